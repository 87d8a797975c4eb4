"""The thesis' triangular Gregory-Bezier patch (tGB, XI.1.2): 15 control points, a reference
evaluator for hole fills and their radial cross-boundary derivatives.

Barycentric parameters (u, v, w), u + v + w = 1; the corners are V_u = T(1, 0, 0), V_v, V_w.
Each edge is a cubic Bezier curve, the edge "x = 0" running from the corner where the next
coordinate is 1 to the one after (edge u = 0: Gamma(t) = T(0, t, 1 - t) from V_w to V_v; edge
v = 0: T(1 - t, 0, t) from V_u to V_w; edge w = 0: T(t, 1 - t, 0) from V_v to V_u). The patch is
the quartic triangle whose boundary net is those cubics elevated, and whose three interior points
are Gregory's pairs: the point (2, 1, 1) near V_u has one version for each of its edges v = 0
and w = 0, blended (w P^(v) + v P^(w)) / (v + w), so each edge's cross derivative depends on
its own versions only (the thesis' "gestion plus independante des contraintes"). Written out,
this is the thesis' TG(u, v, w) = u^3 P_0 + ... + 3 u^2 v (1 - w) P_01 + ... + 12 u^2 v w P_211 + ...

The radial derivative along edge u = 0, towards V_u (direction (1, -t, t - 1) in the domain), is
(Euler's identity on the quartic's homogeneous form) 4 [sum_j P_(1, j, 3 - j) B_j,3(t)] - 4 Gamma(t)
= 4 sum_i c_i (P^T_i - C_i) B_i,3(t), with C_i Gamma's cubic points, P^T_1, P^T_2 the interior
versions for the edge, P^T_0, P^T_3 the cubic points of the neighbouring edges next to it, and
c = (3/4, 1, 1, 3/4) (the elevation of those edges): the thesis' Coef_i. Its Bernstein
coefficients go straight into :func:`~GenCone.core.g1.conditions.g1_residual`.
"""

from math import factorial

import numpy as np

#: the edges by the coordinate that vanishes on them: (that coordinate, the one that is 1 at the
#: edge's start, the one that is 1 at its end), parameters t along the edge
EDGES = {"u": (0, 2, 1), "v": (1, 0, 2), "w": (2, 1, 0)}


class GregoryTriangle:
    """``corners``: (3, d) V_u, V_v, V_w. ``edges``: {"u": (C_1, C_2), "v": ..., "w": ...}, the
    two inner cubic points of each edge in its direction (see the module). ``interior``:
    {"u": (P^u near the edge's start, P^u near its end), ...}: each edge's versions of the two
    interior points next to it."""

    def __init__(self, corners, edges, interior):
        self.corners = np.asarray(corners, dtype=float)
        self.edges = {k: np.asarray(v, dtype=float) for k, v in edges.items()}
        self.interior = {k: np.asarray(v, dtype=float) for k, v in interior.items()}

    def edge_cubic(self, edge):
        """The four cubic Bezier points of ``edge`` ("u", "v" or "w") in its direction."""
        _, start, end = EDGES[edge]
        return np.array([self.corners[start], *self.edges[edge], self.corners[end]])

    def _quartic_net(self):
        """The boundary of the quartic net {(i, j, k): point} and, for each interior index, its
        two versions with the coordinate whose edge each belongs to."""
        net = {}
        for edge, (zero, start, end) in EDGES.items():
            c = self.edge_cubic(edge)
            for m in range(5):  # quartic point m along the edge: elevation of the cubic
                a = m / 4.0
                point = (a * c[m - 1] if m > 0 else 0.0) + ((1 - a) * c[m] if m < 4 else 0.0)
                index = [0, 0, 0]
                index[start], index[end] = 4 - m, m
                net[tuple(index)] = point
        versions = {}
        for edge, (zero, start, end) in EDGES.items():
            near_start, near_end = self.interior[edge]
            for point, heavy in ((near_start, start), (near_end, end)):
                index = [1, 1, 1]
                index[heavy] = 2
                versions.setdefault(tuple(index), []).append((zero, point))
        return net, versions

    def evaluate(self, u, v, w=None):
        """Points at the barycentric parameters (arrays; w = 1 - u - v by default)."""
        u, v = np.atleast_1d(np.asarray(u, float)), np.atleast_1d(np.asarray(v, float))
        w = 1.0 - u - v if w is None else np.atleast_1d(np.asarray(w, float))
        b = (u, v, w)
        net, versions = self._quartic_net()
        out = 0.0
        for (i, j, k), point in net.items():
            out = out + (factorial(4) / (factorial(i) * factorial(j) * factorial(k)) * u ** i * v ** j * w ** k)[:, None] * point
        for (i, j, k), pair in versions.items():
            (a, pa), (c, pc) = pair
            # the version of edge a = 0 weighs b[c], the other's b[a]: each rules on its own edge
            total = b[a] + b[c]
            safe = np.where(total > 0, total, 1.0)
            wa = np.where(total > 0, b[c] / safe, 0.5)[:, None]
            blended = wa * pa + (1 - wa) * pc
            out = out + (12.0 * u ** i * v ** j * w ** k)[:, None] * blended
        return out

    def radial_coefficients(self, edge):
        """The Bernstein coefficients (degree 3 in the edge's parameter t) of the radial derivative
        along ``edge``, towards the opposite corner (see the module)."""
        zero, start, end = EDGES[edge]
        c = self.edge_cubic(edge)
        # the cubic points of the other two edges next to this one's ends
        before = next(e for e, (z, s, f) in EDGES.items() if f == start and e != edge)  # ends at this start
        after = next(e for e, (z, s, f) in EDGES.items() if s == end and e != edge)  # starts at this end
        p0 = self.edge_cubic(before)[2]  # the point of edge "before" next to corner start
        p3 = self.edge_cubic(after)[1]  # the point of edge "after" next to corner end
        p1, p2 = self.interior[edge]
        return 4.0 * np.array([0.75 * (p0 - c[0]), p1 - c[1], p2 - c[2], 0.75 * (p3 - c[3])])

    def point_on_edge(self, edge, t):
        """Barycentric (u, v, w) of the point t along ``edge``, and the radial direction there."""
        zero, start, end = EDGES[edge]
        t = np.atleast_1d(np.asarray(t, float))
        bary = np.zeros((3, len(t)))
        bary[start], bary[end] = 1 - t, t
        direction = -bary.copy()
        direction[zero] = 1.0
        return bary, direction
