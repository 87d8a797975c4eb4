"""O(n) banded solvers (GenCone.core.linalg) against dense numpy.linalg.solve.

The interpolation systems of thesis Annexe 2 are tridiagonal (open curves, M'_0) and cyclic
tridiagonal (closed curves, M_F), strictly diagonally dominant; their odd-degree
generalisation is banded (cyclic when closed). The solvers must handle any trailing
right-hand-side shape, e.g. (n,), (n, 3) or (n, k, 3) pole tracks.
"""

import numpy as np
import pytest

from GenCone.core.linalg import (cross, solve_banded, solve_cyclic_banded, solve_cyclic_tridiagonal, solve_small,
                                 solve_tridiagonal)

RHS_SHAPES = [(), (3,), (4, 3)]


def dominant_bands(rng, n):
    """Random bands with |diag| > |lower| + |upper| (strict diagonal dominance), mixed signs."""
    lower = rng.uniform(-1.0, 1.0, n)
    upper = rng.uniform(-1.0, 1.0, n)
    sign = rng.choice([-1.0, 1.0], n)
    diag = sign * (np.abs(lower) + np.abs(upper) + rng.uniform(0.1, 2.0, n))
    return lower, diag, upper


def dense(lower, diag, upper, cyclic):
    """The full matrix: row i has lower[i] at i-1, diag[i] at i, upper[i] at i+1 (mod n if cyclic)."""
    n = len(diag)
    m = np.zeros((n, n))
    for i in range(n):
        m[i, i] += diag[i]
        if cyclic:
            m[i, (i - 1) % n] += lower[i]
            m[i, (i + 1) % n] += upper[i]
        else:
            if i > 0:
                m[i, i - 1] += lower[i]
            if i < n - 1:
                m[i, i + 1] += upper[i]
    return m


def dense_solve(m, rhs):
    flat = rhs.reshape(len(rhs), -1)
    return np.linalg.solve(m, flat).reshape(rhs.shape)


@pytest.mark.parametrize("shape", RHS_SHAPES, ids=["n", "n,3", "n,k,3"])
@pytest.mark.parametrize("n", [1, 2, 3, 4, 7, 50, 501])
def test_tridiagonal_matches_dense_solve(n, shape):
    """Thomas algorithm == numpy.linalg.solve; lower[0] and upper[-1] are ignored."""
    rng = np.random.default_rng(n * 10 + len(shape))
    lower, diag, upper = dominant_bands(rng, n)
    rhs = rng.normal(size=(n,) + shape)
    expected = dense_solve(dense(lower, diag, upper, cyclic=False), rhs)
    # poison the ignored corner entries: they must not be used
    lower[0], upper[-1] = 1e30, -1e30
    got = solve_tridiagonal(lower, diag, upper, rhs)
    assert got.shape == rhs.shape
    np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-12 * np.abs(expected).max())


@pytest.mark.parametrize("shape", RHS_SHAPES, ids=["n", "n,3", "n,k,3"])
@pytest.mark.parametrize("n", [1, 2, 3, 4, 5, 8, 50, 501])
def test_cyclic_tridiagonal_matches_dense_solve(n, shape):
    """Sherman-Morrison cyclic solver == numpy.linalg.solve on the matrix with corner entries
    (lower[0] at (0, n-1), upper[-1] at (n-1, 0)); n = 1..3 are the edge cases where the
    corners fold onto the band (entries add up)."""
    rng = np.random.default_rng(1000 + n * 10 + len(shape))
    lower, diag, upper = dominant_bands(rng, n)
    rhs = rng.normal(size=(n,) + shape)
    matrix = dense(lower, diag, upper, cyclic=True)
    expected = dense_solve(matrix, rhs)
    got = solve_cyclic_tridiagonal(lower, diag, upper, rhs)
    assert got.shape == rhs.shape
    np.testing.assert_allclose(got, expected, rtol=1e-11, atol=1e-11 * np.abs(expected).max())
    residual = matrix @ got.reshape(n, -1) - rhs.reshape(n, -1)
    assert np.abs(residual).max() <= 1e-12 * max(1.0, np.abs(rhs).max())


@pytest.mark.parametrize("n", [3, 4, 10, 100])
def test_thesis_annexe2_matrices(n):
    """The thesis matrices themselves: M'_0 = tridiag(1, 4, 1)/6 and the cyclic M_F with 1/6
    in the corners; solving then multiplying gives back the right-hand side."""
    rng = np.random.default_rng(n)
    ones = np.full(n, 1.0 / 6.0)
    four = np.full(n, 4.0 / 6.0)
    p = rng.normal(size=(n, 3))
    v = solve_tridiagonal(ones, four, ones, p)
    np.testing.assert_allclose(dense(ones, four, ones, False) @ v, p, atol=1e-13)
    v = solve_cyclic_tridiagonal(ones, four, ones, p)
    np.testing.assert_allclose(dense(ones, four, ones, True) @ v, p, atol=1e-13)


