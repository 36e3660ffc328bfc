"""Synthetic rectified stereo pairs with exact disparity and occlusion masks.

A scene is a background plane plus layers (rectangles, ellipses, polygons), each lying on a
plane that is affine in disparity space, d(x, y) = a + b x + c y, in left-image pixel
coordinates (pixel centres at integers). Two kinds are drawn from the seed: shapes before a
background, and rooms (room_scene: wall, floor, ceiling, side walls, a table on legs, objects);
both get thin rods. Textures are textures.py's (every shipped image, and repetitive patterns),
often pulled towards their mean (weak texture) and shaded. Both views are rendered from the same
description by inverse mapping: a right pixel (x_r, y) meets layer k at the left abscissa
x_l = (x_r + a + c y) / (1 - b), the solution of x_r = x_l - d(x_l, y). Textures are sampled in
each layer's own (x_l, y) coordinates, so both views see the same surface point, and the
nearest layer (largest disparity; on a tie the later layer) wins per pixel.

The camera is modelled as real ones behave, each view on its own: a pixel integrates its
area (2x2 samples), the lens blurs and darkens the corners (vignetting), exposure and colour
balance differ (gain, gamma, bias), the sensor adds noise, and some views are JPEG-compressed.
Point-sampled, sharp, clean views would let the network rely on detail that real cameras blur
and compress away.

Everything random comes from numpy.random.default_rng(seed), drawn in a fixed order, so a seed
gives the same bytes on one machine (the texture list is what its packages ship); switching the
photometric effects (the camera above, and highlights that move between the views) off renders
the plain surfaces, point-sampled, and leaves the scene itself unchanged.

CLI: /usr/bin/python3 -m weights.train.synthetic --out DIR --count N --seed S --size HxW
writes DIR/seedNNNNNN/{im0.png, im1.png, disp0GT.pfm, mask0nocc.png}, a MiddEval3-like layout.
"""
import argparse
import os
from dataclasses import dataclass, field

import cv2
import numpy as np

from . import textures

SHAPES = ("rectangle", "ellipse", "polygon")
KINDS = ("layers", "room")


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
    photo: int              # index into textures.texture()
    texture: tuple          # (scale, angle, u0, v0): texture coordinates from (x_l, y)
    tint: np.ndarray = field(default_factory=lambda: np.ones(3))
    contrast: float = 1.0   # below 1: a weakly textured surface (the texture pulled to its mean)
    shading: tuple = (1.0, 0.0, 0.0)  # (s0, sx, sy): brightness s0 + sx x + sy y over the surface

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

    def colour(self, x, y):
        """The surface's RGB at left coordinates (x, y), float, unclipped."""
        scale, angle, u0, v0 = self.texture
        cos, sin = np.cos(angle), np.sin(angle)
        u = scale * (cos * x - sin * y) + u0
        v = scale * (sin * x + cos * y) + v0
        image, mean = textures.texture(self.photo), textures.texture_mean(self.photo)
        s0, sx, sy = self.shading
        brightness = (s0 + sx * x + sy * y)[..., None]
        return (mean + self.contrast * (bilinear(image, u, v) - mean)) * self.tint * brightness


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
    gammas: np.ndarray = field(default_factory=lambda: np.ones(2))  # (2,): left and right gamma
    speculars: np.ndarray = field(default_factory=lambda: np.zeros((0, 5)))  # (n, 5): x, y, sigma, peak, shift
    blurs: np.ndarray = field(default_factory=lambda: np.zeros(2))  # (2,): the lens's Gaussian sigma, px
    vignettes: np.ndarray = field(default_factory=lambda: np.zeros(2))  # (2,): brightness lost in the corners
    jpeg_qualities: np.ndarray = field(default_factory=lambda: np.zeros(2, dtype=int))  # (2,): 0 = not compressed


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


def random_surface(rng, plane, shape, geometry, height, width, weak):
    """A layer with a random texture, tint, contrast and shading; weak surfaces (walls, floors)
    get little texture more often than objects do."""
    photo = textures.random_texture(rng)
    ph, pw = textures.texture(photo).shape[:2]
    # Up to 2.5 texels a pixel: fine detail, as a downsampled photograph has, which the 2x2
    # area samples still resolve.
    texture = (rng.uniform(0.4, 2.5), rng.uniform(0.0, 2 * np.pi), rng.uniform(0, pw), rng.uniform(0, ph))
    tint = rng.uniform(0.6, 1.2, size=3)
    contrast = float(np.exp(rng.uniform(np.log(0.03), 0.0))) if rng.uniform() < (0.7 if weak else 0.2) else 1.0
    gx, gy = rng.uniform(-0.3, 0.3, size=2)  # brightness changes by at most 0.6 across the frame
    shading = (1.0 - gx / 2 - gy / 2, gx / max(width - 1, 1), gy / max(height - 1, 1))
    return Layer(plane, shape, geometry, photo, texture, tint, contrast, shading)


