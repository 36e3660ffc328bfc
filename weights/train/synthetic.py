"""Synthetic rectified stereo pairs with exact disparity and occlusion masks.

A scene is a background plane plus layers (rectangles, ellipses, polygons), each lying on a
plane that is affine in disparity space, d(x, y) = a + b x + c y, in left-image pixel
coordinates (pixel centres at integers). Both views are rendered from the same description by
inverse mapping: a right pixel (x_r, y) meets layer k at the left abscissa
x_l = (x_r + a + c y) / (1 - b), the solution of x_r = x_l - d(x_l, y). Textures are sampled in
each layer's own (x_l, y) coordinates, so both views see the same surface point, and the
nearest layer (largest disparity; on a tie the later layer) wins per pixel.

Everything random comes from numpy.random.default_rng(seed), drawn in a fixed order, so a seed
gives the same bytes; switching photometric effects off leaves the scene itself unchanged.

CLI: /usr/bin/python3 -m weights.train.synthetic --out DIR --count N --seed S --size HxW
writes DIR/seedNNNNNN/{im0.png, im1.png, disp0GT.pfm, mask0nocc.png}, a MiddEval3-like layout.
"""
import argparse
import functools
import os
from dataclasses import dataclass, field

import cv2
import numpy as np

# Real photographs that Debian's python3-skimage ships. Astronaut and chelsea are left out
# because their PNGs make libpng print an sRGB-profile warning on every load.
PHOTO_DIR = "/usr/lib/python3/dist-packages/skimage/data"
PHOTO_FILES = ("coffee.png", "rocket.jpg", "ihc.png", "brick.png", "grass.png", "gravel.png",
               "camera.png", "moon.png", "coins.png")

SHAPES = ("rectangle", "ellipse", "polygon")


@functools.lru_cache(maxsize=None)
def load_photos(directory=PHOTO_DIR):
    """The texture photographs as float32 HxWx3 RGB arrays (grey ones repeated to 3 channels)."""
    photos = []
    for name in PHOTO_FILES:
        path = os.path.join(directory, name)
        image = cv2.imread(path, cv2.IMREAD_COLOR) if os.path.isfile(path) else None
        if image is not None:
            photos.append(np.ascontiguousarray(image[:, :, ::-1], dtype=np.float32))
    if not photos:
        raise FileNotFoundError(
            f"no texture photographs found: expected some of {', '.join(PHOTO_FILES)} in {directory} "
            "(Debian package python3-skimage)")
    return tuple(photos)


def mirror(coordinate, size):
    """Reflects coordinates into [0, size - 1] so any texture coordinate has a value."""
    period = 2.0 * (size - 1)
    t = np.mod(coordinate, period)
    return np.where(t > size - 1, period - t, t)


def bilinear(photo, u, v):
    """Bilinear samples of photo at column u, row v (arrays of the same shape)."""
    h, w = photo.shape[:2]
    u = mirror(u, w)
    v = mirror(v, h)
    u0 = np.minimum(np.floor(u).astype(np.int64), w - 2)
    v0 = np.minimum(np.floor(v).astype(np.int64), h - 2)
    fu = (u - u0)[..., None]
    fv = (v - v0)[..., None]
    top = photo[v0, u0] * (1 - fu) + photo[v0, u0 + 1] * fu
    bottom = photo[v0 + 1, u0] * (1 - fu) + photo[v0 + 1, u0 + 1] * fu
    return top * (1 - fv) + bottom * fv


