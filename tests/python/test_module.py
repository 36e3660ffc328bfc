"""The Python module: the runners with numpy arrays, the same bits as the command, and a
ValueError, RuntimeError or MemoryError with the runtime's message for what it cannot run."""
import threading

import cv2
import numpy as np
import pytest

import cogstereo
from conftest import cli, pattern, read_pfm


def test_devices_lists_what_the_loader_sees():
    devices = cogstereo.devices()
    assert devices, "no Vulkan device: lavapipe should always be there"
    for d in devices:
        assert set(d) == {"index", "name", "type", "driver", "vulkan", "usable", "unmet_requirement"}
        assert d["usable"] == (d["unmet_requirement"] == "")
    assert cogstereo.__version__.count(".") == 2


def stereo_command(weights, tmp_path, *options):
    """The pair both stereo tests run, written as PNGs; `cogstereo stereo` on them at 2 iterations
    with `options`, its disparity in tmp_path/d.pfm. Returns the pair as RGB arrays."""
    left, right = pattern(48, 70), pattern(48, 70, 3)
    cv2.imwrite(str(tmp_path / "l.png"), left[:, :, ::-1])  # OpenCV writes BGR
    cv2.imwrite(str(tmp_path / "r.png"), right[:, :, ::-1])
    code, err = cli("stereo", "--left", tmp_path / "l.png", "--right", tmp_path / "r.png", "--weights", weights,
                    "--iters", 2, "--out", tmp_path / "d.pfm", *options)
    assert code == 0, err
    return left, right


def test_stereo_gives_the_bits_of_the_command(seeded, tmp_path):
    weights = seeded("igev-tiny_64x96", "igev")
    left, right = stereo_command(weights, tmp_path)
    stereo = cogstereo.Stereo(weights, iters=2)
    assert (stereo.family, stereo.name, stereo.has_uncertainty, stereo.iterations) == ("igev", "igev-tiny", False, 2)
    out = stereo.run(left, right)
    assert set(out) == {"disparity"}
    disparity = out["disparity"]
    assert disparity.dtype == np.float32 and disparity.shape == (48, 70)
    assert np.array_equal(disparity.view(np.uint32), read_pfm(tmp_path / "d.pfm").view(np.uint32))
    # A strided view (BGR reversed) and a Fortran-order copy are the same pixels.
    assert np.array_equal(stereo.run(left[:, :, ::-1][:, :, ::-1], np.asfortranarray(right))["disparity"], disparity)
    assert np.array_equal(cogstereo.read_image(str(tmp_path / "l.png")), left)


def test_stereo_in_fp16_arithmetic_gives_the_bits_of_the_command(seeded, tmp_path):
    weights = seeded("igev-tiny_64x96", "igev")
    left, right = stereo_command(weights, tmp_path, "--precision", "fp16", "--fp16-arithmetic", "on")
    half = cogstereo.Stereo(weights, iters=2, precision="fp16", fp16_arithmetic=True).run(left, right)["disparity"]
    assert np.array_equal(half.view(np.uint32), read_pfm(tmp_path / "d.pfm").view(np.uint32))
    storage = cogstereo.Stereo(weights, iters=2, precision="fp16", fp16_arithmetic=False).run(left, right)["disparity"]
    assert not np.array_equal(half, storage)  # the sums did round to fp16
    assert np.abs(half - storage).max() < 1e-2 * np.abs(storage).max()


def test_stereo_returns_cogstereos_uncertainty(seeded):
    stereo = cogstereo.Stereo(seeded("cogstereo-tiny_64x96", "cogstereo"), iters=1, dav2_input_size=56)
    assert stereo.has_uncertainty
    out = stereo.run(pattern(48, 70), pattern(48, 70, 2))
    assert out["disparity"].shape == out["uncertainty"].shape == (48, 70)
    assert np.isfinite(out["uncertainty"]).all()


def test_stereo_runs_raft_stereo_with_the_bits_of_the_command(seeded, tmp_path):
    weights = seeded("raft-stereo-realtime-tiny_64x96", "raft-stereo")
    left, right = pattern(48, 70), pattern(48, 70, 5)
    cv2.imwrite(str(tmp_path / "l.png"), left[:, :, ::-1])
    cv2.imwrite(str(tmp_path / "r.png"), right[:, :, ::-1])
    code, err = cli("stereo", "--left", tmp_path / "l.png", "--right", tmp_path / "r.png", "--weights", weights,
                    "--iters", 2, "--out", tmp_path / "d.pfm")
    assert code == 0, err
    stereo = cogstereo.Stereo(weights, iters=2)
    assert (stereo.family, stereo.name, stereo.has_uncertainty) == ("raft-stereo", "raft-stereo-realtime-tiny", False)
    disparity = stereo.run(left, right)["disparity"]
    assert np.array_equal(disparity.view(np.uint32), read_pfm(tmp_path / "d.pfm").view(np.uint32))


def test_mono_gives_the_bits_of_the_command(seeded, tmp_path):
    weights = seeded("dav2-tiny_56x84", "dav2")
    image = pattern(40, 50, 1)
    cv2.imwrite(str(tmp_path / "i.png"), image[:, :, ::-1])
    code, err = cli("mono", "--image", tmp_path / "i.png", "--weights", weights, "--input-size", 56,
                    "--out", tmp_path / "depth.pfm")
    assert code == 0, err
    mono = cogstereo.Mono(weights, input_size=56)
    assert mono.name == "dav2-tiny"
    depth = mono.run(image)
    assert depth.dtype == np.float32 and depth.shape == (40, 50)
    assert np.array_equal(depth.view(np.uint32), read_pfm(tmp_path / "depth.pfm").view(np.uint32))


