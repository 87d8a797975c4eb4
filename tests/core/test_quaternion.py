"""Quaternions (GenCone.core.quaternion; thesis VI) and orientation keyframes (laws.OrientationLaw).

Truths: a rotation matrix -> quaternion -> matrix round trip is the identity in every branch of
the conversion (including the thesis' degenerate ones: half turns, q_w = 0); the Hamilton
product composes rotations and its scalar form agrees with its array form; slerp stays on the
unit sphere and ends at its ends; slerpg moves the norm monotonically while the angle is below
90 degrees and refuses otherwise.
"""

import math

import numpy as np
import pytest

from GenCone.core import quaternion as quat
from GenCone.core.errors import InputError, ProfileError
from GenCone.core.laws import OrientationLaw


def random_rotations(rng, n):
    q = quat.normalize(rng.normal(size=(n, 4)))
    return quat.to_matrix(q)


@pytest.mark.parametrize("seed", range(5))
def test_matrix_quaternion_round_trip(seed):
    rng = np.random.default_rng(seed)
    m = random_rotations(rng, 200)
    q = quat.from_matrix(m)
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-15)
    np.testing.assert_allclose(quat.to_matrix(q), m, atol=1e-14)
    assert np.all(q[:, 0] >= 0)


@pytest.mark.parametrize("axis", [(1, 0, 0), (0, 1, 0), (0, 0, 1), (1, 1, 0), (1, -2, 3), (0, 1, 1)])
def test_half_turns_and_degenerate_branches(axis):
    """Half turns (trace -1: the thesis' q_w = 0 branch and its sub-branches) and the identity."""
    for angle in (math.pi, math.pi - 1e-9, 1e-12, 0.0):
        q = quat.from_axis_angle(np.array(axis, float), angle)
        m = quat.to_matrix(q)
        back = quat.from_matrix(m)
        np.testing.assert_allclose(quat.to_matrix(back), m, atol=1e-14)
        assert abs(abs(back @ q) - 1) < 1e-12  # same rotation up to the sign of q


@pytest.mark.parametrize("seed", range(3))
def test_scalar_product_agrees_with_the_array_product(seed):
    """multiply_one (plain Python, for running products) is multiply on one pair, also for
    non-unit quaternions; the two sum in other orders, so they agree to rounding."""
    rng = np.random.default_rng(seed)
    a, b = rng.normal(size=(100, 4)), rng.normal(size=(100, 4))
    one = np.array([quat.multiply_one(x, y) for x, y in zip(a.tolist(), b.tolist())])
    np.testing.assert_allclose(one, quat.multiply(a, b), rtol=0, atol=1e-14)
    assert quat.multiply_one([1.0, 0.0, 0.0, 0.0], b[0].tolist()) == b[0].tolist()


def test_product_composes_rotations_and_rotate_matches_the_matrix():
    rng = np.random.default_rng(7)
    a, b = quat.normalize(rng.normal(size=(50, 4))), quat.normalize(rng.normal(size=(50, 4)))
    np.testing.assert_allclose(quat.to_matrix(quat.multiply(a, b)), quat.to_matrix(a) @ quat.to_matrix(b), atol=1e-14)
    v = rng.normal(size=(50, 3))
    np.testing.assert_allclose(quat.rotate(a, v), np.einsum("mij,mj->mi", quat.to_matrix(a), v), atol=1e-14)
    # thesis VI.2: q [0, v] q^-1 with q^-1 = [w, -v]
    pure = np.c_[np.zeros(50), v]
    sandwich = quat.multiply(quat.multiply(a, pure), quat.conjugate(a))
    np.testing.assert_allclose(sandwich[:, 1:], quat.rotate(a, v), atol=1e-13)
    np.testing.assert_allclose(sandwich[:, 0], 0.0, atol=1e-13)


def test_axis_angle_rotates_by_the_angle():
    q = quat.from_axis_angle(np.array([0.0, 0.0, 1.0]), math.pi / 2)
    np.testing.assert_allclose(quat.rotate(q, np.array([1.0, 0.0, 0.0])), [0, 1, 0], atol=1e-15)


