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

GWC_GROUPS = 8          # cost_agg and corr_stem are built for 8 groups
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


# ----------------------------------------------------------------------------------------------
# Conv building blocks. Attribute names are the checkpoint's, so they produce its keys.

def _conv(cin, cout, kernel, stride, padding, dims, transposed, bias):
    cls = {(2, False): nn.Conv2d, (2, True): nn.ConvTranspose2d,
           (3, False): nn.Conv3d, (3, True): nn.ConvTranspose3d}[(dims, transposed)]
    return cls(cin, cout, kernel, stride=stride, padding=padding, bias=bias)


class ConvBNAct(nn.Module):
    """conv (no bias) -> BatchNorm -> LeakyReLU(0.01); upstream `BasicConv`."""

    def __init__(self, cin, cout, kernel, stride=1, padding=0, dims=2, transposed=False,
                 use_bn=True, act=True):
        super().__init__()
        self.conv = _conv(cin, cout, kernel, stride, padding, dims, transposed, bias=False)
        # Created even when unused (cost_agg.conv1_up): the checkpoint holds its keys.
        self.bn = (nn.BatchNorm2d if dims == 2 else nn.BatchNorm3d)(cout)
        self.use_bn, self.act = use_bn, act

    def forward(self, x):
        x = self.conv(x)
        if self.use_bn:
            x = self.bn(x)
        return F.leaky_relu(x, 0.01) if self.act else x


class ConvINAct(nn.Module):
    """conv (no bias) -> InstanceNorm (run-time stats, no affine, no keys) -> LeakyReLU(0.01);
    upstream `BasicConv_IN`."""

    def __init__(self, cin, cout, kernel, stride=1, padding=0, transposed=False):
        super().__init__()
        self.conv = _conv(cin, cout, kernel, stride, padding, 2, transposed, bias=False)
        self.IN = nn.InstanceNorm2d(cout)

    def forward(self, x):
        return F.leaky_relu(self.IN(self.conv(x)), 0.01)


class UpConcat(nn.Module):
    """2x transposed conv (k4 s2 p1), concat with the skip, 3x3 conv to 2*cout channels;
    upstream `Conv2x` (batch norm) / `Conv2x_IN` (instance norm) with deconv and keep_concat."""

    def __init__(self, cin, cout, norm):
        super().__init__()
        block = ConvBNAct if norm == "batch" else ConvINAct
        self.conv1 = block(cin, cout, 4, 2, 1, transposed=True)
        self.conv2 = block(2 * cout, 2 * cout, 3, 1, 1)

    def forward(self, x, skip):
        x = self.conv1(x)
        if x.shape[-2:] != skip.shape[-2:]:  # only when H, W are not multiples of 32
            x = F.interpolate(x, size=skip.shape[-2:], mode="nearest")
        return self.conv2(torch.cat((x, skip), 1))


def conv_in_relu_stem(cin, cout, stride):
    """ConvINAct, then conv3x3 (no bias) + InstanceNorm + ReLU: stem_2, stem_4, spx_4."""
    return nn.Sequential(ConvINAct(cin, cout, 3, stride, 1),
                         nn.Conv2d(cout, cout, 3, 1, 1, bias=False),
                         nn.InstanceNorm2d(cout), nn.ReLU())


# ----------------------------------------------------------------------------------------------
# Matching features: timm mobilenetv2_100 (stages 0..5) + an instance-norm U-Net neck.

class DepthwiseSeparable(nn.Module):
    """dw3x3 + BN + ReLU6, pw1x1 + BN (no activation); timm `DepthwiseSeparableConv`."""

    def __init__(self, cin, cout):
        super().__init__()
        self.conv_dw = nn.Conv2d(cin, cin, 3, 1, 1, groups=cin, bias=False)
        self.bn1 = nn.BatchNorm2d(cin)
        self.conv_pw = nn.Conv2d(cin, cout, 1, bias=False)
        self.bn2 = nn.BatchNorm2d(cout)
        self.residual = cin == cout

    def forward(self, x):
        y = self.bn2(self.conv_pw(F.relu6(self.bn1(self.conv_dw(x)))))
        return x + y if self.residual else y


class InvertedResidual(nn.Module):
    """pw1x1 expand x6 + BN + ReLU6, dw3x3 (stride) + BN + ReLU6, pw1x1 project + BN,
    residual when stride 1 and cin == cout; timm `InvertedResidual`."""

    def __init__(self, cin, cout, stride, expand=6):
        super().__init__()
        mid = cin * expand
        self.conv_pw = nn.Conv2d(cin, mid, 1, bias=False)
        self.bn1 = nn.BatchNorm2d(mid)
        self.conv_dw = nn.Conv2d(mid, mid, 3, stride, 1, groups=mid, bias=False)
        self.bn2 = nn.BatchNorm2d(mid)
        self.conv_pwl = nn.Conv2d(mid, cout, 1, bias=False)
        self.bn3 = nn.BatchNorm2d(cout)
        self.residual = stride == 1 and cin == cout

    def forward(self, x):
        y = F.relu6(self.bn1(self.conv_pw(x)))
        y = F.relu6(self.bn2(self.conv_dw(y)))
        y = self.bn3(self.conv_pwl(y))
        return x + y if self.residual else y


