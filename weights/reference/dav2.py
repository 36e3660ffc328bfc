"""Depth-Anything-V2 reference: DINOv2 ViT-S/B/L + DPT head, and its exact preprocessing.

Written from docs/models.md (sections 2, 3.2, 3.8-3.10). Module and parameter names follow
the public checkpoints (weights/keys/dav2_*.txt), so `depth_anything_v2_{vits,vitb,vitl}.pth`
load with strict=True. The checkpoint's `pretrained.mask_token` and
`depth_head.scratch.refinenet4.resConfUnit1.*` are loaded but never used, as upstream.

Stage names written into `record` by `forward(x, record)` and returned by `features(x)`
(h, w = the patch grid H/14, W/14; C = embed_dim; F = DPT features):

  pos_embed          1 x (1+h*w) x C  the positional table actually added (cls position first)
  tokens_{i}         1 x C x h x w    output of block i (i in config.tapped_blocks), after the
                                      shared final LayerNorm, cls dropped
  cls_{i}            1 x C            the cls token of the same normed output
  dpt_layer{n}       1 x o_n x ...    n = 1..4: project (1x1) + resize layer (x4, x2, x1, /2)
  dpt_layer{n}_rn    1 x F x ...      the 3x3 no-bias conv after it
  dpt_path_{n}       1 x F x ...      fusion block outputs: path_4 at h x w ... path_1 at 8h x 8w
  dpt_out1           1 x F/2 x 8h x 8w  output_conv1, before the bilinear resize to 14h x 14w
  depth              1 x 14h x 14w    relative inverse depth (forward's return value)
  input              1 x 3 x H x W    the preprocessed image (infer_image's record only)

tokens_{i} are channels-last views of the token rows (as upstream feeds them to the DPT
projects); call .contiguous() before dumping raw bytes.
"""

import math
from dataclasses import dataclass
from typing import Dict, List, Optional, Tuple

import cv2
import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F

IMAGENET_MEAN = (0.485, 0.456, 0.406)
IMAGENET_STD = (0.229, 0.224, 0.225)


@dataclass(frozen=True)
class DAv2Config:
    embed_dim: int
    depth: int                           # number of transformer blocks
    num_heads: int
    mlp_ratio: int
    tapped_blocks: Tuple[int, int, int, int]  # 0-based blocks whose outputs feed the DPT head
    features: int                        # DPT fusion width F
    out_channels: Tuple[int, int, int, int]   # DPT reassemble widths o1..o4
    patch_size: int = 14
    pretrained_grid: int = 37            # pos_embed holds pretrained_grid**2 patch positions (518/14)


CONFIGS: Dict[str, DAv2Config] = {
    "dav2-vits": DAv2Config(384, 12, 6, 4, (2, 5, 8, 11), 64, (48, 96, 192, 384)),
    "dav2-vitb": DAv2Config(768, 12, 12, 4, (2, 5, 8, 11), 128, (96, 192, 384, 768)),
    "dav2-vitl": DAv2Config(1024, 24, 16, 4, (4, 11, 17, 23), 256, (256, 512, 1024, 1024)),
    # Same structure, tiny widths, for unit tests and goldens. Head dim 16 (scale 0.25, a power of
    # two like the real 0.125). The as-is pos_embed special case is a 56x56 input (4x4 grid).
    "dav2-tiny": DAv2Config(32, 4, 2, 4, (0, 1, 2, 3), 16, (8, 16, 32, 32), pretrained_grid=4),
    # The bundled demo model's monocular branch: a ViT small enough to pretrain on this machine's
    # CPU (weights/train/pretrain_dav2.py), head dim 32.
    "dav2-demo": DAv2Config(64, 4, 2, 4, (0, 1, 2, 3), 32, (16, 32, 64, 64)),
}

# output_conv2's hidden width is fixed at 32 for every size.
HEAD_HIDDEN = 32


# ---------------------------------------------------------------------------------------------
# DINOv2 backbone (`pretrained.*`)

