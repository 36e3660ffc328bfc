#!/usr/bin/python3
r"""Compare our RAFT-Stereo reference (weights/reference/raft_stereo.py) with upstream
princeton-vl/RAFT-Stereo, stage by stage.

Both models get the same seeded random weights (BatchNorm statistics randomised too) and the
same seeded random stereo pair; fp32, CPU, eval, test_mode, upstream's "reg" correlation.
Upstream is imported from its checkout unmodified; its intermediates are caught with module
hooks and by wrapping CorrBlock1D. Upstream's update.py imports opt_einsum without using it in
the model; where the package is missing a stand-in module is registered for that import.

    git clone https://github.com/princeton-vl/RAFT-Stereo /tmp/raft_upstream   # outside the repo
    /usr/bin/python3 weights/tools/compare_raft_upstream.py --upstream /tmp/raft_upstream \
        [--config raft-stereo-realtime] [--sizes 128x160,96x352] [--iters 4] [--fp64]

Upstream's CorrBlock1D pools one pyramid level more than it samples, and fails once that level
would be 0 wide: the width at 1/2^n_downsample must be at least 2^corr_levels (W >= 128 for the
realtime configuration, 64 for the others). Ours stops at the last level it samples.

Per stage it prints max|ours - upstream|, that divided by max|upstream| and max|upstream|; with
--fp64 also how far each fp32 run is from our float64 run (rounding, not a bug, when both are
about as far). Exits 1 when a final disparity differs by more than --tolerance px.
"""
import argparse
import os
import sys
import types

import torch

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import compare_cases  # noqa: E402
from compare_igev_upstream import diff, randomise_layers, stereo_pair  # noqa: E402
from reference.raft_stereo import CONFIGS, RAFTStereo  # noqa: E402


def load_upstream(upstream):
    if not os.path.isfile(os.path.join(upstream, "core", "raft_stereo.py")):
        sys.exit(f"no core/raft_stereo.py under {upstream}: give a princeton-vl/RAFT-Stereo checkout")
    try:
        import opt_einsum  # noqa: F401
    except ImportError:
        sys.modules["opt_einsum"] = types.SimpleNamespace(contract=torch.einsum)
    sys.path.insert(0, upstream)
    from core import corr, raft_stereo
    return raft_stereo, corr


def upstream_args(cfg):
    return types.SimpleNamespace(hidden_dims=list(cfg.hidden_dims), n_gru_layers=cfg.n_gru_layers,
                                 n_downsample=cfg.n_downsample, corr_levels=cfg.corr_levels,
                                 corr_radius=cfg.corr_radius, shared_backbone=cfg.shared_backbone,
                                 slow_fast_gru=cfg.slow_fast_gru, context_norm=cfg.context_norm,
                                 corr_implementation="reg", mixed_precision=False)


def capture_upstream(model, corr_module):
    """Upstream's matching features and first correlation lookup, per forward call."""
    caught = {}
    features = model.conv2 if hasattr(model, "conv2") else model.fnet

    def on_features(module, args, output):
        if isinstance(output, (tuple, list)):
            caught["fmap_left"], caught["fmap_right"] = output
        else:
            caught["fmap_left"], caught["fmap_right"] = output.split(output.shape[0] // 2, 0)

    handle = features.register_forward_hook(on_features)
    original = corr_module.CorrBlock1D.__call__

    def call(self, coords):
        out = original(self, coords)
        caught.setdefault("corr_0", out)
        return out

    corr_module.CorrBlock1D.__call__ = call

    def close():
        handle.remove()
        corr_module.CorrBlock1D.__call__ = original
    return caught, close


def run_case(raft_module, corr_module, cfg_name, h, w, iters, seed, fp64):
    cfg = CONFIGS[cfg_name]
    torch.manual_seed(seed)
    ours = RAFTStereo(cfg).eval()
    randomise_layers(ours, seed)
    theirs = raft_module.RAFTStereo(upstream_args(cfg)).eval()
    state = ours.state_dict()
    same_keys = [(k, tuple(v.shape)) for k, v in theirs.state_dict().items()] == \
        [(k, tuple(v.shape)) for k, v in state.items()]
    theirs.load_state_dict(state, strict=True)
    left, right = stereo_pair(h, w, seed + 1, shift=12)

    print(f"\n=== {cfg_name} {h}x{w} iters={iters} seed={seed}  (state_dict keys/order/shapes equal: {same_keys})")
    record = {}
    caught, close = capture_upstream(theirs, corr_module)
    with torch.no_grad():
        out_ours = ours(left, right, iters=iters, test_mode=True, record=record)
        flow_low, flow_up = theirs(left, right, iters=iters, test_mode=True)
    close()
    rows = [("fmap_left", record["fmap_left"], caught["fmap_left"]),
            ("fmap_right", record["fmap_right"], caught["fmap_right"]),
            ("corr_0", record["corr_0"], caught["corr_0"]),
            (f"disp_iter_{iters - 1} (low res)", record[f"disp_iter_{iters - 1}"], -flow_low[:, :1]),
            ("disp_up (final)", out_ours, -flow_up)]
    print(f"{'stage':<26} {'max abs':>11} {'rel':>11} {'max|up|':>11}")
    for name, mine, ref in rows:
        a, r, s = diff(mine, ref)
        print(f"{name:<26} {a:11.3e} {r:11.3e} {s:11.3e}")
    if fp64:
        ours64 = RAFTStereo(cfg).double().eval()
        ours64.load_state_dict(state)
        with torch.no_grad():
            out64 = ours64(left.double(), right.double(), iters=iters)
        print(f"  fp64 check disp_up  |ours32-fp64| {diff(out_ours, out64)[0]:.3e}  |up32-fp64| {diff(-flow_up, out64)[0]:.3e}")
    return diff(out_ours, -flow_up)[0]


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--upstream", required=True, help="princeton-vl/RAFT-Stereo checkout")
    parser.add_argument("--config", default="raft-stereo", choices=sorted(CONFIGS))
    compare_cases.add_arguments(parser)
    parser.add_argument("--tolerance", type=float, default=1e-3, help="px allowed on the final disparity")
    args = parser.parse_args()

    raft_module, corr_module = load_upstream(args.upstream)
    worst = {}
    for size, h, w, iters in compare_cases.cases(args):
        worst[(size, iters)] = run_case(raft_module, corr_module, args.config, h, w, iters, args.seed, args.fp64)
    print("\nfinal disparity, max abs difference (full-resolution px):")
    for (size, iters), value in worst.items():
        print(f"  {size} iters={iters}: {value:.3e}")
    return 0 if max(worst.values()) <= args.tolerance else 1


if __name__ == "__main__":
    sys.exit(main())
