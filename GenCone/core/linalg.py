"""O(n) solvers for the banded systems of B-spline interpolation (thesis Annexe 2).

The interpolation systems of Annexe 2 are tridiagonal (open curves) or cyclic tridiagonal
(closed curves) and strongly diagonally dominant, so Gaussian elimination without pivoting
(the Thomas algorithm) is stable. Right-hand sides are solved all at once: ``d`` may have any
trailing shape, e.g. (n, k, 3) for k pole tracks in 3D.
"""

import numpy as np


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
        return np.linalg.solve(matrix, flat).reshape(rhs.shape)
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