@dataclass
class Layer:
    """One surface: a plane in disparity space, a footprint in left coordinates, a texture."""
    plane: tuple            # (a, b, c): d(x, y) = a + b x + c y
    shape: str              # "background", "rectangle", "ellipse" or "polygon"
    geometry: dict          # centre/half sizes/angle, or polygon vertices
    photo: int              # index into load_photos()
    texture: tuple          # (scale, angle, u0, v0): texture coordinates from (x_l, y)
    tint: np.ndarray = field(default_factory=lambda: np.ones(3))

    def disparity(self, x, y):
        a, b, c = self.plane
        return a + b * x + c * y

    def left_abscissa(self, x_right, y):
        """The left x of the surface point that the right view sees at (x_right, y)."""
        a, b, c = self.plane
        return (x_right + a + c * y) / (1.0 - b)

    def covers(self, x, y):
        """Whether the points (x, y), left coordinates, lie on this layer's footprint."""
        if self.shape == "background":
            return np.ones(np.broadcast(x, y).shape, dtype=bool)
        if self.shape == "polygon":
            return inside_polygon(self.geometry["vertices"], x, y)
        g = self.geometry
        cos, sin = np.cos(g["angle"]), np.sin(g["angle"])
        u = (x - g["cx"]) * cos + (y - g["cy"]) * sin
        v = -(x - g["cx"]) * sin + (y - g["cy"]) * cos
        if self.shape == "rectangle":
            return (np.abs(u) <= g["rx"]) & (np.abs(v) <= g["ry"])
        return (u / g["rx"]) ** 2 + (v / g["ry"]) ** 2 <= 1.0

    def colour(self, x, y, photos):
        """The surface's RGB at left coordinates (x, y), float, unclipped."""
        scale, angle, u0, v0 = self.texture
        cos, sin = np.cos(angle), np.sin(angle)
        u = scale * (cos * x - sin * y) + u0
        v = scale * (sin * x + cos * y) + v0
        return bilinear(photos[self.photo], u, v) * self.tint


def inside_polygon(vertices, x, y):
    """Even-odd rule: a point is inside when a ray to +x crosses the edges an odd number of times."""
    x, y = np.broadcast_arrays(np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64))
    inside = np.zeros(x.shape, dtype=bool)
    for (x0, y0), (x1, y1) in zip(vertices, np.roll(vertices, -1, axis=0)):
        straddles = (y0 > y) != (y1 > y)
        with np.errstate(divide="ignore", invalid="ignore"):
            crossing = x0 + (y - y0) * (x1 - x0) / (y1 - y0)
        inside ^= straddles & (x < crossing)
    return inside


@dataclass
class Scene:
    height: int
    width: int
    layers: list            # back to front: the background first
    gains: np.ndarray       # (2, 3): left and right per-channel gain
    biases: np.ndarray      # (2,): left and right bias, grey levels
    noise_sigma: np.ndarray  # (2,): left and right Gaussian noise, grey levels


def random_plane(rng, centre_disparity, margin, x0, y0, half_w, half_h, slanted, integer_disparity):
    """(a, b, c) of a plane through centre_disparity at (x0, y0) that stays within +-margin over
    the box |x - x0| <= half_w, |y - y0| <= half_h."""
    gx, gy = rng.normal(size=2)
    spread = rng.uniform(0.0, 1.0) * margin
    if not slanted:
        if integer_disparity:
            centre_disparity = float(np.round(centre_disparity))
        return (centre_disparity, 0.0, 0.0)
    norm = abs(gx) * half_w + abs(gy) * half_h
    b, c = gx * spread / norm, gy * spread / norm
    b = float(np.clip(b, -0.5, 0.5))  # keeps 1 - b well away from 0: x_r is monotonic in x_l
    return (centre_disparity - b * x0 - c * y0, b, c)


def random_geometry(rng, shape, height, width):
    size = min(height, width)
    cx, cy = rng.uniform(-0.1, 1.1) * (width - 1), rng.uniform(-0.1, 1.1) * (height - 1)
    rx, ry = rng.uniform(0.08, 0.4, size=2) * size
    angle = rng.uniform(0.0, np.pi)
    if shape != "polygon":
        return dict(cx=cx, cy=cy, rx=rx, ry=ry, angle=angle)
    count = int(rng.integers(3, 9))
    angles = np.sort(rng.uniform(0.0, 2 * np.pi, size=count))
    radii = rng.uniform(0.3, 1.0, size=count)
    vertices = np.stack([cx + rx * radii * np.cos(angles + angle), cy + ry * radii * np.sin(angles + angle)], axis=1)
    return dict(vertices=vertices)


