"""CogStereo's training objective (paper arXiv 2510.22119), the terms whose form is fixed, each
over the pixels a validity mask keeps (ground truth present and below the maximum disparity):

  initial_disparity_loss   smooth-L1 of the initial (cost-volume) disparity, as IGEV trains it
  sequence_loss            gamma-weighted L1 over every iteration's aligned disparity, later
                           iterations weighted more; IGEV's rule rescales gamma so that the first
                           prediction's weight does not depend on the iteration count
  uncertainty_nll          0.5 exp(-s) (d - d_gt)^2 + 0.5 s, s = the predicted log variance
  gradient_loss            the paper's ADDG gradient term (below), or its multi-scale form
  scale_shift_invariant_loss   the monocular pretraining objective of the DAv2 branch

ADDG: docs/models.md §7.6 gives the paper's form, the L1 of the forward differences along x and
y of the aligned disparity's error R = d - d_gt, over pixel pairs whose two pixels are valid:
scales=1 here. Its weight (1 as written) and the iterations it covers are left open, and are
training options (train.py: gradient_weight, gradient_iterations). scales > 1 adds the error
subsampled by 2^s, the gradient matching loss of MegaDepth/MiDaS, which the bundled model was
trained with (4 scales, weight 0.5, last iteration) before the paper's form was read:
  sum over scales s = 0..S-1 (R and the mask subsampled by 2^s) of
  mean over pixel pairs whose two pixels are valid of |R(x+1) - R(x)| (and the same along y).
It punishes errors that change from pixel to pixel (blurred or misplaced edges, noise) and
ignores a constant offset, which the L1 terms already handle.
"""
import torch
import torch.nn.functional as F


def valid_mask(gt, max_disparity, valid=None):
    """Pixels with finite ground truth in (0, max_disparity), and in `valid` when given."""
    mask = torch.isfinite(gt) & (gt > 0) & (gt < max_disparity)
    return mask if valid is None else mask & valid.bool()


def initial_disparity_loss(init_disp, gt, mask):
    return F.smooth_l1_loss(init_disp[mask], gt[mask], reduction="mean")


def sequence_weights(n, gamma=0.9, igev_rescale=True):
    """Weight of prediction i (0 = first) of n: gamma'^(n - 1 - i), gamma' = gamma^(15 / (n - 1))
    with IGEV's rescaling, gamma itself otherwise."""
    if n < 1:
        raise ValueError(f"sequence_weights: n must be >= 1, got {n}")
    g = gamma ** (15.0 / (n - 1)) if igev_rescale and n > 1 else gamma
    return [g ** (n - 1 - i) for i in range(n)]


def sequence_loss(predictions, gt, mask, gamma=0.9, igev_rescale=True):
    weights = sequence_weights(len(predictions), gamma, igev_rescale)
    return sum(w * (p - gt).abs()[mask].mean() for w, p in zip(weights, predictions))


def gradient_loss(pred, gt, mask, scales=1):
    """Multi-scale gradient matching of R = pred - gt over valid neighbour pairs (see above);
    pred, gt, mask: ...xHxW. A scale with no valid pair adds nothing."""
    total = pred.new_zeros(())
    residual = torch.where(mask, pred - gt, torch.zeros_like(pred))
    for s in range(scales):
        step = 2 ** s
        r, m = residual[..., ::step, ::step], mask[..., ::step, ::step]
        for dim in (-1, -2):
            n = r.shape[dim] - 1
            if n < 1:
                continue
            pair = m.narrow(dim, 1, n) & m.narrow(dim, 0, n)
            if pair.any():
                total = total + (r.narrow(dim, 1, n) - r.narrow(dim, 0, n)).abs()[pair].mean()
    return total


def scale_shift_invariant_loss(pred, target, mask):
    """MiDaS's affine-invariant L1 for monocular (relative) disparity: pred and target (BxHxW)
    are each shifted by their median and scaled by their mean absolute deviation over the mask,
    per image, then compared by L1."""
    losses = []
    for p, t, m in zip(pred, target, mask):
        if m.sum() < 2:
            continue
        p, t = p[m], t[m]
        p = (p - p.median()) / (p - p.median()).abs().mean().clamp_min(1e-6)
        t = (t - t.median()) / (t - t.median()).abs().mean().clamp_min(1e-6)
        losses.append((p - t).abs().mean())
    if not losses:
        raise ValueError("scale_shift_invariant_loss: no image has two valid pixels")
    return torch.stack(losses).mean()


def uncertainty_nll(log_variance, pred, gt, mask, detach_disparity=True):
    """Mean over the mask of 0.5 exp(-s) (pred - gt)^2 + 0.5 s. By default the disparity error
    is not propagated through: the adapter learns how wrong the disparity is, and the L1 terms
    alone train the disparity (the paper does not say; the other choice is one flag away)."""
    s = log_variance[mask]
    d = pred.detach() if detach_disparity else pred
    err2 = (d[mask] - gt[mask]) ** 2
    return (0.5 * torch.exp(-s) * err2 + 0.5 * s).mean()
