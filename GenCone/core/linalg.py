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


#: From this many rows on, :func:`solve_banded` substitutes by chunks (see there).
_CHUNKED_FROM = 48


def solve_banded(rows, lower, rhs):
    """Solve a banded system without pivoting, O(n k^2) for half-bandwidth k.

    ``rows`` is (n, 2k + 1): ``rows[i, k + d]`` is the entry (i, i + d), d in -k..k (entries
    outside the matrix are ignored). B-spline collocation matrices are totally positive, so
    elimination without pivoting is stable for them (de Boor). The LU factors are computed on
    Python floats; the right-hand side (any trailing shape) is then substituted row by row for
    small systems, and by chunks for larger ones (:func:`_substitute_by_chunks`): the cost of
    this solver is the number of numpy steps, about ten per row row by row.

    Not LAPACK: OpenBLAS threads even small solves, and its sleeping second thread then costs
    1-5 ms to wake whenever the other core is busy (a 20 x 20 solve measured 0.03 ms back to
    back and 1.5 ms on average with a build's work between calls, under load), while these
    loops take the same time loaded or not.
    """
    k = lower
    n = len(rows)
    a = np.asarray(rows, dtype=float).tolist()
    mult = [[0.0] * k for _ in range(n)]  # mult[r][s - 1]: the multiplier of row r - s
    for i in range(n):
        pivot = a[i][k]
        if pivot == 0.0:
            raise np.linalg.LinAlgError("singular banded system (zero pivot at row %d)" % i)
        upper = a[i][k + 1:]  # the entry the elimination zeroes is not updated: it is never read again
        for shift in range(1, min(n - i, k + 1)):
            row_r = a[i + shift]
            factor = row_r[k - shift] / pivot
            if factor == 0.0:
                continue
            mult[i + shift][shift - 1] = factor
            base = k - shift + 1
            for d, u in enumerate(upper):
                row_r[base + d] -= factor * u
    b = np.array(rhs, dtype=float, copy=True)
    shape = b.shape
    b = b.reshape(n, -1)
    if k and n >= _CHUNKED_FROM:
        return _substitute_by_chunks(a, mult, k, b).reshape(shape)
    for r in range(1, n):  # forward: L y = b
        m = min(k, r)
        coeffs = mult[r][m - 1::-1]  # rows r - m .. r - 1
        if any(coeffs):
            b[r] -= np.dot(coeffs, b[r - m:r])
    for i in range(n - 1, -1, -1):  # back: U x = y
        m = min(k, n - 1 - i)
        if m:
            upper = a[i][k + 1:k + 1 + m]
            if any(upper):
                b[i] -= np.dot(upper, b[i + 1:i + 1 + m])
        b[i] /= a[i][k]
    return b.reshape(shape)


def _substitute_by_chunks(a, mult, k, b):
    """Solve L U x = b (the factors of :func:`solve_banded`) by blocked substitution.

    The rows are cut into C chunks of c ~ sqrt(n). The inverses of the chunks' diagonal blocks
    of L and U are found for all chunks at once, by substitution on the identity (c steps of
    numpy on (C, c, c) arrays); the chunks are then solved in turn, each one a small matrix
    product after the k rows that couple it to its neighbour. About 6 (c + C) numpy steps
    instead of 10 n: 0.4 ms instead of 1.9 ms for the 139 rows of bench_tube's B-spline tube.
    Substitution throughout (no explicit inverse of the whole), so as stable as row by row.
    """
    n, w = b.shape
    c = int(min(max(round(n ** 0.5), 2 * k, 8), 64))
    chunks = -(-n // c)
    size = chunks * c
    lm = np.zeros((size, k))
    lm[:n] = mult
    band = np.asarray(a)
    diag = np.ones(size)
    diag[:n] = band[:, k]
    um = np.zeros((size, k))
    um[:n] = band[:, k + 1:]
    rows = np.arange(n)[:, None] + np.arange(1, k + 1)[None, :]
    um[:n][rows >= n] = 0.0  # entries outside the matrix
    lm3, um3, d3 = lm.reshape(chunks, c, k), um.reshape(chunks, c, k), diag.reshape(chunks, c)
    eye = np.broadcast_to(np.eye(c), (chunks, c, c))
    linv = eye.copy()  # rows of L_jj^-1
    for r in range(1, c):
        m = min(k, r)
        linv[:, r] -= np.einsum("cs,csj->cj", lm3[:, r, m - 1::-1], linv[:, r - m:r])
    uinv = eye / d3[:, :, None]  # rows of U_jj^-1
    for r in range(c - 2, -1, -1):
        m = min(k, c - 1 - r)
        uinv[:, r] -= np.einsum("cs,csj->cj", um3[:, r, :m], uinv[:, r + 1:r + 1 + m]) / d3[:, r, None]
    # couplings: the first k rows of a chunk to the last k of the one before (L), the last k
    # rows of a chunk to the first k of the one after (U)
    q = np.arange(k)
    s_of = k + q[:, None] - q[None, :] - 1  # [r, q] -> multiplier index of row r on row c - k + q
    lower_c = np.where(q[None, :] >= q[:, None], lm3[:, :k, :][:, q[:, None], np.clip(s_of, 0, k - 1)], 0.0)
    d_of = q[None, :] + k - q[:, None] - 1  # [r', q] -> entry index of row c - k + r' on row q of the next
    upper_c = np.where(q[None, :] <= q[:, None], um3[:, c - k:, :][:, q[:, None], np.clip(d_of, 0, k - 1)], 0.0)
    x = np.zeros((chunks, c, w))
    x.reshape(size, w)[:n] = b
    for j in range(chunks):  # forward
        if j:
            x[j, :k] -= lower_c[j] @ x[j - 1, c - k:]
        x[j] = linv[j] @ x[j]
    for j in range(chunks - 1, -1, -1):  # back
        if j < chunks - 1:
            x[j, c - k:] -= upper_c[j] @ x[j + 1, :k]
        x[j] = uinv[j] @ x[j]
    return x.reshape(size, w)[:n]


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


def cross(a, b):
    """``np.cross`` of 3-vectors (last axis), broadcasting as it does, written out: numpy 1.24's
    cross spends ~70 us a call in axis handling, this ~10 us (hundreds of calls a build)."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    out = np.empty(np.broadcast(a, b).shape)
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    out[..., 0] = a1 * b2 - a2 * b1
    out[..., 1] = a2 * b0 - a0 * b2
    out[..., 2] = a0 * b1 - a1 * b0
    return out


def norm(v, keepdims=False):
    """``np.linalg.norm(v, axis=-1)`` of real vectors, the same numbers without its argument
    handling (~2 us a call instead of ~5, over the 60 calls of a build). Short vectors (3D
    points) sum their squares component by component, in the order numpy's reduction does:
    a reduction over an axis of 3 is 4x slower (the 3354 speeds of the helix's arc-length
    table: 40 -> 11 us)."""
    v = np.asarray(v)
    if v.ndim < 2 or not 0 < v.shape[-1] <= 4:
        return np.sqrt(np.add.reduce(v * v, axis=-1, keepdims=keepdims))
    x = v[..., 0]
    total = x * x
    for i in range(1, v.shape[-1]):
        x = v[..., i]
        total += x * x
    total = np.sqrt(total, out=total)
    return total[..., None] if keepdims else total


def unit(v):
    """``v`` (..., d) scaled to unit length along its last axis; zero vectors stay zero."""
    n = norm(v, keepdims=True)
    return v / np.where(n > 0, n, 1.0)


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