def test_cyclic_solver_with_zero_corners_is_plain_tridiagonal():
    """With zero corner entries the cyclic system is the open one."""
    rng = np.random.default_rng(3)
    lower, diag, upper = dominant_bands(rng, 9)
    lower[0] = upper[-1] = 0.0
    rhs = rng.normal(size=(9, 2))
    np.testing.assert_allclose(
        solve_cyclic_tridiagonal(lower, diag, upper, rhs), solve_tridiagonal(lower, diag, upper, rhs), rtol=1e-12, atol=1e-13
    )


def test_empty_tridiagonal_system():
    """n = 0 returns an empty solution."""
    got = solve_tridiagonal([], [], [], np.zeros((0, 3)))
    assert got.shape == (0, 3)


def test_tridiagonal_does_not_modify_inputs():
    """The bands and the right-hand side are left untouched."""
    rng = np.random.default_rng(11)
    lower, diag, upper = dominant_bands(rng, 6)
    rhs = rng.normal(size=(6, 3))
    copies = [a.copy() for a in (lower, diag, upper, rhs)]
    solve_tridiagonal(lower, diag, upper, rhs)
    solve_cyclic_tridiagonal(lower, diag, upper, rhs)
    for a, b in zip((lower, diag, upper, rhs), copies):
        np.testing.assert_array_equal(a, b)


def test_zero_pivot_raises_linalg_error():
    """A zero pivot is reported as singular with its row instead of returning inf/NaN."""
    with pytest.raises(np.linalg.LinAlgError, match="zero pivot at row 0"):
        solve_tridiagonal([0.0, 1.0], [0.0, 1.0], [1.0, 0.0], [1.0, 1.0])
    # row 1 pivot: 1 - 1 * (1 / 1) = 0
    with pytest.raises(np.linalg.LinAlgError, match="zero pivot at row 1"):
        solve_tridiagonal([0.0, 1.0], [1.0, 1.0], [1.0, 0.0], [1.0, 1.0])


# --------------------------------------------------------------------------- general bands


def dominant_rows(rng, n, k):
    """(n, 2k + 1) band rows, rows[i, k + d] = entry (i, i + d), strictly diagonally dominant."""
    rows = rng.uniform(-1.0, 1.0, (n, 2 * k + 1))
    off = np.abs(rows).sum(axis=1) - np.abs(rows[:, k])
    rows[:, k] = rng.choice([-1.0, 1.0], n) * (off + rng.uniform(0.1, 2.0, n))
    return rows


def dense_band(rows, k, cyclic):
    n = len(rows)
    m = np.zeros((n, n))
    for i in range(n):
        for d in range(-k, k + 1):
            j = i + d
            if cyclic:
                m[i, j % n] += rows[i, k + d]
            elif 0 <= j < n:
                m[i, j] = rows[i, k + d]
    return m


@pytest.mark.parametrize("shape", RHS_SHAPES, ids=["n", "n,3", "n,k,3"])
@pytest.mark.parametrize("k", [0, 1, 2, 3])
@pytest.mark.parametrize("n", [1, 2, 3, 5, 8, 40, 48, 131])  # 48 and up: by chunks
def test_banded_matches_dense_solve(n, k, shape):
    """Banded elimination == numpy.linalg.solve; entries that fall outside the matrix are ignored."""
    rng = np.random.default_rng(10000 + 100 * n + 10 * k + len(shape))
    rows = dominant_rows(rng, n, k)
    rhs = rng.normal(size=(n,) + shape)
    expected = dense_solve(dense_band(rows, k, cyclic=False), rhs)
    poisoned = rows.copy()
    for i in range(n):
        for d in range(-k, k + 1):
            if not 0 <= i + d < n:
                poisoned[i, k + d] = 1e30
    got = solve_banded(poisoned, k, rhs)
    assert got.shape == rhs.shape
    np.testing.assert_allclose(got, expected, rtol=1e-11, atol=1e-11 * np.abs(expected).max())