def random_scene(rng, height, width, max_disparity, layers=None, slanted=True, integer_disparity=False):
    if integer_disparity and slanted:
        raise ValueError("integer_disparity needs slanted=False: a slanted plane has fractional disparities")
    if max_disparity < 2:
        raise ValueError(f"max_disparity must be at least 2, got {max_disparity}")
    photos = load_photos()
    count = int(rng.integers(3, 9)) if layers is None else layers
    low, high = 1.0, float(max_disparity)
    # Planes are bounded over every left abscissa either view can reach: [0, W - 1 + max_disparity].
    x0, y0 = (width - 1 + max_disparity) / 2.0, (height - 1) / 2.0
    half_w, half_h = (width - 1 + max_disparity) / 2.0, max(height - 1, 1) / 2.0
    centres = np.sort(rng.uniform(low + 0.1 * (high - low), high - 0.1 * (high - low), size=count + 1))
    centres[0] = rng.uniform(low + 0.05 * (high - low), centres[0])  # the background is the farthest
    scene_layers = []
    for k in range(count + 1):
        shape = "background" if k == 0 else SHAPES[int(rng.integers(len(SHAPES)))]
        margin = min(centres[k] - low, high - centres[k])
        plane = random_plane(rng, centres[k], margin, x0, y0, half_w, half_h, slanted, integer_disparity)
        geometry = {} if k == 0 else random_geometry(rng, shape, height, width)
        photo = int(rng.integers(len(photos)))
        ph, pw = photos[photo].shape[:2]
        texture = (rng.uniform(0.4, 1.5), rng.uniform(0.0, 2 * np.pi), rng.uniform(0, pw), rng.uniform(0, ph))
        tint = rng.uniform(0.6, 1.2, size=3)
        scene_layers.append(Layer(plane, shape, geometry, photo, texture, tint))
    gain = rng.uniform(0.8, 1.2)
    gains = np.stack([gain * rng.uniform(0.97, 1.03, size=3), gain * rng.uniform(0.9, 1.1) * rng.uniform(0.97, 1.03, size=3)])
    return Scene(height, width, scene_layers, gains, rng.uniform(-10.0, 10.0, size=2), rng.uniform(0.5, 3.0, size=2))


def render(scene, right):
    """Z-buffers the layers in one view: (RGB float HxWx3, left disparity of the visible point,
    index of the visible layer)."""
    photos = load_photos()
    ys, xs = np.mgrid[0:scene.height, 0:scene.width].astype(np.float64)
    best = np.full(xs.shape, -np.inf)
    index = np.zeros(xs.shape, dtype=np.int16)
    rgb = np.zeros(xs.shape + (3,))
    for k, layer in enumerate(scene.layers):
        x_left = layer.left_abscissa(xs, ys) if right else xs
        d = layer.disparity(x_left, ys)
        wins = layer.covers(x_left, ys) & (d >= best)  # later layers win ties
        best[wins] = d[wins]
        index[wins] = k
        rgb[wins] = layer.colour(x_left[wins], ys[wins], photos)
    return rgb, best, index


def occlusion(scene, disparity, index):
    """Left pixels whose surface point the right view does not see at x_r = x - d: out of the
    frame, or behind another layer there (nearer, or as near and later)."""
    ys, xs = np.mgrid[0:scene.height, 0:scene.width].astype(np.float64)
    x_right = xs - disparity
    occluded = x_right < 0
    for k, layer in enumerate(scene.layers):
        x_left = layer.left_abscissa(x_right, ys)
        d = layer.disparity(x_left, ys)
        in_front = (d > disparity) | ((d == disparity) & (k > index))
        occluded |= (index != k) & layer.covers(x_left, ys) & in_front
    return occluded


