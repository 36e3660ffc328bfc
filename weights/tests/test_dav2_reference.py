"""Tests of weights/reference/dav2.py against docs/models.md (sections 2 and 3.9).

  cd /work/main && /usr/bin/python3 -m unittest discover -s weights/tests -p 'test_dav2*.py'
"""

import math
import os
import sys
import unittest

import cv2
import numpy as np
import torch
import torch.nn.functional as F

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
sys.path.insert(0, REPO)
from weights.reference import dav2  # noqa: E402

KEYS_DIR = os.path.join(REPO, "weights", "keys")  # the public checkpoints' key lists


def seeded_model(name, seed=0):
    model = dav2.build(name)
    model.load_state_dict(dav2.random_state_dict(model, seed), strict=True)
    return model


def expected_record_names(cfg):
    names = ["pos_embed"]
    names += [f"{kind}_{i}" for i in cfg.tapped_blocks for kind in ("tokens", "cls")]
    names += [f"dpt_layer{n}{suffix}" for n in range(1, 5) for suffix in ("", "_rn")]
    names += [f"dpt_path_{n}" for n in (4, 3, 2, 1)] + ["dpt_out1", "depth"]
    return names


# --- float64 NumPy references written from the spec ------------------------------------------

def keys_cubic(t, a=-0.75):
    """Weights of taps floor-1 .. floor+2 at fraction t (Keys cubic, A = -0.75)."""
    def near(x):
        return ((a + 2) * x - (a + 3)) * x * x + 1

    def far(x):
        return ((a * x - 5 * a) * x + 8 * a) * x - 4 * a
    return np.array([far(t + 1), near(t), near(1 - t), far(2 - t)])


def pos_embed_reference(table, grid, grid_h, grid_w):
    """Spec 3.9 in float64: bicubic by scale factor, src = (dst+0.5)/s - 0.5, clamped taps."""
    table = table.astype(np.float64)[0]
    if grid_h * grid_w == grid * grid and grid_h == grid_w:
        return table[None]

    def axis_matrix(n_out, scale):
        m = np.zeros((n_out, grid))
        for dst in range(n_out):
            src = (dst + 0.5) / scale - 0.5
            base = math.floor(src)
            for k, wk in zip(range(-1, 3), keys_cubic(src - base)):
                m[dst, min(max(base + k, 0), grid - 1)] += wk
        return m

    patches = table[1:].reshape(grid, grid, -1)
    my = axis_matrix(grid_h, (grid_h + 0.1) / grid)
    mx = axis_matrix(grid_w, (grid_w + 0.1) / grid)
    out = np.einsum("yi,ijc,xj->yxc", my, patches, mx).reshape(grid_h * grid_w, -1)
    return np.concatenate([table[:1], out])[None]


def cv2_cubic_reference(image, out_h, out_w):
    """Spec 2.2.3: cv2 INTER_CUBIC on float64 data: half-pixel mapping, edge-clamped taps,
    coordinates and weights in float32 (w3 = 1 - w0 - w1 - w2), accumulation in float64."""
    def axis(n_in, n_out):
        scale = 1.0 / (n_out / n_in)
        fx = ((np.arange(n_out) + 0.5) * scale - 0.5).astype(np.float32)
        base = np.floor(fx)
        t = (fx - base).astype(np.float32)
        a = np.float32(-0.75)
        w0 = ((a * (t + 1) - 5 * a) * (t + 1) + 8 * a) * (t + 1) - 4 * a
        w1 = ((a + 2) * t - (a + 3)) * t * t + 1
        w2 = ((a + 2) * (1 - t) - (a + 3)) * (1 - t) * (1 - t) + 1
        w3 = 1 - w0 - w1 - w2
        taps = np.clip(base.astype(int)[:, None] + np.arange(-1, 3), 0, n_in - 1)
        return taps, np.stack([w0, w1, w2, w3], axis=1).astype(np.float64)

    ty, wy = axis(image.shape[0], out_h)
    tx, wx = axis(image.shape[1], out_w)
    rows = np.einsum("hxkc,xk->hxc", image[:, tx], wx)
    return np.einsum("ykxc,yk->yxc", rows[ty], wy)


# --------------------------------------------------------------------------------------------

