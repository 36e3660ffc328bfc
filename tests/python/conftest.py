"""What the module tests share: the paths ctest passes (tests/CMakeLists.txt), seeded weights from
the goldens' key lists, and the cogstereo command."""
import os
import subprocess

import numpy as np
import pytest

import cogstereo  # noqa: F401  (from PYTHONPATH=<build>/python, set by ctest)


def env_path(name):
    value = os.environ.get(name)
    if not value:
        pytest.fail(f"{name} is not set: run these tests through ctest (tests/CMakeLists.txt)")
    return value


@pytest.fixture(scope="session")
def seeded(tmp_path_factory):
    """seeded("igev-tiny_64x96", "igev"): a converted file of that golden's shapes, seeded weights."""
    folder = tmp_path_factory.mktemp("weights")

    def make(golden, family):
        out = folder / f"{golden}.safetensors"
        if not out.exists():
            data = env_path("COGSTEREO_TEST_DATA")
            subprocess.run([env_path("COGSTEREO_SEEDED_WEIGHTS"), f"{data}/{golden}.safetensors", family, "13",
                            str(out)], check=True)
        return str(out)

    return make


def cli(*args):
    """Runs the cogstereo command; returns its exit code and standard error."""
    r = subprocess.run([env_path("COGSTEREO_CLI"), *map(str, args)], capture_output=True, text=True,
                       stdin=subprocess.DEVNULL)
    return r.returncode, r.stderr


def read_pfm(path):
    """A one-channel PFM as H x W float32, top row first (the file holds the bottom row first)."""
    with open(path, "rb") as f:
        assert f.readline().strip() == b"Pf"
        width, height = map(int, f.readline().split())
        scale = float(f.readline())
        data = np.frombuffer(f.read(), dtype="<f4" if scale < 0 else ">f4")
    return data.reshape(height, width)[::-1].astype(np.float32)


def pattern(height, width, shift=0):
    """A deterministic H x W x 3 uint8 image with texture for a stereo network."""
    i = np.arange(height * width * 3, dtype=np.int64)
    return ((i * 37 + shift * 11) % 251).astype(np.uint8).reshape(height, width, 3)