class PatchEmbed(nn.Module):
    def __init__(self, cfg: DAv2Config):
        super().__init__()
        self.proj = nn.Conv2d(3, cfg.embed_dim, cfg.patch_size, stride=cfg.patch_size)

    def forward(self, x):
        return self.proj(x).flatten(2).transpose(1, 2)  # 1 x h*w x C, row-major (h outer)


class Attention(nn.Module):
    def __init__(self, dim: int, num_heads: int):
        super().__init__()
        self.num_heads = num_heads
        self.scale = (dim // num_heads) ** -0.5
        self.qkv = nn.Linear(dim, 3 * dim)
        self.proj = nn.Linear(dim, dim)

    def forward(self, x):
        n_batch, n_tokens, dim = x.shape
        # qkv rows are [q | k | v], each split into heads of dim//num_heads consecutive rows.
        qkv = self.qkv(x).reshape(n_batch, n_tokens, 3, self.num_heads, dim // self.num_heads)
        q, k, v = qkv.permute(2, 0, 3, 1, 4)
        attn = (q * self.scale) @ k.transpose(-2, -1)
        out = attn.softmax(dim=-1) @ v
        return self.proj(out.transpose(1, 2).reshape(n_batch, n_tokens, dim))


class Mlp(nn.Module):
    def __init__(self, dim: int, hidden: int):
        super().__init__()
        self.fc1 = nn.Linear(dim, hidden)
        self.fc2 = nn.Linear(hidden, dim)

    def forward(self, x):
        return self.fc2(F.gelu(self.fc1(x)))  # exact erf GELU, not the tanh form


class LayerScale(nn.Module):
    def __init__(self, dim: int):
        super().__init__()
        self.gamma = nn.Parameter(torch.ones(dim))  # DAv2 builds DINOv2 with init_values=1.0

    def forward(self, x):
        return x * self.gamma


class Block(nn.Module):
    def __init__(self, cfg: DAv2Config):
        super().__init__()
        dim = cfg.embed_dim
        self.norm1 = nn.LayerNorm(dim, eps=1e-6)
        self.attn = Attention(dim, cfg.num_heads)
        self.ls1 = LayerScale(dim)
        self.norm2 = nn.LayerNorm(dim, eps=1e-6)
        self.mlp = Mlp(dim, dim * cfg.mlp_ratio)
        self.ls2 = LayerScale(dim)

    def forward(self, x):
        x = x + self.ls1(self.attn(self.norm1(x)))
        return x + self.ls2(self.mlp(self.norm2(x)))


class DINOv2(nn.Module):
    def __init__(self, cfg: DAv2Config):
        super().__init__()
        self.cfg = cfg
        dim, grid = cfg.embed_dim, cfg.pretrained_grid
        # Parameters first, in checkpoint order (state_dict lists own parameters before children).
        self.cls_token = nn.Parameter(torch.zeros(1, 1, dim))
        self.pos_embed = nn.Parameter(torch.zeros(1, 1 + grid * grid, dim))
        self.mask_token = nn.Parameter(torch.zeros(1, dim))  # training-only; kept for strict loading
        nn.init.normal_(self.cls_token, std=0.02)
        nn.init.normal_(self.pos_embed, std=0.02)
        self.patch_embed = PatchEmbed(cfg)
        self.blocks = nn.ModuleList(Block(cfg) for _ in range(cfg.depth))
        self.norm = nn.LayerNorm(dim, eps=1e-6)

    def interpolate_pos_embed(self, grid_h: int, grid_w: int) -> torch.Tensor:
        """The 1 x (1+grid_h*grid_w) x C table added to [cls, patches] (spec 3.9)."""
        grid = self.cfg.pretrained_grid
        if grid_h * grid_w == grid * grid and grid_h == grid_w:
            return self.pos_embed  # exactly the pretrained size (518x518): used as stored
        table = self.pos_embed.float()
        cls_pos, patch_pos = table[:, :1], table[:, 1:]
        patch_pos = patch_pos.reshape(1, grid, grid, -1).permute(0, 3, 1, 2)
        # By scale factor, not by size: bicubic then maps dst -> (dst+0.5)/scale - 0.5, so even a
        # 37 -> 37 axis is resampled. The +0.1 makes floor(grid*scale) land on the wanted count.
        scale = ((grid_h + 0.1) / grid, (grid_w + 0.1) / grid)
        patch_pos = F.interpolate(patch_pos, scale_factor=scale, mode="bicubic", align_corners=False)
        if tuple(patch_pos.shape[-2:]) != (grid_h, grid_w):
            raise ValueError(f"pos_embed resized to {tuple(patch_pos.shape[-2:])}, "
                             f"expected {(grid_h, grid_w)}")
        patch_pos = patch_pos.permute(0, 2, 3, 1).reshape(1, grid_h * grid_w, -1)
        return torch.cat((cls_pos, patch_pos), dim=1)

    def tapped_token_maps(self, x, record: dict) -> List[torch.Tensor]:
        """Runs the blocks up to the last tap; returns the tapped outputs as 1 x C x h x w maps."""
        if x.shape[-2] % self.cfg.patch_size or x.shape[-1] % self.cfg.patch_size:
            raise ValueError(f"input {tuple(x.shape[-2:])} is not a multiple of the patch size")
        grid_h, grid_w = x.shape[-2] // self.cfg.patch_size, x.shape[-1] // self.cfg.patch_size
        tokens = self.patch_embed(x)
        tokens = torch.cat((self.cls_token.expand(tokens.shape[0], -1, -1), tokens), dim=1)
        pos_embed = self.interpolate_pos_embed(grid_h, grid_w)
        record["pos_embed"] = pos_embed
        tokens = tokens + pos_embed
        maps = []
        for i, block in enumerate(self.blocks[: max(self.cfg.tapped_blocks) + 1]):
            tokens = block(tokens)
            if i in self.cfg.tapped_blocks:
                normed = self.norm(tokens)  # one final LayerNorm, shared by all four taps
                token_map = normed[:, 1:].permute(0, 2, 1).reshape(-1, normed.shape[-1], grid_h, grid_w)
                record[f"tokens_{i}"] = token_map
                record[f"cls_{i}"] = normed[:, 0]
                maps.append(token_map)
        return maps


# ---------------------------------------------------------------------------------------------
# DPT head (`depth_head.*`)

class ResidualConvUnit(nn.Module):
    def __init__(self, features: int):
        super().__init__()
        self.conv1 = nn.Conv2d(features, features, 3, padding=1)
        self.conv2 = nn.Conv2d(features, features, 3, padding=1)

    def forward(self, x):
        # Pre-activation; the skip adds the un-activated input.
        return self.conv2(F.relu(self.conv1(F.relu(x)))) + x


class FusionBlock(nn.Module):
    def __init__(self, features: int):
        super().__init__()
        self.out_conv = nn.Conv2d(features, features, 1)
        self.resConfUnit1 = ResidualConvUnit(features)  # unused in refinenet4 (single input)
        self.resConfUnit2 = ResidualConvUnit(features)

    def forward(self, x, skip=None, size=None):
        if skip is not None:
            x = x + self.resConfUnit1(skip)
        x = self.resConfUnit2(x)
        # refinenet1 gets no size and doubles; with align_corners=True only the output size matters.
        resize = {"size": size} if size is not None else {"scale_factor": 2}
        x = F.interpolate(x, **resize, mode="bilinear", align_corners=True)
        return self.out_conv(x)


class Scratch(nn.Module):
    def __init__(self, cfg: DAv2Config):
        super().__init__()
        feat = cfg.features
        o1, o2, o3, o4 = cfg.out_channels
        self.layer1_rn = nn.Conv2d(o1, feat, 3, padding=1, bias=False)
        self.layer2_rn = nn.Conv2d(o2, feat, 3, padding=1, bias=False)
        self.layer3_rn = nn.Conv2d(o3, feat, 3, padding=1, bias=False)
        self.layer4_rn = nn.Conv2d(o4, feat, 3, padding=1, bias=False)
        self.refinenet1 = FusionBlock(feat)
        self.refinenet2 = FusionBlock(feat)
        self.refinenet3 = FusionBlock(feat)
        self.refinenet4 = FusionBlock(feat)
        self.output_conv1 = nn.Conv2d(feat, feat // 2, 3, padding=1)
        self.output_conv2 = nn.Sequential(
            nn.Conv2d(feat // 2, HEAD_HIDDEN, 3, padding=1), nn.ReLU(),
            nn.Conv2d(HEAD_HIDDEN, 1, 1), nn.ReLU())


class DPTHead(nn.Module):
    def __init__(self, cfg: DAv2Config):
        super().__init__()
        self.projects = nn.ModuleList(nn.Conv2d(cfg.embed_dim, o, 1) for o in cfg.out_channels)
        o1, o2, _, o4 = cfg.out_channels
        self.resize_layers = nn.ModuleList([
            nn.ConvTranspose2d(o1, o1, 4, stride=4),  # x4
            nn.ConvTranspose2d(o2, o2, 2, stride=2),  # x2
            nn.Identity(),                            # x1 (no parameters: key index 2 is absent)
            nn.Conv2d(o4, o4, 3, stride=2, padding=1),  # /2, ceil
        ])
        self.scratch = Scratch(cfg)

    def fuse(self, token_maps: List[torch.Tensor], record: dict) -> torch.Tensor:
        """Reassemble + fusion; returns path_1 (1 x F x 8h x 8w)."""
        s = self.scratch
        layers_rn = []
        for n, (token_map, project, resize, layer_rn) in enumerate(zip(
                token_maps, self.projects, self.resize_layers,
                (s.layer1_rn, s.layer2_rn, s.layer3_rn, s.layer4_rn)), start=1):
            layer = resize(project(token_map))
            record[f"dpt_layer{n}"] = layer
            record[f"dpt_layer{n}_rn"] = layer_rn(layer)
            layers_rn.append(record[f"dpt_layer{n}_rn"])
        l1, l2, l3, l4 = layers_rn
        path = s.refinenet4(l4, size=l3.shape[2:])
        record["dpt_path_4"] = path
        path = s.refinenet3(path, l3, size=l2.shape[2:])
        record["dpt_path_3"] = path
        path = s.refinenet2(path, l2, size=l1.shape[2:])
        record["dpt_path_2"] = path
        path = s.refinenet1(path, l1)
        record["dpt_path_1"] = path
        return path

    def predict(self, path_1, out_size: Tuple[int, int], record: dict, final_relu: bool = True) -> torch.Tensor:
        """Output convs: path_1 -> 1 x 1 x H x W, H, W = 14 x the patch grid. final_relu=False
        leaves out output_conv2's last ReLU (depth pretraining fits the value before it)."""
        out = self.scratch.output_conv1(path_1)
        record["dpt_out1"] = out
        out = F.interpolate(out, out_size, mode="bilinear", align_corners=True)
        convs = self.scratch.output_conv2
        return convs(out) if final_relu else convs[:-1](out)


# ---------------------------------------------------------------------------------------------

class DepthAnythingV2(nn.Module):
    def __init__(self, cfg: DAv2Config):
        super().__init__()
        self.cfg = cfg
        self.pretrained = DINOv2(cfg)
        self.depth_head = DPTHead(cfg)

    def features(self, x, record: Optional[dict] = None) -> dict:
        """ViT taps and DPT fusion only (what CogStereo consumes); skips the full-res output convs.
        Returns `record` with pos_embed, tokens_*, cls_*, dpt_layer*, dpt_layer*_rn, dpt_path_*."""
        record = {} if record is None else record
        self.depth_head.fuse(self.pretrained.tapped_token_maps(x, record), record)
        return record

    def forward(self, x, record: Optional[dict] = None) -> torch.Tensor:
        """x: 1x3xHxW normalised, H and W multiples of 14. Returns 1xHxW relative inverse depth."""
        record = self.features(x, record)
        grid_h, grid_w = x.shape[-2] // self.cfg.patch_size, x.shape[-1] // self.cfg.patch_size
        out_size = (grid_h * self.cfg.patch_size, grid_w * self.cfg.patch_size)
        depth = F.relu(self.depth_head.predict(record["dpt_path_1"], out_size, record)).squeeze(1)
        record["depth"] = depth
        return depth


def build(name: str, checkpoint: Optional[str] = None) -> DepthAnythingV2:
    """A model from CONFIGS, in eval mode, optionally loading a public checkpoint strictly."""
    model = DepthAnythingV2(CONFIGS[name])
    if checkpoint is not None:
        model.load_state_dict(torch.load(checkpoint, map_location="cpu"), strict=True)
    return model.eval()


# ---------------------------------------------------------------------------------------------
# Preprocessing (upstream `image2tensor` / `infer_image`, spec 2.2)

def _multiple_of(x: float, multiple: int, min_val: int) -> int:
    y = int(np.round(x / multiple) * multiple)  # half-to-even, as np.round
    if y < min_val:
        y = int(math.ceil(x / multiple) * multiple)
    return y


def network_size(h: int, w: int, input_size: int = 518, multiple: int = 14) -> Tuple[int, int]:
    """Keep-aspect 'lower_bound' resize: both sides >= input_size, multiples of 14."""
    scale = max(input_size / h, input_size / w)
    return _multiple_of(scale * h, multiple, input_size), _multiple_of(scale * w, multiple, input_size)


def preprocess(bgr_uint8: np.ndarray, input_size: int = 518) -> torch.Tensor:
    """HxWx3 BGR uint8 -> 1x3xH'xW' float32, normalised, H', W' from network_size."""
    h, w = bgr_uint8.shape[:2]
    rgb = cv2.cvtColor(bgr_uint8, cv2.COLOR_BGR2RGB) / 255.0  # float64 from here on
    new_h, new_w = network_size(h, w, input_size)
    # Cubic on float64 data (on uint8, cv2 would switch to fixed point); no clamp to [0, 1].
    rgb = cv2.resize(rgb, (new_w, new_h), interpolation=cv2.INTER_CUBIC)
    rgb = (rgb - np.array(IMAGENET_MEAN)) / np.array(IMAGENET_STD)
    chw = np.ascontiguousarray(rgb.transpose(2, 0, 1)).astype(np.float32)
    return torch.from_numpy(chw).unsqueeze(0)


@torch.no_grad()
def infer_image(model: DepthAnythingV2, bgr_uint8: np.ndarray, input_size: int = 518,
                record: Optional[dict] = None) -> np.ndarray:
    """Relative inverse depth at the image's own size, HxW float32. `record` also gets "input"."""
    h, w = bgr_uint8.shape[:2]
    x = preprocess(bgr_uint8, input_size).to(next(model.parameters()).device)
    if record is not None:
        record["input"] = x
    depth = model(x, record)
    depth = F.interpolate(depth[:, None], (h, w), mode="bilinear", align_corners=True)
    return depth[0, 0].cpu().numpy()


# ---------------------------------------------------------------------------------------------

def random_state_dict(model: nn.Module, seed: int) -> Dict[str, torch.Tensor]:
    """Seeded random weights with O(1) activations throughout (for tests, goldens, comparisons).
    Default inits leave LayerNorm affine at 1/0 and biases near 0; this exercises every term."""
    gen = torch.Generator().manual_seed(seed)
    out = {}
    for name, ref in model.state_dict().items():
        shape = ref.shape
        noise = torch.randn(shape, generator=gen)
        if name.endswith("gamma"):
            value = 0.1 + 0.4 * torch.rand(shape, generator=gen)
        elif ref.dim() == 1 and "norm" in name and name.endswith("weight"):
            value = 1.0 + 0.2 * noise
        elif name.endswith("bias"):
            value = 0.1 * noise
        elif ref.dim() >= 2 and name.endswith("weight"):
            value = noise / math.sqrt(math.prod(shape[1:]))
        else:  # cls_token, pos_embed, mask_token
            value = noise
        out[name] = value.to(ref.dtype)
    return out
