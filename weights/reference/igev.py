"""IGEV-Stereo (Xu et al., CVPR 2023), our fp32 PyTorch reference, written from docs/models.md.

Its state_dict has exactly the keys, order and shapes of the public sceneflow.pth
(weights/keys/igev_sceneflow.txt) once the DataParallel prefix `module.` is stripped, so
`load_checkpoint(model, torch.load(path))` works with strict=True.

Usage:
    model = IGEVStereo(CONFIGS["igev"]).eval()
    disp = model.predict(left, right, iters=32)       # 1x3xHxW in 0..255 -> 1x1xHxW, any H, W

`forward(left, right, iters, test_mode, record, hooks)` needs H, W multiples of 32.

record: pass a dict to receive these intermediate tensors (B = batch, D = max_disp // 4,
h, w = H/4, W/4). Names are stable; the Vulkan port's stage tests key on them.
    features_left, features_right  list of 4 MobileNetV2+neck outputs [48@1/4, 64@1/8, 192@1/16, 160@1/32]
    stem_2_left, stem_2_right      Bx32xH/2xW/2
    stem_4_left, stem_4_right      Bx48xhxw
    match_left, match_right        Bx96xhxw    desc(conv(cat(features[0], stem_4)))
    gwc_volume                     Bx8xDxhxw   group-wise correlation (spec 3.3)
    gwc_attended                   Bx8xDxhxw   after corr_stem and corr_feature_att (hourglass input)
    geo_volume                     Bx8xDxhxw   cost_agg output G
    cost_logits                    BxDxhxw     classifier output, squeezed
    init_disp                      Bx1xhxw     softmax regression, 1/4-resolution pixels
    net                            list per GRU level (0 = 1/4) of the initial hidden state, tanh
    inp                            list per GRU level of the context features, relu
    context                        list per GRU level of (cz, cr, cq), after hooks.on_context
    all_pairs_corr                 BxhxwxW/4   unscaled all-pairs correlation (spec 3.4)
    geo_feat_0                     Bx(levels*(2r+1)*9)xhxw  the lookup of the first iteration
    disp_iter_{k}                  Bx1xhxw     disparity after iteration k (0-based), after hooks.on_iteration
    mask_feat                      Bx32xhxw    mask features of the last iteration
    disp_up                        Bx1xHxW     final upsampled disparity, full-resolution pixels

hooks: any object; each method is optional (a missing one is a no-op).
    on_cost(logits, geo_volume)            once, after the cost volume (Uncertainty Adapter)
    on_context(level, cz, cr, cq) -> (cz, cr, cq)   once per GRU level before the loop (UG-SCA: level 0)
    on_iteration(k, disp_new, disp_prev) -> disp     after each update, 1/4 resolution (LU-KSS)
"""
from dataclasses import dataclass

import torch
import torch.nn as nn
import torch.nn.functional as F

from .igev_blocks import (GWC_GROUPS, ContextEncoder, ConvBNAct, ConvINAct, Feature, FeatureAtt, Hourglass, UpConcat,
                          build_gwc_volume, conv_in_relu_stem, disparity_regression)

MATCH_CHANNELS = 96     # 48 Feature channels + 48 stem_4 channels at 1/4
MASK_CHANNELS = 32      # mask_feat_4 and the spx_2_gru upsampler


