"""Selective-IGEV (Wang et al., "Selective-Stereo", CVPR 2024), our fp32 PyTorch reference,
written from docs/models.md (§6.2, §8) and the upstream model definitions' facts.

IGEV-Stereo (igev.py) with another update loop, everything before it unchanged:
- no context_zqr_convs: each level's context is enhanced by channel attention, inp = cam(inp) * inp,
  and a spatial attention map att = sam(inp) (sigmoid, one channel) is taken from it;
- every GRU is a Selective Recurrent Unit: a 1x1 ConvGRU and a 3x3 ConvGRU on the same input
  (which includes inp, as no cz/cr/cq is added), mixed as small * att + large * (1 - att);
- the mask features are scaled by 0.25.

Its state_dict has exactly the keys, order and shapes of the public checkpoint (weights/keys/
selective_igev.txt) once `module.` is stripped. Usage, record and hooks as IGEVStereo's, except
that `context` records per level (inp, att) and on_context is not called (its signature is
IGEV's (cz, cr, cq)): on_context_input(level, inp) -> inp is, once per level, before the
attentions (CogStereo adds its prior there).
"""
import torch
import torch.nn as nn
import torch.nn.functional as F

from .igev import CONFIGS as IGEV_CONFIGS
from .igev import MASK_CHANNELS, DispHead, IGEVConfig, IGEVStereo, MotionEncoder, interp, pool2x
from .igev_blocks import GWC_GROUPS

CONFIGS = {
    "selective-igev": IGEV_CONFIGS["igev"],
    "selective-igev-tiny": IGEV_CONFIGS["igev-tiny"],
}


class PlainConvGRU(nn.Module):
    """upstream `RaftConvGRU`: a ConvGRU of any odd kernel with no context terms."""

    def __init__(self, hidden_dim, input_dim, kernel):
        super().__init__()
        self.convz = nn.Conv2d(hidden_dim + input_dim, hidden_dim, kernel, padding=kernel // 2)
        self.convr = nn.Conv2d(hidden_dim + input_dim, hidden_dim, kernel, padding=kernel // 2)
        self.convq = nn.Conv2d(hidden_dim + input_dim, hidden_dim, kernel, padding=kernel // 2)

    def forward(self, h, x):
        hx = torch.cat((h, x), 1)
        z = torch.sigmoid(self.convz(hx))
        r = torch.sigmoid(self.convr(hx))
        q = torch.tanh(self.convq(torch.cat((r * h, x), 1)))
        return (1 - z) * h + z * q


class SelectiveConvGRU(nn.Module):
    """The Selective Recurrent Unit: where att is high the small receptive field wins."""

    def __init__(self, hidden_dim, input_dim, small=1, large=3):
        super().__init__()
        self.small_gru = PlainConvGRU(hidden_dim, input_dim, small)
        self.large_gru = PlainConvGRU(hidden_dim, input_dim, large)

    def forward(self, att, h, *inputs):
        x = torch.cat(inputs, 1)
        return self.small_gru(h, x) * att + self.large_gru(h, x) * (1 - att)


class ChannelAttention(nn.Module):
    """upstream `ChannelAttentionEnhancement`: sigmoid(fc(avg pool) + fc(max pool)), fc a
    bias-free 1x1 bottleneck of a sixteenth of the width."""

    def __init__(self, channels):
        super().__init__()
        self.fc = nn.Sequential(nn.Conv2d(channels, channels // 16, 1, bias=False), nn.ReLU(),
                                nn.Conv2d(channels // 16, channels, 1, bias=False))

    def forward(self, x):
        return torch.sigmoid(self.fc(F.adaptive_avg_pool2d(x, 1)) + self.fc(F.adaptive_max_pool2d(x, 1)))


class SpatialAttention(nn.Module):
    """upstream `SpatialAttentionExtractor`: sigmoid of a 7x7 conv over the channel mean and max."""

    def __init__(self, kernel=7):
        super().__init__()
        self.samconv = nn.Conv2d(2, 1, kernel, padding=kernel // 2, bias=False)

    def forward(self, x):
        pooled = torch.cat((x.mean(1, keepdim=True), x.max(1, keepdim=True)[0]), 1)
        return torch.sigmoid(self.samconv(pooled))


class SelectiveUpdateBlock(nn.Module):
    """upstream `BasicSelectiveMultiUpdateBlock`: gru16, gru08, motion encoder, gru04, each GRU
    reading its level's inp (and gru04 also the motion features) and att."""

    MOTION_CHANNELS = 128

    def __init__(self, cfg):
        super().__init__()
        h, n = cfg.hidden_dim, cfg.n_gru_layers
        self.n_levels = n
        self.encoder = MotionEncoder(cfg.corr_levels * (2 * cfg.corr_radius + 1) * (GWC_GROUPS + 1))
        if n == 3:
            self.gru16 = SelectiveConvGRU(h, 2 * h)
        self.gru08 = SelectiveConvGRU(h, h * (n == 3) + 2 * h)
        self.gru04 = SelectiveConvGRU(h, self.MOTION_CHANNELS + 2 * h)
        self.disp_head = DispHead(h)
        self.mask_feat_4 = nn.Sequential(nn.Conv2d(h, MASK_CHANNELS, 3, padding=1), nn.ReLU())

    def forward(self, net, context, geo_feat, disp, need_mask):
        (inp, att) = zip(*context)
        net = list(net)
        if self.n_levels == 3:
            net[2] = self.gru16(att[2], net[2], inp[2], pool2x(net[1]))
        coarser = [interp(net[2], net[1])] if self.n_levels == 3 else []
        net[1] = self.gru08(att[1], net[1], inp[1], pool2x(net[0]), *coarser)
        motion = torch.cat((inp[0], self.encoder(disp, geo_feat)), 1)
        net[0] = self.gru04(att[0], net[0], motion, interp(net[1], net[0]))
        delta = self.disp_head(net[0])
        mask_feat = 0.25 * self.mask_feat_4(net[0]) if need_mask else None
        return net, mask_feat, delta


class SelectiveIGEV(IGEVStereo):
    def __init__(self, cfg=CONFIGS["selective-igev"]):
        if cfg.n_gru_layers < 2:
            # Upstream runs gru04 only when there are coarser levels, so one level never updates.
            raise ValueError("Selective-IGEV needs n_gru_layers 2 or 3")
        super().__init__(cfg)

    def build_update(self, cfg: IGEVConfig):
        self.update_block = SelectiveUpdateBlock(cfg)
        self.sam = SpatialAttention()
        self.cam = ChannelAttention(cfg.hidden_dim)

    def make_context(self, inp, hook):
        replaced = [hook("on_context_input", level, x) for level, x in enumerate(inp)]
        inp = [x if r is None else r for x, r in zip(inp, replaced)]
        enhanced = [self.cam(x) * x for x in inp]
        return [(x, self.sam(x)) for x in enhanced]
