"""O(n) solvers for the banded systems of B-spline interpolation (thesis Annexe 2).

The interpolation systems of Annexe 2 are tridiagonal (open curves) or cyclic tridiagonal
(closed curves) and strongly diagonally dominant, so Gaussian elimination without pivoting
(the Thomas algorithm) is stable. Right-hand sides are solved all at once: ``d`` may have any
trailing shape, e.g. (n, k, 3) for k pole tracks in 3D.
"""

import numpy as np


def solve_small(matrix, rhs):
    """Solve a small dense system (n up to a dozen) for many right-hand sides at once.

    Gaussian elimination with partial pivoting written in numpy, used instead of
    ``np.linalg.solve`` for the small end-condition systems: LAPACK through OpenBLAS threads its
    triangular solves over the right-hand sides and then takes about 0.5-0.9 ms for a 3x3 system
    with 60 of them (measured on 2 cores), this about 30 us. ``rhs`` has shape (n, ...)."""
    a = np.array(matrix, dtype=float)
    n = a.shape[0]
    if n == 0:
        return np.zeros(np.shape(rhs))
    b = np.array(rhs, dtype=float).reshape(n, -1)
    for col in range(n):
        pivot = col + int(np.argmax(np.abs(a[col:, col])))
        if a[pivot, col] == 0.0:
            raise np.linalg.LinAlgError("singular matrix")
        if pivot != col:
            a[[col, pivot]] = a[[pivot, col]]
            b[[col, pivot]] = b[[pivot, col]]
        if col + 1 < n:
            factors = a[col + 1:, col] / a[col, col]
            a[col + 1:, col:] -= factors[:, None] * a[col, col:]
            b[col + 1:] -= factors[:, None] * b[col]
    x = np.empty_like(b)
    for row in range(n - 1, -1, -1):
        x[row] = (b[row] - a[row, row + 1:] @ x[row + 1:]) / a[row, row]
    return x.reshape(np.shape(rhs))


def solve_tridiagonal(lower, diag, upper, rhs):
    """Solve ``lower[i] x[i-1] + diag[i] x[i] + upper[i] x[i+1] = rhs[i]``.

    ``lower[0]`` and ``upper[-1]`` are ignored. Cost O(n) in the number of rows.
    """
    lower = np.asarray(lower, dtype=float)
    diag = np.asarray(diag, dtype=float)
    upper = np.asarray(upper, dtype=float)
    rhs = np.asarray(rhs, dtype=float)
    n = diag.shape[0]
    if n == 0:
        return rhs.copy()
    cp = np.empty(n)
    dp = np.empty_like(rhs)
    beta = diag[0]
    if beta == 0.0:
        raise np.linalg.LinAlgError("singular tridiagonal system (zero pivot at row 0)")
    cp[0] = upper[0] / beta if n > 1 else 0.0
    dp[0] = rhs[0] / beta
    for i in range(1, n):
        beta = diag[i] - lower[i] * cp[i - 1]
        if beta == 0.0:
            raise np.linalg.LinAlgError("singular tridiagonal system (zero pivot at row %d)" % i)
        cp[i] = upper[i] / beta if i < n - 1 else 0.0
        dp[i] = (rhs[i] - lower[i] * dp[i - 1]) / beta
    x = np.empty_like(rhs)
    x[-1] = dp[-1]
    for i in range(n - 2, -1, -1):
        x[i] = dp[i] - cp[i] * x[i + 1]
    return x


def solve_cyclic_tridiagonal(lower, diag, upper, rhs):
    """Solve a tridiagonal system with corner entries (closed curves, thesis Annexe 2 case 2).

    Row i reads ``lower[i] x[i-1] + diag[i] x[i] + upper[i] x[i+1] = rhs[i]`` with indices
    taken modulo n. Solved by the Sherman-Morrison formula around two Thomas solves, O(n).
    """
    lower = np.asarray(lower, dtype=float)
    diag = np.asarray(diag, dtype=float)
    upper = np.asarray(upper, dtype=float)
    rhs = np.asarray(rhs, dtype=float)
    n = diag.shape[0]
    if n < 3:
        matrix = np.zeros((n, n))
        for i in range(n):
            matrix[i, i] += diag[i]
            matrix[i, (i - 1) % n] += lower[i]
            matrix[i, (i + 1) % n] += upper[i]
        flat = rhs.reshape(n, -1)
        return solve_small(matrix, flat).reshape(rhs.shape)
    alpha = upper[-1]  # entry (n-1, 0)
    beta = lower[0]  # entry (0, n-1)
    gamma = -diag[0]
    d = diag.copy()
    d[0] = diag[0] - gamma
    d[-1] = diag[-1] - alpha * beta / gamma
    x = solve_tridiagonal(lower, d, upper, rhs)
    u = np.zeros(n)
    u[0] = gamma
    u[-1] = alpha
    z = solve_tridiagonal(lower, d, upper, u)
    factor = (x[0] + beta * x[-1] / gamma) / (1.0 + z[0] + beta * z[-1] / gamma)
    return x - np.multiply.outer(z, factor)


