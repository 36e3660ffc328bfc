"""The synthetic stereo generator against brute force: per-pixel loops over every layer, with
footprints and right-view intersections computed by code of their own (a winding number, a
bisection), reprojection of the left view into the right one, determinism and the files."""
import os
import subprocess
import sys
import tempfile
import unittest

import cv2
import numpy as np

ROOT = os.path.join(os.path.dirname(__file__), "..", "..")
sys.path.insert(0, ROOT)
from weights.train import synthetic  # noqa: E402

H, W, MAX_DISPARITY = 40, 60, 16


def winding_number(vertices, x, y):
    """How many times the polygon winds around (x, y), by summed signed angles."""
    total = 0.0
    for (x0, y0), (x1, y1) in zip(vertices, np.roll(vertices, -1, axis=0)):
        total += np.arctan2((x0 - x) * (y1 - y) - (y0 - y) * (x1 - x), (x0 - x) * (x1 - x) + (y0 - y) * (y1 - y))
    return round(total / (2 * np.pi))


def covers(layer, x, y):
    """Footprint membership of one point, written apart from Layer.covers."""
    if layer.shape == "background":
        return True
    if layer.shape == "polygon":
        return winding_number(layer.geometry["vertices"], x, y) != 0
    g = layer.geometry
    dx, dy = x - g["cx"], y - g["cy"]
    along = dx * np.cos(g["angle"]) + dy * np.sin(g["angle"])
    across = dy * np.cos(g["angle"]) - dx * np.sin(g["angle"])
    if layer.shape == "rectangle":
        return abs(along) <= g["rx"] and abs(across) <= g["ry"]
    return (along / g["rx"]) ** 2 + (across / g["ry"]) ** 2 <= 1.0


def right_intersection(layer, x_right, y):
    """The left abscissa x_l with x_l - d(x_l, y) = x_right, by bisection (one root:
    x_l - d is increasing in x_l because the slope b < 1)."""
    lo, hi = np.full_like(x_right, -4.0 * W), np.full_like(x_right, 4.0 * W)
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        below = mid - layer.disparity(mid, y) < x_right
        lo, hi = np.where(below, mid, lo), np.where(below, hi, mid)
    return 0.5 * (lo + hi)


def nearest(scene, x_per_layer, ys, xs):
    """Per pixel, the covering layer of largest disparity (ties: the later one), by loops."""
    index = np.full((H, W), -1)
    disparity = np.full((H, W), -np.inf)
    for y in range(H):
        for x in range(W):
            for k, layer in enumerate(scene.layers):
                x_left = x_per_layer[k][y, x]
                d = layer.disparity(x_left, y)
                if covers(layer, x_left, y) and d >= disparity[y, x]:
                    index[y, x], disparity[y, x] = k, d
    return index, disparity


def brute_force(scene):
    """Left disparity and layer, right layer, and occlusion, from the scene description alone."""
    ys, xs = np.mgrid[0:H, 0:W].astype(np.float64)
    left_index, left_disparity = nearest(scene, [xs] * len(scene.layers), ys, xs)
    right_index, _ = nearest(scene, [right_intersection(layer, xs, ys) for layer in scene.layers], ys, xs)
    x_right = xs - left_disparity
    hits = [right_intersection(layer, x_right, ys) for layer in scene.layers]
    occluded = np.zeros((H, W), dtype=bool)
    for y in range(H):
        for x in range(W):
            seen = left_index[y, x]
            if x_right[y, x] < 0:
                occluded[y, x] = True
                continue
            for k, layer in enumerate(scene.layers):
                d = layer.disparity(hits[k][y, x], y)
                nearer = d > left_disparity[y, x] or (d == left_disparity[y, x] and k > seen)
                if k != seen and covers(layer, hits[k][y, x], y) and nearer:
                    occluded[y, x] = True
    return left_index, left_disparity, right_index, occluded


def sample_row(image, y, x):
    """Linear interpolation of image row y at fractional column x."""
    x0 = min(int(np.floor(x)), W - 2)
    f = x - x0
    return image[y, x0].astype(np.float64) * (1 - f) + image[y, x0 + 1].astype(np.float64) * f


