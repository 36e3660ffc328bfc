"""Tests of our IGEV-Stereo reference (weights/reference/igev.py).

    /usr/bin/python3 -m unittest discover -s weights/tests -p 'test_igev*.py'     (from the repo root)

The checkpoint key list is weights/keys/igev_sceneflow.txt (IGEV_KEYS overrides the path); its
embedded SHA-256 also pins the list.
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
from reference.igev import (CONFIGS, IGEVStereo, build_gwc_volume, context_upsample,  # noqa: E402
                            lerp_zero_pad, load_checkpoint, pad_to_multiple, pool2x, unpad)
from key_listing import key_listing  # noqa: E402

KEYS_SHA256 = "b3c65060f189463c731eed532733914ee11efd0ed2c67acff947d4fdf2914a43"
KEYS_COUNT = 770
H, W, ITERS = 64, 96, 3


def find_keys_file():
    """The committed key list of upstream's sceneflow.pth, or another given by $IGEV_KEYS."""
    candidates = [os.environ.get("IGEV_KEYS", ""), os.path.join(HERE, "..", "keys", "igev_sceneflow.txt")]
    return next((p for p in candidates if p and os.path.isfile(p)), None)


def stereo_pair(seed, h=H, w=W):
    gen = torch.Generator().manual_seed(seed)
    return torch.rand(1, 3, h, w, generator=gen) * 255, torch.rand(1, 3, h, w, generator=gen) * 255


def run(model, seed=0, **kw):
    record = {}
    left, right = stereo_pair(seed)
    with torch.no_grad():
        out = model(left, right, iters=ITERS, record=record, **kw)
    return out, record


class CallLog:
    """Hooks that log each call's shapes; on_context / on_iteration return their inputs."""

    def __init__(self):
        self.cost, self.context, self.iterations = [], [], []

    def on_cost(self, logits, geo_volume):
        self.cost.append((tuple(logits.shape), tuple(geo_volume.shape)))

    def on_context(self, level, cz, cr, cq):
        self.context.append((level, tuple(cz.shape), tuple(cr.shape), tuple(cq.shape)))
        return cz, cr, cq

    def on_iteration(self, k, disp_new, disp_prev):
        self.iterations.append((k, tuple(disp_new.shape), tuple(disp_prev.shape)))
        return disp_new


class TestCheckpointKeys(unittest.TestCase):
    def test_key_list_matches_spec(self):
        lines = key_listing(IGEVStereo(CONFIGS["igev"]))
        self.assertEqual(len(lines), KEYS_COUNT)
        path = find_keys_file()
        self.assertIsNotNone(path, "weights/keys/igev_sceneflow.txt is missing")
        with open(path) as f:
            self.assertEqual(lines, f.read().splitlines())
        digest = hashlib.sha256(("\n".join(lines) + "\n").encode()).hexdigest()
        self.assertEqual(digest, KEYS_SHA256)

    def test_strict_load_of_prefixed_checkpoint(self):
        model = IGEVStereo(CONFIGS["igev"])
        gen = torch.Generator().manual_seed(1)
        checkpoint = {}
        for line in key_listing(model):  # same listing as the spec file (checked above)
            name, shape, dtype = line.split()
            if dtype == "int64":
                checkpoint[name] = torch.tensor(7, dtype=torch.int64)
            else:
                dims = [] if shape == "scalar" else [int(s) for s in shape.split("x")]
                checkpoint[name] = torch.randn(dims, generator=gen)
        load_checkpoint(model, checkpoint)  # strict=True inside
        state = model.state_dict()
        for name in ("feature.block3.1.2.conv_pwl.weight", "cnet.layer2.0.downsample.1.running_var",
                     "update_block.gru04.convq.bias", "spx_4.0.conv.weight"):
            self.assertTrue(torch.equal(state[name], checkpoint["module." + name]), name)
        self.assertEqual(int(state["cost_agg.conv1.0.bn.num_batches_tracked"]), 7)


