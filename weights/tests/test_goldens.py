"""The committed goldens are what the reference computes today: regenerating the small cases
gives the same tensors and metadata (a change to the reference must come with new goldens:
run weights/make_goldens.py)."""
import os
import sys
import tempfile
import unittest

import torch

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
sys.path.insert(0, ROOT)
from weights import make_goldens, safetensors_io  # noqa: E402

DATA = os.path.join(ROOT, "tests", "data")


class GoldensUpToDate(unittest.TestCase):
    def test_small_cases_regenerate_identically(self):
        with tempfile.TemporaryDirectory() as tmp:
            for case in ("igev-tiny_64x96", "dav2-tiny_56x84", "cogstereo-tiny_64x96", "cogstereo-demo-bundled_96x128",
                         "raft-stereo-tiny_64x96", "raft-stereo-realtime-tiny_64x96", "selective-igev-tiny_64x96",
                         "cogstereo-selective-tiny_64x96", "cogstereo-raft-tiny_64x96",
                         "cogstereo-raft-realtime-tiny_64x96"):
                with self.subTest(case=case):
                    fresh, fresh_meta = safetensors_io.load(make_goldens.generate(case, tmp))
                    committed, meta = safetensors_io.load(os.path.join(DATA, case + ".safetensors"))
                    # the same stages; their order in the file (the order the reference records
                    # them) is no part of what the goldens promise
                    self.assertEqual(sorted(fresh), sorted(committed))
                    for k in ("model", "config", "seed", "weights", "weight_keys"):
                        self.assertEqual(fresh_meta[k], meta[k], k)
                    for name, t in committed.items():
                        self.assertTrue(torch.allclose(fresh[name], t, rtol=1e-5, atol=1e-6), name)


if __name__ == "__main__":
    unittest.main()