class CheckpointKeys(unittest.TestCase):
    def test_state_dict_equals_spec_key_lists(self):
        for name in ("dav2-vits", "dav2-vitb", "dav2-vitl"):
            with self.subTest(name):
                with open(os.path.join(KEYS_DIR, name.replace("-", "_") + ".txt")) as f:
                    spec = [line.strip() for line in f if line.strip()]
                ours = [f"{k} {'x'.join(map(str, v.shape))} {str(v.dtype).replace('torch.', '')}"
                        for k, v in dav2.DepthAnythingV2(dav2.CONFIGS[name]).state_dict().items()]
                self.assertEqual(ours, spec)


class Preprocessing(unittest.TestCase):
    def test_size_rule(self):
        # Checked against upstream's Resize(lower_bound, keep_aspect, multiple of 14).
        cases = {
            (480, 640, 518): (518, 686), (640, 480, 518): (686, 518), (240, 320, 518): (518, 686),
            (518, 518, 518): (518, 518), (1080, 1920, 518): (518, 924), (375, 1242, 518): (518, 1722),
            (518, 525, 518): (518, 532), (518, 539, 518): (518, 532),  # 37.5, 38.5 -> half to even
            (480, 640, 520): (532, 700),  # 520 is no multiple of 14: round gives 518 < 520 -> ceil
            (48, 64, 70): (70, 98),
        }
        for (h, w, size), expected in cases.items():
            self.assertEqual(dav2.network_size(h, w, size), expected, (h, w, size))

    def test_values_match_cv2_cubic_formula(self):
        bgr = np.random.default_rng(1).integers(0, 256, (37, 50, 3), dtype=np.uint8)
        x = dav2.preprocess(bgr, input_size=70)
        self.assertEqual((x.dtype, tuple(x.shape)), (torch.float32, (1, 3, 70, 98)))
        rgb = bgr[:, :, ::-1] / 255.0
        expected = (cv2_cubic_reference(rgb, 70, 98) - dav2.IMAGENET_MEAN) / dav2.IMAGENET_STD
        # Within one float32 ulp (|x| < 4): a float32 resize is off by ~1e-6, a uint8 one by ~1e-2.
        np.testing.assert_allclose(x[0].numpy(), expected.transpose(2, 0, 1), rtol=0, atol=2.5e-7)

    def test_channel_order_and_no_clamp(self):
        bgr = np.zeros((20, 20, 3), np.uint8)
        bgr[:, :, 0] = 255  # pure blue
        x = dav2.preprocess(bgr, input_size=28)[0].double()
        rgb = x.permute(1, 2, 0).numpy() * dav2.IMAGENET_STD + dav2.IMAGENET_MEAN
        np.testing.assert_allclose(rgb.reshape(-1, 3).mean(0), [0, 0, 1], atol=1e-6)
        checker = (np.indices((20, 20)).sum(0) % 2 * 255).astype(np.uint8)
        x = dav2.preprocess(np.repeat(checker[:, :, None], 3, axis=2), input_size=28)[0, 0].double()
        unnormalised = x * dav2.IMAGENET_STD[0] + dav2.IMAGENET_MEAN[0]
        self.assertGreater(unnormalised.max().item(), 1.0)  # cubic overshoot is kept
        self.assertLess(unnormalised.min().item(), 0.0)

    def test_infer_image_resizes_back(self):
        model = seeded_model("dav2-tiny")
        bgr = np.random.default_rng(2).integers(0, 256, (48, 64, 3), dtype=np.uint8)
        record = {}
        out = dav2.infer_image(model, bgr, input_size=70, record=record)
        self.assertEqual(out.shape, (48, 64))
        expected = F.interpolate(record["depth"][:, None], (48, 64), mode="bilinear", align_corners=True)
        np.testing.assert_array_equal(out, expected[0, 0].numpy())
        self.assertEqual(out[0, 0], record["depth"][0, 0, 0].item())  # corners coincide