@pytest.mark.parametrize("shape", RHS_SHAPES, ids=["n", "n,3", "n,k,3"])
@pytest.mark.parametrize("k", [1, 2, 3])
@pytest.mark.parametrize("n", [1, 2, 3, 4, 5, 7, 8, 40])
def test_cyclic_banded_matches_dense_solve(n, k, shape):
    """Cyclic banded (Woodbury around banded solves) == numpy.linalg.solve with indices mod n;
    small n (n <= 2k + 1) fold several band entries onto one matrix entry."""
    rng = np.random.default_rng(20000 + 100 * n + 10 * k + len(shape))
    rows = dominant_rows(rng, n, k)
    rhs = rng.normal(size=(n,) + shape)
    matrix = dense_band(rows, k, cyclic=True)
    assert abs(np.linalg.det(matrix)) > 1e-6  # the seeded folded matrices are regular
    expected = dense_solve(matrix, rhs)
    got = solve_cyclic_banded(rows, k, rhs)
    assert got.shape == rhs.shape
    np.testing.assert_allclose(got, expected, rtol=1e-10, atol=1e-10 * np.abs(expected).max())


def test_banded_with_one_band_equals_thomas():
    """k = 1 banded == the tridiagonal Thomas solver; cyclic k = 1 == the cyclic tridiagonal one."""
    rng = np.random.default_rng(5)
    lower, diag, upper = dominant_bands(rng, 12)
    rows = np.c_[lower, diag, upper]
    rhs = rng.normal(size=(12, 3))
    np.testing.assert_allclose(solve_banded(rows, 1, rhs), solve_tridiagonal(lower, diag, upper, rhs), rtol=1e-12, atol=1e-13)
    np.testing.assert_allclose(
        solve_cyclic_banded(rows, 1, rhs), solve_cyclic_tridiagonal(lower, diag, upper, rhs), rtol=1e-11, atol=1e-12
    )


def test_banded_zero_pivot_raises():
    with pytest.raises(np.linalg.LinAlgError, match="zero pivot at row 0"):
        solve_banded(np.array([[0.0, 0.0, 1.0], [1.0, 1.0, 0.0]]), 1, np.ones(2))


@pytest.mark.parametrize("k", [1, 2, 3])
def test_banded_long_systems_and_sparse_bands(k):
    """250 rows (the multipliers applied k at a time over a long run), and rows whose band
    entries are partly zero (the loops skip them), against numpy.linalg.solve."""
    rng = np.random.default_rng(300 + k)
    rows = dominant_rows(rng, 250, k)
    rows[::3, :k] = 0.0  # no coupling to the rows above (chunks start at such rows too)
    rows[1::4, k + 1:] = 0.0  # nor to the rows below
    rhs = rng.normal(size=(250, 20, 3))
    expected = dense_solve(dense_band(rows, k, cyclic=False), rhs)
    np.testing.assert_allclose(solve_banded(rows, k, rhs), expected, rtol=1e-11, atol=1e-12 * np.abs(expected).max())


@pytest.mark.parametrize("n, shape", [(1, ()), (3, (60,)), (6, (20, 3)), (9, (2,))])
def test_small_solve_matches_lapack(n, shape):
    rng = np.random.default_rng(n)
    a = rng.normal(size=(n, n))
    b = rng.normal(size=(n,) + shape)
    x = solve_small(a, b)
    assert x.shape == b.shape
    np.testing.assert_allclose(x, np.linalg.solve(a, b.reshape(n, -1)).reshape(b.shape), rtol=1e-9, atol=1e-12)


def test_small_solve_pivots_and_refuses_singular_matrices():
    a = np.array([[0.0, 1.0, 2.0], [1e-12, 3.0, 1.0], [4.0, 0.0, 1.0]])  # zero / tiny leading entries
    b = np.array([1.0, 2.0, 3.0])
    np.testing.assert_allclose(a @ solve_small(a, b), b, atol=1e-12)
    vander = np.vander(np.linspace(0, 1, 8), 8, increasing=True)  # the end-derivative systems
    y = np.sin(np.linspace(0, 1, 8))
    np.testing.assert_allclose(vander @ solve_small(vander, y), y, atol=1e-12)
    with pytest.raises(np.linalg.LinAlgError):
        solve_small(np.array([[1.0, 2.0], [2.0, 4.0]]), np.ones(2))
    a0 = a.copy()
    solve_small(a, b)
    assert np.array_equal(a, a0)  # inputs untouched


@pytest.mark.parametrize("shapes", [((3,), (3,)), ((5, 3), (5, 3)), ((3,), (7, 3)), ((4, 1, 3), (1, 6, 3))])
def test_cross_matches_numpy(shapes):
    """linalg.cross == np.cross for 3-vectors, broadcasting included; b x a = -(a x b)."""
    rng = np.random.default_rng(len(shapes[0]) + len(shapes[1]))
    a, b = rng.normal(size=shapes[0]), rng.normal(size=shapes[1])
    got = cross(a, b)
    np.testing.assert_allclose(got, np.cross(a, b), rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(cross(b, a), -got, rtol=0, atol=0)
    assert np.allclose(np.sum(got * a, axis=-1), 0.0, atol=1e-12)
