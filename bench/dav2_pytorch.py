#!/usr/bin/python3
"""The same Depth-Anything-V2 run as `cogstereo bench model --model dav2-vits`, on PyTorch 1.13 CPU with our
reference: seeded weights, preprocessing, forward, resize back; 1 warm-up, median of N.
Run it with OpenBLAS (see bench/dav2_vs_pytorch.sh): the system libblas is the slow
reference BLAS."""
import argparse
import os
import sys
import time

import numpy as np
import torch

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from weights import seeded  # noqa: E402
from weights.reference import dav2  # noqa: E402

p = argparse.ArgumentParser()
p.add_argument("--model", default="dav2-vits")
p.add_argument("--height", type=int, default=480)
p.add_argument("--width", type=int, default=640)
p.add_argument("--input-size", type=int, default=518)
p.add_argument("--reps", type=int, default=3)
args, _ = p.parse_known_args()  # --top, --device and the rest are the Vulkan bench's

torch.set_num_threads(os.cpu_count())
model = dav2.DepthAnythingV2(dav2.CONFIGS[args.model]).eval()
model.load_state_dict(seeded.seeded_state_dict(model, 1))
image = (np.arange(args.height * args.width * 3, dtype=np.uint64) * 2654435761 >> 24).astype(np.uint8)
image = image.reshape(args.height, args.width, 3)
dav2.infer_image(model, image, args.input_size)  # warm-up
times = []
for _ in range(args.reps):
    t0 = time.perf_counter()
    dav2.infer_image(model, image, args.input_size)
    times.append(time.perf_counter() - t0)
blas = "OpenBLAS" if "openblas" in os.environ.get("LD_LIBRARY_PATH", "") else "system libblas"
print(f"PyTorch {torch.__version__} CPU ({torch.get_num_threads()} threads, {blas}): {args.model} "
      f"{args.width}x{args.height}: median {sorted(times)[len(times) // 2]:.3f} s over {args.reps} runs")
