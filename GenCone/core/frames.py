"""Frames carried along the trajectory (thesis III.1.1.1, III.2.2.1, III.2.4, II.1, VI).

A frame is a 3x3 matrix whose columns are (N, B, TG): the normal, the binormal and the unit
tangent. (N, B, TG) is right handed, so section-local (x, y, z) maps to x N + y B + z TG
without mirroring. Frames are functions of the arc length s only, never of the sampling, so
adaptive refinement sees one fixed surface.

Every mode but Fixed is built the same way. A rotation-minimizing frame (RMF) is carried along
the whole trajectory by the double-reflection method (Wang, Juttler, Zheng, Liu 2008) between
nodes dense enough for its error to stay far below the tolerances of a cone; at a sharp (G1)
corner it turns by the minimal rotation taking one tangent to the other, which is exactly what
the Klok-Post construction does to a section (thesis II.1). The RMF is stored as unit
quaternions at the nodes (thesis VI) and evaluated anywhere by one more double-reflection step
from the node before. A mode is then a roll angle phi(s) about the tangent, relative to the RMF:

* RotationMinimizing: phi = 0, or on a closed trajectory the closing twist spread evenly;
* Frenet (thesis III.2.4): the angle to the Frenet normal where the curvature defines it, taken
  modulo pi so the normal keeps its side through inflections (the thesis' sign parity);
  linear in s across straight stretches (the slerp of III.2.4.3), constant on straight
  stretches at the ends, and a deterministic normal on a wholly straight trajectory;
* UpVector: the angle to the frame whose binormal is closest to a given direction.

Where a mode's roll jumps at a vertex of the trajectory (two curves meeting at a corner or with
a jump of curvature plane), half of the jump is ramped away, linearly by length, over each of
the two curves, so the frame stays continuous. The closing vertex of a closed trajectory is one
of them: a closed curve need not be G2 where it closes (FreeCAD's periodic interpolation leaves
a double knot there, C1: the Frenet normal of a wavy ring turns by tens of degrees), and the
frame must come back to itself after the RMF's own closing twist, so the jump there is taken
modulo 2 pi, and a straight stretch over it is one stretch, interpolated across.
"""

import numpy as np

from . import quaternion as quat
from .errors import InputError, TrajectoryError
from .linalg import clip, cross, norm, unit
from .path import unit_tangent

FRAME_MODES = ("Frenet", "RotationMinimizing", "Fixed", "UpVector")

_CORNER_ANGLE = 1e-6  # radians: tangents that differ by more make a sharp corner
_NODE_TURN = 0.04  # radians of tangent turning between RMF nodes (RMF error ~ 3e-9 rad on a helix)
_FLAT = 1e-9  # curvature times length below which the Frenet normal is not trusted
_POINTWISE_JUMP = 1e-3  # radians: a larger jump of the Frenet normal at a vertex goes the RMF way
_CLOSED_TWIST = 1e-9  # radians: a smaller closing twist of the RMF is not what keeps a ring open


def frame_matrix(normal, binormal, tangent):
    """Stack column vectors into frames (m, 3, 3) with columns N, B, TG."""
    return np.stack([normal, binormal, tangent], axis=-1)


def default_normal(tangent):
    """A deterministic normal for straight trajectories.

    The global axis least aligned with the tangent (X first, then Y, then Z), made
    orthogonal to it: a trajectory along Z gets N = X and B = Y, so a section sketched in the
    XY plane keeps its look.
    """
    tangent = np.atleast_2d(tangent)
    axes = np.eye(3)
    dots = np.abs(tangent @ axes.T)
    ref = axes[np.argmin(dots + np.array([0.0, 1e-9, 2e-9]), axis=1)]
    n = ref - np.sum(ref * tangent, axis=1, keepdims=True) * tangent
    return unit(n)


def rotate_about(v, axis, angle):
    """Rodrigues rotation of vectors ``v`` about unit ``axis`` by ``angle`` (all broadcast)."""
    angle = np.asarray(angle, dtype=float)[..., None]
    c, s = np.cos(angle), np.sin(angle)
    return v * c + cross(axis, v) * s + axis * np.sum(axis * v, axis=-1, keepdims=True) * (1 - c)


