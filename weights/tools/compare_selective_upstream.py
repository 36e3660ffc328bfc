#!/usr/bin/python3
r"""Compare our Selective-IGEV reference (weights/reference/selective_igev.py) with upstream
Windsrain/Selective-Stereo's Selective-IGEV.

Both models get the same seeded random weights (compare_igev_upstream.randomise: BatchNorm
statistics random, the classifier scaled) and the same seeded random stereo pair; fp32, CPU,
eval, test_mode. Upstream is imported from its checkout unmodified, with timm v0.5.4 as for
IGEV; its update.py imports opt_einsum without using it in the model, so where the package is
missing a stand-in module is registered for that import.

    git clone https://github.com/Windsrain/Selective-Stereo /tmp/sel_upstream       # outside the repo
    git clone https://github.com/huggingface/pytorch-image-models /tmp/timm054 && git -C /tmp/timm054 checkout v0.5.4
    /usr/bin/python3 weights/tools/compare_selective_upstream.py \
        --upstream /tmp/sel_upstream --timm /tmp/timm054 [--sizes 128x160] [--iters 4] [--fp64]

Per stage (the geometry encoding volume, each level's spatial attention, the final disparity)
it prints max|ours - upstream|, that divided by max|upstream| and max|upstream|. Exits 1 when a
final disparity differs by more than --tolerance px plus --relative of its range (docs/models.md
§8: upstream itself moves by up to 1.5e-3 px between 1 and 2 threads).
"""
import argparse
import os
import sys
import types

import torch

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import compare_cases  # noqa: E402
from compare_igev_upstream import diff, load_upstream, randomise, stereo_pair, upstream_args  # noqa: E402
from reference.selective_igev import CONFIGS, SelectiveIGEV  # noqa: E402


def load(upstream, timm_dir):
    root = os.path.join(upstream, "Selective-IGEV") if os.path.isdir(os.path.join(upstream, "Selective-IGEV")) else upstream
    try:
        import opt_einsum  # noqa: F401
    except ImportError:
        sys.modules["opt_einsum"] = types.SimpleNamespace(contract=torch.einsum)
    return load_upstream(root, timm_dir)


def run_case(module, cfg_name, h, w, iters, seed, fp64):
    cfg = CONFIGS[cfg_name]
    torch.manual_seed(seed)
    ours = SelectiveIGEV(cfg).eval()
    randomise(ours, seed)
    theirs = module.IGEVStereo(upstream_args(cfg)).eval()
    state = ours.state_dict()
    same_keys = [(k, tuple(v.shape)) for k, v in theirs.state_dict().items()] == \
        [(k, tuple(v.shape)) for k, v in state.items()]
    theirs.load_state_dict(state, strict=True)
    left, right = stereo_pair(h, w, seed + 1)

    print(f"\n=== {cfg_name} {h}x{w} iters={iters} seed={seed}  (state_dict keys/order/shapes equal: {same_keys})")
    caught = {"att": []}
    handles = [theirs.cost_agg.register_forward_hook(lambda m, a, out: caught.setdefault("geo_volume", out)),
               theirs.sam.register_forward_hook(lambda m, a, out: caught["att"].append(out))]
    record = {}
    with torch.no_grad():
        out_ours = ours(left, right, iters=iters, test_mode=True, record=record)
        out_theirs = theirs(left, right, iters=iters, test_mode=True)
    for handle in handles:
        handle.remove()
    rows = [("geo_volume", record["geo_volume"], caught["geo_volume"])]
    rows += [(f"att[{level}]", record["context"][level][1], att) for level, att in enumerate(caught["att"])]
    rows.append(("disp_up (final)", out_ours, out_theirs))
    print(f"{'stage':<22} {'max abs':>11} {'rel':>11} {'max|up|':>11}")
    for name, mine, ref in rows:
        a, r, s = diff(mine, ref)
        print(f"{name:<22} {a:11.3e} {r:11.3e} {s:11.3e}")
    if fp64:
        ours64 = SelectiveIGEV(cfg).double().eval()
        ours64.load_state_dict(state)
        with torch.no_grad():
            out64 = ours64(left.double(), right.double(), iters=iters)
        print(f"  fp64 check disp_up  |ours32-fp64| {diff(out_ours, out64)[0]:.3e}  |up32-fp64| {diff(out_theirs, out64)[0]:.3e}")
    return diff(out_ours, out_theirs)[0], float(out_theirs.max() - out_theirs.min())


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--upstream", required=True, help="Windsrain/Selective-Stereo checkout (or its Selective-IGEV/)")
    parser.add_argument("--timm", required=True, help="folder with a timm 0.5.x package")
    parser.add_argument("--config", default="selective-igev", choices=sorted(CONFIGS))
    compare_cases.add_arguments(parser)
    parser.add_argument("--tolerance", type=float, default=1e-3, help="px allowed on the final disparity")
    parser.add_argument("--relative", type=float, default=1e-4, help="plus this fraction of its range")
    args = parser.parse_args()

    module = load(args.upstream, args.timm)
    results = {}
    for size, h, w, iters in compare_cases.cases(args):
        results[(size, iters)] = run_case(module, args.config, h, w, iters, args.seed, args.fp64)
    print("\nfinal disparity, max abs difference (full-resolution px), and the disparity's range:")
    for (size, iters), (value, span) in results.items():
        print(f"  {size} iters={iters}: {value:.3e} (range {span:.1f} px)")
    return 0 if all(v <= args.tolerance + args.relative * s for v, s in results.values()) else 1


if __name__ == "__main__":
    sys.exit(main())
