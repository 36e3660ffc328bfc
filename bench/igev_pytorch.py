#!/usr/bin/python3
"""The same IGEV-Stereo run as cogstereo-bench-igev, on PyTorch 1.13 CPU with our reference:
seeded weights, padding, forward in test mode; 1 warm-up, median of N, and the process's
peak RSS. Run it with OpenBLAS (see bench/igev_vs_pytorch.sh)."""
import argparse
import os
import resource
import sys
import time

import numpy as np
import torch

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from weights import seeded  # noqa: E402
from weights.reference import igev  # noqa: E402

p = argparse.ArgumentParser()
p.add_argument("--height", type=int, default=480)
p.add_argument("--width", type=int, default=640)
p.add_argument("--iters", type=int, default=32)
p.add_argument("--reps", type=int, default=1)
args, _ = p.parse_known_args()  # --device is the Vulkan bench's

torch.set_num_threads(os.cpu_count())
model = igev.IGEVStereo(igev.CONFIGS["igev"]).eval()
model.load_state_dict(seeded.seeded_state_dict(model, 1))
n = args.height * args.width * 3
pixels = lambda k: torch.from_numpy(((np.arange(n, dtype=np.uint64) + k) * 2654435761 >> 24 & 255).astype(np.float32))
left = pixels(0).view(args.height, args.width, 3).permute(2, 0, 1)[None].contiguous()
right = pixels(7).view(args.height, args.width, 3).permute(2, 0, 1)[None].contiguous()
model.predict(left, right, iters=args.iters)  # warm-up
times = []
for _ in range(args.reps):
    t0 = time.perf_counter()
    model.predict(left, right, iters=args.iters)
    times.append(time.perf_counter() - t0)
blas = "OpenBLAS" if "openblas" in os.environ.get("LD_LIBRARY_PATH", "") else "system libblas"
rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
print(f"PyTorch {torch.__version__} CPU ({torch.get_num_threads()} threads, {blas}): igev {args.width}x{args.height}, "
      f"{args.iters} iterations: median {sorted(times)[len(times) // 2]:.3f} s over {args.reps} runs, "
      f"peak RSS {rss:.0f} MiB")
