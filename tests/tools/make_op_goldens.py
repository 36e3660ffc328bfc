#!/usr/bin/python3
# Writes the PyTorch results the small-op tests compare with (tests/data/*_golden.inc), as
# hex floats. Inputs are x[i] = ((i * 37) % 101 - 50) / 7 in float32, which C++ computes to
# the same bits. Run with Debian's torch: /usr/bin/python3 tests/tools/make_op_goldens.py
import os
import sys

import torch

HERE = os.path.dirname(os.path.abspath(__file__))
DATA = os.path.join(HERE, "..", "data")
sys.path.insert(0, os.path.join(HERE, "..", "..", "weights", "reference"))
import igev  # noqa: E402  (the model's PyTorch reference)


def pattern(n, shape):
    return (torch.tensor([float((i * 37) % 101 - 50) for i in range(n)], dtype=torch.float32) / 7.0).reshape(shape)


def write(name, what, values):
    lines = [f"// {what}, PyTorch {torch.__version__} CPU; written by tests/tools/make_op_goldens.py"]
    hexes = [float(v).hex() + "f" for v in values.reshape(-1).tolist()]
    lines += ["    " + ", ".join(hexes[i:i + 4]) + "," for i in range(0, len(hexes), 4)]
    with open(os.path.join(DATA, name), "w") as f:
        f.write("\n".join(lines) + "\n")


write("avg_pool_golden.inc", "igev.pool2x(x 1x2x5x7)", igev.pool2x(pattern(70, (1, 2, 5, 7))))
# disp 1x1x2x3 and logits 1x9x8x12 (the pattern from its 6th value): IGEVStereo.upsample.
flat = pattern(6 + 9 * 8 * 12, (-1,))
write("context_upsample_golden.inc", "igev.IGEVStereo.upsample(disp 1x1x2x3, logits 1x9x8x12)",
      igev.IGEVStereo.upsample(None, flat[:6].reshape(1, 1, 2, 3), flat[6:].reshape(1, 9, 8, 12)))