class TestForward(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        torch.manual_seed(0)
        cls.models = {name: IGEVStereo(cfg).eval() for name, cfg in CONFIGS.items()}

    def check_record(self, cfg, out, record):
        b, h, w, num_disp = 1, H // 4, W // 4, cfg.max_disp // 4
        hidden, levels = cfg.hidden_dim, cfg.n_gru_layers
        expected = {
            "stem_2_left": (b, 32, H // 2, W // 2), "stem_2_right": (b, 32, H // 2, W // 2),
            "stem_4_left": (b, 48, h, w), "stem_4_right": (b, 48, h, w),
            "match_left": (b, 96, h, w), "match_right": (b, 96, h, w),
            "gwc_volume": (b, 8, num_disp, h, w), "gwc_attended": (b, 8, num_disp, h, w),
            "geo_volume": (b, 8, num_disp, h, w), "cost_logits": (b, num_disp, h, w),
            "init_disp": (b, 1, h, w), "all_pairs_corr": (b, h, w, w),
            "geo_feat_0": (b, cfg.corr_levels * (2 * cfg.corr_radius + 1) * 9, h, w),
            "mask_feat": (b, 32, h, w), "disp_up": (b, 1, H, W),
        }
        expected.update({f"disp_iter_{k}": (b, 1, h, w) for k in range(ITERS)})
        features = [(b, 48, h, w), (b, 64, h // 2, w // 2), (b, 192, h // 4, w // 4), (b, 160, h // 8, w // 8)]
        level_shapes = [(b, hidden, h >> i, w >> i) for i in range(levels)]
        for name, shape in expected.items():
            self.assertEqual(tuple(record[name].shape), shape, name)
            self.assertTrue(torch.isfinite(record[name]).all(), name)
        for side in ("left", "right"):
            self.assertEqual([tuple(f.shape) for f in record[f"features_{side}"]], features)
        self.assertEqual([tuple(t.shape) for t in record["net"]], level_shapes)
        self.assertEqual([tuple(t.shape) for t in record["inp"]], level_shapes)
        self.assertEqual([tuple(t.shape) for czrq in record["context"] for t in czrq],
                         [s for s in level_shapes for _ in range(3)])
        self.assertEqual(tuple(out.shape), (b, 1, H, W))
        self.assertTrue(torch.isfinite(out).all())
        self.assertTrue(torch.equal(out, record["disp_up"]))

    def test_forward_shapes_and_record(self):
        for name, model in self.models.items():
            with self.subTest(config=name):
                out, record = run(model)
                self.check_record(model.cfg, out, record)

    def test_deterministic(self):
        for name, model in self.models.items():
            with self.subTest(config=name):
                a, rec_a = run(model, seed=3)
                b, rec_b = run(model, seed=3)
                self.assertTrue(torch.equal(a, b))
                self.assertTrue(torch.equal(rec_a["geo_volume"], rec_b["geo_volume"]))

    def test_hooks_called_with_expected_shapes(self):
        model = self.models["igev-tiny"]
        cfg, h, w = model.cfg, H // 4, W // 4
        log = CallLog()
        out, _ = run(model, hooks=log)
        num_disp, hidden = cfg.max_disp // 4, cfg.hidden_dim
        self.assertEqual(log.cost, [((1, num_disp, h, w), (1, 8, num_disp, h, w))])
        self.assertEqual(log.context, [(i, *[(1, hidden, h >> i, w >> i)] * 3) for i in range(cfg.n_gru_layers)])
        self.assertEqual(log.iterations, [(k, (1, 1, h, w), (1, 1, h, w)) for k in range(ITERS)])
        # Identity hooks change nothing.
        self.assertTrue(torch.equal(out, run(model)[0]))

    def test_hooks_take_effect_and_missing_methods_are_noops(self):
        model = self.models["igev-tiny"]

        class Replace:  # no on_cost: must be skipped
            def on_context(self, level, cz, cr, cq):
                return (cz + 1, cr, cq) if level == 0 else (cz, cr, cq)

            def on_iteration(self, k, disp_new, disp_prev):
                return torch.full_like(disp_new, 5.0)

        out, record = run(model, hooks=Replace())
        _, plain = run(model)
        self.assertTrue(torch.equal(record["context"][0][0], plain["context"][0][0] + 1))
        for k in range(ITERS):
            self.assertTrue(torch.equal(record[f"disp_iter_{k}"], torch.full((1, 1, H // 4, W // 4), 5.0)))
        # A constant 1/4 disparity upsamples to 4x that value inside the image (weights sum to 1).
        self.assertTrue(torch.allclose(out[..., 4:-4, 4:-4], torch.tensor(20.0), atol=1e-4))

    def test_training_mode_outputs(self):
        model = self.models["igev-tiny"]
        left, right = stereo_pair(5)
        with torch.no_grad():
            init_up, preds = model(left, right, iters=2, test_mode=False)
            final = model(left, right, iters=2, test_mode=True)
        self.assertEqual(tuple(init_up.shape), (1, 1, H, W))
        self.assertEqual([tuple(p.shape) for p in preds], [(1, 1, H, W)] * 2)
        self.assertTrue(torch.equal(preds[-1], final))

    def test_predict_pads_and_crops(self):
        model = self.models["igev-tiny"]
        left, right = stereo_pair(6, 50, 70)
        out = model.predict(left, right, iters=1)
        self.assertEqual(tuple(out.shape), (1, 1, 50, 70))
        with self.assertRaises(ValueError):
            model(left, right, iters=1)


class TestOps(unittest.TestCase):
    """Spec section 3 formulas, checked against direct (slow) statements of them."""

    def test_padding_helpers(self):
        x = torch.arange(2 * 3 * 50 * 70, dtype=torch.float32).view(2, 3, 50, 70)
        padded, pads = pad_to_multiple(x, 32)
        self.assertEqual(tuple(padded.shape), (2, 3, 64, 96))
        self.assertEqual(pads, (13, 13, 7, 7))
        self.assertTrue(torch.equal(padded[..., 0, 0], x[..., 0, 0]))  # replicate
        self.assertTrue(torch.equal(unpad(padded, pads), x))
        self.assertEqual(pad_to_multiple(torch.zeros(1, 1, 33, 64))[1], (0, 0, 15, 16))

    def test_gwc_volume(self):
        gen = torch.Generator().manual_seed(0)
        left, right = torch.randn(1, 16, 3, 7, generator=gen), torch.randn(1, 16, 3, 7, generator=gen)
        vol = build_gwc_volume(left, right, 4, 2)
        for g in range(2):
            for d in range(4):
                for x in range(7):
                    want = (left[0, 8 * g:8 * g + 8, :, x] * right[0, 8 * g:8 * g + 8, :, x - d]).mean(0) \
                        if x >= d else torch.zeros(3)
                    self.assertTrue(torch.allclose(vol[0, g, d, :, x], want, atol=1e-6))

    def test_lerp_zero_pad_matches_grid_sample(self):
        gen = torch.Generator().manual_seed(0)
        values = torch.randn(5, 3, 11, generator=gen)
        pos = torch.rand(5, 9, generator=gen) * 16 - 3  # reaches outside [0, 10] on both sides
        pos[0, :3] = torch.tensor([0.0, 10.0, -1.0])
        grid = torch.stack((2 * pos / 10 - 1, torch.zeros_like(pos)), -1).unsqueeze(1)
        want = F.grid_sample(values.unsqueeze(2), grid, align_corners=True).squeeze(2)
        self.assertTrue(torch.allclose(lerp_zero_pad(values, pos), want, atol=1e-5))

    def test_context_upsample_zero_border(self):
        gen = torch.Generator().manual_seed(0)
        disp = torch.randn(1, 1, 3, 4, generator=gen)
        weights = F.softmax(torch.randn(1, 9, 12, 16, generator=gen), 1)
        windows = F.unfold(disp, 3, padding=1).view(1, 9, 3, 4)
        want = (F.interpolate(windows, (12, 16), mode="nearest") * weights).sum(1)
        self.assertTrue(torch.allclose(context_upsample(disp, weights), want, atol=1e-6))

    def test_pool2x_counts_padding(self):
        pooled = pool2x(torch.ones(1, 1, 4, 4))
        self.assertAlmostEqual(pooled[0, 0, 0, 0].item(), 4 / 9, places=6)  # corner: 4 real taps / 9


if __name__ == "__main__":
    unittest.main()