class PosEmbed(unittest.TestCase):
    def test_against_float64_formula(self):
        for name, grids in (("dav2-vits", [(37, 49), (5, 7), (40, 40), (49, 37), (37, 37)]),
                            ("dav2-tiny", [(5, 7), (3, 2), (4, 4)])):
            model = seeded_model(name)
            vit = model.pretrained
            table = vit.pos_embed.detach().numpy()
            for grid_h, grid_w in grids:
                with self.subTest(name=name, grid=(grid_h, grid_w)):
                    ours = vit.interpolate_pos_embed(grid_h, grid_w).detach().numpy()
                    ref = pos_embed_reference(table, vit.cfg.pretrained_grid, grid_h, grid_w)
                    self.assertEqual(ours.shape, ref.shape)
                    np.testing.assert_allclose(ours, ref, rtol=0, atol=3e-5)  # N(0,1) table
                    np.testing.assert_array_equal(ours[0, 0], table[0, 0])  # cls untouched

    def test_pretrained_size_uses_table_as_stored(self):
        vit = seeded_model("dav2-vits").pretrained
        self.assertIs(vit.interpolate_pos_embed(37, 37), vit.pos_embed)
        record = {}
        tiny = seeded_model("dav2-tiny")  # pretrained grid 4: 56x56 is its "518x518"
        with torch.no_grad():
            tiny.features(torch.zeros(1, 3, 56, 56), record)
        self.assertIs(record["pos_embed"], tiny.pretrained.pos_embed)

    def test_size_ratio_would_be_wrong(self):
        # Guards the test itself: resizing by size (dst*in/out) instead of by scale differs a lot.
        vit = seeded_model("dav2-vits").pretrained
        grid = vit.pos_embed[:, 1:].reshape(1, 37, 37, -1).permute(0, 3, 1, 2)
        by_size = F.interpolate(grid, size=(37, 49), mode="bicubic", align_corners=False)
        by_size = by_size.permute(0, 2, 3, 1).reshape(1, -1, grid.shape[1])
        ours = vit.interpolate_pos_embed(37, 49)[:, 1:]
        self.assertGreater((by_size - ours).abs().max().item(), 0.1)


class OpSemantics(unittest.TestCase):
    def test_block_against_float64_formula(self):
        block = seeded_model("dav2-tiny").pretrained.blocks[1].double()
        p = {k: v.detach().numpy() for k, v in block.state_dict().items()}
        x = np.random.default_rng(3).standard_normal((1, 9, 32))

        def layer_norm(v, w, b):
            mu = v.mean(-1, keepdims=True)
            var = ((v - mu) ** 2).mean(-1, keepdims=True)  # biased
            return (v - mu) / np.sqrt(var + 1e-6) * w + b

        h = layer_norm(x, p["norm1.weight"], p["norm1.bias"]) @ p["attn.qkv.weight"].T + p["attn.qkv.bias"]
        q, k, v = (h[0, :, i * 32:(i + 1) * 32].reshape(9, 2, 16).transpose(1, 0, 2) for i in range(3))
        logits = q @ k.transpose(0, 2, 1) / math.sqrt(16)
        attn = np.exp(logits - logits.max(-1, keepdims=True))
        attn /= attn.sum(-1, keepdims=True)
        heads = (attn @ v).transpose(1, 0, 2).reshape(1, 9, 32)
        x = x + p["ls1.gamma"] * (heads @ p["attn.proj.weight"].T + p["attn.proj.bias"])
        h = layer_norm(x, p["norm2.weight"], p["norm2.bias"]) @ p["mlp.fc1.weight"].T + p["mlp.fc1.bias"]
        h = 0.5 * h * (1 + np.vectorize(math.erf)(h / math.sqrt(2)))
        expected = x + p["ls2.gamma"] * (h @ p["mlp.fc2.weight"].T + p["mlp.fc2.bias"])
        with torch.no_grad():
            ours = block(torch.from_numpy(np.random.default_rng(3).standard_normal((1, 9, 32)))).numpy()
        np.testing.assert_allclose(ours, expected, rtol=0, atol=1e-12)

    def test_residual_conv_unit_is_pre_activation(self):
        rcu = dav2.ResidualConvUnit(4).double()
        x = torch.randn(1, 4, 6, 6, dtype=torch.float64, generator=torch.Generator().manual_seed(4))
        with torch.no_grad():
            expected = x + rcu.conv2(torch.relu(rcu.conv1(torch.relu(x))))
            torch.testing.assert_close(rcu(x), expected, rtol=0, atol=0)

    def test_fusion_block_bilinear_align_corners(self):
        def bilinear_align_corners(x, out_h, out_w):  # src = dst * (in-1)/(out-1)
            def axis(n_in, n_out):
                src = np.arange(n_out) * ((n_in - 1) / (n_out - 1))
                lo = np.minimum(np.floor(src).astype(int), n_in - 2)
                m = np.zeros((n_out, n_in))
                m[np.arange(n_out), lo] = 1 - (src - lo)
                m[np.arange(n_out), lo + 1] = src - lo
                return m
            return np.einsum("yi,ncij,xj->ncyx", axis(x.shape[2], out_h), x, axis(x.shape[3], out_w))

        block = dav2.FusionBlock(4).double()
        gen = torch.Generator().manual_seed(5)
        x, skip = (torch.randn(1, 4, 5, 7, dtype=torch.float64, generator=gen) for _ in range(2))
        with torch.no_grad():
            fused = block.resConfUnit2(x + block.resConfUnit1(skip)).numpy()
            for size, out_size in (((9, 13), (9, 13)), (None, (10, 14))):  # None: x2, as refinenet1
                expected = block.out_conv(torch.from_numpy(bilinear_align_corners(fused, *out_size)))
                torch.testing.assert_close(block(x, skip, size=size), expected, rtol=0, atol=1e-12)


