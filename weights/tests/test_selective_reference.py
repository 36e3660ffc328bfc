"""Tests of our Selective-IGEV reference (weights/reference/selective_igev.py). Its agreement with
upstream's code is measured by weights/tools/compare_selective_upstream.py (docs/models.md §8);
these tests hold the checkpoint's exact keys, the front end shared with IGEV, the Selective
Recurrent Unit's mixing, the attention modules and the mask scale.
"""
import hashlib
import os
import sys
import unittest

import torch
import torch.nn.functional as F

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, ".."))
sys.path.insert(0, HERE)  # key_listing.py
from reference.igev import CONFIGS as IGEV_CONFIGS  # noqa: E402
from reference.igev import IGEVConfig, IGEVStereo  # noqa: E402
from reference.selective_igev import (CONFIGS, ChannelAttention, SelectiveConvGRU, SelectiveIGEV,  # noqa: E402
                                      SpatialAttention)
from key_listing import key_listing  # noqa: E402

KEYS_SHA256_PREFIX = "6acf5232"


def stereo_pair(seed, h=64, w=96):
    gen = torch.Generator().manual_seed(seed)
    return torch.rand(1, 3, h, w, generator=gen) * 255, torch.rand(1, 3, h, w, generator=gen) * 255


class SelectiveTest(unittest.TestCase):
    def test_key_list_matches_the_public_checkpoint(self):
        with open(os.path.join(HERE, "..", "keys", "selective_igev.txt"), "rb") as f:
            content = f.read()
        self.assertTrue(hashlib.sha256(content).hexdigest().startswith(KEYS_SHA256_PREFIX))
        model = SelectiveIGEV(CONFIGS["selective-igev"])
        self.assertEqual(key_listing(model), content.decode().splitlines())
        self.assertEqual(sum(v.numel() for v in model.state_dict().values() if v.is_floating_point()), 13_179_172)

    def test_front_end_is_igevs(self):
        torch.manual_seed(1)
        selective = SelectiveIGEV(CONFIGS["selective-igev-tiny"]).eval()
        igev = IGEVStereo(IGEV_CONFIGS["igev-tiny"]).eval()
        shared = {k: v for k, v in selective.state_dict().items() if k in igev.state_dict()}
        igev.load_state_dict({**igev.state_dict(), **shared})
        left, right = stereo_pair(2)
        a, b = {}, {}
        with torch.no_grad():
            selective(left, right, iters=1, record=a)
            igev(left, right, iters=1, record=b)
        for name in ("geo_volume", "init_disp", "all_pairs_corr", "net.0"):
            first = a[name] if "." not in name else a[name.split(".")[0]][0]
            second = b[name] if "." not in name else b[name.split(".")[0]][0]
            self.assertTrue(torch.equal(first, second), name)

    def test_selective_unit_mixes_small_and_large_by_attention(self):
        torch.manual_seed(3)
        unit = SelectiveConvGRU(4, 6)
        h, x = torch.randn(1, 4, 5, 7), torch.randn(1, 6, 5, 7)
        small, large = unit.small_gru(h, x), unit.large_gru(h, x)
        torch.testing.assert_close(unit(torch.ones(1, 1, 5, 7), h, x), small)
        torch.testing.assert_close(unit(torch.zeros(1, 1, 5, 7), h, x), large)
        att = torch.rand(1, 1, 5, 7)
        torch.testing.assert_close(unit(att, h, x[:, :2], x[:, 2:]), small * att + large * (1 - att))
        self.assertEqual(unit.small_gru.convz.kernel_size, (1, 1))
        self.assertEqual(unit.large_gru.convz.kernel_size, (3, 3))

    def test_attention_modules(self):
        torch.manual_seed(4)
        x = torch.randn(1, 32, 6, 8)
        cam, sam = ChannelAttention(32), SpatialAttention()
        fc = cam.fc
        expected = torch.sigmoid(fc(x.mean((2, 3), keepdim=True)) + fc(x.amax((2, 3), keepdim=True)))
        torch.testing.assert_close(cam(x), expected)
        pooled = torch.cat((x.mean(1, keepdim=True), x.amax(1, keepdim=True)), 1)
        torch.testing.assert_close(sam(x), torch.sigmoid(F.conv2d(pooled, sam.samconv.weight, padding=3)))

    def test_context_record_and_mask_scale(self):
        model = SelectiveIGEV(CONFIGS["selective-igev-tiny"]).eval()
        record = {}
        with torch.no_grad():
            model(*stereo_pair(5), iters=2, record=record)
        inp, att = record["context"][0]
        self.assertEqual(att.shape, (1, 1, 16, 24))
        self.assertTrue(torch.equal(inp, model.cam(record["inp"][0]) * record["inp"][0]))
        captured = {}
        model.update_block.mask_feat_4.register_forward_hook(lambda m, a, out: captured.setdefault("raw", out))
        with torch.no_grad():
            model(*stereo_pair(5), iters=1, record=(record := {}))
        torch.testing.assert_close(record["mask_feat"], 0.25 * captured["raw"])

    def test_one_gru_level_is_refused(self):
        with self.assertRaises(ValueError):
            SelectiveIGEV(IGEVConfig(hidden_dims=(32, 32, 32), corr_radius=2, max_disp=64, n_gru_layers=1))


if __name__ == "__main__":
    unittest.main()
