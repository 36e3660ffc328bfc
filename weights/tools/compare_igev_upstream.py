#!/usr/bin/python3
r"""Compare our IGEV reference (weights/reference/igev.py) with upstream gangweiX/IGEV, stage by stage.

Both models get the same seeded random weights (BN running stats randomised too, so BN is not
the identity) and the same seeded random stereo pair; fp32, CPU, eval, test_mode unless noted.
Upstream intermediates are captured with module hooks and by wrapping its module-level helpers;
nothing upstream is modified on disk.

    # upstream and timm v0.5.4 (the version IGEV pins), outside the repo:
    git clone https://github.com/gangweiX/IGEV /tmp/igev_upstream
    git clone https://github.com/huggingface/pytorch-image-models /tmp/timm054 && git -C /tmp/timm054 checkout v0.5.4
    /usr/bin/python3 weights/tools/compare_igev_upstream.py \
        --upstream /tmp/igev_upstream --timm /tmp/timm054 [--fp64]

--upstream: a gangweiX/IGEV checkout (the repo root or its IGEV-Stereo/ folder).
--timm:     a folder holding a `timm` package that has mobilenetv2_100 with `act1` (timm v0.5.4,
            the version IGEV pins, or a shim). If torchvision is missing, an in-memory stand-in is
            registered: timm 0.5.4 imports torchvision names only for its data pipeline.

Per stage it prints max|ours - upstream|, that divided by max|upstream| ("rel", relative to the
tensor's range) and max|upstream|. With --fp64 it also runs ours in float64 and prints how far
each fp32 run is from it, to show the fp32 differences are rounding, not a bug.
"""
import argparse
import importlib.abc
import importlib.machinery
import os
import sys
import types

import torch
import torch.nn as nn
import torch.nn.functional as F

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from reference.igev import CONFIGS, IGEVStereo  # noqa: E402


# ----------------------------------------------------------------------------------------------
# Loading upstream

def install_torchvision_standin():
    """Any `torchvision.*` import yields an empty module whose attributes are inert classes."""
    class Meta(type):
        def __getattr__(cls, name):
            if name.startswith("__"):
                raise AttributeError(name)
            return f"{cls.__name__}.{name}"

    def attr(name):
        if name.startswith("__"):
            raise AttributeError(name)
        return Meta(name, (), {"__init__": lambda self, *a, **k: None})

    class Finder(importlib.abc.MetaPathFinder, importlib.abc.Loader):
        def find_spec(self, fullname, path, target=None):
            if fullname == "torchvision" or fullname.startswith("torchvision."):
                return importlib.machinery.ModuleSpec(fullname, self, is_package=True)

        def create_module(self, spec):
            module = types.ModuleType(spec.name)
            module.__path__, module.__getattr__ = [], attr
            return module

        def exec_module(self, module):
            pass

    sys.meta_path.insert(0, Finder())


def load_upstream(upstream, timm_dir):
    root = os.path.join(upstream, "IGEV-Stereo") if os.path.isdir(os.path.join(upstream, "IGEV-Stereo")) else upstream
    if not os.path.isdir(os.path.join(root, "core")):
        sys.exit(f"no IGEV-Stereo/core under {upstream}")
    sys.path.insert(0, timm_dir)
    try:
        import torchvision  # noqa: F401
    except ImportError:
        install_torchvision_standin()
    import timm
    create_model = timm.create_model
    # Upstream hard-codes pretrained=True (an ImageNet download); the state dict overwrites it all.
    timm.create_model = lambda name, pretrained=False, **kw: create_model(name, pretrained=False, **kw)
    sys.path.insert(0, root)
    import core.igev_stereo as upstream_module
    return upstream_module


def upstream_args(cfg):
    return types.SimpleNamespace(hidden_dims=list(cfg.hidden_dims), n_gru_layers=cfg.n_gru_layers,
                                 n_downsample=cfg.n_downsample, corr_levels=cfg.corr_levels,
                                 corr_radius=cfg.corr_radius, max_disp=cfg.max_disp,
                                 mixed_precision=False, precision_dtype="float32")


# ----------------------------------------------------------------------------------------------
# Weights and inputs

