#!/usr/bin/python3
"""A small Middlebury-layout dataset for the Slurm test: ROOT/<scene>/{im0.png, im1.png,
disp0GT.pfm} from weights/train/synthetic.py's scenes (exact ground truth; occluded pixels are
+inf, as invalid).

  tests/cluster/make_tree.py ROOT --scenes 12 --size 64x96
"""
import argparse
import os
import sys

import cv2
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
from weights.train import synthetic  # noqa: E402


def write_pfm(path, image):
    """Grey PFM, little endian, bottom row first."""
    with open(path, "wb") as f:
        f.write(f"Pf\n{image.shape[1]} {image.shape[0]}\n-1\n".encode())
        f.write(np.flipud(image).astype("<f4").tobytes())


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("root")
    p.add_argument("--scenes", type=int, default=12)
    p.add_argument("--size", default="64x96", help="HxW")
    args = p.parse_args()
    h, w = (int(v) for v in args.size.split("x"))
    for i in range(args.scenes):
        s = synthetic.generate(i, h, w, w // 4)
        scene = os.path.join(args.root, f"scene{i:03d}")
        os.makedirs(scene, exist_ok=True)
        cv2.imwrite(os.path.join(scene, "im0.png"), cv2.cvtColor(s["left"], cv2.COLOR_RGB2BGR))
        cv2.imwrite(os.path.join(scene, "im1.png"), cv2.cvtColor(s["right"], cv2.COLOR_RGB2BGR))
        gt = np.where(s["occlusion"], np.inf, s["disparity"]).astype(np.float32)
        write_pfm(os.path.join(scene, "disp0GT.pfm"), gt)


if __name__ == "__main__":
    main()
