"""The synthetic scenes' textures: every shipped image but the evaluation scenes, deterministic
repetitive patterns, draws from every pool; and the Aloe sample's reduction to third size."""
import importlib.util
import os
import sys
import unittest

import numpy as np

ROOT = os.path.join(os.path.dirname(__file__), "..", "..")
sys.path.insert(0, ROOT)
from weights.train import textures  # noqa: E402


def load_tool(name):
    spec = importlib.util.spec_from_file_location(name, os.path.join(ROOT, "weights", "tools", f"{name}.py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


class TextureTest(unittest.TestCase):
    def test_images_are_large_enough_and_leave_out_the_evaluation_scenes(self):
        paths = textures.image_paths()
        self.assertGreater(len(paths), 20, "python3-skimage alone ships more")
        self.assertEqual(list(paths), sorted(paths))
        names = [os.path.basename(p).lower() for p in paths]
        self.assertFalse([n for n in names if n.startswith(("motorcycle_", "aloe"))])
        self.assertIn("coffee.png", names)

    def test_a_texture_is_rgb_float_within_the_side_limit(self):
        for index in (0, len(textures.image_paths()) - 1):
            image = textures.texture(index)
            self.assertEqual(image.dtype, np.float32)
            self.assertEqual(image.ndim, 3)
            self.assertEqual(image.shape[2], 3)
            self.assertLessEqual(max(image.shape[:2]), textures.MAX_SIDE)
            self.assertGreaterEqual(min(image.shape[:2]), 1)

    def test_procedural_patterns_repeat_and_are_deterministic(self):
        for kind, variant in textures.PROCEDURAL:
            a, b = textures.procedural(kind, variant), textures.procedural(kind, variant)
            np.testing.assert_array_equal(a, b)
            self.assertGreater(a.std(), 10.0, f"{kind} {variant} should have contrast")
        stripes = textures.procedural("stripes", 0)
        columns = stripes[0, :, 0]
        changes = np.count_nonzero(np.diff(columns))
        self.assertGreater(changes, 8, "stripes should repeat across 256 px")
        with self.assertRaises(ValueError):
            textures.procedural("plaid", 0)

    def test_draws_reach_every_pool(self):
        rng = np.random.default_rng(1)
        drawn = {textures.random_texture(rng) for _ in range(400)}
        for pool in textures.pools():
            self.assertTrue(drawn & set(pool), "every pool should be drawn from")
        self.assertTrue(all(0 <= i < textures.texture_count() for i in drawn))


class AloeSampleTest(unittest.TestCase):
    def test_third_size_averages_images_and_divides_the_centre_disparities(self):
        aloe = load_tool("sample_aloe")
        truth = np.zeros((7, 10), dtype=np.uint8)  # 2x3 blocks of 3x3, the last row and column cut
        truth[1, 1], truth[1, 4], truth[4, 7] = 30, 60, 90
        truth[0, 0] = 200  # not a block centre: ignored
        left = np.arange(7 * 10 * 3, dtype=np.uint8).reshape(7, 10, 3)
        small_left, small_right, disparity = aloe.third_size(left, left.copy(), truth)
        self.assertEqual(small_left.shape, (2, 3, 3))
        self.assertEqual(small_left[0, 0, 0], int(np.round(left[:3, :3, 0].mean())))
        np.testing.assert_array_equal(small_left, small_right)
        expected = np.full((2, 3), np.inf, dtype=np.float32)
        expected[0, 0], expected[0, 1], expected[1, 2] = 10, 20, 30
        np.testing.assert_array_equal(disparity, expected)


if __name__ == "__main__":
    unittest.main()
