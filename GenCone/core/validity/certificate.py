"""The tube certificate: a proof of validity for the commonest cones, without comparing sections.

Most cones users build are tubes: a section kept in the normal plane of a smooth trajectory,
within some radius rho of it, moving steadily along it. Such a cone is valid when the
trajectory has room for rho (its reach), and that is cheap to prove:

* Near (the local fold and its neighbourhood). Let X lie in the sections at arc lengths t and
  u, d = |u - t|: then g(v) = (X - c(v)) . T(v) vanishes at both, so (Rolle) its derivative
  g'(v) = -1 + kappa(v) (X - c(v)) . N(v) vanishes at some v between them, where therefore
  |X - c(v)| >= 1 / kappa, kappa the largest curvature. With e the nearer of t and u to v,
  delta = |v - e| <= d / 2, X - c(e) normal to T(e) and |c(v) - c(e) - (v - e) T(e)| <=
  kappa delta^2 / 2: |X - c(v)|^2 <= rho^2 + (1 + kappa rho) delta^2. So where
  kappa^2 (rho^2 + (1 + kappa rho) W^2 / 4) < 1, no two sections within W of each other along
  the trajectory meet. The same bound keeps the cone immersed (dF/dp has the component
  x'(p) (1 - kappa (w . N)) > 0 along T, while every other derivative lies in the section
  plane), so there is no local fold.
* Far. The trajectory is cut into n intervals of arc length h; the part of the cone over
  interval i lies in the ball of radius h / 2 + rho about the interval's middle point m_i.
  Intervals that hold two points farther apart along the trajectory than W must have
  |m_i - m_j| > h + 2 rho + touch: their balls, hence their parts of the cone, are apart by
  more than the check's touching distance. W is the arc whose chord, bent at the curvature
  bound (chord >= 2 sin(kappa a / 2) / kappa), just exceeds that distance, with
  ``cert_window`` to spare: the pairs the near test leaves to the far one are then far enough
  apart in space wherever the trajectory does not come back near itself. Where it does, but the
  closest middles leave room (a spring's turns a little more than 2 rho apart), the intervals are
  shortened to that room and the far test runs again (``_ROUNDS`` times at most).

Every point of the built surface is within Tolerance of the exact cone, so rho here is the
section's reach plus Tolerance. The certificate only accepts; when it cannot prove validity
(a section too large for the bends, a trajectory coming back near itself, or a cone outside its
scope: morphs, orientation keys, corners, a closed trajectory whose cone is not a ring, a
profile that turns back or stalls, a Fixed frame) the full check decides. The sampled quantities are the trajectory's
curvature (times ``cert_curvature_safety``), the profile's scales and the section's extent (each
with the largest step between samples added); positions and arc lengths are exact.
"""

from dataclasses import dataclass

import numpy as np

from ..cone import ConeSampler, matched_profiles
from ..linalg import cross
from ..path import CircularArc
from .broadphase import near_pairs
from .rows import curve_params, placed, sample_section

# Profile samples for the scales and x'(p); knots of point-based laws are uniform in p, so this
# puts 1024 / (points - 1) samples between consecutive profile points.
_PROFILE_SAMPLES = 1025
# Section samples per curve: curve_params times this many.
_SECTION_FACTOR = 8
# Above this many trajectory intervals the certificate is not worth its memory: the full check.
_MAX_INTERVALS = 200000
# Curvature samples per knot span of the trajectory's curves (besides the intervals' ends and
# middles): a span's curvature is a smooth function sampled well at this density.
_SPAN_SAMPLES = 16
# Rounds of the far test: where two passes of the trajectory come closer than the intervals'
# slack allows, the intervals are shortened (to the slack the closest pair leaves) and it runs again.
_ROUNDS = 4
# Block pairs measured at once by the far test (memory: this times 64^2 distances at most).
_BLOCK_PAIRS = 256


@dataclass(frozen=True)
class Certificate:
    """What :func:`certify` found: ``valid`` (proved), else ``reason`` (why not proved)."""

    valid: bool
    reason: str = ""
    radius: float = 0.0  # rho: the section's reach from the trajectory, Tolerance included
    curvature: float = 0.0  # kappa: the trajectory's largest curvature, times the safety
    window: float = 0.0  # W
    step: float = 0.0  # h
    intervals: int = 0  # n


