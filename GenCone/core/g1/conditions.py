"""G1 between two patches along a common boundary (thesis IX, X.2 (10.3)), as polynomial
identities in Bernstein form.

Two patches S and T share the boundary curve L(t), t in [0, 1]. Let S_c(t) and T_c(t) be their
cross-boundary derivatives along it, each pointing into its own patch. The patches are G1 along
L when, for connection functions alpha(t), beta(t), gamma(t) (polynomials),

    alpha S_c + beta T_c + gamma L' = 0   for every t,   alpha beta > 0,

that is, S_c, T_c and L' are coplanar (one tangent plane) and S_c, T_c lie on opposite sides of
L' in it (the patches do not fold onto each other). With the connection functions fixed, the
identity is linear in the control points of S, T and L: it holds exactly when every Bernstein
coefficient of its left side is zero, and by the convex hull property the largest coefficient
bounds the left side over the whole boundary (a certificate, not a sample).
"""

import numpy as np

from . import bezier


def _degree(c):
    return len(np.atleast_1d(c)) - 1


def g1_matrices(alpha, beta, gamma, p, q, n):
    """(A, B, G): the Bernstein coefficients of alpha S_c + beta T_c + gamma L' are
    A @ s + B @ t + G @ l, for S_c of degree p (coefficients s), T_c of degree q (t) and the
    boundary L of degree n (its coefficients l, not those of L'), all at the common degree of
    the three products."""
    deg = max(_degree(alpha) + p, _degree(beta) + q, _degree(gamma) + n - 1)
    a = bezier.elevation_matrix(_degree(alpha) + p, deg - _degree(alpha) - p) @ bezier.product_matrix(alpha, p)
    b = bezier.elevation_matrix(_degree(beta) + q, deg - _degree(beta) - q) @ bezier.product_matrix(beta, q)
    g = (bezier.elevation_matrix(_degree(gamma) + n - 1, deg - _degree(gamma) - n + 1)
         @ bezier.product_matrix(gamma, n - 1) @ bezier.derivative_matrix(n))
    return a, b, g


def g1_residual(alpha, beta, gamma, s_cross, t_cross, curve):
    """The Bernstein coefficients of alpha S_c + beta T_c + gamma L' (``curve`` is L's
    coefficients): all zero exactly when the patches are G1 along L (with alpha beta > 0)."""
    s_cross, t_cross, curve = (np.asarray(x, dtype=float) for x in (s_cross, t_cross, curve))
    a, b, g = g1_matrices(alpha, beta, gamma, _degree(s_cross), _degree(t_cross), _degree(curve))
    return a @ s_cross + b @ t_cross + g @ curve


def g1_bound(alpha, beta, gamma, s_cross, t_cross, curve):
    """The largest length of the residual's coefficients, relative to the largest term's: a
    bound of |alpha S_c + beta T_c + gamma L'| / max(|terms|) over the whole boundary."""
    s_cross, t_cross, curve = (np.asarray(x, dtype=float) for x in (s_cross, t_cross, curve))
    a, b, g = g1_matrices(alpha, beta, gamma, _degree(s_cross), _degree(t_cross), _degree(curve))
    terms = [a @ s_cross, b @ t_cross, g @ curve]
    scale = max(float(np.max(np.linalg.norm(x, axis=-1))) for x in terms)
    residual = terms[0] + terms[1] + terms[2]
    return float(np.max(np.linalg.norm(residual, axis=-1))) / max(scale, 1e-300)