def signed_angle(a, b, axis):
    """Angle turning unit vector a into b about ``axis`` (both orthogonal to it), in (-pi, pi]."""
    return np.arctan2(np.sum(cross(a, b) * axis, axis=-1), np.sum(a * b, axis=-1))


def minimal_rotation(t0, t1):
    """Quaternions of the smallest rotations taking unit t0 to t1 (identity when equal)."""
    axis = cross(t0, t1)
    sin = np.linalg.norm(axis, axis=-1)
    cos = np.sum(t0 * t1, axis=-1)
    angle = np.arctan2(sin, cos)
    safe = np.where(sin[..., None] > 1e-15, axis / np.maximum(sin, 1e-300)[..., None], np.array([1.0, 0.0, 0.0]))
    return quat.from_axis_angle(safe, np.where(sin > 1e-15, angle, 0.0))


def double_reflection(x0, t0, x1, t1):
    """Quaternions of the double-reflection steps from (x0, t0) to (x1, t1).

    The first mirror is the bisector plane of the chord x0 x1, the second the plane that then
    sends the reflected tangent onto t1; their product is the rotation q = n2 n1 (pure
    quaternions), which carries a frame from one point to the other with fourth-order accuracy
    in rotation-minimizing motion.
    """
    v1 = x1 - x0
    c1 = norm(v1, keepdims=True)
    n1 = v1 / np.where(c1 > 0, c1, 1.0)
    t_l = t0 - 2.0 * np.sum(n1 * t0, axis=-1, keepdims=True) * n1
    v2 = t1 - t_l
    c2 = norm(v2, keepdims=True)
    n2 = v2 / np.where(c2 > 0, c2, 1.0)
    q = np.concatenate([-np.sum(n2 * n1, axis=-1, keepdims=True), cross(n2, n1)], axis=-1)
    degenerate = (c1[..., 0] <= 1e-14) | (c2[..., 0] <= 1e-14)
    if np.any(degenerate):
        q[degenerate] = minimal_rotation(t0[degenerate], t1[degenerate])
    return q


