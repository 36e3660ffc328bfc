"""Textures for the synthetic scenes: every PNG and JPEG of at least 128x128 pixels that the
Debian packages installed on this machine ship, plus procedural repetitive patterns.

The images are found by a walk over TEXTURE_ROOTS (photographs from python3-skimage and, when
installed, opencv-doc's examples; icons, plots and screenshots from the rest), in sorted path
order, so the same packages give the same list. The two real stereo scenes this project
evaluates on are left out, so training never sees them: skimage's Motorcycle and opencv-doc's
Aloe (weights/tools/sample_aloe.py). The procedural patterns (stripes, checkers, dot grids,
bricks, gratings) are the repetitive texture that matching must not be fooled by.

A texture is float32 HxWx3 RGB in 0..255, at most MAX_SIDE pixels on its long side; images are
decoded with Pillow (no libpng colour-profile warnings), transparency composited on mid grey.
"""
import fnmatch
import functools
import os

import numpy as np

TEXTURE_ROOTS = ("/usr/lib/python3/dist-packages", "/usr/share")
MIN_SIDE, MAX_SIDE = 128, 512
# The evaluation scenes, by file name: Middlebury Motorcycle (skimage) and Aloe (opencv-doc).
EXCLUDED = ("motorcycle_*", "aloe*")
PROCEDURAL = tuple((kind, variant) for kind in ("stripes", "checkers", "dots", "bricks", "grating")
                   for variant in range(4))


def _image_size(path):
    from PIL import Image
    try:
        with Image.open(path) as image:
            return image.size
    except Exception:  # a file Pillow cannot read is no texture; the walk goes on
        return (0, 0)


@functools.lru_cache(maxsize=None)
def image_paths(roots=TEXTURE_ROOTS):
    """Sorted paths of the shipped images usable as textures."""
    paths = []
    for root in roots:
        for directory, _, names in os.walk(root):
            for name in names:
                lower = name.lower()
                if not lower.endswith((".png", ".jpg", ".jpeg")):
                    continue
                if any(fnmatch.fnmatch(lower, pattern) for pattern in EXCLUDED):
                    continue
                path = os.path.join(directory, name)
                if min(_image_size(path)) >= MIN_SIDE:
                    paths.append(path)
    if not paths:
        raise FileNotFoundError(f"no images of at least {MIN_SIDE}x{MIN_SIDE} found under {', '.join(roots)} "
                                "(Debian package python3-skimage ships some)")
    return tuple(sorted(paths))


def texture_count():
    return len(image_paths()) + len(PROCEDURAL)


def is_photograph(path):
    """JPEGs and the sample-data folders' images (skimage's, matplotlib's, opencv-doc's examples)
    are mostly photographs; the rest are mostly icons, plots and screenshots."""
    return path.lower().endswith((".jpg", ".jpeg")) or os.path.basename(os.path.dirname(path)) in ("data", "sample_data")


@functools.lru_cache(maxsize=None)
def pools():
    """Texture indices by kind: (photographs, other images, procedural patterns)."""
    paths = image_paths()
    photos = tuple(i for i, p in enumerate(paths) if is_photograph(p))
    others = tuple(i for i, p in enumerate(paths) if not is_photograph(p))
    return photos, others, tuple(range(len(paths), len(paths) + len(PROCEDURAL)))


# How often each pool is drawn: photographs most, as real scenes are photographs, but every
# shipped image and pattern is seen. A pool with nothing in it passes its share to the photos.
POOL_WEIGHTS = (0.55, 0.3, 0.15)


def random_texture(rng):
    """A texture index drawn with POOL_WEIGHTS (two draws from rng, always)."""
    choice, position = rng.uniform(), rng.uniform()
    pool = int(np.searchsorted(np.cumsum(POOL_WEIGHTS), choice, side="right"))
    indices = pools()[min(pool, 2)] or pools()[0] or pools()[1]
    return indices[min(int(position * len(indices)), len(indices) - 1)]


def _load_image(path):
    from PIL import Image
    with Image.open(path) as image:
        image = image.convert("RGBA")
        grey = Image.new("RGBA", image.size, (128, 128, 128, 255))
        image = Image.alpha_composite(grey, image).convert("RGB")
        scale = MAX_SIDE / max(image.size)
        if scale < 1:
            image = image.resize((max(1, round(image.size[0] * scale)), max(1, round(image.size[1] * scale))),
                                 Image.BILINEAR)
        return np.asarray(image, dtype=np.float32)


def procedural(kind, variant, size=256):
    """One repetitive pattern: its period and colours fixed by (kind, variant)."""
    rng = np.random.default_rng((hash_kind(kind), variant))
    ys, xs = np.mgrid[0:size, 0:size].astype(np.float32)
    period = float(rng.uniform(4.0, 24.0))
    low, high = rng.uniform(20, 120, size=3), rng.uniform(140, 240, size=3)
    if kind == "stripes":
        t = (np.floor(xs / period) % 2)[..., None]
    elif kind == "checkers":
        t = ((np.floor(xs / period) + np.floor(ys / period)) % 2)[..., None]
    elif kind == "dots":
        r = period * rng.uniform(0.2, 0.4)
        t = (((xs % period) - period / 2) ** 2 + ((ys % period) - period / 2) ** 2 <= r * r)[..., None]
    elif kind == "bricks":
        row = np.floor(ys / period)
        shifted = xs + (row % 2) * period
        mortar = (ys % period < 1.5) | (shifted % (2 * period) < 1.5)
        t = (~mortar)[..., None]
    elif kind == "grating":
        angle = rng.uniform(0, np.pi)
        t = (0.5 + 0.5 * np.sin(2 * np.pi * (np.cos(angle) * xs + np.sin(angle) * ys) / period))[..., None]
    else:
        raise ValueError(f"unknown procedural texture '{kind}'")
    return (low + (high - low) * t.astype(np.float32)).astype(np.float32)


def hash_kind(kind):
    """A stable integer for a pattern name (Python's hash() of a str changes per process)."""
    return int.from_bytes(kind.encode("ascii"), "little")


@functools.lru_cache(maxsize=96)
def texture(index):
    """Texture number index of texture_count(): the images first, then the patterns."""
    paths = image_paths()
    if index < len(paths):
        return _load_image(paths[index])
    return procedural(*PROCEDURAL[index - len(paths)])


@functools.lru_cache(maxsize=96)
def texture_mean(index):
    """The texture's per-channel mean, what a weakly textured surface is pulled towards."""
    return texture(index).mean(axis=(0, 1))