def certify(spec, prepared, tol, tolerances):
    """The :class:`Certificate` of ``spec`` (its :class:`Prepared` data, Tolerance ``tol`` and
    the check's :class:`CheckTolerances`)."""
    out_of_scope = _scope(spec, prepared)
    if out_of_scope:
        return Certificate(False, out_of_scope)
    p = np.linspace(0.0, 1.0, _PROFILE_SAMPLES)
    if spec.profile.breaks:
        p = np.union1d(p, np.asarray(spec.profile.breaks, dtype=float))
    x, y = spec.profile.evaluate(p)
    pace = np.diff(x) / np.diff(p)
    if not np.all(pace >= tolerances.cert_pace * max(float(x[-1] - x[0]), 0.0)) or x[-1] <= x[0]:
        return Certificate(False, "the profile stalls or turns back along the trajectory")
    scales, least = y, float(np.min(y))
    if spec.profile2 is not None:
        y2 = matched_profiles(spec)[0].scale(p)
        scales, least = np.maximum(y, y2), min(least, float(np.min(y2)))
    if not least > 0.0:
        return Certificate(False, "a section shrinks to a point")
    scale = float(scales.max() + np.abs(np.diff(scales)).max(initial=0.0))
    size = scale * _section_extent(spec.section)
    rho = size + tol

    path = spec.trajectory
    s0, s1 = float(np.clip(x[0], 0, 1)) * path.length, float(np.clip(x[-1], 0, 1)) * path.length
    loop = bool(path.closed and s1 - s0 >= path.length * (1.0 - 1e-12))
    if loop and not _ring(spec, prepared, tol):
        return Certificate(False, "a closed trajectory whose cone does not close into a ring")
    step = tolerances.cert_step * rho
    spans = _span_curvature(path, s0, s1)  # the same every round; the middles' are added to it
    found = {}
    for _ in range(_ROUNDS):
        n = int(max(np.ceil((s1 - s0) / step), 8))
        if n > _MAX_INTERVALS:
            return Certificate(False, "the trajectory is too long for the section's size (%d intervals)" % n,
                               **found)
        h = (s1 - s0) / n
        middles = s0 + h * (np.arange(n) + 0.5)
        d = path.evaluate(middles, 2)
        kappa = tolerances.cert_curvature_safety * max(spans, _curvature(d))
        touch = tolerances.touch * size
        gap = h + 2.0 * rho + touch
        if not kappa * gap < 2.0:
            return Certificate(False, "the section is too large for the trajectory's bends", **found)
        window = tolerances.cert_window * (h + 2.0 * np.arcsin(0.5 * kappa * gap) / kappa if kappa > 0 else h + gap)
        near = kappa * np.sqrt(rho ** 2 + (1.0 + kappa * rho) * (0.5 * window) ** 2)
        found = dict(radius=rho, curvature=kappa, window=window, step=h, intervals=n)
        if not near < 1.0:
            return Certificate(False, "the section is too large for the trajectory's bends (%.3g)" % near, **found)
        # intervals i < j hold points farther apart than the window when (j - i + 1) h > window;
        # middles k h apart with (W - h) <= k h <= pi / kappa are apart by Schur's comparison
        # (a chord is at least the chord of the arc of curvature kappa as long: >= gap by W's choice)
        skip = int(np.floor(window / h))
        if kappa > 0:
            skip = max(skip, int(np.floor(np.pi / (kappa * h))) + 1)
        pair, closest = _close_pair(d[0], h, gap, skip, loop)
        if pair is None:
            return Certificate(True, **found)
        # the closest middles leave this room beyond what two sections need: shorter intervals
        # (less slack) may prove them apart; none can where there is no room
        room = closest - 2.0 * rho - touch
        if not room > 0.0:
            break
        step = max(min(0.5 * h, 0.45 * room), h / 16.0)
    return Certificate(False, "the trajectory comes back near itself (s=%.6g and s=%.6g mm)"
                       % tuple(middles[np.asarray(pair)]), **found)


def _curvature(d):
    """The largest curvature at the points whose derivatives are ``d`` (:meth:`Path.evaluate`,
    order 2)."""
    return float(np.max(np.linalg.norm(cross(d[1], d[2]), axis=1) / np.linalg.norm(d[1], axis=1) ** 3))


def _span_curvature(path, s0, s1):
    """The largest curvature of ``path`` between arc lengths s0 and s1 at _SPAN_SAMPLES points
    of every knot span of its curves that reaches into [s0, s1] (the intervals' middles are
    sampled besides). Only the spans' ends are located by arc length (its Gauss sums cost more
    than the curvature: 10 000 spans, a path imported with a knot per mm)."""
    kappa = 0.0
    for i, fast in enumerate(path.fast):
        ends = path.arc_length_of(i, np.concatenate([fast.a, fast.a + fast.h]))
        inside = (ends[len(fast.a):] >= s0) & (ends[:len(fast.a)] <= s1)
        a, h = fast.a[inside], fast.h[inside]
        t = (a[:, None] + h[:, None] * np.linspace(0.0, 1.0, _SPAN_SAMPLES + 1)[None, :]).ravel()
        if len(t):
            kappa = max(kappa, _curvature(fast.evaluate(t, 2)))
    return kappa