class BruteForceTest(unittest.TestCase):
    def check_scene(self, sample, max_disparity=MAX_DISPARITY):
        left_index, left_disparity, right_index, occluded = brute_force(sample["scene"])
        np.testing.assert_array_equal(sample["layer_left"], left_index)
        np.testing.assert_array_equal(sample["disparity"], left_disparity.astype(np.float32))
        np.testing.assert_array_equal(sample["layer_right"], right_index)
        np.testing.assert_array_equal(sample["occlusion"], occluded)
        self.assertGreater(len(np.unique(left_index)), 2, "the scene should show several layers")
        self.assertTrue(0.01 < occluded.mean() < 0.6, f"occluded fraction {occluded.mean()}")
        self.assertGreater(sample["disparity"].min(), 0)
        self.assertLessEqual(sample["disparity"].max(), max_disparity)

    def test_slanted_scene_matches_brute_force(self):
        for seed in (3, 11):
            with self.subTest(seed=seed):
                self.check_scene(synthetic.generate(seed, H, W, MAX_DISPARITY, layers=5))

    def test_room_scene_matches_brute_force(self):
        # Floors, ceilings, side walls, tables on thin legs, rods: all must still be exact.
        for seed in (2, 5, 6):
            with self.subTest(seed=seed):
                sample = synthetic.generate(seed, H, W, MAX_DISPARITY, kind="room")
                self.check_scene(sample)
                floor = sample["scene"].layers[1]
                self.assertGreater(floor.plane[2], 0, "the floor's disparity should grow towards the bottom")

    def test_seeds_draw_both_kinds_and_thin_rods(self):
        scenes = [synthetic.random_scene(np.random.default_rng(seed), H, W, MAX_DISPARITY) for seed in range(20)]
        floors = sum(len(s.layers) > 1 and s.layers[1].shape == "polygon" and s.layers[1].plane[2] > 0 for s in scenes)
        rods = sum(any(layer.shape == "rectangle" and layer.geometry["ry"] <= 2.5 for layer in s.layers) for s in scenes)
        self.assertTrue(5 <= floors <= 17, floors)
        self.assertGreater(rods, 3)

    def test_integer_scene_matches_brute_force(self):
        self.check_scene(synthetic.generate(4, H, W, MAX_DISPARITY, layers=5, slanted=False, integer_disparity=True))

    def test_equal_disparities_go_to_the_later_layer_in_both_views(self):
        # Disparities 1 to 4 for nine layers: overlapping layers at equal depth are common.
        self.check_scene(synthetic.generate(4, H, W, 4, layers=8, slanted=False, integer_disparity=True), max_disparity=4)

    def test_integer_disparity_reprojects_exactly(self):
        s = synthetic.generate(4, H, W, MAX_DISPARITY, layers=5, slanted=False, integer_disparity=True,
                               photometric_effects=False)
        d = s["disparity"].astype(np.int64)
        np.testing.assert_array_equal(d, s["disparity"])
        ys, xs = np.nonzero(~s["occlusion"])
        np.testing.assert_array_equal(s["right"][ys, xs - d[ys, xs]], s["left"][ys, xs])
        # One pixel off, most pixels differ where the texture varies along the row: the check
        # above can fail. (Where the textures are flat, and how much of them is, depends on the
        # images the machine's packages ship: textures.image_paths.)
        shifted = np.maximum(xs - d[ys, xs] - 1, 0)
        textured = np.any(s["left"][ys, np.maximum(xs - 1, 0)] != s["left"][ys, xs], axis=1)
        self.assertGreater(textured.mean(), 0.05)
        differs = np.any(s["right"][ys, shifted] != s["left"][ys, xs], axis=1)
        self.assertGreater(differs[textured].mean(), 0.5)

    def test_slanted_disparity_reprojects_within_interpolation_error(self):
        s = synthetic.generate(3, H, W, MAX_DISPARITY, layers=5, photometric_effects=False)
        errors, shifted_errors = [], []
        for y, x in zip(*np.nonzero(~s["occlusion"])):
            x_right = x - float(s["disparity"][y, x])
            x0 = int(np.floor(x_right))
            # Interpolate only between right pixels that see the same layer as the left pixel.
            if x0 + 2 >= W or x0 < 1 or np.any(s["layer_right"][y, x0 - 1:x0 + 3] != s["layer_left"][y, x]):
                continue
            errors.append(np.abs(sample_row(s["right"], y, x_right) - s["left"][y, x]).mean())
            shifted_errors.append(np.abs(sample_row(s["right"], y, x_right + 1) - s["left"][y, x]).mean())
        self.assertGreater(len(errors), 0.3 * H * W)
        self.assertLess(np.median(errors), 4.0)
        # Means, not medians: over flat textures both errors are 0, and how many pixels are flat
        # depends on the images the machine ships.
        self.assertLess(np.mean(errors), 0.5 * np.mean(shifted_errors))


