#!/usr/bin/python3
"""Lays out the Middlebury 2014 "Motorcycle" pair that Debian's python3-skimage ships (quarter
size, 741x500, docs/design.md §6) as a MiddEval3 scene, so `cogstereo demo` and
`cogstereo eval --dataset middlebury` read it: OUT/motorcycle/{im0.png, im1.png, disp0GT.pfm}.
The ground truth's +inf (no ground truth) stays +inf in the PFM, as Middlebury writes it.
Middlebury data is free for research use with citation (Scharstein et al., GCPR 2014).

  /usr/bin/python3 weights/tools/sample_motorcycle.py OUT
"""
import os
import shutil
import sys

import numpy as np

SKIMAGE_DATA = "/usr/lib/python3/dist-packages/skimage/data"


def write_pfm(path, disparity):
    """Grey PFM, little endian (negative scale), rows bottom to top."""
    h, w = disparity.shape
    with open(path, "wb") as f:
        f.write(f"Pf\n{w} {h}\n-1\n".encode("ascii"))
        f.write(np.ascontiguousarray(disparity[::-1], dtype="<f4").tobytes())


def main(argv):
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    scene = os.path.join(argv[1], "motorcycle")
    os.makedirs(scene, exist_ok=True)
    for name, target in (("motorcycle_left.png", "im0.png"), ("motorcycle_right.png", "im1.png")):
        shutil.copyfile(os.path.join(SKIMAGE_DATA, name), os.path.join(scene, target))
    with np.load(os.path.join(SKIMAGE_DATA, "motorcycle_disp.npz")) as npz:
        write_pfm(os.path.join(scene, "disp0GT.pfm"), npz["arr_0"].astype(np.float32))
    print(f"sample: {scene}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
