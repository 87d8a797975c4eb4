"""Quaternions for frames and orientations (thesis VI).

A quaternion is an array [..., 4] = (w, x, y, z). Unit quaternions rotate vectors by
q [0, v] q^-1 (thesis VI.2). The frame -> quaternion conversion (thesis VI.4) is derived here
from the rotation matrix rather than copied (the printed component formulas are garbled): the
largest of the four quantities 1 + trace, 1 + 2 R_xx - trace, ... is used as the pivot, so the
division is always by a number >= 1/2 (the degenerate branches of VI.4, q_w = 0 and so on, are
the cases where another pivot wins).
"""

import numpy as np

from .errors import InputError
from .linalg import cross, norm


def multiply(a, b):
    """Hamilton product a b (thesis VI.1): [w1 w2 - v1.v2, w1 v2 + w2 v1 + v1 x v2]."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    w1, v1 = a[..., :1], a[..., 1:]
    w2, v2 = b[..., :1], b[..., 1:]
    w = w1 * w2 - np.sum(v1 * v2, axis=-1, keepdims=True)
    v = w1 * v2 + w2 * v1 + cross(v1, v2)
    return np.concatenate([w, v], axis=-1)


def multiply_one(a, b):
    """:func:`multiply` of one pair given as sequences of four floats, in plain Python: a running
    product (the RMF's nodes) calls it once a step, where it takes 0.5 us on lists of floats
    and :func:`multiply` 11 us on arrays of four (measured on 2000 steps)."""
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return [w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
            w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2]


def conjugate(q):
    q = np.asarray(q, dtype=float)
    return np.concatenate([q[..., :1], -q[..., 1:]], axis=-1)


def normalize(q):
    q = np.asarray(q, dtype=float)
    return q / norm(q, keepdims=True)


def from_axis_angle(axis, angle):
    """The rotation of ``angle`` radians about unit ``axis``: [cos(a/2), sin(a/2) axis]."""
    axis = np.asarray(axis, dtype=float)
    angle = np.asarray(angle, dtype=float)[..., None]
    axis = axis / np.linalg.norm(axis, axis=-1, keepdims=True)
    return np.concatenate([np.cos(angle / 2), np.sin(angle / 2) * axis], axis=-1)


def rotate(q, v):
    """q [0, v] q^-1 for unit q (vectorised, the expanded form of the sandwich product)."""
    q = np.asarray(q, dtype=float)
    v = np.asarray(v, dtype=float)
    w, u = q[..., :1], q[..., 1:]
    t = 2.0 * cross(u, v)
    return v + w * t + cross(u, t)


def to_matrix(q):
    """Rotation matrix (..., 3, 3) of unit quaternions; its columns are the rotated axes."""
    q = normalize(q)
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    m = np.empty(q.shape[:-1] + (3, 3))
    m[..., 0, 0] = 1 - 2 * (y * y + z * z)
    m[..., 0, 1] = 2 * (x * y - w * z)
    m[..., 0, 2] = 2 * (x * z + w * y)
    m[..., 1, 0] = 2 * (x * y + w * z)
    m[..., 1, 1] = 1 - 2 * (x * x + z * z)
    m[..., 1, 2] = 2 * (y * z - w * x)
    m[..., 2, 0] = 2 * (x * z - w * y)
    m[..., 2, 1] = 2 * (y * z + w * x)
    m[..., 2, 2] = 1 - 2 * (x * x + y * y)
    return m


def from_matrix(m):
    """Unit quaternion (w >= 0) of rotation matrices (..., 3, 3), robust in every branch.

    From R = to_matrix(q): 1 + tr = 4 w^2, 1 + 2 R_xx - tr = 4 x^2 (same for y, z), and the
    off-diagonal sums and differences give the products 4 wx, 4 xy, ... The component with the
    largest square is computed from its square root and the others from the products.
    """
    m = np.asarray(m, dtype=float)
    tr = m[..., 0, 0] + m[..., 1, 1] + m[..., 2, 2]
    squares = np.stack([1 + tr, 1 + 2 * m[..., 0, 0] - tr, 1 + 2 * m[..., 1, 1] - tr, 1 + 2 * m[..., 2, 2] - tr], -1)
    pivot = np.argmax(squares, axis=-1)
    wx = m[..., 2, 1] - m[..., 1, 2]
    wy = m[..., 0, 2] - m[..., 2, 0]
    wz = m[..., 1, 0] - m[..., 0, 1]
    xy = m[..., 0, 1] + m[..., 1, 0]
    xz = m[..., 0, 2] + m[..., 2, 0]
    yz = m[..., 1, 2] + m[..., 2, 1]
    big = np.sqrt(np.take_along_axis(squares, pivot[..., None], -1)[..., 0])  # 2 |component|
    q = np.empty(m.shape[:-2] + (4,))
    # each row: the four components times 4 * (pivot component), given the pivot
    table = [
        (squares[..., 0], wx, wy, wz),
        (wx, squares[..., 1], xy, xz),
        (wy, xy, squares[..., 2], yz),
        (wz, xz, yz, squares[..., 3]),
    ]
    for k in range(4):
        sel = pivot == k
        if np.any(sel):
            q[sel] = np.stack([c[sel] for c in table[k]], -1) / (2.0 * big[sel])[..., None]
    q = normalize(q)
    return np.where(q[..., :1] < 0, -q, q)


def align_signs(q):
    """Flip quaternions along an array so neighbours are in the same hemisphere (q ~ -q)."""
    q = np.array(q, dtype=float, copy=True)
    for i in range(1, len(q)):
        if np.dot(q[i], q[i - 1]) < 0:
            q[i] = -q[i]
    return q


def slerp(q1, q2, u):
    """Spherical linear interpolation of unit quaternions (thesis VI.3, with u and theta in their
    right places): sin((1-u) theta)/sin theta q1 + sin(u theta)/sin theta q2, the short way."""
    q1 = normalize(q1)
    q2 = normalize(q2)
    dot = np.sum(q1 * q2, axis=-1, keepdims=True)
    q2 = np.where(dot < 0, -q2, q2)
    return slerpg(q1, q2, u, check=False)


def slerpg(q1, q2, u, check=True):
    """slerp for non-unit quaternions (or vectors): the direction moves along the great arc and
    the norm varies monotonically from |q1| to |q2| (thesis VI.3, III.2.3.2.1).

    The norm is monotone only while the angle theta between q1 and q2 is below pi/2 (thesis
    VI.3); with ``check`` a larger angle raises :class:`InputError`.
    """
    q1 = np.asarray(q1, dtype=float)
    q2 = np.asarray(q2, dtype=float)
    u = np.asarray(u, dtype=float)[..., None]
    n1 = norm(q1, keepdims=True)
    n2 = norm(q2, keepdims=True)
    cos = np.clip(np.sum(q1 * q2, axis=-1, keepdims=True) / np.maximum(n1 * n2, 1e-300), -1.0, 1.0)
    theta = np.arccos(cos)
    if check and np.any(theta >= np.pi / 2):
        raise InputError(
            "slerpg needs the two vectors less than 90 degrees apart (thesis VI.3: beyond, the "
            "interpolated norm is no longer monotone); got %.4g degrees" % np.degrees(theta.max())
        )
    small = theta < 1e-9
    sin = np.where(small, 1.0, np.sin(theta))
    a = np.where(small, 1.0 - u, np.sin((1.0 - u) * theta) / sin)
    b = np.where(small, u, np.sin(u * theta) / sin)
    return a * q1 + b * q2


def to_angles_nbt(q):
    """Degrees (about N, about B, about TG) of q = R_B . R_N . R_TG (N, B, TG = x, y, z).

    The inverse of the keyframe convention of :class:`GenCone.core.laws.OrientationLaw`:
    R = Ry(b) Rx(n) Rz(t) has R[1, 2] = -sin n, R[0, 2] / R[2, 2] = tan b, R[1, 0] / R[1, 1] = tan t.
    """
    m = to_matrix(q)
    n = np.arcsin(np.clip(-m[..., 1, 2], -1.0, 1.0))
    b = np.arctan2(m[..., 0, 2], m[..., 2, 2])
    t = np.arctan2(m[..., 1, 0], m[..., 1, 1])
    return np.degrees(np.stack([n, b, t], axis=-1))
