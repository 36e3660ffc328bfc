"""CogStereo's training objective (paper arXiv 2510.22119), the terms whose form is fixed, each
over the pixels a validity mask keeps (ground truth present and below the maximum disparity):

  initial_disparity_loss   smooth-L1 of the initial (cost-volume) disparity, as IGEV trains it
  sequence_loss            gamma-weighted L1 over every iteration's aligned disparity, later
                           iterations weighted more; IGEV's rule rescales gamma so that the first
                           prediction's weight does not depend on the iteration count
  uncertainty_nll          0.5 exp(-s) (d - d_gt)^2 + 0.5 s, s = the predicted log variance

The paper's ADDG gradient term is not here: its definition is not in ../shared/spec and the
paper is not available on this machine.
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


def uncertainty_nll(log_variance, pred, gt, mask, detach_disparity=True):
    """Mean over the mask of 0.5 exp(-s) (pred - gt)^2 + 0.5 s. By default the disparity error
    is not propagated through: the adapter learns how wrong the disparity is, and the L1 terms
    alone train the disparity (the paper does not say; the other choice is one flag away)."""
    s = log_variance[mask]
    d = pred.detach() if detach_disparity else pred
    err2 = (d[mask] - gt[mask]) ** 2
    return (0.5 * torch.exp(-s) * err2 + 0.5 * s).mean()