class DeterminismTest(unittest.TestCase):
    KEYS = ("left", "right", "disparity", "occlusion", "layer_left", "layer_right")

    def test_same_seed_same_bytes_other_seed_differs(self):
        a, b, c = (synthetic.generate(seed, H, W, MAX_DISPARITY) for seed in (7, 7, 8))
        for key in self.KEYS:
            self.assertEqual(a[key].tobytes(), b[key].tobytes(), key)
        self.assertNotEqual(a["disparity"].tobytes(), c["disparity"].tobytes())
        self.assertNotEqual(a["left"].tobytes(), c["left"].tobytes())

    def test_photometric_effects_change_only_the_images(self):
        on = synthetic.generate(7, H, W, MAX_DISPARITY)
        off = synthetic.generate(7, H, W, MAX_DISPARITY, photometric_effects=False)
        for key in ("disparity", "occlusion", "layer_left", "layer_right"):
            self.assertEqual(on[key].tobytes(), off[key].tobytes(), key)
        self.assertNotEqual(on["left"].tobytes(), off["left"].tobytes())
        gain = on["scene"].gains
        self.assertFalse(np.allclose(gain[0], gain[1]), "left and right gains should differ")

    def test_specular_highlights_move_between_views(self):
        # A highlight belongs to the view, not to the surface: the right view's is `shift` px
        # left of the left view's, whatever the surface's disparity there.
        scene = synthetic.random_scene(np.random.default_rng(7), H, W, MAX_DISPARITY)
        scene.speculars = np.array([[30.0, 15.0, 2.0, 150.0, 9.0]])
        flat, quiet = np.full((H, W, 3), 60.0), np.zeros((H, W, 3))
        peaks = [np.unravel_index(np.argmax(synthetic.photometric(flat, scene, view, quiet).sum(axis=2)), (H, W))
                 for view in (0, 1)]
        self.assertEqual(peaks, [(15, 30), (15, 21)])
        self.assertGreater(sum(len(synthetic.random_scene(np.random.default_rng(seed), H, W, MAX_DISPARITY).speculars)
                               for seed in range(20)), 5, "seeds should draw highlights")


