"""The acceptance run: the bundled CogStereo on the Middlebury Motorcycle pair gives, through
Python, the bits `cogstereo stereo` gives (disparity and uncertainty)."""
import subprocess

import numpy as np

import cogstereo
from conftest import cli, env_path, read_pfm


def test_python_gives_the_bits_of_cogstereo_stereo_on_motorcycle(tmp_path):
    source = env_path("COGSTEREO_SOURCE_DIR")
    subprocess.run(["/usr/bin/python3", f"{source}/weights/tools/sample_motorcycle.py", str(tmp_path)], check=True)
    scene, weights = tmp_path / "motorcycle", env_path("COGSTEREO_BUNDLED_WEIGHTS")
    code, err = cli("stereo", "--left", scene / "im0.png", "--right", scene / "im1.png", "--weights", weights,
                    "--iters", 2, "--out", tmp_path / "d.pfm", "--uncertainty", tmp_path / "u.pfm")
    assert code == 0, err
    import cv2  # the pair as a Python user reads it: OpenCV's BGR, reversed to RGB
    left = cv2.imread(str(scene / "im0.png"))[:, :, ::-1]
    right = cv2.imread(str(scene / "im1.png"))[:, :, ::-1]
    out = cogstereo.Stereo(weights, iters=2).run(left, right)
    assert out["disparity"].shape == (500, 741)
    for key, pfm in (("disparity", "d.pfm"), ("uncertainty", "u.pfm")):
        assert np.array_equal(out[key].view(np.uint32), read_pfm(tmp_path / pfm).view(np.uint32)), key
