"""A ray-traced view of exact generalized cones (thesis V's use of the intersection): one ray per
pixel from a camera, the nearest hit over every cone (:func:`GenCone.core.raycast.intersect`),
shaded with the exact cone's normal there: Lambert plus a Blinn-Phong highlight, and optional
shadows (a second ray from each hit toward the light). Pure numpy; the PNG is written with zlib.
"""

import struct
import zlib
from dataclasses import dataclass
from typing import Tuple

import numpy as np

from .errors import InputError
from .raycast import intersect

#: the shading: ambient share, diffuse share, highlight share and its exponent
AMBIENT, DIFFUSE, SPECULAR, SHININESS = 0.18, 0.72, 0.35, 40.0
#: GenCone's own colour (the tree icon's blue) for cones without one
COLOR = (0.35, 0.6, 0.85)


@dataclass
class Camera:
    """A camera as FreeCAD's 3D view has one: ``position`` and the unit view ``direction``,
    ``up`` (made square to it), ``orthographic`` with ``extent`` the view's height in mm, or
    perspective with ``extent`` its vertical opening angle in radians; ``size`` (width, height)
    in pixels. The view's extent is its height when the image is wider than tall, else its
    width (Coin's ADJUST_CAMERA mapping)."""

    position: Tuple[float, float, float]
    direction: Tuple[float, float, float]
    up: Tuple[float, float, float]
    orthographic: bool
    extent: float
    size: Tuple[int, int]

    def rays(self):
        """Origins and unit directions of one ray per pixel, (h * w, 3) each, row by row from
        the top left, through the pixels' centres."""
        w, h = (int(x) for x in self.size)
        if w <= 0 or h <= 0:
            raise InputError("the rendered image needs a positive width and height (got %r)" % (self.size,))
        if not np.isfinite(self.extent) or self.extent <= 0 or (not self.orthographic and self.extent >= np.pi):
            raise InputError("the camera's extent must be a positive height (orthographic) or an angle below 180 "
                             "degrees (perspective), got %r" % self.extent)
        d = np.asarray(self.direction, float)
        d = d / np.linalg.norm(d)
        up = np.asarray(self.up, float)
        up = up - (up @ d) * d
        if np.linalg.norm(up) < 1e-12:
            raise InputError("the camera's up vector runs along its view direction")
        up /= np.linalg.norm(up)
        right = np.cross(d, up)
        aspect = w / h
        if self.orthographic:
            height = self.extent if aspect >= 1 else self.extent / aspect
        else:
            height = 2.0 * np.tan(0.5 * self.extent) * (1.0 if aspect >= 1 else 1.0 / aspect)
        width = height * aspect
        x = ((np.arange(w) + 0.5) / w - 0.5) * width
        y = (0.5 - (np.arange(h) + 0.5) / h) * height
        gx, gy = np.meshgrid(x, y)
        offsets = gx.reshape(-1, 1) * right + gy.reshape(-1, 1) * up
        position = np.asarray(self.position, float)
        if self.orthographic:
            return position + offsets, np.tile(d, (w * h, 1))
        rays = d + offsets
        return np.tile(position, (w * h, 1)), rays / np.linalg.norm(rays, axis=1)[:, None]


def nearest_hits(specs, origins, directions):
    """For each ray the nearest hit over all ``specs``: (distance (n,) with inf for none, the
    point (n, 3), the normal (n, 3), the spec's index (n,) with -1 for none)."""
    n = len(origins)
    best = np.full(n, np.inf)
    point, normal = np.zeros((n, 3)), np.zeros((n, 3))
    owner = np.full(n, -1)
    for index, spec in enumerate(specs):
        # a ConeSpec, or anything with its own intersect (a branched cone's raycast.Union)
        hits = spec.intersect(origins, directions) if hasattr(spec, "intersect") else intersect(spec, origins, directions)
        # the first hit of each ray (sorted by ray, then distance)
        first = np.r_[True, np.diff(hits.ray) != 0] if len(hits.ray) else np.zeros(0, bool)
        ray, dist = hits.ray[first], hits.distance[first]
        closer = dist < best[ray]
        ray = ray[closer]
        best[ray] = dist[closer]
        point[ray] = hits.point[first][closer]
        normal[ray] = hits.normal[first][closer]
        owner[ray] = index
    return best, point, normal, owner