def _close_pair(middle, h, gap, skip, loop=False):
    """The closest pair (i, j) of interval middles ``middle`` (n, 3), j >= i + ``skip`` (on a
    ``loop``, ``skip`` or more apart either way round), closer than ``gap``, and their
    distance; (None, inf) when there is none.
    Intervals are h long, so a block of B consecutive ones lies within B h / 2 of its middle
    interval's point: blocks whose balls are apart by more than ``gap`` hold no such pair, and
    only the pairs of the other blocks are measured (the intervals of a block pair far along
    the trajectory but near in space: a coil's next turn). The block pairs come from a grid
    (:func:`.broadphase.near_pairs`), so the cost grows with the trajectory's length, not its square."""
    n = len(middle)
    size = int(np.clip(np.ceil(gap / h), 2, 64))  # blocks about as long as the gap
    blocks = -(-n // size)
    first = np.arange(blocks) * size
    last = np.minimum(first + size, n) - 1
    centre = middle[(first + last) // 2]
    reach = 0.5 * h * (last - first + 1)
    bi, bj = near_pairs(centre, 2.0 * float(reach.max()) + gap)
    # whether some pair of the two blocks is far enough along (the farthest pair's separation)
    low, high = first[bj] - last[bi], last[bj] - first[bi]
    if loop:
        half = (low <= n // 2) & (high >= n // 2)
        high = np.where(half, n // 2, np.maximum(np.minimum(low, n - low), np.minimum(high, n - high)))
    keep = high >= skip
    keep &= np.linalg.norm(centre[bi] - centre[bj], axis=1) <= reach[bi] + reach[bj] + gap
    bi, bj = bi[keep], bj[keep]
    padded = np.full((blocks * size, 3), np.nan)  # a short last block: its missing points meet nothing
    padded[:n] = middle
    padded = padded.reshape(blocks, size, 3)
    offsets = np.arange(size)
    best, closest = None, np.inf
    for lo in range(0, len(bi), _BLOCK_PAIRS):
        a, b = bi[lo:lo + _BLOCK_PAIRS], bj[lo:lo + _BLOCK_PAIRS]
        # squared distances by |x|^2 + |y|^2 - 2 x.y, one batched matrix product instead of a
        # (pairs, size, size, 3) array of differences, about the first block's centre so that
        # nothing cancels; the closest pair's distance is measured again
        x, y = padded[a] - centre[a][:, None, :], padded[b] - centre[a][:, None, :]
        with np.errstate(invalid="ignore"):
            d2 = (np.sum(x * x, axis=2)[:, :, None] + np.sum(y * y, axis=2)[:, None, :]
                  - 2.0 * np.matmul(x, y.transpose(0, 2, 1)))
        apart = (first[b] - first[a])[:, None, None] + offsets[None, None, :] - offsets[None, :, None]
        if loop:
            apart = np.minimum(apart, n - apart)
        with np.errstate(invalid="ignore"):
            d2 = np.where((apart >= skip) & (d2 <= gap * gap * (1.0 + 1e-9)), d2, np.inf)
        k = int(np.argmin(d2))
        if np.isfinite(d2.flat[k]):
            k, u, v = np.unravel_index(k, d2.shape)
            i, j = int(first[a[k]] + u), int(first[b[k]] + v)
            dist = float(np.linalg.norm(middle[i] - middle[j]))
            if dist <= gap and dist < closest:
                best, closest = (i, j), dist
    return best, closest


def _ring(spec, prepared, tol):
    """Whether the cone along a closed trajectory closes into a ring: a closed section placed at
    p = 0 and p = 1 within Tolerance (the build's own rule, GenCone.core.cone._ends_of)."""
    if not spec.section.closed:
        return False
    section = sample_section(spec, tol)
    ends = placed(ConeSampler(spec, section[0], prepared=prepared), section, np.array([0.0, 1.0]))[0]
    return bool(np.linalg.norm(ends[0] - ends[1], axis=1).max() <= tol)


def _scope(spec, prepared):
    """Why ``spec`` is outside the certificate's scope, or ""."""
    if spec.sections:
        return "a morphing section"
    if spec.orientation is not None:
        return "orientation keys"
    if spec.frame_mode == "Fixed":
        return "a Fixed frame"
    if not spec.section.planar:
        return "a 3D section"
    if prepared.profile_turns:
        return "the profile turns back"
    if prepared.frames.corners:
        return "the trajectory has corners"
    return ""


def _section_extent(section):
    """An upper bound of the section's distance from its origin: exact for circular arcs
    (centre's distance plus radius), else the largest of dense samples plus half the longest
    step between them."""
    extent = 0.0
    for curve in section.curves:
        arc = CircularArc.of(curve) if curve.rational else None
        if arc is not None:
            extent = max(extent, float(np.linalg.norm(arc.center[:2])) + arc.radius)
            continue
        pts = curve(curve_params(curve, _SECTION_FACTOR))[:, :2]
        step = float(np.linalg.norm(np.diff(pts, axis=0), axis=1).max(initial=0.0))
        extent = max(extent, float(np.linalg.norm(pts, axis=1).max()) + 0.5 * step)
    return extent