def mobilenet_stage(cin, cout, stride, repeats):
    return nn.Sequential(*[InvertedResidual(cin if i == 0 else cout, cout, stride if i == 0 else 1)
                           for i in range(repeats)])


class Feature(nn.Module):
    """Returns [48@1/4, 64@1/8, 192@1/16, 160@1/32]. IGEV groups timm's stages as
    block0=[s0] block1=[s1] block2=[s2] block3=[s3, s4] block4=[s5]: hence keys like block3.1.2."""

    def __init__(self):
        super().__init__()
        self.conv_stem = nn.Conv2d(3, 32, 3, 2, 1, bias=False)
        self.bn1 = nn.BatchNorm2d(32)
        self.block0 = nn.Sequential(nn.Sequential(DepthwiseSeparable(32, 16)))   # 1/2
        self.block1 = nn.Sequential(mobilenet_stage(16, 24, 2, 2))                # 1/4
        self.block2 = nn.Sequential(mobilenet_stage(24, 32, 2, 3))                # 1/8
        self.block3 = nn.Sequential(mobilenet_stage(32, 64, 2, 4),                # 1/16
                                    mobilenet_stage(64, 96, 1, 3))
        self.block4 = nn.Sequential(mobilenet_stage(96, 160, 2, 3))               # 1/32
        self.deconv32_16 = UpConcat(160, 96, "instance")
        self.deconv16_8 = UpConcat(192, 32, "instance")
        self.deconv8_4 = UpConcat(64, 24, "instance")
        self.conv4 = ConvINAct(48, 48, 3, 1, 1)

    def forward(self, x):
        x = F.relu6(self.bn1(self.conv_stem(x)))
        x4 = self.block1(self.block0(x))
        x8 = self.block2(x4)
        x16 = self.block3(x8)
        x32 = self.block4(x16)
        x16 = self.deconv32_16(x32, x16)
        x8 = self.deconv16_8(x16, x8)
        x4 = self.conv4(self.deconv8_4(x8, x4))
        return [x4, x8, x16, x32]


# ----------------------------------------------------------------------------------------------
# Cost volume: group-wise correlation, 3D hourglass with feature attention, regression.

