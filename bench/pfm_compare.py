"""Largest difference between two PFM maps (bench/drivers_compare.sh): prints 'identical' or
'max abs D (mean M) of range R'. Debian's /usr/bin/python3 with python3-numpy."""
import sys

import numpy as np


def read_pfm(path):
    with open(path, "rb") as f:
        f.readline()  # PF or Pf
        width, height = map(int, f.readline().split())
        scale = float(f.readline())
        data = np.frombuffer(f.read(), dtype="<f4" if scale < 0 else ">f4")
    return data.reshape(height, width, -1)


a, b = read_pfm(sys.argv[1]), read_pfm(sys.argv[2])
if a.shape != b.shape:
    sys.exit(f"pfm_compare: shapes {a.shape} and {b.shape} differ")
if np.array_equal(a, b):
    print("identical")
else:
    d = np.abs(a.astype(np.float64) - b)
    print(f"max abs {d.max():.2g} (mean {d.mean():.2g}) of range {np.abs(b).max():.3g}")
