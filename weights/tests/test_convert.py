"""The converter: key lists against the spec, round trips, prefixes, fp16, assembly, and the
errors a user gets for wrong, truncated or mismatched checkpoints."""
import contextlib
import io
import json
import os
import sys
import tempfile
import unittest

import torch

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
sys.path.insert(0, ROOT)
from weights import convert, models, safetensors_io, seeded  # noqa: E402

SPEC_KEYS = os.path.join(ROOT, "weights", "keys")  # the public checkpoints' key lists


def spec_shapes(filename):
    """name -> shape from a weights/keys/ list, num_batches_tracked dropped."""
    out = {}
    with open(os.path.join(SPEC_KEYS, filename)) as f:
        for line in f:
            name, shape, _ = line.split()
            if name.endswith("num_batches_tracked"):
                continue
            name = name[len("module."):] if name.startswith("module.") else name
            out[name] = () if shape == "scalar" else tuple(int(d) for d in shape.split("x"))
    return out


def run(argv):
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        code = convert.main(argv)
    return code, err.getvalue()


class ConvertTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.igev = models.build("igev-tiny")
        cls.igev_state = seeded.seeded_state_dict(cls.igev, 3)

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def path(self, name):
        return os.path.join(self.tmp.name, name)

    def test_expected_keys_equal_the_public_checkpoints(self):
        for model, filename in (("igev", "igev_sceneflow.txt"), ("dav2-vits", "dav2_vits.txt"),
                                ("dav2-vitb", "dav2_vitb.txt"), ("dav2-vitl", "dav2_vitl.txt"),
                                ("raft-stereo", "raft_stereo_sceneflow.txt"),
                                ("raft-stereo-realtime", "raft_stereo_realtime.txt"),
                                ("selective-igev", "selective_igev.txt")):
            with self.subTest(model=model):
                expected = models.expected_tensors(models.build(model))
                spec = spec_shapes(filename)
                self.assertEqual(list(expected), list(spec))
                self.assertEqual(expected, spec)

    def test_round_trip_strips_module_prefix_and_counters(self):
        src = self.path("igev_dp.pth")
        torch.save({"module." + k: v for k, v in self.igev_state.items()}, src)
        out = self.path("igev.safetensors")
        self.assertEqual(run([src, out, "--model", "igev-tiny"]), (0, ""))
        tensors, meta = safetensors_io.load(out)
        expected = {k: v for k, v in self.igev_state.items() if not k.endswith("num_batches_tracked")}
        self.assertEqual(list(tensors), list(expected))
        for k, v in expected.items():
            self.assertTrue(torch.equal(tensors[k], v), k)
        self.assertEqual(meta["model"], "igev-tiny")
        self.assertEqual(meta["family"], "igev")
        self.assertEqual(json.loads(meta["config"])["max_disp"], 64)
        self.assertEqual(meta["dtype"], "F32")
        # A converted file converts again to the same bytes' worth of tensors.
        again = self.path("again.safetensors")
        self.assertEqual(run([out, again, "--model", "igev-tiny"])[0], 0)
        self.assertTrue(all(torch.equal(a, b) for a, b in zip(safetensors_io.load(again)[0].values(), tensors.values())))

    def test_raft_stereo_checkpoint_converts_and_a_mismatched_one_is_refused(self):
        model = models.build("raft-stereo-realtime-tiny")
        state = seeded.seeded_state_dict(model, 5)
        src, out = self.path("raft_dp.pth"), self.path("raft.safetensors")
        torch.save({"module." + k: v for k, v in state.items()}, src)
        self.assertEqual(run([src, out, "--model", "raft-stereo-realtime-tiny"]), (0, ""))
        tensors, meta = safetensors_io.load(out)
        self.assertEqual(meta["family"], "raft-stereo")
        config = json.loads(meta["config"])
        self.assertEqual((config["n_downsample"], config["shared_backbone"], config["slow_fast_gru"]), (3, True, True))
        self.assertTrue(torch.equal(tensors["update_block.mask.2.weight"], state["update_block.mask.2.weight"]))
        # The sceneflow configuration has fnet where the realtime one has conv2.
        code, err = run([src, self.path("wrong.safetensors"), "--model", "raft-stereo-tiny"])
        self.assertEqual(code, 1)
        self.assertIn("missing fnet.conv1.weight", err)
        self.assertIn("6 unexpected", err)  # conv2.*, the shared backbone's head

    def test_fp16_and_wrapped_checkpoints(self):
        src = self.path("wrapped.pth")
        torch.save({"state_dict": self.igev_state, "epoch": 3}, src)
        out = self.path("half.safetensors")
        self.assertEqual(run([src, out, "--model", "igev-tiny", "--fp16"])[0], 0)
        tensors, meta = safetensors_io.load(out)
        self.assertEqual(meta["dtype"], "F16")
        name = "feature.conv_stem.weight"
        self.assertEqual(tensors[name].dtype, torch.float16)
        self.assertTrue(torch.equal(tensors[name], self.igev_state[name].half()))

    def test_errors_name_the_problem(self):
        good = self.path("good.pth")
        torch.save(self.igev_state, good)
        code, err = run([good, self.path("x.safetensors"), "--model", "dav2-tiny"])
        self.assertEqual(code, 1)
        self.assertIn("does not match the model", err)
        self.assertIn("missing pretrained.cls_token", err)

        with open(good, "rb") as f:
            blob = f.read()
        truncated = self.path("truncated.pth")
        with open(truncated, "wb") as f:
            f.write(blob[: len(blob) // 2])
        code, err = run([truncated, self.path("x.safetensors"), "--model", "igev-tiny"])
        self.assertEqual(code, 1)
        self.assertIn("cannot read checkpoint", err)

        wrong = dict(self.igev_state)
        wrong["classifier.weight"] = torch.zeros(1, 8, 3, 3, 4)
        del wrong["stem_2.0.conv.weight"]
        wrong["extra.weight"] = torch.zeros(1)
        bad = self.path("bad.pth")
        torch.save(wrong, bad)
        code, err = run([bad, self.path("x.safetensors"), "--model", "igev-tiny"])
        self.assertEqual(code, 1)
        self.assertIn("1 missing, 1 unexpected, 1 with a wrong shape", err)
        self.assertIn("classifier.weight: (1, 8, 3, 3, 4), expected (1, 8, 3, 3, 3)", err)
        self.assertIn("missing stem_2.0.conv.weight", err)

        code, err = run([self.path("nope.pth"), self.path("x.safetensors"), "--model", "igev-tiny"])
        self.assertEqual((code, "no such file" in err), (1, True))
        with self.assertRaises(SystemExit):
            run([good, self.path("x.safetensors"), "--model", "resnet50"])

    def test_assemble_cogstereo_from_its_parts(self):
        cog = models.build("cogstereo-tiny")
        state = seeded.seeded_state_dict(cog, 5)
        igev_part = self.path("igev_part.pth")
        dav2_part = self.path("dav2_part.pth")
        cog_part = self.path("cog_part.pth")
        torch.save({"module." + k[5:]: v for k, v in state.items() if k.startswith("igev.")}, igev_part)
        torch.save({k[5:]: v for k, v in state.items() if k.startswith("dav2.")}, dav2_part)
        torch.save({k: v for k, v in state.items() if k.startswith(("adapter.", "ugsca."))}, cog_part)
        out = self.path("cog.safetensors")
        code, err = run(["--assemble", out, "--model", "cogstereo-tiny", "--igev", igev_part, "--dav2", dav2_part,
                         "--cog", cog_part])
        self.assertEqual((code, err), (0, ""))
        tensors, meta = safetensors_io.load(out)
        self.assertEqual(meta["family"], "cogstereo")
        self.assertIn("igev_config", json.loads(meta["config"]))
        for k, v in state.items():
            if not k.endswith("num_batches_tracked"):
                self.assertTrue(torch.equal(tensors[k], v), k)
        code, err = run(["--assemble", out, "--model", "cogstereo-tiny", "--igev", dav2_part, "--dav2", dav2_part,
                         "--cog", cog_part])
        self.assertEqual(code, 1)
        self.assertIn("(the igev part) does not match the model", err)


if __name__ == "__main__":
    unittest.main()
