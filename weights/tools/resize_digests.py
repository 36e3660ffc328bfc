#!/usr/bin/python3
"""Digests of PyTorch's CPU resize outputs, pinned in tests/ops/test_resize.cpp.

The C++ reference (runtime/ops/resize_ref.cpp) claims PyTorch 1.13's CPU results bit for bit.
This prints, for each case, the FNV-1a 64 hash of torch's fp32 output bytes (NCHW order) on the
input test_resize.cpp builds: x[i] = float(((i * 7919 + 13) % 2001) - 1000) / 1000.

    /usr/bin/python3 weights/tools/resize_digests.py
"""
import numpy as np
import torch

# (N, C, H, W, outH, outW, mode); C == 1 takes PyTorch's channels-last bilinear kernel.
CASES = [
    (2, 3, 5, 7, 8, 12, "bilinear"),
    (1, 1, 5, 7, 8, 12, "bilinear"),
    (1, 2, 19, 25, 37, 49, "bilinear"),
    (1, 2, 40, 50, 21, 25, "bilinear"),
    (1, 3, 7, 11, 1, 1, "bilinear"),
    (1, 2, 1, 1, 3, 4, "bilinear"),
    (1, 2, 5, 7, 11, 3, "nearest"),
    (1, 2, 13, 17, 6, 40, "nearest"),
    (1, 1, 3, 7, 29, 11, "nearest"),
    (1, 2, 14, 9, 46, 20, "nearest"),  # 14 -> 46: fp32 indices differ from floor(dst * in / out)
]


def fnv1a64(data: bytes) -> int:
    h = 0xCBF29CE484222325
    for b in data:
        h = ((h ^ b) * 0x100000001B3) & 0xFFFFFFFFFFFFFFFF
    return h


def main():
    print(f"torch {torch.__version__}")
    for n, c, h, w, oh, ow, mode in CASES:
        i = np.arange(n * c * h * w, dtype=np.int64)
        x = ((i * 7919 + 13) % 2001 - 1000).astype(np.float32) / np.float32(1000)
        t = torch.from_numpy(x.reshape(n, c, h, w))
        kwargs = {"align_corners": True} if mode == "bilinear" else {}
        y = torch.nn.functional.interpolate(t, size=(oh, ow), mode=mode, **kwargs)
        digest = fnv1a64(y.contiguous().numpy().astype("<f4").tobytes())
        print(f"    {{{{{n}, {c}, {h}, {w}}}, {oh}, {ow}, ResizeMode::{'BilinearAlignCorners' if mode == 'bilinear' else 'Nearest'}, 0x{digest:016x}ull}},")


if __name__ == "__main__":
    main()