@dataclass(frozen=True)
class IGEVConfig:
    hidden_dims: tuple = (128, 128, 128)  # GRU width per level; upstream's indexing needs them equal
    n_gru_layers: int = 3                 # 1/4, 1/8, 1/16
    n_downsample: int = 2                 # the GRU runs at 1/4; the rest of the model assumes it
    corr_levels: int = 2
    corr_radius: int = 4
    max_disp: int = 192                   # full-resolution pixels; the volume has max_disp // 4 bins
    context_dims: tuple = (64, 96, 128)   # context encoder widths at full, 1/2 and 1/4 (and below)

    def __post_init__(self):
        if len(set(self.hidden_dims)) != 1 or len(self.hidden_dims) != 3:
            raise ValueError("hidden_dims must be 3 equal widths (upstream mixes their indices)")
        if self.n_downsample != 2:
            raise ValueError("only n_downsample=2 (GRU at 1/4) is supported")
        if not 1 <= self.n_gru_layers <= 3:
            raise ValueError("n_gru_layers must be 1, 2 or 3")
        if (self.max_disp // 4) % 8:
            raise ValueError("max_disp // 4 must be a multiple of 8 (three 2x levels in cost_agg)")
        if len(self.context_dims) != 3 or min(self.context_dims) < 1:
            raise ValueError("context_dims must be 3 positive widths")

    @property
    def hidden_dim(self):
        return self.hidden_dims[0]


CONFIGS = {
    "igev": IGEVConfig(),
    # Same structure, a quarter of the GRU width, 16 disparity bins, radius 2: for tests and goldens.
    "igev-tiny": IGEVConfig(hidden_dims=(32, 32, 32), corr_radius=2, max_disp=64),
    # igev-tiny with a narrower context encoder, for the golden that checks context_dims.
    "igev-tiny-narrow": IGEVConfig(hidden_dims=(32, 32, 32), corr_radius=2, max_disp=64, context_dims=(16, 24, 32)),
    # The bundled demo model's backbone (weights/train/): the tiny GRU width, upstream's radius,
    # 24 bins, enough for Middlebury at quarter size (disparities up to about 60 px), and a context
    # encoder of half the width (a quarter of the cost: it dominates a CPU training step).
    "igev-demo": IGEVConfig(hidden_dims=(32, 32, 32), corr_radius=4, max_disp=96, context_dims=(32, 48, 64)),
}


# Geometry encoding (spec 3.4).

def lerp_zero_pad(values, pos):
    """values (N, C, L), pos (N, T) -> (N, C, T): linear interpolation along L, taps outside
    [0, L-1] read 0. This is grid_sample(bilinear, zeros, align_corners=True) on a 1-row image,
    with the CPU kernel's weights (1 - f, f), but without its normalise/unnormalise round trip."""
    n, c, length = values.shape
    left = torch.floor(pos)
    frac = (pos - left).unsqueeze(1)
    left = left.long()

    def tap(index):
        inside = ((index >= 0) & (index < length)).unsqueeze(1)
        index = index.clamp(0, length - 1).unsqueeze(1).expand(n, c, -1)
        return torch.where(inside, values.gather(2, index), values.new_zeros(()))

    return tap(left) * (1 - frac) + tap(left + 1) * frac


class GeometryEncoding:
    """Geometry-volume pyramid and all-pairs correlation pyramid, sampled around the disparity.
    Output channels per level: geo (c * (2r+1) + tap), then corr (2r+1)."""

    def __init__(self, match_left, match_right, geo_volume, levels, radius):
        b, c, d, h, w = geo_volume.shape
        self.shape, self.radius = (b, h, w), radius
        # Plain dot product over the 96 channels: IGEV does not divide by sqrt(C).
        self.all_pairs = torch.matmul(match_left.permute(0, 2, 3, 1), match_right.permute(0, 2, 1, 3))
        self.geo = [geo_volume.permute(0, 3, 4, 1, 2).reshape(b * h * w, c, d)]
        self.corr = [self.all_pairs.reshape(b * h * w, 1, w)]
        for _ in range(levels - 1):
            self.geo.append(F.avg_pool1d(self.geo[-1], 2, 2))
            self.corr.append(F.avg_pool1d(self.corr[-1], 2, 2))
        x = torch.arange(w, dtype=geo_volume.dtype, device=geo_volume.device)
        self.x = x.repeat(b * h).view(-1, 1)  # column of every pixel, (b, h, w) order

    def __call__(self, disp):
        b, h, w = self.shape
        r = self.radius
        taps = torch.arange(-r, r + 1, dtype=disp.dtype, device=disp.device).view(1, -1)
        d = disp.reshape(-1, 1)
        out = []
        for i, (geo, corr) in enumerate(zip(self.geo, self.corr)):
            scale = 2 ** i
            out.append(lerp_zero_pad(geo, d / scale + taps).reshape(b, h, w, -1))
            # Same op order as upstream: (x/s - d/s) + tap.
            out.append(lerp_zero_pad(corr, (self.x / scale - d / scale) + taps).reshape(b, h, w, -1))
        return torch.cat(out, -1).permute(0, 3, 1, 2).contiguous()


# ----------------------------------------------------------------------------------------------
# Update block (spec 3.5).

def pool2x(x):
    return F.avg_pool2d(x, 3, stride=2, padding=1)  # count_include_pad=True: /9 at borders too


def interp(x, like):
    return F.interpolate(x, like.shape[2:], mode="bilinear", align_corners=True)


class ConvGRU(nn.Module):
    def __init__(self, hidden_dim, input_dim):
        super().__init__()
        self.convz = nn.Conv2d(hidden_dim + input_dim, hidden_dim, 3, padding=1)
        self.convr = nn.Conv2d(hidden_dim + input_dim, hidden_dim, 3, padding=1)
        self.convq = nn.Conv2d(hidden_dim + input_dim, hidden_dim, 3, padding=1)

    def forward(self, h, cz, cr, cq, *inputs):
        x = torch.cat(inputs, 1)
        hx = torch.cat((h, x), 1)
        z = torch.sigmoid(self.convz(hx) + cz)
        r = torch.sigmoid(self.convr(hx) + cr)
        q = torch.tanh(self.convq(torch.cat((r * h, x), 1)) + cq)
        return (1 - z) * h + z * q


class MotionEncoder(nn.Module):
    """128 channels: 127 from (geometry features, disparity), then the raw disparity."""

    def __init__(self, geo_channels):
        super().__init__()
        self.convc1 = nn.Conv2d(geo_channels, 64, 1)
        self.convc2 = nn.Conv2d(64, 64, 3, padding=1)
        self.convd1 = nn.Conv2d(1, 64, 7, padding=3)
        self.convd2 = nn.Conv2d(64, 64, 3, padding=1)
        self.conv = nn.Conv2d(128, 127, 3, padding=1)

    def forward(self, disp, geo_feat):
        c = F.relu(self.convc2(F.relu(self.convc1(geo_feat))))
        d = F.relu(self.convd2(F.relu(self.convd1(disp))))
        return torch.cat((F.relu(self.conv(torch.cat((c, d), 1))), disp), 1)


class DispHead(nn.Module):
    def __init__(self, cin, hidden=256):
        super().__init__()
        self.conv1 = nn.Conv2d(cin, hidden, 3, padding=1)
        self.conv2 = nn.Conv2d(hidden, 1, 3, padding=1)

    def forward(self, x):
        return self.conv2(F.relu(self.conv1(x)))


class UpdateBlock(nn.Module):
    """upstream `BasicMultiUpdateBlock`: gru16 (old net08), gru08 (new net16, old net04),
    motion encoder, gru04 (new net08), then the disparity delta."""

    MOTION_CHANNELS = 128

    def __init__(self, cfg):
        super().__init__()
        h, n = cfg.hidden_dim, cfg.n_gru_layers
        self.n_levels = n
        self.encoder = MotionEncoder(cfg.corr_levels * (2 * cfg.corr_radius + 1) * (GWC_GROUPS + 1))
        self.gru04 = ConvGRU(h, self.MOTION_CHANNELS + h * (n > 1))
        self.gru08 = ConvGRU(h, h * (n == 3) + h)
        self.gru16 = ConvGRU(h, h)
        self.disp_head = DispHead(h)
        self.mask_feat_4 = nn.Sequential(nn.Conv2d(h, MASK_CHANNELS, 3, padding=1), nn.ReLU())

    def forward(self, net, context, geo_feat, disp, need_mask):
        net = list(net)
        if self.n_levels == 3:
            net[2] = self.gru16(net[2], *context[2], pool2x(net[1]))
        if self.n_levels >= 2:
            coarser = [interp(net[2], net[1])] if self.n_levels == 3 else []
            net[1] = self.gru08(net[1], *context[1], pool2x(net[0]), *coarser)
        motion = self.encoder(disp, geo_feat)
        coarser = [interp(net[1], net[0])] if self.n_levels >= 2 else []
        net[0] = self.gru04(net[0], *context[0], motion, *coarser)
        delta = self.disp_head(net[0])
        mask_feat = self.mask_feat_4(net[0]) if need_mask else None
        return net, mask_feat, delta


def context_upsample(disp, weights):
    """disp Bx1xhxw (already x4), weights Bx9x4hx4w -> Bx4hx4w: per output pixel, the weighted sum
    of the zero-padded 3x3 window (k = 3*(dy+1) + (dx+1)) around its 1/4 pixel."""
    b, _, h, w = disp.shape
    padded = F.pad(disp, (1, 1, 1, 1))  # zeros: border taps outside read 0
    windows = torch.cat([padded[:, :, dy:dy + h, dx:dx + w] for dy in range(3) for dx in range(3)], 1)
    windows = windows.repeat_interleave(4, dim=2).repeat_interleave(4, dim=3)  # nearest x4
    return (windows * weights).sum(1)


# ----------------------------------------------------------------------------------------------

class IGEVStereo(nn.Module):
    def __init__(self, cfg=CONFIGS["igev"]):
        super().__init__()
        self.cfg = cfg
        h = cfg.hidden_dim
        # Registration order = checkpoint key order.
        self.cnet = ContextEncoder(h, cfg.context_dims)
        self.build_update(cfg)
        self.feature = Feature()
        self.stem_2 = conv_in_relu_stem(3, 32, 2)
        self.stem_4 = conv_in_relu_stem(32, 48, 2)
        # spx, spx_2, spx_4: upsample the initial disparity for the training loss only.
        self.spx = nn.Sequential(nn.ConvTranspose2d(2 * 32, 9, 4, 2, 1))
        self.spx_2 = UpConcat(24, 32, "instance")
        self.spx_4 = conv_in_relu_stem(MATCH_CHANNELS, 24, 1)
        self.spx_2_gru = UpConcat(MASK_CHANNELS, 32, "batch")
        self.spx_gru = nn.Sequential(nn.ConvTranspose2d(2 * 32, 9, 4, 2, 1))
        self.conv = ConvINAct(MATCH_CHANNELS, MATCH_CHANNELS, 3, 1, 1)
        self.desc = nn.Conv2d(MATCH_CHANNELS, MATCH_CHANNELS, 1)
        self.corr_stem = ConvBNAct(GWC_GROUPS, GWC_GROUPS, 3, 1, 1, dims=3)
        self.corr_feature_att = FeatureAtt(GWC_GROUPS, MATCH_CHANNELS)
        self.cost_agg = Hourglass(GWC_GROUPS)
        self.classifier = nn.Conv3d(GWC_GROUPS, 1, 3, 1, 1, bias=False)

    def build_update(self, cfg):
        """The update loop's modules, registered where the checkpoint has them: the update block
        and the convs that turn the context into each GRU's (cz, cr, cq)."""
        h = cfg.hidden_dim
        self.update_block = UpdateBlock(cfg)
        self.context_zqr_convs = nn.ModuleList(nn.Conv2d(h, 3 * h, 3, padding=1) for _ in range(cfg.n_gru_layers))

    def make_context(self, inp, hook):
        """Per GRU level what the update block reads besides the hidden state: (cz, cr, cq)."""
        context = []
        for level, (x, conv) in enumerate(zip(inp, self.context_zqr_convs)):
            czrq = conv(x).split(self.cfg.hidden_dim, 1)
            context.append(tuple(hook("on_context", level, *czrq) or czrq))
        return context

    @staticmethod
    def upsample(disp, weights):
        """1/4 disparity (1/4 pixels) -> full resolution (full pixels) via the 9 softmax weights."""
        return context_upsample(disp * 4.0, weights).unsqueeze(1)

    def forward(self, left, right, iters=32, test_mode=True, record=None, hooks=None):
        if left.shape[-1] % 32 or left.shape[-2] % 32:
            raise ValueError(f"H, W must be multiples of 32, got {tuple(left.shape[-2:])}; use predict()")
        if iters < 1:
            raise ValueError("iters must be >= 1")
        keep = record.__setitem__ if record is not None else (lambda name, value: None)

        def hook(name, *args):
            fn = getattr(hooks, name, None)
            return fn(*args) if fn is not None else None

        # div, then mul, then sub: the fp32 op order of upstream.
        left = 2 * (left / 255.0) - 1.0
        right = 2 * (right / 255.0) - 1.0

        feats_left, feats_right = self.feature(left), self.feature(right)
        stem_2_left, stem_2_right = self.stem_2(left), self.stem_2(right)
        stem_4_left, stem_4_right = self.stem_4(stem_2_left), self.stem_4(stem_2_right)
        for side, value in (("left", (feats_left, stem_2_left, stem_4_left)),
                            ("right", (feats_right, stem_2_right, stem_4_right))):
            keep(f"features_{side}", list(value[0]))
            keep(f"stem_2_{side}", value[1])
            keep(f"stem_4_{side}", value[2])
        feats_left = [torch.cat((feats_left[0], stem_4_left), 1)] + feats_left[1:]
        feats_right0 = torch.cat((feats_right[0], stem_4_right), 1)

        match_left = self.desc(self.conv(feats_left[0]))
        match_right = self.desc(self.conv(feats_right0))
        keep("match_left", match_left)
        keep("match_right", match_right)

        num_disp = self.cfg.max_disp // 4
        gwc_volume = build_gwc_volume(match_left, match_right, num_disp, GWC_GROUPS)
        keep("gwc_volume", gwc_volume)
        attended = self.corr_feature_att(self.corr_stem(gwc_volume), feats_left[0])
        keep("gwc_attended", attended)
        geo_volume = self.cost_agg(attended, feats_left)
        keep("geo_volume", geo_volume)
        logits = self.classifier(geo_volume).squeeze(1)
        keep("cost_logits", logits)
        hook("on_cost", logits, geo_volume)
        init_disp = disparity_regression(F.softmax(logits, 1))
        keep("init_disp", init_disp)

        if not test_mode:
            spx_init = self.spx(self.spx_2(self.spx_4(feats_left[0]), stem_2_left))

        levels = self.cnet(left, self.cfg.n_gru_layers)
        net = [torch.tanh(heads[0]) for heads in levels]
        inp = [torch.relu(heads[1]) for heads in levels]
        keep("net", list(net))
        keep("inp", list(inp))
        context = self.make_context(inp, hook)
        keep("context", list(context))

        geo_fn = GeometryEncoding(match_left, match_right, geo_volume,
                                  self.cfg.corr_levels, self.cfg.corr_radius)
        keep("all_pairs_corr", geo_fn.all_pairs)

        disp = init_disp
        disp_preds = []
        for k in range(iters):
            disp = disp.detach()  # as upstream: no gradient through the previous estimate
            geo_feat = geo_fn(disp)
            if k == 0:
                keep("geo_feat_0", geo_feat)
            last = k == iters - 1
            net, mask_feat, delta = self.update_block(net, context, geo_feat, disp,
                                                      need_mask=last or not test_mode)
            disp_new = disp + delta
            replaced = hook("on_iteration", k, disp_new, disp)
            disp = disp_new if replaced is None else replaced
            keep(f"disp_iter_{k}", disp)
            if last or not test_mode:
                up_weights = F.softmax(self.spx_gru(self.spx_2_gru(mask_feat, stem_2_left)), 1)
                disp_preds.append(self.upsample(disp, up_weights))
        self.last_upsample_weights = up_weights  # the final prediction's (CogStereo upsamples U with them)
        keep("mask_feat", mask_feat)
        keep("disp_up", disp_preds[-1])

        if test_mode:
            return disp_preds[-1]
        return self.upsample(init_disp, F.softmax(spx_init, 1)), disp_preds

    @torch.no_grad()
    def predict(self, left, right, iters=32):
        """Any H, W: replicate-pads to multiples of 32, runs test mode, crops back."""
        left, pads = pad_to_multiple(left, 32)
        right, _ = pad_to_multiple(right, 32)
        return unpad(self.forward(left, right, iters=iters, test_mode=True), pads)


# ----------------------------------------------------------------------------------------------

def pad_to_multiple(x, multiple=32):
    """Replicate-pads NCHW to multiples of `multiple`, split as upstream InputPadder('sintel'):
    left/top get pad//2, right/bottom the rest. Returns (padded, pads) with pads = (l, r, t, b)."""
    h, w = x.shape[-2:]
    ph, pw = (-h) % multiple, (-w) % multiple
    pads = (pw // 2, pw - pw // 2, ph // 2, ph - ph // 2)
    return F.pad(x, pads, mode="replicate"), pads


def unpad(x, pads):
    left, right, top, bottom = pads
    h, w = x.shape[-2:]
    return x[..., top:h - bottom, left:w - right]


def strip_module_prefix(state_dict):
    """sceneflow.pth was saved from nn.DataParallel: every key starts with `module.`."""
    return {k[len("module."):] if k.startswith("module.") else k: v for k, v in state_dict.items()}


def load_checkpoint(model, state_dict):
    """Strict load of a (possibly DataParallel-prefixed) IGEV state dict."""
    model.load_state_dict(strip_module_prefix(state_dict), strict=True)
    return model