def test_slerp_endpoints_norm_and_constant_speed():
    rng = np.random.default_rng(3)
    q1, q2 = quat.normalize(rng.normal(size=4)), quat.normalize(rng.normal(size=4))
    u = np.linspace(0, 1, 101)
    path = quat.slerp(np.broadcast_to(q1, (101, 4)), np.broadcast_to(q2, (101, 4)), u)
    np.testing.assert_allclose(np.linalg.norm(path, axis=1), 1.0, atol=1e-14)
    assert abs(abs(path[0] @ q1) - 1) < 1e-14 and abs(abs(path[-1] @ q2) - 1) < 1e-14
    steps = np.arccos(np.clip(np.sum(path[1:] * path[:-1], axis=1), -1, 1))
    np.testing.assert_allclose(steps, steps.mean(), atol=1e-9)  # uniform angular speed
    assert steps.sum() <= math.pi / 2 + 1e-12  # the short way on the double cover


def test_slerpg_norm_is_monotone_below_90_degrees():
    a = np.array([3.0, 0.0, 0.0])
    b = 1.5 * np.array([math.cos(1.2), math.sin(1.2), 0.0])  # 69 degrees apart
    u = np.linspace(0, 1, 201)
    path = quat.slerpg(np.broadcast_to(a, (201, 3)), np.broadcast_to(b, (201, 3)), u)
    np.testing.assert_allclose(path[0], a, atol=1e-15)
    np.testing.assert_allclose(path[-1], b, atol=1e-14)
    norms = np.linalg.norm(path, axis=1)
    assert np.all(np.diff(norms) < 0)
    # the direction moves in the plane of a and b, monotonically in angle
    angles = np.arctan2(path[:, 1], path[:, 0])
    assert np.all(np.diff(angles) > 0)


def test_slerpg_refuses_90_degrees_or_more():
    with pytest.raises(InputError, match="less than 90 degrees"):
        quat.slerpg(np.array([1.0, 0, 0]), np.array([0.0, 2.0, 0]), np.array([0.5]))


def test_angles_nbt_round_trip():
    """to_angles_nbt inverts the keyframe convention R_B . R_N . R_TG."""
    rng = np.random.default_rng(11)
    for _ in range(50):
        n, b, t = rng.uniform(-85, 85), rng.uniform(-85, 85), rng.uniform(-180, 180)
        law = OrientationLaw([(0.0, n, b, t)])
        np.testing.assert_allclose(quat.to_angles_nbt(law.q[0]), [n, b, t], atol=1e-9)


def test_orientation_keys_are_hit_and_interpolation_is_continuous():
    keys = [(0.0, 0, 0, 0), (0.3, 40, 0, 10), (0.7, 0, -30, 90), (1.0, 10, 10, 0)]
    law = OrientationLaw(keys)
    for x, n, b, t in keys:
        np.testing.assert_allclose(quat.to_angles_nbt(law.evaluate([x])[0]), [n, b, t], atol=1e-9)
    x = np.linspace(0, 1, 4001)
    q = law.evaluate(x)
    steps = np.arccos(np.clip(np.abs(np.sum(q[1:] * q[:-1], axis=1)), -1, 1))
    assert steps.max() < 2e-3  # no jump at the keys: each step turns by O(dx)
    assert law.breaks == (0.3, 0.7)


def test_orientation_key_given_as_quaternion():
    q = quat.from_axis_angle(np.array([1.0, 0, 0]), math.radians(20))
    law = OrientationLaw([(0.0, (1, 0, 0, 0)), (1.0, tuple(q))])
    np.testing.assert_allclose(quat.to_angles_nbt(law.evaluate([0.5])[0]), [10, 0, 0], atol=1e-9)


@pytest.mark.parametrize("keys, words", [
    ([(0.0, 90, 0, 0)], "tilts the section by 90"),
    ([(0.0, 0, -120, 0)], "below 90 degrees"),
    ([(0.5, 0, 0, 0), (0.4, 0, 0, 0)], "increasing x"),
    ([(1.5, 0, 0, 0)], "within 0..1"),
    ([(0.0, 0, 0)], "must be (x, degrees about N"),
    ([(0.0, float("nan"), 0, 0)], "finite"),
    ([], "at least one key"),
])
def test_bad_orientation_keys(keys, words):
    with pytest.raises(ProfileError) as info:
        OrientationLaw(keys)
    assert words in str(info.value)


def test_tilt_between_keys_is_checked():
    """Two keys each below 90 degrees whose slerp passes 90 degrees out of plane are refused
    at the abscissa where it happens."""
    law = OrientationLaw([(0.0, 81.7, -23.2, 18.9), (1.0, 16.7, 62.0, -127.6)])  # peaks at 94 degrees
    with pytest.raises(ProfileError, match="between its keys"):
        law.check()