#: Banded systems up to this many rows are solved densely (see :func:`solve_banded`).
_DENSE_BELOW = 200


def solve_banded(rows, lower, rhs):
    """Solve a banded system without pivoting, O(n k^2) for half-bandwidth k.

    ``rows`` is (n, 2k + 1): ``rows[i, k + d]`` is the entry (i, i + d), d in -k..k (entries
    outside the matrix are ignored). B-spline collocation matrices are totally positive, so
    elimination without pivoting is stable for them (de Boor). The matrix work is done on
    Python floats; only the right-hand side rows are numpy arrays of any trailing shape.
    """
    k = lower
    n = len(rows)
    if n <= _DENSE_BELOW:
        # small systems: LAPACK's dense LU (partial pivoting) beats the Python loops below by
        # 5-10x up to ~200 rows (measured with both cores busy: 60 rows x 60 right-hand sides
        # 0.11 ms against 1.1 ms, worst of 100 calls 0.25 ms); past ~300 rows O(n^3) loses
        band = np.asarray(rows, dtype=float)
        i, d = np.nonzero(np.ones(band.shape, dtype=bool))
        j = i + d - k
        inside = (j >= 0) & (j < n)
        dense = np.zeros((n, n))
        dense[i[inside], j[inside]] = band[i[inside], d[inside]]
        b = np.asarray(rhs, dtype=float)
        return np.linalg.solve(dense, b.reshape(n, -1)).reshape(b.shape)
    a = [list(map(float, r)) for r in rows]
    b = np.array(rhs, dtype=float, copy=True)
    for i in range(n):
        pivot = a[i][k]
        if pivot == 0.0:
            raise np.linalg.LinAlgError("singular banded system (zero pivot at row %d)" % i)
        for r in range(i + 1, min(n, i + k + 1)):
            factor = a[r][k - (r - i)] / pivot
            if factor == 0.0:
                continue
            row_r, row_i = a[r], a[i]
            shift = r - i
            for d in range(0, k + 1):
                row_r[k - shift + d] -= factor * row_i[k + d]
            b[r] -= factor * b[i]
    x = np.empty_like(b)
    for i in range(n - 1, -1, -1):
        acc = b[i]
        row = a[i]
        for d in range(1, k + 1):
            if i + d < n and row[k + d] != 0.0:
                acc = acc - row[k + d] * x[i + d]
        x[i] = acc / row[k]
    return x


def solve_cyclic_banded(rows, lower, rhs):
    """Solve a banded system whose bands wrap around (closed curves), O(n k^2).

    ``rows`` as in :func:`solve_banded`, with indices taken modulo n. The wrapped corners are a
    rank-2k correction handled by the Woodbury formula around banded solves.
    """
    k = lower
    rows = np.asarray(rows, dtype=float)
    n = len(rows)
    rhs = np.asarray(rhs, dtype=float)
    if n <= 2 * k + 1:
        dense = np.zeros((n, n))
        for i in range(n):
            for d in range(-k, k + 1):
                dense[i, (i + d) % n] += rows[i, k + d]
        return solve_small(dense, rhs.reshape(n, -1)).reshape(rhs.shape)
    band = rows.copy()
    corners = []  # (row, column, value) of the wrapped entries
    for i in range(n):
        for d in range(-k, k + 1):
            j = i + d
            if j < 0 or j >= n:
                corners.append((i, j % n, rows[i, k + d]))
                band[i, k + d] = 0.0
    cols = sorted(set(c for _, c, _ in corners))
    u = np.zeros((n, len(cols)))
    for i, j, v in corners:
        u[i, cols.index(j)] += v
    # A = band + u @ e_cols^T
    y = solve_banded(band, k, rhs)
    z = solve_banded(band, k, u)
    small = np.eye(len(cols)) + z[cols, :]
    flat = y.reshape(n, -1)
    correction = z @ solve_small(small, flat[cols, :])
    return (flat - correction).reshape(rhs.shape)


def clip(x, lo, hi):
    """``np.clip(x, lo, hi)`` for the hot paths: numpy 1.24's clip spends ~10 us per call in
    argument checks, about a twentieth of a build of 100 calls; maximum then minimum give the
    same values (NaN stays NaN)."""
    return np.minimum(np.maximum(x, lo), hi)


def solve_lower_triangular(matrix, rhs):
    """Forward substitution for a lower-triangular ``matrix`` (n small), many right-hand sides
    (``rhs`` (n, ...)): n steps of numpy, no pivoting needed. (LAPACK through OpenBLAS threads
    even tiny solves over their right-hand sides; with the other core busy a call then waits
    now and then, up to milliseconds.)"""
    a = np.asarray(matrix, dtype=float)
    b = np.asarray(rhs, dtype=float)
    n = a.shape[0]
    flat = b.reshape(n, -1)
    x = np.empty_like(flat)
    for row in range(n):
        if a[row, row] == 0.0:
            raise np.linalg.LinAlgError("singular triangular system (zero pivot at row %d)" % row)
        x[row] = (flat[row] - a[row, :row] @ x[:row]) / a[row, row]
    return x.reshape(b.shape)