def test_run_releases_the_gil_while_the_device_works(seeded):
    stereo = cogstereo.Stereo(seeded("igev-tiny_64x96", "igev"), iters=8)
    left, right = pattern(64, 96), pattern(64, 96, 3)
    state = {"running": False, "done": False}

    def work():
        state["running"] = True
        stereo.run(left, right)
        state["done"] = True

    worker = threading.Thread(target=work)
    worker.start()
    ticks = 0  # loops of this thread while the worker is inside run(): none if run() held the GIL
    while not state["done"]:
        if state["running"]:
            ticks += 1
        threading.Event().wait(0.001)
    worker.join()
    assert ticks >= 20, ticks


def test_bad_input_raises_value_error_with_the_runtimes_message(seeded):
    stereo = cogstereo.Stereo(seeded("igev-tiny_64x96", "igev"), iters=1)
    good = pattern(48, 64)
    cases = [
        ((good.astype(np.float32), good), "left must have dtype uint8 (8-bit RGB), got float32"),
        ((good, good[:, :, 0]), "right must be H x W x 3 (RGB), got shape (48, 64)"),
        ((good, np.zeros((48, 64, 4), np.uint8)), "right must be H x W x 3 (RGB), got shape (48, 64, 4)"),
        ((good, np.zeros((0, 64, 3), np.uint8)), "right must be H x W x 3 (RGB), got shape (0, 64, 3)"),
        ((good.tolist(), good), "left must be a numpy array (H x W x 3 uint8 RGB), got list"),
        ((good, pattern(48, 60)), "left image is 64x48 but right image is 60x48; a stereo pair must have one size"),
        ((pattern(20, 30), pattern(20, 30)), "image 30x20 is too small for IGEV"),
    ]
    for args, message in cases:
        with pytest.raises(ValueError) as e:
            stereo.run(*args)
        assert message in str(e.value)
    with pytest.raises(ValueError, match="runner option iterations is 0; expected 1 to 1000"):
        cogstereo.Stereo(seeded("igev-tiny_64x96", "igev"), iters=0)
    with pytest.raises(ValueError, match="precision must be 'fp32' or 'fp16', got 'fp64'"):
        cogstereo.Stereo(seeded("igev-tiny_64x96", "igev"), precision="fp64")
    with pytest.raises(ValueError, match="fp16_arithmetic applies to precision='fp16', got precision='fp32'"):
        cogstereo.Stereo(seeded("igev-tiny_64x96", "igev"), fp16_arithmetic=True)
    with pytest.raises(ValueError, match="dav2InputSize is 50; expected a positive multiple of 14"):
        cogstereo.Mono(seeded("dav2-tiny_56x84", "dav2"), input_size=50)
    with pytest.raises(ValueError, match="image must have dtype uint8"):
        cogstereo.Mono(seeded("dav2-tiny_56x84", "dav2"), input_size=56).run(good.astype(np.int16))


def test_device_and_weights_problems_raise_runtime_error(seeded, tmp_path):
    with pytest.raises(RuntimeError, match="cannot open weights '/no/such.safetensors'"):
        cogstereo.Stereo("/no/such.safetensors")
    with pytest.raises(RuntimeError, match="hold a dav2 model, not a stereo network"):
        cogstereo.Stereo(seeded("dav2-tiny_56x84", "dav2"))
    with pytest.raises(RuntimeError, match="expected a Depth-Anything-V2 model"):
        cogstereo.Mono(seeded("igev-tiny_64x96", "igev"))
    with pytest.raises(RuntimeError, match="no device matches 'no-such-gpu'"):
        cogstereo.Stereo(seeded("igev-tiny_64x96", "igev"), device="no-such-gpu")
    torn = tmp_path / "torn.safetensors"
    torn.write_bytes(open(seeded("igev-tiny_64x96", "igev"), "rb").read()[:1000])
    with pytest.raises(RuntimeError, match="torn.safetensors"):
        cogstereo.Stereo(str(torn))
    with pytest.raises(OSError, match="cannot read image '/no/such.png'"):
        cogstereo.read_image("/no/such.png")


def test_device_memory_and_device_loss_raise_memory_error_and_runtime_error(seeded, monkeypatch):
    weights = seeded("igev-tiny_64x96", "igev")
    image = pattern(48, 70)
    # Both are read when the runner's Context is made.
    monkeypatch.setenv("COGSTEREO_DEVICE_MEMORY_LIMIT", "1M")
    with pytest.raises(MemoryError, match="limited to 1.0 MiB by the device memory limit"):
        cogstereo.Stereo(weights, iters=2).run(image, image)
    monkeypatch.delenv("COGSTEREO_DEVICE_MEMORY_LIMIT")
    monkeypatch.setenv("COGSTEREO_SIMULATE_GPU_FAULT", "device-lost")
    with pytest.raises(RuntimeError, match="was lost while running the warm-up dispatches"):
        cogstereo.Stereo(weights, iters=2).run(image, image)