def render(specs, camera, light=None, shadows=False, colors=None, background=(1.0, 1.0, 1.0)):
    """The image (h, w, 3) in [0, 1] of the exact cones of ``specs`` seen by ``camera``: each
    pixel's nearest hit shaded by ``light`` (the direction light travels; None: from over the
    viewer's left shoulder), ``colors`` one (r, g, b) per spec (None: COLOR), with ``shadows``
    a ray from each hit toward the light. Also returns the depth (h, w), inf where no cone is."""
    w, h = (int(x) for x in camera.size)
    origins, directions = camera.rays()
    view = np.asarray(camera.direction, float)
    view /= np.linalg.norm(view)
    if light is None:
        up = np.asarray(camera.up, float)
        up = up - (up @ view) * view
        up /= np.linalg.norm(up)
        left = -np.cross(view, up)
        light = view - 0.5 * up + 0.6 * left
    light = np.asarray(light, float)
    if not np.all(np.isfinite(light)) or np.linalg.norm(light) == 0:
        raise InputError("the light's direction must be a non-zero vector, got %r" % (light,))
    light = light / np.linalg.norm(light)
    colors = np.array([COLOR] * len(specs) if colors is None else colors, dtype=float).reshape(-1, 3)
    if len(colors) != len(specs):
        raise InputError("give one colour per cone (%d cones, %d colours)" % (len(specs), len(colors)))
    depth, point, normal, owner = nearest_hits(specs, origins, directions)
    image = np.tile(np.asarray(background, float), (w * h, 1))
    hit = owner >= 0
    if np.any(hit):
        n = normal[hit]
        facing = np.einsum("mi,mi->m", n, directions[hit])
        n[facing > 0] *= -1.0  # an inside seen through an open end: lit as the side facing the eye
        to_light = -light
        diffuse = np.clip(n @ to_light, 0.0, None)
        halfway = to_light - directions[hit]
        halfway /= np.linalg.norm(halfway, axis=1)[:, None]
        specular = np.clip(np.einsum("mi,mi->m", n, halfway), 0.0, None) ** SHININESS * (diffuse > 0)
        if shadows:
            lit_rays = point[hit] + 1e-6 * max(1.0, float(np.max(np.abs(point[hit])))) * n
            blocked = nearest_hits(specs, lit_rays, np.tile(to_light, (len(lit_rays), 1)))[0]
            dark = np.isfinite(blocked)
            diffuse[dark] = 0.0
            specular[dark] = 0.0
        base = colors[owner[hit]]
        image[hit] = np.clip(base * (AMBIENT + DIFFUSE * diffuse)[:, None] + SPECULAR * specular[:, None], 0.0, 1.0)
    return image.reshape(h, w, 3), depth.reshape(h, w)


def write_png(path, image):
    """Write an (h, w, 3) image in [0, 1] as an 8-bit RGB PNG."""
    data = np.clip(np.round(np.asarray(image, float) * 255.0), 0, 255).astype(np.uint8)
    if data.ndim != 3 or data.shape[2] != 3:
        raise InputError("an image to write is (height, width, 3), got %s" % (data.shape,))
    h, w, _ = data.shape
    raw = b"".join(b"\x00" + data[row].tobytes() for row in range(h))

    def chunk(kind, payload):
        return struct.pack(">I", len(payload)) + kind + payload + struct.pack(">I", zlib.crc32(kind + payload) & 0xFFFFFFFF)

    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
                + chunk(b"IDAT", zlib.compress(raw, 6)) + chunk(b"IEND", b""))
