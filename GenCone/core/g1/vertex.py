"""G1 at a vertex where N patches meet (thesis IX.4): the connection functions' values there.

N seams L_1..L_N leave the vertex O in turn, with tangents D_1..D_N in the tangent plane at O;
patch Q_i lies between seams i and i + 1. G1 across seam i reads at O

    alpha_i D_(i+1) + beta_i D_(i-1) + gamma_i D_i = 0        (indices cyclic)

(alpha_i weighs the cross derivative of the patch on one side, Q_i, which at O is D_(i+1);
beta_i the other's, Q_(i-1), D_(i-1)): the cyclic system M D = 0 of (9.1), one row per seam.
Its two columns of coordinates (the D's in a basis of the plane) are independent null vectors
of M, so M has rank at most N - 2: every (N - 1) x (N - 1) minor vanishes (the thesis' four
determinant constraints, the minors without the first or last row and column), and
prod alpha_i = prod beta_i (alpha_i / beta_i = (D_(i-1) x D_i) / (D_i x D_(i+1)), a product that
telescopes round the vertex).
"""

import numpy as np


def vertex_values(directions):
    """(alpha, beta, gamma) at the vertex, one value per seam, from the seams' tangents (N, 2)
    or (N, 3) (in one plane, in turn round the vertex): the null vector of
    [D_(i+1), D_(i-1), D_i] scaled to alpha_i = 1, which exists where D_(i-1) and D_i are not
    collinear. beta_i > 0 when the sector from D_(i-1) to D_(i+1) is below pi (the patches on
    opposite sides of the seam)."""
    d = np.asarray(directions, dtype=float)
    if d.shape[1] == 3:  # to the plane's coordinates
        normal = np.cross(d[0], d[1])
        normal /= np.linalg.norm(normal)
        e1 = d[0] / np.linalg.norm(d[0])
        e2 = np.cross(normal, e1)
        d = np.c_[d @ e1, d @ e2]
    n = len(d)
    alpha, beta, gamma = np.ones(n), np.zeros(n), np.zeros(n)
    for i in range(n):
        after, before, here = d[(i + 1) % n], d[i - 1], d[i]
        # D_(i+1) = -beta D_(i-1) - gamma D_i: solve the 2 x 2 system
        beta[i], gamma[i] = np.linalg.solve(np.c_[before, here], -after)
    return alpha, beta, gamma


def vertex_matrix(alpha, beta, gamma):
    """M of (9.1): row i has beta_i at column i - 1, gamma_i at i, alpha_i at i + 1 (cyclic)."""
    n = len(alpha)
    m = np.zeros((n, n))
    for i in range(n):
        m[i, (i - 1) % n] += beta[i]
        m[i, i] += gamma[i]
        m[i, (i + 1) % n] += alpha[i]
    return m


def vertex_minors(alpha, beta, gamma):
    """The thesis' four determinant constraints (IX.4.2): the minors of M without its last row
    and column, last row and first column, first row and last column, first row and column.
    All four vanish when the values come from one tangent plane."""
    m = vertex_matrix(alpha, beta, gamma)
    return np.array([np.linalg.det(m[:-1, :-1]), np.linalg.det(m[:-1, 1:]), np.linalg.det(m[1:, :-1]),
                     np.linalg.det(m[1:, 1:])])
