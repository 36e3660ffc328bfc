#!/usr/bin/python3
"""The same run as `cogstereo bench model` of a stereo network, on PyTorch 1.13 CPU with our reference: seeded
weights, forward in test mode (IGEV, Selective-IGEV and RAFT-Stereo pad to multiples of 32; CogStereo takes multiples of 32
and the left image through DAv2's preprocessing, which is timed); 1 warm-up, median of N, and
the process's peak RSS. Run it with OpenBLAS (see bench/stereo_vs_pytorch.sh)."""
import argparse
import os
import resource
import sys
import time

import numpy as np
import torch

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from weights import models, seeded  # noqa: E402
from weights.reference import dav2  # noqa: E402

p = argparse.ArgumentParser()
p.add_argument("--model", default="igev",
               help="igev, selective-igev, raft-stereo, raft-stereo-realtime, cogstereo-vits|vitb|vitl")
p.add_argument("--height", type=int, default=480)
p.add_argument("--width", type=int, default=640)
p.add_argument("--iters", type=int, default=32)
p.add_argument("--reps", type=int, default=1)
args, _ = p.parse_known_args()  # --device and --top are the Vulkan bench's

torch.set_num_threads(os.cpu_count())
model = models.build(args.model).eval()
model.load_state_dict(seeded.seeded_state_dict(model, 1))
n = args.height * args.width * 3
pixels = lambda k: ((np.arange(n, dtype=np.uint64) + k) * 2654435761 >> 24 & 255).astype(np.float32)
hwc = [pixels(0).reshape(args.height, args.width, 3), pixels(7).reshape(args.height, args.width, 3)]
left, right = (torch.from_numpy(x).permute(2, 0, 1)[None].contiguous() for x in hwc)


def run():
    with torch.no_grad():
        if models.family(args.model) in ("igev", "selective-igev", "raft-stereo"):
            return model.predict(left, right, iters=args.iters)
        image = dav2.preprocess(hwc[0].astype(np.uint8), 518)  # the left image, as BGR bytes
        return model(left, right, image, iters=args.iters, test_mode=True)


run()  # warm-up
times = []
for _ in range(args.reps):
    t0 = time.perf_counter()
    run()
    times.append(time.perf_counter() - t0)
blas = "OpenBLAS" if "openblas" in os.environ.get("LD_LIBRARY_PATH", "") else "system libblas"
rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
print(f"PyTorch {torch.__version__} CPU ({torch.get_num_threads()} threads, {blas}): {args.model} "
      f"{args.width}x{args.height}, {args.iters} iterations: median {sorted(times)[len(times) // 2]:.3f} s over "
      f"{args.reps} runs, peak RSS {rss:.0f} MiB")
