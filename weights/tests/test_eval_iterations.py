"""The per-iteration evaluation: one map per prediction at the sample's size, errors counted over
the pixels with ground truth, LU-KSS switched off changing CogStereo's iterations only."""
import json
import os
import sys
import tempfile
import unittest

import numpy as np
import torch

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
from weights import safetensors_io  # noqa: E402
from weights.train import datasets, eval_iterations, train  # noqa: E402


class EvalIterationsTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        torch.set_num_threads(1)
        cfg = train.TrainConfig(model="cogstereo-tiny", steps=1, iters=2, height=64, width=96, max_disparity=64,
                                dav2_size=56)
        cls.dir = tempfile.TemporaryDirectory()
        cls.path = os.path.join(cls.dir.name, "cogstereo-tiny.safetensors")
        train.export(train.build_model(cfg), cfg, cls.path)
        # 50x70: not multiples of 32, so the maps are padded and cropped back
        cls.sample = datasets.SyntheticStereo(1, 50, 70, 12, seed=4)[0]

    @classmethod
    def tearDownClass(cls):
        cls.dir.cleanup()

    def test_errors_count_only_pixels_with_ground_truth(self):
        gt = np.array([[1.0, np.inf, 0.0], [4.0, 5.0, np.nan]])
        pred = np.array([[1.5, 100.0, 100.0], [1.0, 5.0, 100.0]])
        epe, bp2 = eval_iterations.errors(pred, gt)
        self.assertAlmostEqual(epe, (0.5 + 3.0 + 0.0) / 3)
        self.assertAlmostEqual(bp2, 100 / 3)

    def test_one_map_per_prediction_and_lukss_changes_only_the_iterations(self):
        model, family = eval_iterations.load(self.path)
        self.assertEqual(family, "cogstereo")
        aligned = eval_iterations.per_iteration(model, family, self.sample, 3, 56, lukss=True)
        plain = eval_iterations.per_iteration(model, family, self.sample, 3, 56, lukss=False)
        self.assertEqual(len(aligned), 4)
        for d in aligned + plain:
            self.assertEqual(d.shape, (50, 70))
            self.assertTrue(np.isfinite(d).all())
        np.testing.assert_array_equal(aligned[0], plain[0])  # the initial disparity has no LU-KSS
        self.assertFalse(np.array_equal(aligned[1], plain[1]))

    def test_the_file_s_lukss_choices_are_the_ones_evaluated(self):
        # A file trained with other open choices than its name's config (docs/models.md §7.4)
        # runs as its metadata says, as the runtime runs it.
        tensors, metadata = safetensors_io.load(self.path)
        config = json.loads(metadata["config"])
        self.assertEqual(config["modules"]["non_anchor"], "global")
        config["modules"]["non_anchor"] = "knn"
        knn_path = os.path.join(self.dir.name, "knn.safetensors")
        safetensors_io.save(knn_path, tensors, {**metadata, "config": json.dumps(config)})
        (model, family), (knn_model, _) = eval_iterations.load(self.path), eval_iterations.load(knn_path)
        self.assertEqual(knn_model.cfg.modules.non_anchor, "knn")
        plain = eval_iterations.per_iteration(model, family, self.sample, 2, 56, lukss=True)
        knn = eval_iterations.per_iteration(knn_model, family, self.sample, 2, 56, lukss=True)
        np.testing.assert_array_equal(plain[0], knn[0])
        self.assertFalse(np.array_equal(plain[2], knn[2]))

    def test_update_statistics_give_each_iteration_s_size_and_correlation(self):
        model, family = eval_iterations.load(self.path)
        record = {}
        eval_iterations.per_iteration(model, family, self.sample, 3, 56, True, record)
        rows = eval_iterations.update_statistics(record, self.sample, 3)
        self.assertEqual(len(rows), 3)
        for size, corr in rows:
            self.assertGreater(size, 0)
            self.assertLessEqual(abs(corr), 1.0)
        # On a pair that has ground truth everywhere and needs no padding, the first row is the
        # first iteration's disparity minus the initial one, over every pixel of the 1/4 grid.
        sample = datasets.SyntheticStereo(1, 64, 96, 12, seed=5)[0]
        record = {}
        with torch.no_grad():
            model(sample["left"][None], sample["right"][None], train.dav2_input(sample["left"], 56), iters=1,
                  test_mode=False, record=record)
        update = (record["disp_iter_0"] - record["init_disp"]).flatten()
        error = (torch.nn.functional.avg_pool2d(sample["disparity"][None, None], 4) / 4 - record["init_disp"]).flatten()
        run = {}
        eval_iterations.per_iteration(model, family, sample, 1, 56, True, run)
        (size, corr), = eval_iterations.update_statistics(run, sample, 1)
        self.assertAlmostEqual(size, float(update.abs().mean()), places=6)
        self.assertAlmostEqual(corr, float(np.corrcoef(update.numpy(), error.numpy())[0, 1]), places=6)

    def test_the_command_writes_a_table_per_set(self):
        out = os.path.join(self.dir.name, "iterations.json")
        code = eval_iterations.main(["--weights", self.path, "--iters", "2", "--synthetic", "2", "--size", "64x96",
                                     "--synthetic-disparity", "12", "--dav2-size", "56", "--updates", "--json", out])
        self.assertEqual(code, 0)
        with open(out) as f:
            result = json.load(f)
        (table,) = result["results"].values()
        self.assertEqual(set(table), {"lukss", "no-lukss", "updates"})
        self.assertEqual(len(table["updates"]), 2)
        self.assertEqual(len(table["lukss"]), 3)


if __name__ == "__main__":
    unittest.main()