def thin_rods(rng, count, height, width, low, high):
    """Thin bars (cables, spokes, legs): rectangles 1 to 5 px across at random angles."""
    rods = []
    for _ in range(count):
        d = rng.uniform(low, high)
        cx, cy = rng.uniform(0, width - 1), rng.uniform(0, height - 1)
        geometry = dict(cx=cx, cy=cy, rx=rng.uniform(0.2, 0.8) * max(height, width), ry=rng.uniform(0.5, 2.5),
                        angle=rng.uniform(0.0, np.pi))
        slope = rng.uniform(-0.05, 0.05) * min(d - low, high - d) / max(width, 1)
        rods.append(random_surface(rng, (d - slope * cx, slope, 0.0), "rectangle", geometry, height, width, False))
    return rods


def box(x0, y0, x1, y1):
    return dict(vertices=np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], dtype=np.float64))


def layer_scene(rng, height, width, max_disparity, layers, slanted, integer_disparity):
    """A background plane and 3 to 8 shapes on planes of their own in front of it."""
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
        scene_layers.append(random_surface(rng, plane, shape, geometry, height, width, k == 0))
    return scene_layers


def room_scene(rng, height, width, max_disparity):
    """An indoor view: a back wall, a floor whose disparity grows towards the bottom, sometimes a
    ceiling, side walls and a table on legs, then objects and thin rods in front. Walls, floor
    and ceiling are large, slanted and often weakly textured, as in Middlebury's rooms."""
    low, high = 1.0, float(max_disparity)
    span = high - low
    reach = width - 1 + max_disparity  # the largest left abscissa either view samples
    wall_d = rng.uniform(low + 0.02 * span, low + 0.4 * span)
    wall_slant = rng.uniform(-1.0, 1.0, size=2) * min(wall_d - low, 0.1 * span) / np.array([reach, max(height, 1)])
    layers = [random_surface(rng, (wall_d - wall_slant[0] * reach / 2 - wall_slant[1] * (height - 1) / 2,
                                   wall_slant[0], wall_slant[1]), "background", {}, height, width, True)]
    wall_low = wall_d - abs(wall_slant[0]) * reach / 2 - abs(wall_slant[1]) * height / 2  # >= low
    # The floor: d = wall_low at the horizon row, growing to near_d at the bottom row.
    horizon = rng.uniform(-0.3, 0.8) * (height - 1)
    near_d = rng.uniform(wall_low + 0.3 * (high - wall_low), high)
    c = (near_d - wall_low) / max(height - 1 - horizon, 1.0)
    layers.append(random_surface(rng, (wall_low - c * horizon, 0.0, c), "polygon",
                                 box(-2.0, horizon, reach + 2.0, height + 1.0), height, width, True))
    if rng.uniform() < 0.3:  # a ceiling, the floor's mirror above a row near the top
        top = rng.uniform(0.0, 0.35) * (height - 1)
        c_top = rng.uniform(0.3, 1.0) * (high - wall_low) / (top + 1.0)
        layers.append(random_surface(rng, (wall_low + c_top * top, 0.0, -c_top), "polygon",
                                     box(-2.0, -1.0, reach + 2.0, top), height, width, True))
    for side in (-1, 1):  # side walls: disparity growing towards the frame's edge, slope <= 0.5
        if rng.uniform() < 0.4:
            edge = rng.uniform(0.1, 0.35) * reach
            slope = min(0.5, rng.uniform(0.2, 1.0) * (high - wall_low) / (edge + 2.0))
            start = edge if side < 0 else reach - edge
            plane = (wall_low + slope * start, -slope, 0.0) if side < 0 else (wall_low - slope * start, slope, 0.0)
            footprint = box(-2.0, -2.0, start, height + 1.0) if side < 0 else box(start, -2.0, reach + 2.0, height + 1.0)
            layers.append(random_surface(rng, plane, "polygon", footprint, height, width, True))
    if rng.uniform() < 0.5:  # a table: a top tilted like the floor, two legs under its front edge
        far = rng.uniform(wall_low + 0.2 * (high - wall_low), wall_low + 0.6 * (high - wall_low))
        y_far, depth = rng.uniform(0.1, 0.6) * (height - 1), rng.uniform(0.1, 0.3) * height
        c_table = rng.uniform(0.0, 1.0) * (high - far) / depth
        x_left, x_right = np.sort(rng.uniform(-0.1, 1.1, size=2) * (width - 1))
        inset = rng.uniform(0.0, 0.15) * (x_right - x_left)
        top = dict(vertices=np.array([[x_left + inset, y_far], [x_right - inset, y_far],
                                      [x_right, y_far + depth], [x_left, y_far + depth]]))
        layers.append(random_surface(rng, (far - c_table * y_far, 0.0, c_table), "polygon", top, height, width, False))
        front = far + c_table * depth
        for x in (x_left + 2, x_right - 2):
            leg = box(x - rng.uniform(0.7, 3.0), y_far + depth, x + rng.uniform(0.7, 3.0), height + 1.0)
            layers.append(random_surface(rng, (front, 0.0, 0.0), "polygon", leg, height, width, False))
    x0, y0 = reach / 2.0, (height - 1) / 2.0
    for _ in range(int(rng.integers(1, 5))):  # objects in the room
        centre = rng.uniform(wall_low + 0.1 * (high - wall_low), high - 0.05 * span)
        shape = SHAPES[int(rng.integers(len(SHAPES)))]
        plane = random_plane(rng, centre, min(centre - low, high - centre), x0, y0, reach / 2.0,
                             max(height - 1, 1) / 2.0, True, False)
        layers.append(random_surface(rng, plane, shape, random_geometry(rng, shape, height, width), height, width, False))
    return layers + thin_rods(rng, int(rng.integers(0, 4)), height, width, wall_low, high)


