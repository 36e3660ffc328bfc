"""CogStereo's modules on Selective-IGEV and RAFT-Stereo (weights/reference/cogstereo.py,
docs/models.md §7.7): the state dict is the base's under igev.* plus DAv2's and the modules',
the modules read and write where §7.7 says, a zero injection without LU-KSS leaves the base's
output bit for bit, and the training objective reaches every trainable layer."""
import json
import os
import sys
import tempfile
import unittest

import torch

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
from weights import convert, models, safetensors_io, seeded  # noqa: E402
from weights.reference.cogstereo import CogStereo, CogStereoConfig  # noqa: E402
from weights.train import datasets, losses, train  # noqa: E402

H, W = 64, 96
BASES = {"cogstereo-selective-tiny": "selective-igev-tiny", "cogstereo-raft-tiny": "raft-stereo-tiny",
         "cogstereo-raft-realtime-tiny": "raft-stereo-realtime-tiny"}


def pair(seed):
    g = torch.Generator().manual_seed(seed)
    left = torch.rand(1, 3, H, W, generator=g) * 255
    right = torch.roll(left, -3, dims=-1)
    return left, right, torch.rand(1, 3, 56, 84, generator=g)


def build(name, seed=0):
    torch.manual_seed(seed)
    return models.build(name).eval()


