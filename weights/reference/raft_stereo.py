"""RAFT-Stereo (Lipson et al., 3DV 2021), our fp32 PyTorch reference, written from
docs/models.md (§6.2, §8) and the upstream model definitions' facts (key names, shapes, op order).

Its state_dict has exactly the keys, order and shapes of the public checkpoints once the
DataParallel prefix `module.` is stripped: raftstereo-sceneflow.pth (and the middlebury and eth3d
ones, the same configuration) as CONFIGS["raft-stereo"], raftstereo-realtime.pth as
CONFIGS["raft-stereo-realtime"] (weights/keys/raft_stereo_*.txt).

Usage:
    model = RAFTStereo(CONFIGS["raft-stereo"]).eval()
    disp = model.predict(left, right, iters=32)       # 1x3xHxW in 0..255 -> 1x1xHxW, any H, W

The disparity is the negated x flow: RAFT-Stereo moves a coordinate grid, coords1 = coords0 +
flow, with flow_x = -disparity (the right image's match lies left of the left pixel) and its y
component zeroed every iteration.

record: a dict receiving intermediate tensors (h, w = H / 2^n_downsample, W / 2^n_downsample):
    fmap_left, fmap_right      Bx256xhxw   the matching features (fnet, or conv2 when shared)
    net, inp                   list per GRU level (0 = finest) of tanh hidden states / relu context
    context                    list per GRU level of (cz, cr, cq), after hooks.on_context
    all_pairs_corr             Bxhxwxw     the scaled all-pairs correlation, level 0
    corr_0                     Bx(levels*(2r+1))xhxw  the first iteration's lookup
    disp_iter_{k}              Bx1xhxw     disparity (low-resolution pixels) after iteration k
    up_mask                    Bx(9*f*f)xhxw  the last iteration's mask logits (0.25 * conv)
    disp_up                    Bx1xHxW     the convex-upsampled disparity, full-resolution pixels
hooks: any object; each method is optional.
    on_cost(corr_0)                    once, the first lookup (at disparity 0), before the context
    on_context(level, cz, cr, cq) -> (cz, cr, cq)   once per level
    on_iteration(k, disp_new, disp_prev) -> disp    after each update (low-resolution disparity)
"""
from dataclasses import dataclass

import torch
import torch.nn as nn
import torch.nn.functional as F

from .igev import ConvGRU, interp, lerp_zero_pad, pad_to_multiple, pool2x, unpad

FEATURE_CHANNELS = 256
NORMS = ("batch", "instance", "group", "none")


@dataclass(frozen=True)
class RAFTStereoConfig:
    hidden_dims: tuple = (128, 128, 128)  # GRU width per level; upstream's indexing needs them equal
    n_gru_layers: int = 3                 # 3: GRUs at 1/4, 1/8, 1/16 (n_downsample 2)
    n_downsample: int = 2                 # the disparity field at 1/2^n_downsample
    corr_levels: int = 4
    corr_radius: int = 4
    shared_backbone: bool = False         # the context net also gives the matching features
    slow_fast_gru: bool = False           # the coarser GRUs run again before each full update
    context_norm: str = "batch"

    def __post_init__(self):
        if len(set(self.hidden_dims)) != 1 or len(self.hidden_dims) != 3:
            raise ValueError("hidden_dims must be 3 equal widths (upstream mixes their indices)")
        if not 1 <= self.n_gru_layers <= 3:
            raise ValueError("n_gru_layers must be 1, 2 or 3")
        if self.n_downsample not in (2, 3):
            raise ValueError("n_downsample must be 2 or 3 (the public checkpoints' 1/4 and 1/8)")
        if self.context_norm not in NORMS:
            raise ValueError(f"context_norm must be one of {', '.join(NORMS)}, got {self.context_norm!r}")

    @property
    def hidden_dim(self):
        return self.hidden_dims[0]

    @property
    def factor(self):
        return 2 ** self.n_downsample