class Forward(unittest.TestCase):
    def check_record(self, model, h, w):
        cfg = model.cfg
        gh, gw = h // 14, w // 14
        record = {}
        with torch.no_grad():
            depth = model(torch.randn(1, 3, h, w, generator=torch.Generator().manual_seed(5)), record)
        self.assertEqual(list(record), expected_record_names(cfg))
        for name, value in record.items():
            self.assertTrue(torch.isfinite(value).all(), name)
        self.assertIs(record["depth"], depth)
        self.assertEqual(tuple(depth.shape), (1, h, w))
        self.assertGreaterEqual(depth.min().item(), 0.0)
        self.assertGreater(depth.max().item(), 0.0)
        feat, (o1, o2, o3, o4) = cfg.features, cfg.out_channels
        shapes = {
            "pos_embed": (1, 1 + gh * gw, cfg.embed_dim),
            f"tokens_{cfg.tapped_blocks[0]}": (1, cfg.embed_dim, gh, gw),
            f"cls_{cfg.tapped_blocks[-1]}": (1, cfg.embed_dim),
            "dpt_layer1": (1, o1, 4 * gh, 4 * gw), "dpt_layer2": (1, o2, 2 * gh, 2 * gw),
            "dpt_layer3": (1, o3, gh, gw), "dpt_layer4": (1, o4, (gh + 1) // 2, (gw + 1) // 2),
            "dpt_layer4_rn": (1, feat, (gh + 1) // 2, (gw + 1) // 2),
            "dpt_path_4": (1, feat, gh, gw), "dpt_path_3": (1, feat, 2 * gh, 2 * gw),
            "dpt_path_2": (1, feat, 4 * gh, 4 * gw), "dpt_path_1": (1, feat, 8 * gh, 8 * gw),
            "dpt_out1": (1, feat // 2, 8 * gh, 8 * gw),
        }
        for name, shape in shapes.items():
            self.assertEqual(tuple(record[name].shape), shape, name)
        return record

    def test_tiny_small_and_full_size(self):
        model = seeded_model("dav2-tiny")
        self.check_record(model, 70, 98)
        self.check_record(model, 518, 686)  # the spec's 37x49 grid: layer4_rn 19x25, path_1 296x392

    def test_vits_small(self):
        self.check_record(seeded_model("dav2-vits"), 70, 98)

    def test_features_match_forward(self):
        model = seeded_model("dav2-tiny")
        x = torch.randn(1, 3, 42, 84, generator=torch.Generator().manual_seed(6))
        record = {}
        with torch.no_grad():
            model(x, record)
            feats = model.features(x)
        self.assertEqual(list(feats), [n for n in record if n not in ("dpt_out1", "depth")])
        for name, value in feats.items():
            torch.testing.assert_close(value, record[name], rtol=0, atol=0)

    def test_rejects_sizes_off_the_patch_grid(self):
        with self.assertRaises(ValueError):
            seeded_model("dav2-tiny")(torch.zeros(1, 3, 70, 97))

    def test_deterministic(self):
        x = torch.randn(1, 3, 70, 98, generator=torch.Generator().manual_seed(7))
        with torch.no_grad():
            model = seeded_model("dav2-tiny", seed=3)
            runs = [model(x), model(x), seeded_model("dav2-tiny", seed=3)(x)]
        for run in runs[1:]:
            torch.testing.assert_close(run, runs[0], rtol=0, atol=0)
        with torch.no_grad():
            other = seeded_model("dav2-tiny", seed=4)(x)
        self.assertFalse(torch.equal(other, runs[0]))


if __name__ == "__main__":
    unittest.main()