class FrameField:
    """The frames of one mode along a path; ``at(s)`` gives them as (m, 3, 3) arrays.

    ``located`` may pass what :meth:`Path.locate_evaluate` (s, 2) already returned for these s,
    so a caller that needs positions too inverts the arc length only once. ``breaks`` lists the
    arc lengths where the frame is continuous but not smooth (ends of straight stretches, knots
    where the Frenet frame loses its smoothness): surfaces get an edge there.
    """

    def __init__(self, path, mode="Frenet", up=None, spread_closing_twist=True):
        if mode not in FRAME_MODES:
            raise InputError("unknown FrameMode %r: use one of %s" % (mode, ", ".join(FRAME_MODES)))
        self.path = path
        self.mode = mode
        self.spread_closing_twist = spread_closing_twist
        self.straight = [c.is_straight() for c in path.curves]
        self.up = None
        if mode == "UpVector":
            up = np.asarray(up if up is not None else (0.0, 0.0, 1.0), dtype=float)
            if up.shape != (3,) or not np.all(np.isfinite(up)) or np.linalg.norm(up) == 0:
                raise InputError("the up vector must be a non-zero direction (x, y, z), got %r" % (up,))
            self.up = up / np.linalg.norm(up)
        self.corners = self._find_corners()
        # the Frenet frame is only C0 where the path is C2 but not C3 (every knot of a cubic)
        self.breaks = path.breaks_below(3) if mode == "Frenet" else np.zeros(0)
        self._roll = None
        self.pointwise = False
        if mode == "Fixed":
            self.first = FrameField(path, "Frenet").at(np.array([0.0]))[0]
            return
        self._joint_ramps = None
        self.pointwise = mode == "Frenet" and self._regular_frenet()
        if self.pointwise:
            return
        self._build_nodes()
        self._build_rmf()
        if mode == "RotationMinimizing":
            self._closing = self._closing_twist() if (path.closed and spread_closing_twist) else 0.0
        else:
            self._build_roll()

    def closing_error(self):
        """Why the frame does not come back to itself around a closed trajectory, as a message
        naming the frame and the fix, or None when it does. Every mode closes (the closing
        vertex is ramped like the others, the RMF's closing twist spread) but
        RotationMinimizing with SpreadClosingTwist off, which comes back turned by the
        trajectory's closing twist."""
        if not (self.path.closed and self.mode == "RotationMinimizing" and not self.spread_closing_twist):
            return None
        twist = self._closing_twist()
        if abs(twist) <= _CLOSED_TWIST:
            return None
        return (
            "the cone ends where it starts but its RotationMinimizing frame comes back turned by %.4g degrees "
            "about the trajectory after the loop (SpreadClosingTwist is off), so the end section is turned from the "
            "start one and the two end faces overlap; turn SpreadClosingTwist on, or use FrameMode Frenet"
            % np.degrees(twist)
        )

    # ----------------------------------------------------------------------- vertices
    def _find_corners(self):
        """(joint index, angle) of every vertex where the tangent turns (G1 corners)."""
        path = self.path
        n = len(path.curves)
        pairs = [(i, i + 1) for i in range(n - 1)]
        if path.closed:
            pairs.append((n - 1, 0))
        corners = []
        for i, j in pairs:
            fi, fj = path.fast[i], path.fast[j]
            a = unit_tangent(fi.end_derivatives()[1][:, None], True, fi.scales)[0]
            b = unit_tangent(fj.end_derivatives()[0][:, None], False, fj.scales)[0]
            angle = float(np.arccos(clip(a @ b, -1.0, 1.0)))
            if angle > np.pi - 1e-6:
                s = path.offsets[j] if j else path.length
                raise TrajectoryError(
                    "the trajectory turns back on itself at s=%.6g mm (between edges %d and %d): a section "
                    "cannot turn by 180 degrees there; remove the reversal" % (s, i + 1, j + 1)
                )
            if angle > _CORNER_ANGLE:
                corners.append((i, j, angle))
        return corners

    def _regular_frenet(self):
        """True when the Frenet frame is defined and continuous all along, so it can be used as
        it is: no straight curve, no corner, curvature away from zero at 16 probes per knot
        span, no flip of the normal between probes (an inflection always flips it) and the same
        normal on both sides of every vertex."""
        if self.corners or any(self.straight):
            return False
        path = self.path
        ends = []
        for i, curve in enumerate(path.fast):
            lo, hi = curve.domain
            probe = np.linspace(lo, hi, 16 * len(curve.a) + 2)
            d = curve.evaluate(probe, 3)
            tangent = unit_tangent(d, False, curve.scales)
            perp = d[2] - np.sum(d[2] * tangent, axis=-1, keepdims=True) * tangent
            speed2 = np.sum(d[1] * d[1], axis=-1)
            if np.any(norm(perp) / np.maximum(speed2, 1e-300) * path.length <= 1e3 * _FLAT):
                return False
            normal = unit(perp)
            if np.any(np.sum(normal[1:] * normal[:-1], axis=-1) < 0.5):
                return False
            # the last probe is the end (the span before it); its tangent seen from the left
            # differs only where the curve stops there (a sign by the order of the first
            # derivative that does not vanish)
            if speed2[-1] > (1e-9 * curve.scales[0]) ** 2:
                end_normal = normal[-1]
            else:
                t_end = unit_tangent(d[:, -1:], True, curve.scales)[0]
                end_normal = unit(d[2][-1] - (d[2][-1] @ t_end) * t_end)
            ends.append((normal[0], end_normal, tangent[0]))
        n = len(ends)
        joints = [(i, i + 1) for i in range(n - 1)] + ([(n - 1, 0)] if path.closed else [])
        jumps = [float(signed_angle(ends[i][1], ends[j][0], ends[j][2])) for i, j in joints]
        if not all(abs(a) < _POINTWISE_JUMP for a in jumps):
            return False
        # a small jump of the normal at a vertex (FreeCAD's helix: 1.1e-5 rad at its middle
        # knot) is ramped away half on each side, linear in arc length, as _vertex_ramps does
        # for the RMF-based frame: the frame is then continuous and the ramp turns it by
        # jump / (2 length) per mm at most
        ramps = [[0.0, 0.0] for _ in range(n)]  # per curve: rotation at its start, at its end
        for (i, j), jump in zip(joints, jumps):
            ramps[i][1] += 0.5 * jump
            ramps[j][0] -= 0.5 * jump
        self._joint_ramps = ramps if any(a != 0.0 for r in ramps for a in r) else None
        return True

    # ----------------------------------------------------------------------- RMF
    def _build_nodes(self):
        """Nodes on every curve, spaced so that the tangent turns by about _NODE_TURN."""
        path = self.path
        self.node_s, self.node_x, self.node_t = [], [], []
        for i, (curve, table) in enumerate(zip(path.fast, path.tables)):
            lo, hi = curve.domain
            probe = np.linspace(lo, hi, 8 * len(curve.a) + 2)
            tang = unit_tangent(curve.evaluate(probe, 3), False, curve.scales)
            turning = float(np.sum(np.arccos(clip(np.sum(tang[1:] * tang[:-1], axis=1), -1.0, 1.0))))
            count = int(min(max(np.ceil(turning / _NODE_TURN), 2), 20000)) + 1
            s_local = np.linspace(0.0, table.length, count)
            t = table.parameter_at(s_local)
            t[0], t[-1] = lo, hi
            d = curve.evaluate(t, 3)
            tangents = unit_tangent(d, False, curve.scales)
            d_end = curve.evaluate(np.array([hi]), 3, left=True)
            tangents[-1] = unit_tangent(d_end, True, curve.scales)[0]
            self.node_s.append(path.offsets[i] + s_local)
            self.node_x.append(d[0])
            self.node_t.append(tangents)

    def _initial_normal(self):
        """The RMF's normal at s = 0: the Frenet normal there if it is defined, else the
        Klok-Post normal of the first corner (in the plane of its two edges, thesis II.1.1),
        else the deterministic normal of a straight line."""
        path = self.path
        curve = path.fast[0]
        d = curve.end_derivatives()[0][:, None]
        t0 = unit_tangent(d, False, curve.scales)[0]
        perp = d[2][0] - (d[2][0] @ t0) * t0
        speed2 = float(d[1][0] @ d[1][0])
        if np.linalg.norm(perp) > _FLAT * max(speed2, 1e-300) and not self.straight[0]:
            return unit(perp)
        for i, j, _ in self.corners:
            if all(self.straight[: i + 1]):
                t_out = self.node_t[j][0]
                n = t_out - (t_out @ t0) * t0
                return unit(n)
            break
        return default_normal(t0)[0]

    def _build_rmf(self):
        """Quaternions of the RMF at every node (a running product of double reflections)."""
        n0 = self._initial_normal()
        t0 = self.node_t[0][0]
        q = quat.from_matrix(frame_matrix(n0[None], cross(t0, n0)[None], t0[None]))[0]
        self.node_q = []
        current = [float(c) for c in q]
        for i in range(len(self.node_s)):
            x, t = self.node_x[i], self.node_t[i]
            if i > 0:
                step = minimal_rotation(self.node_t[i - 1][-1][None], t[0][None])[0]
                current = quat.multiply_one(step, current)
            steps = double_reflection(x[:-1], t[:-1], x[1:], t[1:])
            qs = [current]
            for st in steps.tolist():  # Python floats: the product is then 3.6x faster
                current = quat.multiply_one(st, current)
                qs.append(current)
            self.node_q.append(np.array(qs))

    def _rmf_at(self, index, s, x, tangent):
        """RMF normals on curve ``index`` at arc lengths s with positions x and unit tangents."""
        if self.straight[index]:
            # a straight curve (poles on the chord to 1e-9 of its length): its tangent does not
            # turn, so the frame is its first node's all along (a double reflection between two
            # points of one line is the identity); only the numpy calls of one projection
            first = quat.to_matrix(self.node_q[index][:1])[0][:, 0]
            return unit(first[None, :] - (tangent @ first)[:, None] * tangent)
        ns = self.node_s[index]
        last = len(ns) - 1
        k = clip(np.searchsorted(ns, s, side="right") - 1, 0, last)
        nx, nt, nq = self.node_x[index], self.node_t[index], self.node_q[index]
        q = quat.multiply(double_reflection(nx[k], nt[k], x, tangent), nq[k])
        if last > 0:
            # carried from the nodes on both sides and blended by a quintic smoothstep, so the
            # frame is C2 across the nodes: carried from one node alone, by a double reflection
            # whose second derivative differs at the two ends of a step, its second derivative
            # jumps at every node (by twice its size near the tight bend of FreeCAD's 64-turn
            # helix), a kink of the pole tracks under which the normals' sampling could not
            # converge. The two frames differ by the method's error (3e-9 rad on a helix).
            k1 = np.minimum(k + 1, last)
            q1 = quat.multiply(double_reflection(nx[k1], nt[k1], x, tangent), nq[k1])
            q1 = np.where(np.sum(q * q1, axis=-1, keepdims=True) < 0.0, -q1, q1)
            gap = ns[k1] - ns[k]
            with np.errstate(divide="ignore", invalid="ignore"):
                u = np.where(gap > 0, clip((s - ns[k]) / np.where(gap > 0, gap, 1.0), 0.0, 1.0), 0.0)
            w = (u * u * u * (10.0 - 15.0 * u + 6.0 * u * u))[:, None]
            q = (1.0 - w) * q + w * q1
            q = q / norm(q, keepdims=True)
        frames = quat.to_matrix(q)
        normal = frames[..., 0]
        normal = unit(normal - np.sum(normal * tangent, axis=-1, keepdims=True) * tangent)
        return normal

    def _closing_twist(self):
        """Angle the RMF has turned about the tangent after a loop of a closed trajectory."""
        t0 = self.node_t[0][0]
        start = quat.to_matrix(self.node_q[0][0])[:, 0]
        end_q = self.node_q[-1][-1]
        step = minimal_rotation(self.node_t[-1][-1][None], t0[None])[0]
        end = quat.to_matrix(quat.multiply_one(step, end_q))[:, 0]
        return float(signed_angle(start, end, t0))

    # ----------------------------------------------------------------------- roll (Frenet, UpVector)
    def _rule_angles(self, index, s, d, tangent, normal):
        """Roll angle of the mode's own frame relative to the RMF normal, and where it holds."""
        if self.mode == "Frenet":
            perp = d[2] - np.sum(d[2] * tangent, axis=-1, keepdims=True) * tangent
            speed2 = np.sum(d[1] * d[1], axis=-1)
            size = norm(perp)
            curvature = size / np.maximum(speed2, 1e-300)
            ok = (curvature * self.path.length > _FLAT) & (speed2 > 0)
            if self.straight[index]:
                ok[:] = False
            target = unit(perp)
        else:
            b = self.up - np.sum(self.up * tangent, axis=-1, keepdims=True) * tangent
            size = norm(b)
            if np.any(size < 1e-6):
                where = s[np.argmin(size)]
                raise TrajectoryError(
                    "with FrameMode UpVector the trajectory must never run along the up vector, but it does at "
                    "s=%.6g mm; tilt the up vector or use another frame mode" % where
                )
            target = cross(unit(b), tangent)
            ok = np.ones(len(s), dtype=bool)
        return signed_angle(normal, target, tangent), ok

    def _build_roll(self):
        """Nodal roll angles: the rule where it holds, made continuous along the whole path,
        linear in s across the stretches where it does not (thesis III.2.4.3), and the ramps
        that keep the frame continuous at vertices where the rule jumps."""
        ok_all, raw_all = [], []
        for i in range(len(self.node_s)):
            s = self.node_s[i]
            curve = self.path.fast[i]
            t = self.path.tables[i].parameter_at(s - self.path.offsets[i])
            d = curve.evaluate(t, 3)
            d[:, -1] = curve.end_derivatives()[1]
            normal = quat.to_matrix(self.node_q[i])[..., 0]
            raw, ok = self._rule_angles(i, s, d, self.node_t[i], normal)
            raw_all.append(raw)
            ok_all.append(ok)
        s_all = np.concatenate(self.node_s)
        ok = np.concatenate(ok_all)
        phi = np.concatenate(raw_all)
        good = np.nonzero(ok)[0]
        breaks = []
        closed = self.path.closed
        twist = self._closing_twist() if closed else 0.0
        if len(good) == 0:
            phi[:] = 0.0
        else:
            steps = self._reconcile(np.diff(phi[good]))
            phi[good] = phi[good[0]] + np.concatenate([[0.0], np.cumsum(steps)])
            # a large step between neighbouring nodes of one curve is a jump the rule cannot
            # follow: the roll is interpolated across it like a straight stretch (jumps at
            # vertices, between curves, are ramped instead)
            curve_of = np.concatenate([np.full(len(ns), i) for i, ns in enumerate(self.node_s)])
            adjacent = (np.diff(good) == 1) & (np.diff(curve_of[good]) == 0)
            wild = adjacent & (np.abs(steps) > np.pi / 4)
            ok[good[1:][wild]] = False
            good = np.nonzero(ok)[0]
        bad = ~ok
        if np.any(bad) and (closed or len(good)):
            anchor_s, anchor_phi = s_all[good], phi[good]
            if closed:
                # a stretch without the rule that runs over the closing vertex is one stretch:
                # the anchors' images one loop away close it (the RMF comes back turned by
                # ``twist``); with no anchor at all, the frame starts as the RMF does
                if len(good) == 0:
                    anchor_s, anchor_phi = np.zeros(1), np.zeros(1)
                loop = _wrap_angle(anchor_phi[0] - twist - anchor_phi[-1])
                anchor_s = np.concatenate([[anchor_s[-1] - self.path.length], anchor_s, [anchor_s[0] + self.path.length]])
                anchor_phi = np.concatenate([[anchor_phi[0] - loop], anchor_phi, [anchor_phi[-1] + loop]])
            phi[bad] = np.interp(s_all[bad], anchor_s, anchor_phi)
            for e in np.nonzero(np.diff(bad.astype(int)) != 0)[0]:
                breaks.append(float(s_all[e if bad[e + 1] else e + 1]))
        self._roll = []
        start = 0
        for i in range(len(self.node_s)):
            n = len(self.node_s[i])
            self._roll.append({"phi": phi[start:start + n], "ok": ok[start:start + n], "offset": np.zeros(n)})
            start += n
        self._vertex_ramps(twist)
        self.breaks = np.union1d(self.breaks, np.array(sorted(set(breaks))))

    def _reconcile(self, steps):
        """Steps of the roll between consecutive defined values: the smallest turn, and for the
        Frenet frame an inversion of the normal where the two values are about 180 degrees apart
        (an inflection, or a straight stretch between opposite normals: thesis III.2.4.2-3)."""
        steps = _wrap_angle(steps)
        if self.mode == "Frenet":
            flip = np.abs(steps) > np.pi - 0.1
            steps = np.where(flip, steps - np.sign(steps) * np.pi, steps)
        return steps

    def _vertex_ramps(self, twist):
        """Where two curves meet with different rolls, ramp half the jump away on each side.

        The nodal rolls are already reconciled along the path, so the jump across a vertex is
        the smallest one (or what is left of an inversion). The closing vertex of a closed
        trajectory is one too (FreeCAD's periodic interpolation is only C1 there, so the
        Frenet normal jumps): there the frame must come back to itself after the RMF has
        turned by ``twist``, so its jump is the smallest modulo 2 pi, not pi (the Frenet
        normal of the other sign would turn the section over). A curve alone in its loop
        takes both ramps: the jump spread linearly over the loop."""
        n = len(self._roll)
        pairs = [(i, i + 1) for i in range(n - 1)] + ([(n - 1, 0)] if self.path.closed else [])
        for i, j in pairs:
            left, right = self._roll[i], self._roll[j]
            if not (left["ok"][-1] and right["ok"][0]):
                continue
            jump = right["phi"][0] - left["phi"][-1]
            if j == 0:
                jump = _wrap_angle(jump - twist)
            if abs(jump) < 1e-12:
                continue
            si, sj = self.node_s[i], self.node_s[j]
            left["offset"] = left["offset"] + 0.5 * jump * (si - si[0]) / (si[-1] - si[0])
            right["offset"] = right["offset"] - 0.5 * jump * (sj[-1] - sj) / (sj[-1] - sj[0])

    def _roll_at(self, index, s, d, tangent, normal):
        """Roll angles on curve ``index``: the rule where it holds, else the interpolated nodal
        values; plus the vertex ramps."""
        r = self._roll[index]
        ns = self.node_s[index]
        guide = np.interp(s, ns, r["phi"])
        k = clip(np.searchsorted(ns, s, side="right") - 1, 0, len(ns) - 2)
        rule_ok = r["ok"][k] & r["ok"][k + 1]
        phi = guide.copy()
        if np.any(rule_ok):
            period = np.pi if self.mode == "Frenet" else 2 * np.pi  # the Frenet normal's sign is free
            raw, ok = self._rule_angles(index, s[rule_ok], d[:, rule_ok], tangent[rule_ok], normal[rule_ok])
            chosen = raw + period * np.round((guide[rule_ok] - raw) / period)
            phi[rule_ok] = np.where(ok, chosen, guide[rule_ok])
        return phi + np.interp(s, ns, r["offset"])

    # ----------------------------------------------------------------------- evaluation
    def _tangents(self, index, t, d):
        """Unit tangents on curve ``index`` from d = (C, C', C''); where C' vanishes, from the
        third derivative too."""
        curve = self.path.fast[index]
        speed = norm(d[1], keepdims=True)
        if (speed <= 1e-9 * curve.scales[0]).any():
            return unit_tangent(curve.evaluate(t, 3), False, curve.scales)
        return d[1] / np.where(speed > 0, speed, 1.0)  # unit_tangent(d) where C' does not vanish

    def at(self, s, located=None):
        s = np.atleast_1d(np.asarray(s, dtype=float))
        if self.mode == "Fixed":
            return np.broadcast_to(self.first, (len(s), 3, 3)).copy()
        idx, t, d = located if located is not None else self.path.locate_evaluate(s, 2)
        if self.pointwise:
            if len(self.path.fast) == 1:
                tangent = self._tangents(0, t, d)
            else:
                tangent = np.empty((len(s), 3))
                for i in np.unique(idx):
                    m = idx == i
                    tangent[m] = self._tangents(i, t[m], d[:, m])
            normal = unit(d[2] - np.sum(d[2] * tangent, axis=-1, keepdims=True) * tangent)
            if self._joint_ramps is not None:
                path = self.path
                ramps = np.asarray(self._joint_ramps)[idx]
                w = clip((s - path.offsets[idx]) / np.diff(path.offsets)[idx], 0.0, 1.0)
                normal = rotate_about(normal, tangent, ramps[:, 0] * (1.0 - w) + ramps[:, 1] * w)
            return frame_matrix(normal, cross(tangent, normal), tangent)
        normal = np.empty((len(s), 3))
        tangent = np.empty((len(s), 3))
        for i in np.unique(idx):
            m = idx == i
            di = d[:, m]
            tg = self._tangents(i, t[m], di)
            n = self._rmf_at(i, s[m], di[0], tg)
            if self.mode == "RotationMinimizing":
                phi = -self._closing * s[m] / self.path.length if self._closing else None
            else:
                phi = self._roll_at(i, s[m], di, tg, n)
            if phi is not None:
                n = rotate_about(n, tg, phi)
            normal[m], tangent[m] = n, tg
        normal = unit(normal - np.sum(normal * tangent, axis=1, keepdims=True) * tangent)
        return frame_matrix(normal, cross(tangent, normal), tangent)


def _wrap_angle(a):
    """``a`` plus the multiple of 2 pi that brings it into [-pi, pi]."""
    return a - 2 * np.pi * np.round(a / (2 * np.pi))


def make_frames(path, mode="Frenet", up=None, spread_closing_twist=True):
    """The frame field of ``mode`` (one of :data:`FRAME_MODES`) along ``path``."""
    return FrameField(path, mode, up, spread_closing_twist)