CONFIGS = {
    # raftstereo-sceneflow.pth, -middlebury.pth, -eth3d.pth: upstream's defaults.
    "raft-stereo": RAFTStereoConfig(),
    # raftstereo-realtime.pth: --shared_backbone --n_downsample 3 --n_gru_layers 2 --slow_fast_gru.
    "raft-stereo-realtime": RAFTStereoConfig(n_gru_layers=2, n_downsample=3, shared_backbone=True, slow_fast_gru=True),
    # The same structures at a quarter of the GRU width and radius 2: for tests and goldens.
    "raft-stereo-tiny": RAFTStereoConfig(hidden_dims=(32, 32, 32), corr_levels=2, corr_radius=2),
    "raft-stereo-realtime-tiny": RAFTStereoConfig(hidden_dims=(32, 32, 32), corr_levels=2, corr_radius=2, n_gru_layers=2,
                                                  n_downsample=3, shared_backbone=True, slow_fast_gru=True),
}


def make_norm(kind, channels, groups):
    """Upstream's norm_fn: BatchNorm, affine-free InstanceNorm (no keys), GroupNorm, or none."""
    if kind == "batch":
        return nn.BatchNorm2d(channels)
    if kind == "instance":
        return nn.InstanceNorm2d(channels)
    if kind == "group":
        return nn.GroupNorm(groups, channels)
    return nn.Sequential()


