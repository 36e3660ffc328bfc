#!/usr/bin/python3
"""Lays out the Middlebury 2006 "Aloe" pair that Debian's opencv-doc ships (OpenCV's stereo
sample: aloeL.jpg, aloeR.jpg and aloeGT.png, full size 1282x1110, JPEG) at third size, 427x370,
as a MiddEval3 scene: OUT/aloe/{im0.png, im1.png, disp0GT.pfm}. This is the real scene the
bundled model is checked on for generalisation: it is not in the repository, and the synthetic
generator never uses it as a texture (weights/train/textures.py).

Third size because full-size disparities reach 211 px, past the bundled model's 96; at third
size they reach 70, as Motorcycle's quarter size reaches 60 px. The images are reduced by area
averaging; the ground truth (full-size disparities, 0 = unknown) by taking each 3x3 block's
centre pixel and dividing by 3, unknown pixels becoming +inf as Middlebury's PFMs mark them.
Middlebury data is free for research use with citation (Hirschmueller and Scharstein, CVPR 2007).

  /usr/bin/python3 weights/tools/sample_aloe.py OUT     # needs: apt-get install opencv-doc
"""
import os
import sys

import cv2
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
from weights.train.synthetic import write_pfm  # noqa: E402

OPENCV_DATA = "/usr/share/doc/opencv-doc/examples/data"
FACTOR = 3


def read(name, flags):
    path = os.path.join(OPENCV_DATA, name)
    image = cv2.imread(path, flags)
    if image is None:
        raise FileNotFoundError(f"cannot read {path}: install Debian's opencv-doc (apt-get install opencv-doc)")
    return image


def third_size(left, right, truth):
    """(left, right, disparity) at 1/FACTOR of the full size, the disparity +inf where unknown."""
    h, w = truth.shape[0] // FACTOR, truth.shape[1] // FACTOR
    small = [cv2.resize(image[:h * FACTOR, :w * FACTOR], (w, h), interpolation=cv2.INTER_AREA)
             for image in (left, right)]
    centres = truth[FACTOR // 2:h * FACTOR:FACTOR, FACTOR // 2:w * FACTOR:FACTOR].astype(np.float32)
    disparity = np.where(centres > 0, centres / FACTOR, np.inf).astype(np.float32)
    return small[0], small[1], disparity


def main(argv):
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    try:
        left, right, truth = (read("aloeL.jpg", cv2.IMREAD_COLOR), read("aloeR.jpg", cv2.IMREAD_COLOR),
                              read("aloeGT.png", cv2.IMREAD_GRAYSCALE))
    except FileNotFoundError as error:
        print(f"sample_aloe: {error}", file=sys.stderr)
        return 1
    left, right, disparity = third_size(left, right, truth)
    scene = os.path.join(argv[1], "aloe")
    os.makedirs(scene, exist_ok=True)
    for name, image in (("im0.png", left), ("im1.png", right)):
        if not cv2.imwrite(os.path.join(scene, name), image):
            print(f"sample_aloe: cannot write {os.path.join(scene, name)}", file=sys.stderr)
            return 1
    write_pfm(os.path.join(scene, "disp0GT.pfm"), disparity)
    print(f"sample: {scene} ({left.shape[1]}x{left.shape[0]}, disparities up to {disparity[np.isfinite(disparity)].max():.1f} px)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