def randomise(model, seed):
    """randomise_layers, and the classifier scaled so its softmax over D is not nearly flat."""
    randomise_layers(model, seed)
    with torch.no_grad():
        model.classifier.weight.mul_(20.0)


def randomise_layers(model, seed):
    """Default conv init from a seeded generator; BN affine and running stats random too."""
    gen = torch.Generator().manual_seed(seed)
    with torch.no_grad():
        for module in model.modules():
            if isinstance(module, (nn.Conv2d, nn.Conv3d, nn.ConvTranspose2d, nn.ConvTranspose3d)):
                fan_in = module.weight[0].numel()
                if isinstance(module, (nn.ConvTranspose2d, nn.ConvTranspose3d)):
                    # each output sees cin * prod(kernel / stride) taps
                    fan_in = module.weight[:, 0].numel() // (2 ** (module.weight.dim() - 2))
                # Variance 1/fan_in: He's 2/fan_in drives cnet's residual stack to |x| ~ 100
                # and saturates the GRU gates.
                bound = (3.0 / fan_in) ** 0.5
                module.weight.uniform_(-bound, bound, generator=gen)
                if module.bias is not None:
                    module.bias.uniform_(-0.1, 0.1, generator=gen)
            elif isinstance(module, nn.modules.batchnorm._BatchNorm):
                module.weight.uniform_(0.5, 1.5, generator=gen)
                module.bias.normal_(0.0, 0.1, generator=gen)
                module.running_mean.normal_(0.0, 0.2, generator=gen)
                module.running_var.uniform_(0.5, 2.0, generator=gen)