class ResidualBlock(nn.Module):
    def __init__(self, cin, cout, norm, stride=1):
        super().__init__()
        self.conv1 = nn.Conv2d(cin, cout, 3, stride, 1)
        self.conv2 = nn.Conv2d(cout, cout, 3, 1, 1)
        self.norm1 = make_norm(norm, cout, cout // 8)
        self.norm2 = make_norm(norm, cout, cout // 8)
        if stride != 1 or cin != cout:
            # One norm registered under two names, as upstream: a checkpoint holds it twice
            # (norm3.* and downsample.1.*).
            self.norm3 = make_norm(norm, cout, cout // 8)
            self.downsample = nn.Sequential(nn.Conv2d(cin, cout, 1, stride), self.norm3)
        else:
            self.downsample = None

    def forward(self, x):
        y = F.relu(self.norm2(self.conv2(F.relu(self.norm1(self.conv1(x))))))
        if self.downsample is not None:
            x = self.downsample(x)
        return F.relu(x + y)


def residual_stage(cin, cout, norm, stride):
    return nn.Sequential(ResidualBlock(cin, cout, norm, stride), ResidualBlock(cout, cout, norm))


class Stem(nn.Module):
    """The 7x7 conv and layers 1-3 both encoders share: 1/2^n_downsample after layer3."""

    def __init__(self, norm, n_downsample):
        super().__init__()
        self.norm1 = make_norm(norm, 64, 8)
        self.conv1 = nn.Conv2d(3, 64, 7, 1 + (n_downsample > 2), 3)
        self.layer1 = residual_stage(64, 64, norm, 1)
        self.layer2 = residual_stage(64, 96, norm, 1 + (n_downsample > 1))
        self.layer3 = residual_stage(96, 128, norm, 2)

    def stem(self, x):
        return self.layer3(self.layer2(self.layer1(F.relu(self.norm1(self.conv1(x))))))


class FeatureEncoder(Stem):
    """upstream `BasicEncoder` (fnet): instance norm, 256 matching channels, both images as one batch."""

    def __init__(self, n_downsample):
        super().__init__("instance", n_downsample)
        self.conv2 = nn.Conv2d(128, FEATURE_CHANNELS, 1)

    def forward(self, left, right):
        return self.conv2(self.stem(torch.cat((left, right), 0))).chunk(2, 0)


class ContextEncoder(Stem):
    """upstream `MultiBasicEncoder`: (net, inp) heads at the three GRU levels, named by upstream's
    1/8, 1/16, 1/32 whatever n_downsample is. Every head is built, as the checkpoints hold them."""

    def __init__(self, cfg):
        super().__init__(cfg.context_norm, cfg.n_downsample)
        h, norm = cfg.hidden_dim, cfg.context_norm
        self.layer4 = residual_stage(128, 128, norm, 2)
        self.layer5 = residual_stage(128, 128, norm, 2)
        self.outputs08 = nn.ModuleList(nn.Sequential(ResidualBlock(128, 128, norm), nn.Conv2d(128, h, 3, 1, 1))
                                       for _ in range(2))
        self.outputs16 = nn.ModuleList(nn.Sequential(ResidualBlock(128, 128, norm), nn.Conv2d(128, h, 3, 1, 1))
                                       for _ in range(2))
        self.outputs32 = nn.ModuleList(nn.Conv2d(128, h, 3, 1, 1) for _ in range(2))

    def forward(self, x, num_levels, dual=False):
        """[net, inp] raw head outputs per level; with dual (x = left and right as one batch), the
        heads see the left half and the layer3 output of both comes back too."""
        both = self.stem(x)
        x = both[:both.shape[0] // 2] if dual else both
        levels = [[head(x) for head in self.outputs08]]
        for layer, heads in ((self.layer4, self.outputs16), (self.layer5, self.outputs32))[:num_levels - 1]:
            x = layer(x)
            levels.append([head(x) for head in heads])
        return (levels, both) if dual else levels


class CorrelationPyramid:
    """upstream `CorrBlock1D` ("reg"; "alt" is the same sums): all-pairs dot products / sqrt(256)
    along each row, average-pooled by 2 along the right image's x per level (odd widths floor),
    sampled at x_right / 2^level + (-r..r) with linear interpolation, zeros outside."""

    def __init__(self, fmap_left, fmap_right, levels, radius):
        b, c, h, w = fmap_left.shape
        self.shape, self.radius = (b, h, w), radius
        scale = torch.sqrt(torch.tensor(c).float())
        self.all_pairs = torch.matmul(fmap_left.permute(0, 2, 3, 1), fmap_right.permute(0, 2, 1, 3)) / scale
        self.levels = [self.all_pairs.reshape(b * h * w, 1, w)]
        for _ in range(levels - 1):
            self.levels.append(F.avg_pool1d(self.levels[-1], 2, 2))

    def __call__(self, x_right):
        b, h, w = self.shape
        r = self.radius
        taps = torch.arange(-r, r + 1, dtype=x_right.dtype, device=x_right.device).view(1, -1)
        x = x_right.reshape(-1, 1)
        out = [lerp_zero_pad(corr, taps + x / 2 ** i).reshape(b, h, w, -1) for i, corr in enumerate(self.levels)]
        return torch.cat(out, -1).permute(0, 3, 1, 2).contiguous()


class MotionEncoder(nn.Module):
    """upstream `BasicMotionEncoder`: 126 channels from (correlation, flow), then the 2-channel flow."""

    def __init__(self, corr_channels):
        super().__init__()
        self.convc1 = nn.Conv2d(corr_channels, 64, 1)
        self.convc2 = nn.Conv2d(64, 64, 3, padding=1)
        self.convf1 = nn.Conv2d(2, 64, 7, padding=3)
        self.convf2 = nn.Conv2d(64, 64, 3, padding=1)
        self.conv = nn.Conv2d(128, 126, 3, padding=1)

    def forward(self, flow, corr):
        c = F.relu(self.convc2(F.relu(self.convc1(corr))))
        f = F.relu(self.convf2(F.relu(self.convf1(flow))))
        return torch.cat((F.relu(self.conv(torch.cat((c, f), 1))), flow), 1)


class FlowHead(nn.Module):
    def __init__(self, cin, hidden=256):
        super().__init__()
        self.conv1 = nn.Conv2d(cin, hidden, 3, padding=1)
        self.conv2 = nn.Conv2d(hidden, 2, 3, padding=1)

    def forward(self, x):
        return self.conv2(F.relu(self.conv1(x)))


class UpdateBlock(nn.Module):
    """upstream `BasicMultiUpdateBlock`; its GRU names count from 1/8 whatever the resolution:
    gru08 is the finest level, gru32 the coarsest."""

    MOTION_CHANNELS = 128

    def __init__(self, cfg):
        super().__init__()
        h, n = cfg.hidden_dim, cfg.n_gru_layers
        self.n_levels = n
        self.encoder = MotionEncoder(cfg.corr_levels * (2 * cfg.corr_radius + 1))
        self.gru08 = ConvGRU(h, self.MOTION_CHANNELS + h * (n > 1))
        self.gru16 = ConvGRU(h, h * (n == 3) + h)
        self.gru32 = ConvGRU(h, h)
        self.flow_head = FlowHead(h)
        self.mask = nn.Sequential(nn.Conv2d(h, 256, 3, padding=1), nn.ReLU(), nn.Conv2d(256, cfg.factor ** 2 * 9, 1))

    def coarse(self, net, context, levels):
        """The GRUs of the coarser levels alone (levels: 2 for the coarsest, 1 for the two coarsest),
        as the slow-fast schedule runs them before the full update."""
        net = list(net)
        if self.n_levels == 3:
            net[2] = self.gru32(net[2], *context[2], pool2x(net[1]))
        if levels == 1 and self.n_levels >= 2:
            coarser = [interp(net[2], net[1])] if self.n_levels == 3 else []
            net[1] = self.gru16(net[1], *context[1], pool2x(net[0]), *coarser)
        return net

    def forward(self, net, context, corr, flow):
        net = self.coarse(net, context, 1)
        motion = self.encoder(flow, corr)
        coarser = [interp(net[1], net[0])] if self.n_levels >= 2 else []
        net[0] = self.gru08(net[0], *context[0], motion, *coarser)
        delta = self.flow_head(net[0])
        return net, 0.25 * self.mask(net[0]), delta  # the mask scaled as upstream "balances gradients"


def convex_upsample(flow, mask, factor):
    """flow Bx1xhxw (low-resolution pixels), mask logits Bx(9*f*f)xhxw -> Bx1x(fh)x(fw): each output
    pixel a softmax-weighted sum of the zero-padded 3x3 window of f * flow around its coarse pixel;
    sub-pixel (i, j)'s weight for tap k is mask channel k * f * f + i * f + j (upstream's
    view(N, 1, 9, f, f, h, w))."""
    b, _, h, w = flow.shape
    weights = torch.softmax(mask.view(b, 1, 9, factor, factor, h, w), dim=2)
    windows = F.unfold(factor * flow, (3, 3), padding=1).view(b, 1, 9, 1, 1, h, w)
    up = (weights * windows).sum(2)                         # b, 1, f, f, h, w
    return up.permute(0, 1, 4, 2, 5, 3).reshape(b, 1, factor * h, factor * w)


class RAFTStereo(nn.Module):
    def __init__(self, cfg=CONFIGS["raft-stereo"]):
        super().__init__()
        self.cfg = cfg
        h = cfg.hidden_dim
        # Registration order = checkpoint key order.
        self.cnet = ContextEncoder(cfg)
        self.update_block = UpdateBlock(cfg)
        self.context_zqr_convs = nn.ModuleList(nn.Conv2d(h, 3 * h, 3, padding=1) for _ in range(cfg.n_gru_layers))
        if cfg.shared_backbone:
            self.conv2 = nn.Sequential(ResidualBlock(128, 128, "instance"), nn.Conv2d(128, FEATURE_CHANNELS, 3, padding=1))
        else:
            self.fnet = FeatureEncoder(cfg.n_downsample)

    def forward(self, left, right, iters=32, test_mode=True, record=None, hooks=None):
        multiple = 32
        if left.shape[-1] % multiple or left.shape[-2] % multiple:
            raise ValueError(f"H, W must be multiples of {multiple}, got {tuple(left.shape[-2:])}; use predict()")
        if iters < 1:
            raise ValueError("iters must be >= 1")
        keep = record.__setitem__ if record is not None else (lambda name, value: None)

        def hook(name, *args):
            fn = getattr(hooks, name, None)
            return fn(*args) if fn is not None else None

        cfg = self.cfg
        left = 2 * (left / 255.0) - 1.0
        right = 2 * (right / 255.0) - 1.0
        if cfg.shared_backbone:
            levels, both = self.cnet(torch.cat((left, right), 0), cfg.n_gru_layers, dual=True)
            fmap_left, fmap_right = self.conv2(both).chunk(2, 0)
        else:
            levels = self.cnet(left, cfg.n_gru_layers)
            fmap_left, fmap_right = self.fnet(left, right)
        keep("fmap_left", fmap_left)
        keep("fmap_right", fmap_right)
        net = [torch.tanh(heads[0]) for heads in levels]
        inp = [torch.relu(heads[1]) for heads in levels]
        keep("net", list(net))
        keep("inp", list(inp))

        corr_fn = CorrelationPyramid(fmap_left, fmap_right, cfg.corr_levels, cfg.corr_radius)
        keep("all_pairs_corr", corr_fn.all_pairs)
        b, _, h, w = fmap_left.shape
        x0 = torch.arange(w, dtype=left.dtype, device=left.device).view(1, 1, 1, w).expand(b, 1, h, w)
        # The first lookup, at disparity 0, is RAFT-Stereo's cost volume: taken before the
        # context so that a hook can read it first (CogStereo's Uncertainty Adapter).
        corr_0 = corr_fn(x0)
        keep("corr_0", corr_0)
        hook("on_cost", corr_0)

        context = []
        for level, (x, conv) in enumerate(zip(inp, self.context_zqr_convs)):
            czrq = conv(x).split(cfg.hidden_dim, 1)
            context.append(tuple(hook("on_context", level, *czrq) or czrq))
        keep("context", list(context))

        x1 = x0.clone()  # coords1's x; its y stays coords0's, as the y flow is zeroed
        preds = []
        for k in range(iters):
            x1 = x1.detach()
            corr = corr_0 if k == 0 else corr_fn(x1)
            flow = torch.cat((x1 - x0, torch.zeros_like(x0)), 1)
            if cfg.slow_fast_gru:
                if cfg.n_gru_layers == 3:
                    net = self.update_block.coarse(net, context, 2)
                if cfg.n_gru_layers >= 2:
                    net = self.update_block.coarse(net, context, 1)
            net, up_mask, delta = self.update_block(net, context, corr, flow)
            x1_new = x1 + delta[:, :1]
            replaced = hook("on_iteration", k, x0 - x1_new, x0 - x1)
            x1 = x1_new if replaced is None else x0 - replaced
            keep(f"disp_iter_{k}", x0 - x1)
            if k == iters - 1 or not test_mode:
                preds.append(-convex_upsample(x1 - x0, up_mask, cfg.factor))
        self.last_up_mask = up_mask  # the final prediction's (CogStereo upsamples U with it)
        keep("up_mask", up_mask)
        keep("disp_up", preds[-1])
        return preds[-1] if test_mode else preds

    @torch.no_grad()
    def predict(self, left, right, iters=32):
        """Any H, W: replicate-pads to multiples of 32 (upstream's InputPadder), runs test mode,
        crops back."""
        left, pads = pad_to_multiple(left, 32)
        right, _ = pad_to_multiple(right, 32)
        return unpad(self.forward(left, right, iters=iters, test_mode=True), pads)
