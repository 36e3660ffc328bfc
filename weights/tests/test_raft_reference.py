"""Tests of our RAFT-Stereo reference (weights/reference/raft_stereo.py). Its agreement with
upstream's code is measured by weights/tools/compare_raft_upstream.py (docs/models.md §8 gives
the figures); these tests hold what does not need upstream: the checkpoints' exact keys, the
op semantics §8 names, the slow-fast schedule, shapes, hooks and determinism.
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
from reference.raft_stereo import CONFIGS, CorrelationPyramid, RAFTStereo, RAFTStereoConfig, convex_upsample  # noqa: E402
from key_listing import key_listing  # noqa: E402

KEYS = {  # key list file -> (config, SHA-256 of the file, key count, float parameters)
    "raft_stereo_sceneflow.txt": ("raft-stereo", "6648402a", 337, 11_125_584),
    "raft_stereo_realtime.txt": ("raft-stereo-realtime", "190f359f", 309, 9_874_976),
}


def stereo_pair(seed, h=64, w=96):
    gen = torch.Generator().manual_seed(seed)
    return torch.rand(1, 3, h, w, generator=gen) * 255, torch.rand(1, 3, h, w, generator=gen) * 255


class KeysTest(unittest.TestCase):
    def test_key_lists_match_the_public_checkpoints(self):
        for filename, (config, digest, count, parameters) in KEYS.items():
            with self.subTest(config=config):
                path = os.path.join(HERE, "..", "keys", filename)
                with open(path, "rb") as f:
                    content = f.read()
                self.assertTrue(hashlib.sha256(content).hexdigest().startswith(digest), f"{filename} changed")
                model = RAFTStereo(CONFIGS[config])
                self.assertEqual(key_listing(model), content.decode().splitlines())
                self.assertEqual(len(model.state_dict()), count)
                floats = sum(v.numel() for k, v in model.state_dict().items() if v.is_floating_point())
                self.assertEqual(floats, parameters)

    def test_a_prefixed_checkpoint_loads_strictly(self):
        source = RAFTStereo(CONFIGS["raft-stereo-tiny"])
        prefixed = {"module." + k: v for k, v in source.state_dict().items()}
        target = RAFTStereo(CONFIGS["raft-stereo-tiny"])
        target.load_state_dict({k[len("module."):]: v for k, v in prefixed.items()}, strict=True)
        for k, v in source.state_dict().items():
            self.assertTrue(torch.equal(v, target.state_dict()[k]), k)

    def test_bad_configs_are_refused(self):
        for kwargs in ({"hidden_dims": (32, 64, 32)}, {"n_gru_layers": 4}, {"n_downsample": 1},
                       {"context_norm": "layer"}):
            with self.subTest(**kwargs), self.assertRaises(ValueError):
                RAFTStereoConfig(**kwargs)


class OpsTest(unittest.TestCase):
    def test_correlation_is_scaled_pooled_with_floor_and_sampled_with_zeros(self):
        gen = torch.Generator().manual_seed(3)
        left, right = torch.randn(1, 16, 2, 11, generator=gen), torch.randn(1, 16, 2, 11, generator=gen)
        pyramid = CorrelationPyramid(left, right, levels=3, radius=1)
        direct = torch.einsum("bchx,bchy->bhxy", left, right) / 4.0  # sqrt(16)
        torch.testing.assert_close(pyramid.all_pairs, direct)
        self.assertEqual([level.shape[-1] for level in pyramid.levels], [11, 5, 2])  # odd widths floor
        x_right = torch.full((1, 1, 2, 11), 2.25)
        out = pyramid(x_right)
        self.assertEqual(out.shape, (1, 9, 2, 11))
        row = pyramid.levels[0][0, 0]  # pixel (0, 0): taps at 1.25, 2.25, 3.25
        expected = [0.75 * row[t] + 0.25 * row[t + 1] for t in (1, 2, 3)]
        torch.testing.assert_close(out[0, :3, 0, 0], torch.stack(expected))
        far = pyramid(torch.full((1, 1, 2, 11), -10.0))  # level 2 taps at -3.5 .. -1.5
        self.assertEqual(far.abs().max().item(), 0.0)  # every tap left of the row reads zero

    def test_convex_upsampling_against_a_loop(self):
        gen = torch.Generator().manual_seed(4)
        f, h, w = 4, 3, 5
        flow = torch.randn(1, 1, h, w, generator=gen)
        mask = torch.randn(1, 9 * f * f, h, w, generator=gen)
        up = convex_upsample(flow, mask, f)
        padded = F.pad(f * flow, (1, 1, 1, 1))
        for y in range(h * f):
            for x in range(w * f):
                cy, cx, i, j = y // f, x // f, y % f, x % f
                logits = torch.stack([mask[0, k * f * f + i * f + j, cy, cx] for k in range(9)])
                weights = torch.softmax(logits, 0)
                taps = torch.stack([padded[0, 0, cy + k // 3, cx + k % 3] for k in range(9)])
                self.assertAlmostEqual(up[0, 0, y, x].item(), (weights * taps).sum().item(), places=5)


class ForwardTest(unittest.TestCase):
    def test_shapes_record_and_determinism(self):
        for name in ("raft-stereo-tiny", "raft-stereo-realtime-tiny"):
            with self.subTest(name=name):
                torch.manual_seed(0)
                model = RAFTStereo(CONFIGS[name]).eval()
                left, right = stereo_pair(1)
                record = {}
                with torch.no_grad():
                    out = model(left, right, iters=2, record=record)
                    again = model(left, right, iters=2)
                self.assertEqual(out.shape, (1, 1, 64, 96))
                self.assertTrue(torch.equal(out, again))
                f = CONFIGS[name].factor
                self.assertEqual(record["fmap_left"].shape, (1, 256, 64 // f, 96 // f))
                self.assertEqual(len(record["net"]), CONFIGS[name].n_gru_layers)
                self.assertEqual(record["up_mask"].shape[1], 9 * f * f)
                self.assertTrue(torch.equal(record["disp_up"], out))

    def test_slow_fast_runs_the_coarse_gru_again(self):
        calls = []
        model = RAFTStereo(CONFIGS["raft-stereo-realtime-tiny"]).eval()
        model.update_block.gru16.register_forward_hook(lambda *args: calls.append("gru16"))
        model.update_block.gru08.register_forward_hook(lambda *args: calls.append("gru08"))
        model.update_block.gru32.register_forward_hook(lambda *args: calls.append("gru32"))
        with torch.no_grad():
            model(*stereo_pair(2), iters=3)
        self.assertEqual(calls, ["gru16", "gru16", "gru08"] * 3)  # two levels: gru32 never runs

    def test_hooks_take_effect(self):
        class Freeze:
            def on_iteration(self, k, disp_new, disp_prev):
                return torch.full_like(disp_new, 1.5)
        model = RAFTStereo(CONFIGS["raft-stereo-tiny"]).eval()
        record = {}
        with torch.no_grad():
            model(*stereo_pair(3), iters=2, record=record, hooks=Freeze())
        self.assertTrue(torch.equal(record["disp_iter_1"], torch.full_like(record["disp_iter_1"], 1.5)))

    def test_predict_pads_any_size_and_training_returns_every_iteration(self):
        model = RAFTStereo(CONFIGS["raft-stereo-tiny"]).eval()
        left, right = stereo_pair(4, 50, 70)
        self.assertEqual(model.predict(left, right, iters=1).shape, (1, 1, 50, 70))
        with torch.no_grad():
            preds = model(*stereo_pair(5), iters=3, test_mode=False)
        self.assertEqual(len(preds), 3)
        with self.assertRaises(ValueError):
            model(*stereo_pair(6, 50, 70), iters=1)


if __name__ == "__main__":
    unittest.main()
