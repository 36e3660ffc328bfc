"""Deterministic test weights that C++ regenerates bit for bit (runtime/weights/seeded_weights.cpp), so
goldens need not carry megabytes of weights: only the key list, the seed and the outputs.

Each value comes from SplitMix64 over (seed, FNV-1a hash of the key, element index), turned
into u in [0, 1) with 24 random bits, then scaled by a rule chosen from the key and shape.
All arithmetic is float64 rounded once to float32, identically in both languages.
"""
import math

import numpy as np
import torch

MASK64 = (1 << 64) - 1
VERSION = "seeded-v1"


def fnv1a64(text):
    h = 0xcbf29ce484222325
    for b in text.encode():
        h = ((h ^ b) * 0x100000001b3) & MASK64
    return h


def splitmix64(x):
    """Vectorised SplitMix64 finaliser over uint64 arrays."""
    x = (x + np.uint64(0x9E3779B97F4A7C15))
    x = (x ^ (x >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    x = (x ^ (x >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return x ^ (x >> np.uint64(31))


def uniform01(seed, name, count):
    base = np.uint64((fnv1a64(name) ^ (seed * 0x9E3779B97F4A7C15)) & MASK64)
    with np.errstate(over="ignore"):
        bits = splitmix64(base + np.arange(count, dtype=np.uint64))
    return (bits >> np.uint64(40)).astype(np.float64) * (1.0 / (1 << 24))


def value_rule(name, shape):
    """(low, high) of the uniform distribution for a tensor: keeps activations O(1) through
    deep stacks, BatchNorm variances positive and norm gains near 1."""
    leaf = name.rsplit(".", 1)[-1]
    fan_in = int(np.prod(shape[1:])) if len(shape) > 1 else 1
    if leaf == "running_var":
        return 0.5, 1.5
    if leaf == "running_mean":
        return -0.1, 0.1
    if leaf == "bias":
        return -0.1, 0.1
    if leaf == "weight" and len(shape) == 1:  # BatchNorm / LayerNorm gain
        return 0.8, 1.2
    if leaf == "gamma":  # LayerScale
        return 0.05, 0.15
    if leaf == "weight":
        bound = math.sqrt(3.0 / fan_in)
        return -bound, bound
    return -0.5, 0.5  # tokens and embeddings


def seeded_tensor(seed, name, shape):
    lo, hi = value_rule(name, shape)
    u = uniform01(seed, name, int(np.prod(shape)) if shape else 1)
    return torch.from_numpy((lo + (hi - lo) * u).astype(np.float32).reshape(shape))


def seeded_state_dict(model, seed):
    """Every float tensor of the model's state_dict, seeded; BatchNorm counters kept as zero."""
    out = {}
    for name, t in model.state_dict().items():
        out[name] = t.clone() if not t.is_floating_point() else seeded_tensor(seed, name, tuple(t.shape))
    return out