def build_gwc_volume(left, right, num_disp, groups):
    """V[g, d, y, x] = mean over the group's channels of L[c, y, x] * R[c, y, x - d]; 0 for x < d."""
    b, c, h, w = left.shape
    volume = left.new_zeros(b, groups, num_disp, h, w)
    for d in range(min(num_disp, w)):
        prod = left[..., d:] * right[..., :w - d]
        volume[:, :, d, :, d:] = prod.view(b, groups, c // groups, h, w - d).mean(2)
    return volume


class FeatureAtt(nn.Module):
    """Scales a cost volume by sigmoid of a per-pixel, per-channel gate from 2D features."""

    def __init__(self, volume_channels, feat_channels):
        super().__init__()
        self.feat_att = nn.Sequential(ConvBNAct(feat_channels, feat_channels // 2, 1),
                                      nn.Conv2d(feat_channels // 2, volume_channels, 1))

    def forward(self, volume, feat):
        return torch.sigmoid(self.feat_att(feat)).unsqueeze(2) * volume


class Hourglass(nn.Module):
    """cost_agg: 3D U-Net over (D, h, w), gated by the 1/8, 1/16, 1/32 matching features."""

    def __init__(self, c=GWC_GROUPS):
        super().__init__()

        def conv3d(cin, cout, kernel=3, stride=1):
            return ConvBNAct(cin, cout, kernel, stride, kernel // 2, dims=3)

        def up3d(cin, cout, **kw):
            return ConvBNAct(cin, cout, 4, 2, 1, dims=3, transposed=True, **kw)

        self.conv1 = nn.Sequential(conv3d(c, 2 * c, stride=2), conv3d(2 * c, 2 * c))
        self.conv2 = nn.Sequential(conv3d(2 * c, 4 * c, stride=2), conv3d(4 * c, 4 * c))
        self.conv3 = nn.Sequential(conv3d(4 * c, 6 * c, stride=2), conv3d(6 * c, 6 * c))
        self.conv3_up = up3d(6 * c, 4 * c)
        self.conv2_up = up3d(4 * c, 2 * c)
        self.conv1_up = up3d(2 * c, 8, use_bn=False, act=False)
        self.agg_0 = nn.Sequential(conv3d(8 * c, 4 * c, 1), conv3d(4 * c, 4 * c), conv3d(4 * c, 4 * c))
        self.agg_1 = nn.Sequential(conv3d(4 * c, 2 * c, 1), conv3d(2 * c, 2 * c), conv3d(2 * c, 2 * c))
        self.feature_att_8 = FeatureAtt(2 * c, 64)
        self.feature_att_16 = FeatureAtt(4 * c, 192)
        self.feature_att_32 = FeatureAtt(6 * c, 160)
        self.feature_att_up_16 = FeatureAtt(4 * c, 192)
        self.feature_att_up_8 = FeatureAtt(2 * c, 64)

    def forward(self, x, feats):
        conv1 = self.feature_att_8(self.conv1(x), feats[1])
        conv2 = self.feature_att_16(self.conv2(conv1), feats[2])
        conv3 = self.feature_att_32(self.conv3(conv2), feats[3])
        conv2 = self.agg_0(torch.cat((self.conv3_up(conv3), conv2), 1))
        conv2 = self.feature_att_up_16(conv2, feats[2])
        conv1 = self.agg_1(torch.cat((self.conv2_up(conv2), conv1), 1))
        conv1 = self.feature_att_up_8(conv1, feats[1])
        return self.conv1_up(conv1)


def disparity_regression(prob):
    """sum_d p_d * d over dim 1 (bins 0..D-1)."""
    bins = torch.arange(prob.shape[1], dtype=prob.dtype, device=prob.device).view(1, -1, 1, 1)
    return torch.sum(prob * bins, 1, keepdim=True)


# ----------------------------------------------------------------------------------------------
# Context encoder (left image only, batch norm, full-resolution 7x7 stem).

class ResidualBlock(nn.Module):
    def __init__(self, cin, cout, stride=1):
        super().__init__()
        self.conv1 = nn.Conv2d(cin, cout, 3, stride, 1)
        self.conv2 = nn.Conv2d(cout, cout, 3, 1, 1)
        self.norm1 = nn.BatchNorm2d(cout)
        self.norm2 = nn.BatchNorm2d(cout)
        if stride != 1 or cin != cout:
            # One BN registered under two names, as upstream: the checkpoint holds it twice
            # (norm3.* and downsample.1.*).
            self.norm3 = nn.BatchNorm2d(cout)
            self.downsample = nn.Sequential(nn.Conv2d(cin, cout, 1, stride), self.norm3)
        else:
            self.downsample = None

    def forward(self, x):
        y = F.relu(self.norm1(self.conv1(x)))
        y = F.relu(self.norm2(self.conv2(y)))
        if self.downsample is not None:
            x = self.downsample(x)
        return F.relu(x + y)


class ContextEncoder(nn.Module):
    """upstream `MultiBasicEncoder`: two heads (net, inp) at 1/4, 1/8 and 1/16."""

    def __init__(self, hidden_dim, widths=(64, 96, 128), heads=2):
        super().__init__()
        c1, c2, c3 = widths  # upstream: 64, 96, 128
        self.norm1 = nn.BatchNorm2d(c1)
        self.conv1 = nn.Conv2d(3, c1, 7, 1, 3)
        self.layer1 = nn.Sequential(ResidualBlock(c1, c1), ResidualBlock(c1, c1))
        self.layer2 = nn.Sequential(ResidualBlock(c1, c2, 2), ResidualBlock(c2, c2))   # 1/2
        self.layer3 = nn.Sequential(ResidualBlock(c2, c3, 2), ResidualBlock(c3, c3))   # 1/4
        self.layer4 = nn.Sequential(ResidualBlock(c3, c3, 2), ResidualBlock(c3, c3))   # 1/8
        self.layer5 = nn.Sequential(ResidualBlock(c3, c3, 2), ResidualBlock(c3, c3))   # 1/16
        self.outputs04 = nn.ModuleList(nn.Sequential(ResidualBlock(c3, c3), nn.Conv2d(c3, hidden_dim, 3, 1, 1))
                                       for _ in range(heads))
        self.outputs08 = nn.ModuleList(nn.Sequential(ResidualBlock(c3, c3), nn.Conv2d(c3, hidden_dim, 3, 1, 1))
                                       for _ in range(heads))
        self.outputs16 = nn.ModuleList(nn.Conv2d(c3, hidden_dim, 3, 1, 1) for _ in range(heads))

    def forward(self, x, num_levels):
        """Returns a list per level (1/4, 1/8, 1/16)[:num_levels] of [net, inp] raw head outputs."""
        x = F.relu(self.norm1(self.conv1(x)))
        x = self.layer3(self.layer2(self.layer1(x)))
        levels = [[head(x) for head in self.outputs04]]
        for layer, heads in ((self.layer4, self.outputs08), (self.layer5, self.outputs16))[:num_levels - 1]:
            x = layer(x)
            levels.append([head(x) for head in heads])
        return levels


# ----------------------------------------------------------------------------------------------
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
        self.update_block = UpdateBlock(cfg)
        self.context_zqr_convs = nn.ModuleList(nn.Conv2d(h, 3 * h, 3, padding=1) for _ in range(cfg.n_gru_layers))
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
        context = []
        for level, (x, conv) in enumerate(zip(inp, self.context_zqr_convs)):
            czrq = conv(x).split(self.cfg.hidden_dim, 1)
            context.append(tuple(hook("on_context", level, *czrq) or czrq))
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
