"""The ray-traced view (GenCone.core.render), judged by closed forms: an orthographic view of a
cylinder covers exactly the pixels whose centres fall inside its outline, each shaded with
Lambert and Blinn-Phong on the cylinder's own normal at that pixel; a thin cylinder in front of
the light darkens exactly the band of a second one it hides from it; the PNG decodes back."""

import math
import struct
import zlib

import numpy as np
import pytest

from GenCone.core.bspline import Nurbs
from GenCone.core.cone import ConeSpec, Section
from GenCone.core.errors import InputError
from GenCone.core.path import Path, nurbs_line
from GenCone.core import render

W = math.sqrt(0.5)


def circle(radius, centre=(0.0, 0.0)):
    sq = np.array([[1, 0], [1, 1], [0, 1], [-1, 1], [-1, 0], [-1, -1], [0, -1], [1, -1], [1, 0]], float)
    knots = np.array([0, 0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 4], float) * np.pi / 2
    return Nurbs(2, knots, np.c_[radius * sq + centre, np.zeros(9)], [1, W, 1, W, 1, W, 1, W, 1])


def cylinder(radius, x=0.0):
    return ConeSpec(Path([nurbs_line([x, 0, 0], [x, 0, 10])]), Section.from_curves([circle(radius)]))


def side_view(size=100, extent=20.0):
    # looking along -y from y = 30 at the middle of the cylinders, up +z: +x is on the left
    return render.Camera((0.0, 30.0, 5.0), (0.0, -1.0, 0.0), (0.0, 0.0, 1.0), True, extent, (size, size))


def test_a_cylinder_seen_side_on_is_its_outline_shaded_by_its_normals():
    camera = side_view()
    image, depth = render.render([cylinder(2.0)], camera, light=(0.0, -1.0, 0.0))
    x = -((np.arange(100) + 0.5) / 100 - 0.5) * 20.0
    z = 5.0 + (0.5 - (np.arange(100) + 0.5) / 100) * 20.0
    gx, gz = np.meshgrid(x, z)
    inside = (np.abs(gx) < 2.0) & (gz > 0) & (gz < 10)
    assert np.array_equal(np.isfinite(depth), inside) and inside.sum() == 1000
    lam = np.sqrt(1 - (gx[inside] / 2.0) ** 2)  # the normal's share toward the viewer and the light
    want = np.clip(np.array(render.COLOR)[None, :] * (render.AMBIENT + render.DIFFUSE * lam)[:, None]
                   + render.SPECULAR * lam[:, None] ** render.SHININESS, 0, 1)
    assert np.max(np.abs(image[inside] - want)) < 1e-9
    assert np.max(np.abs(depth[inside] - (30.0 - 2.0 * lam))) < 1e-9
    assert np.all(image[~inside] == 1.0)


def test_shadows_darken_exactly_the_band_the_front_cylinder_hides_from_the_light():
    specs = [cylinder(1.5), cylinder(2.0, x=-6.0)]
    camera = side_view()
    light = (-1.0, 0.0, 0.0)  # travelling toward -x: cylinder 1 stands between it and cylinder 2
    lit, _ = render.render(specs, camera, light=light)
    shaded, depth = render.render(specs, camera, light=light, shadows=True)
    x = -((np.arange(100) + 0.5) / 100 - 0.5) * 20.0
    z = 5.0 + (0.5 - (np.arange(100) + 0.5) / 100) * 20.0
    gx, gz = np.meshgrid(x, z)
    on_second = (np.abs(gx + 6.0) < 2.0) & (gz > 0) & (gz < 10)
    y = np.sqrt(np.clip(4.0 - (gx + 6.0) ** 2, 0, None))  # the point seen: on the viewer's side
    facing_light = gx + 6.0 > 0
    band = on_second & facing_light & (y < 1.5 - 1e-6)
    clear = on_second & facing_light & (y > 1.5 + 1e-6)
    ambient = np.array(render.COLOR) * render.AMBIENT
    assert band.sum() > 50 and clear.sum() > 50
    assert np.max(np.abs(shaded[band] - ambient)) < 1e-9
    assert np.array_equal(shaded[clear], lit[clear]) and np.all(lit[band].sum(axis=1) > ambient.sum() + 0.05)


def test_a_perspective_camera_sees_nearer_things_larger():
    far = render.Camera((0.0, 60.0, 5.0), (0.0, -1.0, 0.0), (0.0, 0.0, 1.0), False, math.radians(30), (120, 120))
    near = render.Camera((0.0, 30.0, 5.0), (0.0, -1.0, 0.0), (0.0, 0.0, 1.0), False, math.radians(30), (120, 120))
    a = np.isfinite(render.render([cylinder(2.0)], far)[1]).sum()
    b = np.isfinite(render.render([cylinder(2.0)], near)[1]).sum()
    assert 2.5 * a < b  # about (60 / 30)^2 = 4 times, less the silhouette's own perspective


def test_the_png_decodes_to_the_image():
    image = np.random.default_rng(0).uniform(size=(7, 5, 3))
    import tempfile, os

    path = os.path.join(tempfile.mkdtemp(), "x.png")
    render.write_png(path, image)
    with open(path, "rb") as f:
        data = f.read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    w, h = struct.unpack(">II", data[16:24])
    start = data.index(b"IDAT") + 4
    size = struct.unpack(">I", data[start - 8:start - 4])[0]
    raw = zlib.decompress(data[start:start + size])
    rows = np.frombuffer(raw, np.uint8).reshape(h, 1 + 3 * w)
    assert (w, h) == (5, 7) and np.all(rows[:, 0] == 0)
    assert np.array_equal(rows[:, 1:].reshape(h, w, 3), np.round(image * 255).astype(np.uint8))


def test_bad_cameras_and_lights_are_refused_by_name():
    with pytest.raises(InputError, match="positive width and height"):
        render.Camera((0, 0, 0), (0, 0, -1), (0, 1, 0), True, 10.0, (0, 10)).rays()
    with pytest.raises(InputError, match="up vector runs along"):
        render.Camera((0, 0, 0), (0, 0, -1), (0, 0, 1), True, 10.0, (10, 10)).rays()
    with pytest.raises(InputError, match="extent"):
        render.Camera((0, 0, 0), (0, 0, -1), (0, 1, 0), False, 4.0, (10, 10)).rays()
    with pytest.raises(InputError, match="light's direction"):
        render.render([cylinder(1.0)], side_view(10), light=(0, 0, 0))
    with pytest.raises(InputError, match="one colour per cone"):
        render.render([cylinder(1.0)], side_view(10), colors=[(1, 0, 0), (0, 1, 0)])
