"""CogStereo: IGEV-Stereo + frozen Depth-Anything-V2 features + the Uncertainty Adapter, UG-SCA
and LU-KSS (cogstereo_modules.py), wired as docs/models.md §7.1 proposes:

  logits --UncertaintyAdapter--> U (1/4, once)
  DAv2(left) --> F (last ViT tap, or the DPT fused features at 1/4), once
  F_sc = UG-SCA(U, F), injected into the 1/4 GRU context (cz, cr, cq), once
  anchors from U, once;   every iteration: disp = LU-KSS(disp + delta, disp)

State dict: igev.* (the IGEV checkpoint's keys), dav2.* (the DAv2 checkpoint's keys),
adapter.* and ugsca.* (CogStereo's own layers).

record names: IGEV's as igev.py gives them, DAv2's prefixed "dav2_", and
  uncertainty   1x1xhxw   log variance at 1/4
  f_sc          1xdxhxw   UG-SCA output
  anchors       (n,)      row-major pixel indices of the anchors at 1/4
  lukss_s_{k}, lukss_t_{k}  per-anchor scale and shift of iteration k
  disp_iter_{k} (IGEV's) is the aligned disparity
"""
from dataclasses import asdict, dataclass, field

import torch
import torch.nn as nn
import torch.nn.functional as F

from . import dav2, igev
from .cogstereo_modules import UGSCA, AnchorGraph, CogModulesConfig, UncertaintyAdapter, lukss_align


@dataclass
class CogStereoConfig:
    igev: str = "igev"
    dav2: str = "dav2-vitl"
    modules: CogModulesConfig = field(default_factory=CogModulesConfig)

    def to_dict(self):
        return asdict(self)

    @staticmethod
    def from_dict(d):
        return CogStereoConfig(d["igev"], d["dav2"], CogModulesConfig(**d["modules"]))


CONFIGS = {
    "cogstereo-vits": CogStereoConfig(dav2="dav2-vits"),
    "cogstereo-vitb": CogStereoConfig(dav2="dav2-vitb"),
    "cogstereo-vitl": CogStereoConfig(dav2="dav2-vitl"),  # the paper's choice
    "cogstereo-tiny": CogStereoConfig(igev="igev-tiny", dav2="dav2-tiny",
                                      modules=CogModulesConfig(adapter_channels=16, attention_dim=32)),
    # the bundled demo model (weights/bundled/), trained on this machine's CPU
    "cogstereo-demo": CogStereoConfig(igev="igev-demo", dav2="dav2-demo",
                                      modules=CogModulesConfig(adapter_channels=16, attention_dim=32)),
    # the other side of every open choice, for tests: DPT keys, two heads, the gate, knn means,
    # and a context encoder narrower than upstream's
    "cogstereo-tiny-dpt": CogStereoConfig(igev="igev-tiny-narrow", dav2="dav2-tiny",
                                          modules=CogModulesConfig(adapter_channels=16, attention_dim=32,
                                                                   attention_heads=2, feature="dpt",
                                                                   gate_by_uncertainty=True, non_anchor="knn")),
}


class CogStereo(nn.Module):
    def __init__(self, cfg: CogStereoConfig):
        super().__init__()
        self.cfg = cfg
        igev_cfg, dav2_cfg, m = igev.CONFIGS[cfg.igev], dav2.CONFIGS[cfg.dav2], cfg.modules
        if m.feature not in ("tokens", "dpt"):
            raise ValueError(f"modules.feature must be 'tokens' or 'dpt', got {m.feature!r}")
        if m.non_anchor not in ("global", "knn"):
            raise ValueError(f"modules.non_anchor must be 'global' or 'knn', got {m.non_anchor!r}")
        self.igev = igev.IGEVStereo(igev_cfg)
        self.dav2 = dav2.DepthAnythingV2(dav2_cfg)
        feature_dim = dav2_cfg.embed_dim if m.feature == "tokens" else dav2_cfg.features
        self.adapter = UncertaintyAdapter(igev_cfg.max_disp // 4, m.adapter_channels)
        self.ugsca = UGSCA(feature_dim, m.attention_dim, m.attention_heads, igev_cfg.hidden_dim)

    def spatial_features(self, dav2_image, quarter_size, record=None):
        """F for UG-SCA: the last tapped ViT token map, or the DPT fused map resized to 1/4."""
        feats = self.dav2.features(dav2_image)
        if record is not None:
            for name, value in feats.items():
                record["dav2_" + name] = value
        if self.cfg.modules.feature == "tokens":
            return feats[f"tokens_{self.dav2.cfg.tapped_blocks[-1]}"]
        return F.interpolate(feats["dpt_path_1"], size=quarter_size, mode="bilinear", align_corners=True)

    def forward(self, left, right, dav2_image, iters=32, test_mode=True, record=None, lukss=True):
        """left, right: 1x3xHxW in 0..255 (H, W multiples of 32); dav2_image: the left image
        through dav2.preprocess. Returns what IGEVStereo.forward returns; the uncertainty map is
        in record["uncertainty"] (1/4) and uncertainty_full_res() gives it at full resolution.
        lukss=False leaves each iteration's disparity unaligned (an ablation; the runtime always
        aligns)."""
        quarter = (left.shape[-2] // 4, left.shape[-1] // 4)
        with torch.no_grad():  # DAv2 is frozen
            features = self.spatial_features(dav2_image, quarter, record)
        hooks = _CogStereoHooks(self, features, record, lukss)
        out = self.igev(left, right, iters=iters, test_mode=test_mode, record=record, hooks=hooks)
        self.last_uncertainty = hooks.uncertainty
        return out

    def uncertainty_full_res(self):
        """The last forward's log variance at full resolution, upsampled with the final
        disparity's own context weights (not scaled: it is no disparity), as the runtime does."""
        return igev.context_upsample(self.last_uncertainty, self.igev.last_upsample_weights).unsqueeze(1)


class _CogStereoHooks:
    """Connects the modules to IGEV's hook points (igev.py documents them)."""

    def __init__(self, model, features, record, lukss=True):
        self.model, self.features, self.record, self.lukss = model, features, record, lukss
        self.uncertainty = None
        self.graph = None

    def keep(self, name, value):
        if self.record is not None:
            self.record[name] = value

    def on_cost(self, logits, geo_volume):
        self.uncertainty = self.model.adapter(logits)
        self.keep("uncertainty", self.uncertainty)
        self.graph = AnchorGraph(self.uncertainty, self.model.cfg.modules)
        self.keep("anchors", self.graph.anchors)

    def on_context(self, level, cz, cr, cq):
        if level != 0:
            return cz, cr, cq
        f_sc = self.model.ugsca.attend(self.uncertainty, self.features)
        self.keep("f_sc", f_sc)
        dz, dr, dq = self.model.ugsca.context_delta(f_sc)
        if self.model.cfg.modules.gate_by_uncertainty:
            gate = torch.sigmoid(self.uncertainty)
            dz, dr, dq = dz * gate, dr * gate, dq * gate
        return cz + dz, cr + dr, cq + dq

    def on_iteration(self, k, disp_new, disp_prev):
        if not self.lukss:
            return None
        aligned, s, t = lukss_align(self.graph, disp_new, disp_prev, self.model.cfg.modules)
        self.keep(f"lukss_s_{k}", s)
        self.keep(f"lukss_t_{k}", t)
        return aligned