def random_scene(rng, height, width, max_disparity, layers=None, slanted=True, integer_disparity=False, kind=None):
    """kind: "layers" (shapes before a background), "room" (room_scene), or None: drawn from the
    seed, a room 60 % of the time (layers= and the fronto-parallel options ask for "layers")."""
    if integer_disparity and slanted:
        raise ValueError("integer_disparity needs slanted=False: a slanted plane has fractional disparities")
    if max_disparity < 2:
        raise ValueError(f"max_disparity must be at least 2, got {max_disparity}")
    drawn = KINDS[int(rng.uniform() < 0.6)]
    if kind is None:
        kind = "layers" if layers is not None or not slanted else drawn
    if kind == "layers":
        scene_layers = layer_scene(rng, height, width, max_disparity, layers, slanted, integer_disparity)
        scene_layers += thin_rods(rng, int(rng.integers(0, 3)), height, width, 1.0, float(max_disparity)) \
            if layers is None and slanted else []
    elif kind == "room":
        if layers is not None or not slanted:
            raise ValueError("a room's layers are its own: layers= and slanted=False need kind='layers'")
        scene_layers = room_scene(rng, height, width, max_disparity)
    else:
        raise ValueError(f"kind must be one of {', '.join(KINDS)}, got '{kind}'")
    # The views differ in exposure (gain, gamma), colour balance, bias and noise, and each sees
    # its own specular highlights: blobs whose left and right positions do not follow the surface.
    gain = rng.uniform(0.75, 1.25)
    gains = np.stack([gain * rng.uniform(0.94, 1.06, size=3),
                      gain * rng.uniform(0.85, 1.18) * rng.uniform(0.92, 1.08, size=3)])
    gammas = rng.uniform(0.85, 1.15, size=2)
    count = int(rng.choice(4, p=(0.5, 0.3, 0.15, 0.05)))
    speculars = np.stack([rng.uniform(0, width - 1, size=count), rng.uniform(0, height - 1, size=count),
                          rng.uniform(1.0, 0.06 * min(height, width) + 1.5, size=count),
                          rng.uniform(40.0, 160.0, size=count), rng.uniform(0.0, max_disparity, size=count)], axis=1)
    # The two lenses focus and shade differently; a third of the views are JPEG-compressed.
    blurs = rng.uniform(0.0, 1.2, size=2)
    vignettes = rng.uniform(0.0, 0.35, size=2)
    jpeg_qualities = np.where(rng.uniform(size=2) < 0.35, rng.integers(50, 96, size=2), 0)
    return Scene(height, width, scene_layers, gains, rng.uniform(-12.0, 12.0, size=2), rng.uniform(0.5, 3.0, size=2),
                 gammas, speculars, blurs, vignettes, jpeg_qualities)


def render(scene, right, samples=1):
    """Z-buffers the layers in one view: (RGB float HxWx3, left disparity of the visible point,
    index of the visible layer). The disparity and the layer are those at the pixel's centre; the
    colour is the mean over samples x samples points spread over the pixel's area (1: its centre)."""
    ys, xs = np.mgrid[0:scene.height, 0:scene.width].astype(np.float64)
    rgb, best, index = nearest_surface(scene, right, xs, ys, colour=samples == 1)
    if samples > 1:
        offsets = (np.arange(samples) + 0.5) / samples - 0.5
        rgb = sum(nearest_surface(scene, right, xs + dx, ys + dy)[0] for dy in offsets for dx in offsets)
        rgb /= samples * samples
    return rgb, best, index