class CameraTest(unittest.TestCase):
    def flat_scene(self):
        """A flat grey background and, before it, a flat rectangle whose left edge lies at x = 15.1."""
        def layer(disparity, shape, geometry, tint):
            return synthetic.Layer((disparity, 0.0, 0.0), shape, geometry, 0, (1.0, 0.0, 0.0, 0.0),
                                   tint=np.full(3, tint), contrast=0.0)
        rectangle = dict(cx=25.1, cy=20.0, rx=10.0, ry=30.0, angle=0.0)
        return synthetic.Scene(H, W, [layer(2.0, "background", {}, 0.5), layer(6.0, "rectangle", rectangle, 1.0)],
                               np.ones((2, 3)), np.zeros(2), np.zeros(2))

    def test_area_samples_mix_the_colours_at_an_edge_and_keep_the_centres_geometry(self):
        scene = self.flat_scene()
        point, d1, i1 = synthetic.render(scene, right=False)
        area, d2, i2 = synthetic.render(scene, right=False, samples=2)
        np.testing.assert_array_equal(d1, d2)
        np.testing.assert_array_equal(i1, i2)
        background, rectangle = point[0, 5], point[0, 20]
        self.assertFalse(np.allclose(background, rectangle))
        # Pixel 15's centre misses the rectangle; its samples at x = 14.75 and 15.25 straddle the edge.
        np.testing.assert_array_equal(point[:, 15], np.broadcast_to(background, (H, 3)))
        np.testing.assert_allclose(area[:, 15], np.broadcast_to((background + rectangle) / 2, (H, 3)))
        np.testing.assert_allclose(area[:, 16:35], point[:, 16:35])
        np.testing.assert_allclose(area[:, :15], point[:, :15])

    def test_vignetting_darkens_the_corners_by_its_strength(self):
        v = synthetic.vignetting(H, W, 0.3)
        self.assertAlmostEqual(float(v.max()), 1.0, delta=0.01)
        for corner in (v[0, 0], v[0, -1], v[-1, 0], v[-1, -1]):
            self.assertAlmostEqual(float(corner), 0.7, places=6)

    def test_jpeg_keeps_the_image_near_and_quality_zero_leaves_it_alone(self):
        image = synthetic.generate(7, H, W, MAX_DISPARITY, photometric_effects=False)["left"]
        self.assertIs(synthetic.jpeg(image, 0), image)
        compressed = synthetic.jpeg(image, 60)
        self.assertEqual((compressed.shape, compressed.dtype), (image.shape, image.dtype))
        error = np.abs(compressed.astype(np.int64) - image).mean()
        self.assertTrue(0 < error < 12, error)

    def test_seeds_draw_cameras_that_differ_between_the_views(self):
        scenes = [synthetic.random_scene(np.random.default_rng(seed), H, W, MAX_DISPARITY) for seed in range(20)]
        blurs = np.array([s.blurs for s in scenes])
        qualities = np.array([s.jpeg_qualities for s in scenes])
        self.assertTrue(np.all(blurs[:, 0] != blurs[:, 1]))
        self.assertTrue(np.all((0 <= blurs) & (blurs <= 1.2)))
        self.assertTrue(all(0 <= s.vignettes.min() and s.vignettes.max() <= 0.35 for s in scenes))
        self.assertTrue(0 < (qualities > 0).sum() < qualities.size, qualities)
        self.assertTrue(np.all((qualities == 0) | ((50 <= qualities) & (qualities <= 95))))


class CommandLineTest(unittest.TestCase):
    def test_writes_middlebury_files(self):
        with tempfile.TemporaryDirectory() as out:
            subprocess.run([sys.executable, "-m", "weights.train.synthetic", "--out", out, "--count", "2", "--seed", "9",
                            "--size", f"{H}x{W}", "--max-disparity", str(MAX_DISPARITY)], cwd=ROOT, check=True)
            self.assertEqual(sorted(os.listdir(out)), ["seed000009", "seed000010"])
            scene = os.path.join(out, "seed000010")
            expected = synthetic.generate(10, H, W, MAX_DISPARITY)
            with open(os.path.join(scene, "disp0GT.pfm"), "rb") as f:
                self.assertEqual(f.readline(), b"Pf\n")
                self.assertEqual(f.readline(), f"{W} {H}\n".encode())
                self.assertEqual(f.readline(), b"-1\n")
                rows = np.frombuffer(f.read(), dtype="<f4").reshape(H, W)
            np.testing.assert_array_equal(rows, expected["disparity"][::-1])  # bottom row first
            np.testing.assert_array_equal(cv2.imread(os.path.join(scene, "im0.png"))[:, :, ::-1], expected["left"])
            np.testing.assert_array_equal(cv2.imread(os.path.join(scene, "im1.png"))[:, :, ::-1], expected["right"])
            mask = cv2.imread(os.path.join(scene, "mask0nocc.png"), cv2.IMREAD_UNCHANGED)
            self.assertEqual(mask.dtype, np.uint8)
            self.assertEqual(mask.ndim, 2)
            np.testing.assert_array_equal(mask, np.where(expected["occlusion"], 128, 255))

    def test_rejects_a_bad_size(self):
        result = subprocess.run([sys.executable, "-m", "weights.train.synthetic", "--out", "/nonexistent", "--size", "40by60"],
                                cwd=ROOT, capture_output=True, text=True)
        self.assertNotEqual(result.returncode, 0)
        self.assertIn("size must be HxW", result.stderr)


if __name__ == "__main__":
    unittest.main()