def photometric(rgb, scene, view, noise):
    """Gain, bias and Gaussian noise of one view, then rounding to uint8."""
    if view is not None:
        rgb = rgb * scene.gains[view] + scene.biases[view] + noise * scene.noise_sigma[view]
    return np.clip(np.round(rgb), 0, 255).astype(np.uint8)


def generate(seed, height, width, max_disparity, layers=None, slanted=True, integer_disparity=False,
             photometric_effects=True):
    """One synthetic rectified pair.

    Returns dict(left, right: HxWx3 uint8 RGB; disparity: HxW float32, left view, pixels, > 0;
    occlusion: HxW bool, left pixels the right view does not see; layer_left, layer_right: HxW
    int16, the visible layer per pixel; scene: the Scene, for checks).
    layers: how many layers above the background (default: 3 to 8 from the seed).
    slanted=False gives fronto-parallel layers; integer_disparity also rounds their disparities.
    photometric_effects=False renders the plain textures (no gain, bias or noise) of the same scene.
    """
    rng = np.random.default_rng(seed)
    scene = random_scene(rng, height, width, max_disparity, layers, slanted, integer_disparity)
    noise = rng.normal(size=(2, height, width, 3))
    left_rgb, disparity, layer_left = render(scene, right=False)
    right_rgb, _, layer_right = render(scene, right=True)
    views = (0, 1) if photometric_effects else (None, None)
    return dict(left=photometric(left_rgb, scene, views[0], noise[0]),
                right=photometric(right_rgb, scene, views[1], noise[1]),
                disparity=disparity.astype(np.float32),
                occlusion=occlusion(scene, disparity, layer_left),
                layer_left=layer_left, layer_right=layer_right, scene=scene)


def write_pfm(path, disparity):
    """Middlebury PFM: "Pf", little endian (scale -1), rows bottom to top."""
    h, w = disparity.shape
    with open(path, "wb") as f:
        f.write(f"Pf\n{w} {h}\n-1\n".encode("ascii"))
        f.write(np.ascontiguousarray(disparity[::-1], dtype="<f4").tobytes())


def write_sample(directory, sample):
    os.makedirs(directory, exist_ok=True)
    for name, image in (("im0.png", sample["left"]), ("im1.png", sample["right"])):
        if not cv2.imwrite(os.path.join(directory, name), image[:, :, ::-1]):
            raise OSError(f"cannot write {os.path.join(directory, name)}")
    write_pfm(os.path.join(directory, "disp0GT.pfm"), sample["disparity"])
    mask = np.where(sample["occlusion"], 128, 255).astype(np.uint8)
    if not cv2.imwrite(os.path.join(directory, "mask0nocc.png"), mask):
        raise OSError(f"cannot write {os.path.join(directory, 'mask0nocc.png')}")


def parse_size(text):
    try:
        h, w = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"size must be HxW, e.g. 384x512; got '{text}'") from None
    if h < 2 or w < 2:
        raise argparse.ArgumentTypeError(f"size must be at least 2x2; got '{text}'")
    return h, w


def main(argv=None):
    parser = argparse.ArgumentParser(description="Write synthetic stereo pairs in a MiddEval3-like layout.")
    parser.add_argument("--out", required=True, help="directory that receives one folder per pair")
    parser.add_argument("--count", type=int, default=1, help="how many pairs")
    parser.add_argument("--seed", type=int, default=0, help="pair i uses seed + i")
    parser.add_argument("--size", type=parse_size, default=(384, 512), help="HxW (default 384x512)")
    parser.add_argument("--max-disparity", type=float, default=None, help="default: a quarter of the width")
    args = parser.parse_args(argv)
    h, w = args.size
    max_disparity = args.max_disparity if args.max_disparity is not None else w / 4.0
    for i in range(args.count):
        seed = args.seed + i
        write_sample(os.path.join(args.out, f"seed{seed:06d}"), generate(seed, h, w, max_disparity))


if __name__ == "__main__":
    main()
