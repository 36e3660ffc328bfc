"""IGEV-Stereo's building blocks, from the conv layers to the context encoder: the MobileNetV2
feature network, the group-wise cost volume, the 3-D hourglass and the disparity regression
(docs/models.md §1). igev.py assembles them with the geometry encoding and the GRU updates.
Attribute names are the checkpoint's, so the modules produce its keys."""

import torch
import torch.nn as nn
import torch.nn.functional as F

GWC_GROUPS = 8          # cost_agg and corr_stem are built for 8 groups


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