class ModulesOnOtherBases(unittest.TestCase):
    def test_state_dict_is_the_base_under_igev_plus_dav2_and_the_modules(self):
        for name, base in BASES.items():
            with self.subTest(name=name):
                model, reference = build(name), models.build(base)
                keys = list(model.state_dict())
                base_keys = [k[len("igev."):] for k in keys if k.startswith("igev.")]
                self.assertEqual(base_keys, list(reference.state_dict()))
                self.assertEqual({k.split(".")[0] for k in keys}, {"igev", "dav2", "adapter", "ugsca"})
                state = model.state_dict()
                cfg = model.cfg.base_config()
                hidden = cfg.hidden_dim
                # The adapter reads IGEV's D logits or RAFT-Stereo's levels * (2r + 1) taps; F_sc goes
                # into Selective-IGEV's inp (hidden channels) or RAFT-Stereo's (cz, cr, cq).
                if model.cfg.base == "raft-stereo":
                    bins, injected = cfg.corr_levels * (2 * cfg.corr_radius + 1), 3 * hidden
                else:
                    bins, injected = cfg.max_disp // 4, hidden
                self.assertEqual(state["adapter.conv1.weight"].shape[1], bins)
                self.assertEqual(state["ugsca.inject.weight"].shape[0], injected)

    def test_zero_injection_without_lukss_is_the_base_network(self):
        for name, base in BASES.items():
            with self.subTest(name=name):
                model = build(name, seed=1)
                reference = models.build(base).eval()
                reference.load_state_dict({k[len("igev."):]: v for k, v in model.state_dict().items()
                                           if k.startswith("igev.")})
                left, right, image = pair(2)
                with torch.no_grad():
                    ours = model(left, right, image, iters=3, lukss=False)
                    theirs = reference(left, right, iters=3)
                    self.assertTrue(torch.equal(ours, theirs))
                    aligned = model(left, right, image, iters=3)  # LU-KSS on: the disparity changes
                self.assertFalse(torch.equal(aligned, theirs))

    def test_the_modules_read_and_write_where_the_design_says(self):
        for name in BASES:
            with self.subTest(name=name):
                model = build(name, seed=3)
                with torch.no_grad():
                    model.ugsca.inject.weight.normal_(0, 0.1)
                left, right, image = pair(4)
                record = {}
                with torch.no_grad():
                    out = model(left, right, image, iters=2, record=record)
                base = model.cfg.base
                factor = model.igev.cfg.factor if base == "raft-stereo" else 4
                grid = (H // factor, W // factor)
                self.assertEqual(tuple(record["uncertainty"].shape), (1, 1) + grid)
                self.assertEqual(tuple(record["f_sc"].shape[-2:]), grid)
                if base == "raft-stereo":  # U is the adapter on the first lookup, at disparity 0
                    with torch.no_grad():
                        self.assertTrue(torch.equal(record["uncertainty"], model.adapter(record["corr_0"])))
                    # the finest level's (cz, cr, cq) carry F_sc; the coarser ones do not
                    inp = record["inp"]
                    with torch.no_grad():
                        plain = [conv(x).split(model.igev.cfg.hidden_dim, 1)
                                 for x, conv in zip(inp, model.igev.context_zqr_convs)]
                    self.assertFalse(torch.equal(record["context"][0][0], plain[0][0]))
                    self.assertTrue(torch.equal(record["context"][1][0], plain[1][0]))
                else:
                    with torch.no_grad():
                        self.assertTrue(torch.equal(record["uncertainty"], model.adapter(record["cost_logits"])))
                        enhanced = record["inp"][0] + model.ugsca.inject(record["f_sc"])
                        enhanced = model.igev.cam(enhanced) * enhanced
                    self.assertTrue(torch.equal(record["context"][0][0], enhanced))
                u = model.uncertainty_full_res()
                self.assertEqual(tuple(u.shape), tuple(out.shape))

    def test_training_objective_reaches_the_modules(self):
        for name in ("cogstereo-selective-tiny", "cogstereo-raft-tiny"):
            with self.subTest(name=name):
                model = build(name, seed=5)
                model.train()
                model.dav2.eval()
                left, right, image = pair(6)
                init, preds = model(left, right, image, iters=2, test_mode=False)
                self.assertEqual(len(preds), 2)
                # RAFT-Stereo has no initial disparity; Selective-IGEV's is IGEV's
                self.assertEqual(init is None, model.cfg.base == "raft-stereo")
                gt = torch.full((1, 1, H, W), 3.0)
                mask = losses.valid_mask(gt, 64)
                u = model.uncertainty_full_res()
                loss = losses.sequence_loss(preds, gt, mask) + losses.uncertainty_nll(u, preds[-1], gt, mask)
                loss.backward()
                for key in ("adapter.conv1.weight", "ugsca.inject.weight", "igev.update_block.gru08.convz.weight"
                            if model.cfg.base == "raft-stereo" else "igev.update_block.gru04.small_gru.convz.weight"):
                    grad = dict(model.named_parameters())[key].grad
                    self.assertTrue(grad is not None and grad.abs().sum() > 0, key)
                # DAv2 is frozen: no gradient reaches it
                self.assertTrue(all(p.grad is None for p in model.dav2.parameters()))

    def test_train_runs_on_raft_stereo_without_an_initial_disparity_and_exports(self):
        cfg = train.TrainConfig(model="cogstereo-raft-tiny", steps=3, lr=1e-3, iters=2, height=64, width=96,
                                max_disparity=64, dav2_size=56, log_every=1, checkpoint_every=100)
        data = datasets.SyntheticStereo(1, 64, 96, 16, seed=3)
        model = train.build_model(cfg)
        train.set_train_mode(model, cfg.freeze_bn)
        terms = train.loss_terms(model, data[0], cfg)
        self.assertEqual(float(terms["init"]), 0.0)
        self.assertTrue(torch.isfinite(terms["total"]))
        with tempfile.TemporaryDirectory() as out:
            model = train.train(cfg, data, out)
            path = os.path.join(out, "cog.safetensors")
            train.export(model, cfg, path)
            tensors, meta = safetensors_io.load(path)
            self.assertEqual(json.loads(meta["config"])["base"], "raft-stereo")
            self.assertEqual(set(tensors), set(models.expected_tensors(model)))

    def test_assemble_takes_the_base_checkpoint_and_refuses_another_base(self):
        state = seeded.seeded_state_dict(models.build("cogstereo-raft-tiny"), 7)
        with tempfile.TemporaryDirectory() as tmp:
            parts = {}
            for part, prefix in (("base", "igev."), ("dav2", "dav2."), ("cog", ("adapter.", "ugsca."))):
                parts[part] = os.path.join(tmp, part + ".pth")
                strip = len(prefix) if isinstance(prefix, str) else 0
                module = "module." if part == "base" else ""  # as RAFT-Stereo's DataParallel checkpoints
                torch.save({module + k[strip:]: v for k, v in state.items() if k.startswith(prefix)}, parts[part])
            out = os.path.join(tmp, "cog.safetensors")
            convert.assemble(out, "cogstereo-raft-tiny", parts["base"], parts["dav2"], parts["cog"])
            tensors, meta = safetensors_io.load(out)
            config = json.loads(meta["config"])
            self.assertEqual((config["base"], config["igev"]), ("raft-stereo", "raft-stereo-tiny"))
            for k, v in state.items():
                if not k.endswith("num_batches_tracked"):
                    self.assertTrue(torch.equal(tensors[k], v), k)
            with self.assertRaisesRegex(convert.ConversionError, r"\(the igev part\) does not match the model"):
                convert.assemble(out, "cogstereo-selective-tiny", parts["base"], parts["dav2"], parts["cog"])

    def test_config_round_trips_with_its_base(self):
        for name in list(BASES) + ["cogstereo-tiny"]:
            with self.subTest(name=name):
                cfg = models.FAMILIES["cogstereo"][name]
                self.assertEqual(CogStereoConfig.from_dict(cfg.to_dict()), cfg)
        with self.assertRaisesRegex(ValueError, "base must be one of"):
            CogStereo(CogStereoConfig(igev="igev-tiny", dav2="dav2-tiny", base="psmnet"))


if __name__ == "__main__":
    unittest.main()
