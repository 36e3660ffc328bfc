#!/usr/bin/python3
"""Compare weights/reference/dav2.py with upstream Depth-Anything-V2, stage by stage.

Both models get one seeded random state dict; both run the whole path (preprocess, forward,
resize back) on one seeded random BGR image, fp32 on the CPU. Per stage it prints
max |ours - upstream| and that divided by max |upstream| (relative to the stage's range).

  /usr/bin/python3 weights/tools/compare_dav2_upstream.py --upstream /tmp/dav2_upstream

`--upstream` is a checkout of github.com/DepthAnything/Depth-Anything-V2 (not part of this
repository); its dpt.py imports torchvision (Debian: python3-torchvision).
"""

import argparse
import os
import sys
import time

import numpy as np
import torch

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
from weights.reference import dav2  # noqa: E402

# (raw image h, w, input_size): 48x64 at input_size 70 -> 70x98; 480x640 at 518 -> 518x686.
CASES = {"small": (48, 64, 70), "480x640": (480, 640, 518)}


def capture_upstream(up, taps):
    """Wraps upstream methods and hooks modules so one infer_image call records every stage."""
    rec = {}

    def wrap(obj, name, store):
        original = getattr(obj, name)

        def wrapped(*args, **kwargs):
            out = original(*args, **kwargs)
            store(out)
            return out
        setattr(obj, name, wrapped)

    wrap(up, "image2tensor", lambda out: rec.__setitem__("input", out[0]))
    wrap(up.pretrained, "interpolate_pos_encoding", lambda out: rec.__setitem__("pos_embed", out))

    def store_taps(outs):
        for i, (patch_tokens, cls) in zip(taps, outs):
            rec[f"tokens_{i}"] = patch_tokens  # 1 x N x C; reshaped when compared
            rec[f"cls_{i}"] = cls
    wrap(up.pretrained, "get_intermediate_layers", store_taps)

    for n, resize in enumerate(up.depth_head.resize_layers, start=1):
        resize.register_forward_hook(lambda m, i, o, n=n: rec.__setitem__(f"dpt_layer{n}", o))
    scratch = up.depth_head.scratch
    for n in range(1, 5):
        getattr(scratch, f"layer{n}_rn").register_forward_hook(
            lambda m, i, o, n=n: rec.__setitem__(f"dpt_layer{n}_rn", o))
        getattr(scratch, f"refinenet{n}").register_forward_hook(
            lambda m, i, o, n=n: rec.__setitem__(f"dpt_path_{n}", o))
    scratch.output_conv1.register_forward_hook(lambda m, i, o: rec.__setitem__("dpt_out1", o))
    wrap(up, "forward", lambda out: rec.__setitem__("depth", out))  # infer_image calls self.forward
    return rec


def diff(ours, ref):
    ours = torch.as_tensor(ours).double()
    ref = torch.as_tensor(ref).double().reshape(ours.shape)
    max_abs = (ours - ref).abs().max().item()
    scale = ref.abs().max().item()
    return max_abs, max_abs / scale if scale > 0 else float("nan"), scale


def check_size_rule():
    """network_size against upstream's Resize over many raw sizes; returns the mismatch count."""
    import cv2
    from depth_anything_v2.util.transform import Resize
    bad = total = 0
    for input_size in (518, 70, 520):
        resize = Resize(input_size, input_size, resize_target=False, keep_aspect_ratio=True,
                        ensure_multiple_of=14, resize_method="lower_bound",
                        image_interpolation_method=cv2.INTER_CUBIC)
        for h in range(20, 2000, 13):
            for w in range(20, 2000, 17):
                up_w, up_h = resize.get_size(w, h)
                bad += dav2.network_size(h, w, input_size) != (int(up_h), int(up_w))
                total += 1
    print(f"size rule: {bad} mismatches in {total} raw sizes x input sizes")
    return bad


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--upstream", required=True, help="Depth-Anything-V2 checkout")
    ap.add_argument("--models", default="vits,vitb,vitl")
    ap.add_argument("--cases", default="small,480x640", help=",".join(CASES))
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--threads", type=int, default=os.cpu_count())
    args = ap.parse_args()

    torch.set_num_threads(args.threads)
    sys.path.insert(0, os.path.abspath(args.upstream))
    from depth_anything_v2.dpt import DepthAnythingV2 as UpstreamDAv2

    size_mismatches = check_size_rule()
    worst = 0.0
    for enc in args.models.split(","):
        cfg = dav2.CONFIGS[f"dav2-{enc}"]
        ours = dav2.build(f"dav2-{enc}")
        state = dav2.random_state_dict(ours, args.seed)
        ours.load_state_dict(state, strict=True)
        up = UpstreamDAv2(encoder=enc, features=cfg.features, out_channels=list(cfg.out_channels))
        up.load_state_dict(state, strict=True)
        up.eval()
        up_rec = capture_upstream(up, cfg.tapped_blocks)

        for case in args.cases.split(","):
            h, w, input_size = CASES[case]
            rng = np.random.default_rng(args.seed)
            image = rng.integers(0, 256, (h, w, 3), dtype=np.uint8)

            t0 = time.time()
            our_rec = {}
            our_depth = dav2.infer_image(ours, image, input_size, our_rec)
            t1 = time.time()
            up_rec.clear()
            up_depth = up.infer_image(image, input_size)
            t2 = time.time()

            x = our_rec["input"]
            print(f"\n== {enc}  raw {h}x{w} -> net {x.shape[2]}x{x.shape[3]}  "
                  f"(ours {t1 - t0:.1f} s, upstream {t2 - t1:.1f} s, {args.threads} threads)")
            print(f"  {'stage':<16}{'max abs':>12}{'max rel':>12}{'max |ref|':>12}")
            names = (["input", "pos_embed"]
                     + [f"{kind}_{i}" for i in cfg.tapped_blocks for kind in ("tokens", "cls")]
                     + [f"dpt_layer{n}{sfx}" for n in range(1, 5) for sfx in ("", "_rn")]
                     + [f"dpt_path_{n}" for n in (4, 3, 2, 1)] + ["dpt_out1", "depth"])
            rows = [(n, our_rec[n], up_rec[n]) for n in names]
            rows.append(("depth_resized", our_depth, up_depth))
            for name, a, b in rows:
                if name.startswith("tokens_"):
                    b = b.permute(0, 2, 1)  # upstream keeps 1 x N x C; ours is 1 x C x h x w
                max_abs, max_rel, scale = diff(a, b)
                worst = max(worst, max_rel)
                print(f"  {name:<16}{max_abs:12.3e}{max_rel:12.3e}{scale:12.4g}")
            positive = float((our_depth > 0).mean())
            print(f"  depth > 0 on {100 * positive:.1f}% of pixels")
        del ours, up
    print(f"\nworst max rel over all stages: {worst:.3e}; size-rule mismatches: {size_mismatches}")


if __name__ == "__main__":
    main()