def stereo_pair(h, w, seed, shift=6):
    """Smooth random texture plus fine noise; the right view is the left shifted by `shift` px."""
    gen = torch.Generator().manual_seed(seed)
    coarse = torch.rand(1, 3, h // 8 + 1, (w + shift) // 8 + 1, generator=gen)
    scene = F.interpolate(coarse, (h, w + shift), mode="bilinear", align_corners=True) * 200
    scene = scene + torch.rand(1, 3, h, w + shift, generator=gen) * 55
    left, right = scene[..., shift:], scene[..., :w]
    return left.contiguous(), right.contiguous()


# ----------------------------------------------------------------------------------------------
# Capturing upstream intermediates

class UpstreamRecorder:
    def __init__(self, module, model):
        self.rec, self.handles, self.saved = {}, [], []
        rec = self.rec

        def hook(mod, name, fn):
            self.handles.append(getattr(mod, name)(fn))

        def append(key):
            return lambda m, i, o: rec.setdefault(key, []).append(o)

        hook(model.feature, "register_forward_hook", lambda m, i, o: rec.setdefault("features", []).append(list(o)))
        hook(model.stem_2, "register_forward_hook", append("stem_2"))
        hook(model.stem_4, "register_forward_hook", append("stem_4"))
        hook(model.desc, "register_forward_hook", append("match"))
        hook(model.corr_stem, "register_forward_pre_hook", lambda m, i: rec.__setitem__("gwc_volume", i[0]))
        hook(model.cost_agg, "register_forward_pre_hook", lambda m, i: rec.__setitem__("gwc_attended", i[0]))
        hook(model.cost_agg, "register_forward_hook", lambda m, i, o: rec.__setitem__("geo_volume", o))
        hook(model.classifier, "register_forward_hook", lambda m, i, o: rec.__setitem__("cost_logits", o.squeeze(1)))
        hook(model.cnet, "register_forward_hook", lambda m, i, o: rec.__setitem__("cnet", o))
        for level, conv in enumerate(model.context_zqr_convs):
            hook(conv, "register_forward_hook", lambda m, i, o, level=level: rec.__setitem__(f"zqr_{level}", o))
        hook(model.update_block, "register_forward_pre_hook",
             lambda m, i: rec.setdefault("update_in", []).append((i[2], i[3])))
        hook(model.update_block, "register_forward_hook",
             lambda m, i, o: rec.setdefault("delta", []).append(o[2]))

        # Module-level helpers: wrap the names igev_stereo looks up at call time.
        def wrap(name, key):
            original = getattr(module, name)
            self.saved.append((name, original))

            def wrapped(*a, **k):
                out = original(*a, **k)
                rec.setdefault(key, []).append(out)
                return out
            setattr(module, name, wrapped)
        wrap("disparity_regression", "init_disp")

        geo_class = module.Combined_Geo_Encoding_Volume
        self.saved.append(("Combined_Geo_Encoding_Volume", geo_class))

        class RecordingGeo(geo_class):
            def __init__(s, *a, **k):
                super().__init__(*a, **k)
                rec["all_pairs_corr"] = s.init_corr_pyramid[0]
        module.Combined_Geo_Encoding_Volume = RecordingGeo
        self.module = module

    def close(self):
        for handle in self.handles:
            handle.remove()
        for name, original in self.saved:
            setattr(self.module, name, original)

    def stages(self, hidden_dim):
        """Upstream's tensors under our record names."""
        rec, out = self.rec, {}
        out["features_left"], out["features_right"] = rec["features"]
        out["stem_2_left"], out["stem_2_right"] = rec["stem_2"]
        out["stem_4_left"], out["stem_4_right"] = rec["stem_4"]
        out["match_left"], out["match_right"] = rec["match"]
        for key in ("gwc_volume", "gwc_attended", "geo_volume", "cost_logits"):
            out[key] = rec[key]
        out["init_disp"] = rec["init_disp"][0]
        out["net"] = [torch.tanh(x[0]) for x in rec["cnet"]]
        out["inp"] = [torch.relu(x[1]) for x in rec["cnet"]]
        out["context"] = [rec[f"zqr_{i}"].split(hidden_dim, 1) for i in range(len(rec["cnet"]))]
        b, _, _, h, w = rec["geo_volume"].shape
        out["all_pairs_corr"] = rec["all_pairs_corr"].reshape(b, h, w, -1)
        out["geo_feat_0"] = rec["update_in"][0][0]
        # The disparity entering iteration k+1 is upstream's own tensor after iteration k.
        for k, (_, disp_in) in enumerate(rec["update_in"][1:]):
            out[f"disp_iter_{k}"] = disp_in
        last = len(rec["update_in"]) - 1
        out[f"disp_iter_{last}"] = rec["update_in"][last][1] + rec["delta"][last]
        return out


# ----------------------------------------------------------------------------------------------

def diff(ours, ref):
    ours, ref = ours.double(), ref.double()
    assert ours.shape == ref.shape, (ours.shape, ref.shape)
    abs_err = (ours - ref).abs().max().item()
    scale = ref.abs().max().item()
    return abs_err, abs_err / scale if scale else float("nan"), scale


def flatten(record, iters):
    """(name, tensor) rows in pipeline order for printing."""
    rows = []
    for side in ("left", "right"):
        for i, f in enumerate(record[f"features_{side}"]):
            rows.append((f"features_{side}[{i}]", f))
        rows += [(f"stem_2_{side}", record[f"stem_2_{side}"]), (f"stem_4_{side}", record[f"stem_4_{side}"])]
    rows += [(k, record[k]) for k in ("match_left", "match_right", "gwc_volume", "gwc_attended",
                                      "geo_volume", "cost_logits", "init_disp")]
    for level in range(len(record["net"])):
        rows.append((f"net[{level}]", record["net"][level]))
        rows.append((f"inp[{level}]", record["inp"][level]))
        for name, t in zip("zrq", record["context"][level]):
            rows.append((f"c{name}[{level}]", t))
    rows += [("all_pairs_corr", record["all_pairs_corr"]), ("geo_feat_0", record["geo_feat_0"])]
    for k in sorted({0, 1, iters - 1} & set(range(iters))):
        rows.append((f"disp_iter_{k}", record[f"disp_iter_{k}"]))
    return rows


def run_case(upstream_module, cfg_name, h, w, iters, seed, fp64, train_too):
    cfg = CONFIGS[cfg_name]
    torch.manual_seed(seed)
    ours = IGEVStereo(cfg).eval()
    randomise(ours, seed)
    theirs = upstream_module.IGEVStereo(upstream_args(cfg)).eval()
    state = ours.state_dict()
    their_keys = [(k, tuple(v.shape)) for k, v in theirs.state_dict().items()]
    same_keys = their_keys == [(k, tuple(v.shape)) for k, v in state.items()]
    theirs.load_state_dict(state, strict=True)
    left, right = stereo_pair(h, w, seed + 1)

    print(f"\n=== {cfg_name} {h}x{w} iters={iters} seed={seed}  (state_dict keys/order/shapes equal: {same_keys})")
    record = {}
    recorder = UpstreamRecorder(upstream_module, theirs)
    with torch.no_grad():
        out_ours = ours(left, right, iters=iters, test_mode=True, record=record)
        out_theirs = theirs(left, right, iters=iters, test_mode=True)
    their_stages = recorder.stages(cfg.hidden_dim)
    recorder.close()

    print(f"{'stage':<22} {'max abs':>11} {'rel':>11} {'max|up|':>11}")
    ours_rows = dict(flatten(record, iters))
    for name, ref in flatten(their_stages, iters):
        a, r, s = diff(ours_rows[name], ref)
        print(f"{name:<22} {a:11.3e} {r:11.3e} {s:11.3e}")
    a, r, s = diff(out_ours, out_theirs)
    print(f"{'disp_up (final)':<22} {a:11.3e} {r:11.3e} {s:11.3e}")

    if fp64:
        ours64 = IGEVStereo(cfg).double().eval()
        ours64.load_state_dict(state)
        rec64 = {}
        with torch.no_grad():
            out64 = ours64(left.double(), right.double(), iters=iters, record=rec64)
        for name in [f"disp_iter_{k}" for k in sorted({0, 1, iters - 1})] + ["disp_up"]:
            ref64 = out64 if name == "disp_up" else rec64[name]
            o = out_ours if name == "disp_up" else record[name]
            t = out_theirs if name == "disp_up" else their_stages[name]
            print(f"  fp64 check {name:<14} |ours32-fp64| {diff(o, ref64)[0]:.3e}  |up32-fp64| {diff(t, ref64)[0]:.3e}")

    if train_too:
        with torch.no_grad():
            init_ours, preds_ours = ours(left, right, iters=iters, test_mode=False)
            init_theirs, preds_theirs = theirs(left, right, iters=iters, test_mode=False)
        a, r, s = diff(init_ours, init_theirs)
        print(f"{'train: init_disp_up':<22} {a:11.3e} {r:11.3e} {s:11.3e}")
        worst = max(diff(p, q)[0] for p, q in zip(preds_ours, preds_theirs))
        print(f"{'train: preds (worst)':<22} {worst:11.3e}   ({len(preds_ours)} vs {len(preds_theirs)} preds)")
    return diff(out_ours, out_theirs)[0]


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--upstream", required=True, help="gangweiX/IGEV checkout")
    parser.add_argument("--timm", required=True, help="folder with a timm 0.5.x package (or a shim)")
    parser.add_argument("--config", default="igev", choices=sorted(CONFIGS))
    parser.add_argument("--sizes", default="128x160,256x320", help="HxW list, each a multiple of 32")
    parser.add_argument("--iters", type=int, default=4)
    parser.add_argument("--long-size", default="128x160", help="size of the extra long run ('' skips it)")
    parser.add_argument("--long-iters", type=int, default=32)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--fp64", action="store_true", help="also compare both with our float64 run")
    parser.add_argument("--threads", type=int, default=0, help="torch threads (0: torch default)")
    args = parser.parse_args()
    if args.threads:
        torch.set_num_threads(args.threads)

    module = load_upstream(args.upstream, args.timm)
    cases = [(s, args.iters, i == 0) for i, s in enumerate(args.sizes.split(",")) if s]
    if args.long_size:
        cases.append((args.long_size, args.long_iters, False))
    worst = {}
    for size, iters, train_too in cases:
        h, w = map(int, size.split("x"))
        worst[(size, iters)] = run_case(module, args.config, h, w, iters, args.seed, args.fp64, train_too)
    print("\nfinal disparity, max abs difference (full-resolution px):")
    for (size, iters), value in worst.items():
        print(f"  {size} iters={iters}: {value:.3e}")


if __name__ == "__main__":
    main()