def nearest_surface(scene, right, xs, ys, colour=True):
    """At the points (xs, ys) of one view: the colour (None unless asked for), the left disparity
    and the index of the nearest layer."""
    best = np.full(xs.shape, -np.inf)
    index = np.zeros(xs.shape, dtype=np.int16)
    rgb = np.zeros(xs.shape + (3,)) if colour else None
    for k, layer in enumerate(scene.layers):
        x_left = layer.left_abscissa(xs, ys) if right else xs
        d = layer.disparity(x_left, ys)
        wins = layer.covers(x_left, ys) & (d >= best)  # later layers win ties
        best[wins] = d[wins]
        index[wins] = k
        if colour:
            rgb[wins] = layer.colour(x_left[wins], ys[wins])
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
    """Lens blur, vignetting, gamma, gain, bias, specular highlights and Gaussian noise of one
    view, then rounding to uint8; view None renders the plain surfaces."""
    if view is not None:
        if scene.blurs[view] > 0:
            rgb = cv2.GaussianBlur(rgb, (0, 0), float(scene.blurs[view]), borderType=cv2.BORDER_REFLECT)
        rgb = rgb * vignetting(scene.height, scene.width, scene.vignettes[view])[..., None]
        rgb = 255.0 * (np.clip(rgb, 0.0, 255.0) / 255.0) ** scene.gammas[view]
        rgb = rgb * scene.gains[view] + scene.biases[view] + noise * scene.noise_sigma[view]
        ys, xs = np.mgrid[0:scene.height, 0:scene.width].astype(np.float64)
        for x, y, sigma, peak, shift in scene.speculars:
            x = x - shift if view == 1 else x
            rgb = rgb + (peak * np.exp(-((xs - x) ** 2 + (ys - y) ** 2) / (2 * sigma * sigma)))[..., None]
    return np.clip(np.round(rgb), 0, 255).astype(np.uint8)


def vignetting(height, width, strength):
    """Brightness falling off with the squared distance from the centre, by `strength` in the corners."""
    ys, xs = np.mgrid[0:height, 0:width].astype(np.float64)
    r2 = ((xs - (width - 1) / 2) ** 2 + (ys - (height - 1) / 2) ** 2) / (((width - 1) / 2) ** 2 + ((height - 1) / 2) ** 2)
    return 1.0 - strength * r2


def jpeg(image, quality):
    """The RGB uint8 image through a JPEG encoder and decoder at `quality` (0: unchanged)."""
    if not quality:
        return image
    ok, data = cv2.imencode(".jpg", image[:, :, ::-1], [cv2.IMWRITE_JPEG_QUALITY, int(quality)])
    if not ok:
        raise RuntimeError(f"OpenCV could not JPEG-encode a {image.shape} image at quality {quality}")
    return cv2.imdecode(data, cv2.IMREAD_COLOR)[:, :, ::-1]


def generate(seed, height, width, max_disparity, layers=None, slanted=True, integer_disparity=False,
             photometric_effects=True, kind=None):
    """One synthetic rectified pair.

    Returns dict(left, right: HxWx3 uint8 RGB; disparity: HxW float32, left view, pixels, > 0;
    occlusion: HxW bool, left pixels the right view does not see; layer_left, layer_right: HxW
    int16, the visible layer per pixel; scene: the Scene, for checks).
    layers: how many layers above the background (default: 3 to 8 from the seed).
    slanted=False gives fronto-parallel layers; integer_disparity also rounds their disparities.
    photometric_effects=False renders the plain surfaces of the same scene, one point a pixel (no
    area sampling, blur, vignetting, gamma, gain, bias, highlights, noise or JPEG). kind: see
    random_scene.
    """
    rng = np.random.default_rng(seed)
    scene = random_scene(rng, height, width, max_disparity, layers, slanted, integer_disparity, kind)
    noise = rng.normal(size=(2, height, width, 3))
    samples = 2 if photometric_effects else 1
    left_rgb, disparity, layer_left = render(scene, right=False, samples=samples)
    right_rgb, _, layer_right = render(scene, right=True, samples=samples)
    views = (0, 1) if photometric_effects else (None, None)
    qualities = scene.jpeg_qualities if photometric_effects else (0, 0)
    return dict(left=jpeg(photometric(left_rgb, scene, views[0], noise[0]), qualities[0]),
                right=jpeg(photometric(right_rgb, scene, views[1], noise[1]), qualities[1]),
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
