"""The tuned constants of the validity check, in one place.

Lengths are fractions of the section's size (the largest distance of a placed boundary point
from the trajectory), so the check judges a cone the same at any scale. The local fold has none:
it is judged exactly, with the cone's Tolerance as its margin; the end faces' near look takes
the bands' slack. tests/core/test_validity.py pins each constant ("the tuned constants,
pinned") with cases just inside it on either side.
"""

from dataclasses import dataclass


@dataclass(frozen=True)
class CheckTolerances:
    """Every tuned constant of the check, with what it guards."""

    #: at most this many placed rows: the rows' refinement stops there (the cost of the global looks)
    max_rows: int = 720
    #: a row is added where the placed midpoint section is off its neighbours' average by more
    #: than this (of the size): the bands between rows are then nearly flat
    row_chord: float = 0.02
    #: ... or where the section plane turns by more than this many radians between rows
    row_turn: float = 0.2
    #: how far the check's bands can be off the cone (of the size) where the band slack cannot
    #: be measured (the rows are refined to row_chord, a circle's 24-point chords are 0.86 % inside
    #: it); four times this caps the measured slack
    band_slack: float = 0.03
    #: the band slack is the measured deviations (row, sides, quad twist) times this: their sum is
    #: the largest deviation of a quadratic surface, the factor covers the rest
    slack_safety: float = 1.25
    #: parts of the cone closer than this (of the size) count as touching: the solid is refused
    touch: float = 1e-3
    #: the finer looks (touching bands, bands near an end face) sample this many times finer
    #: along p and along the section
    fine: int = 8
    #: sections (and bands) farther apart along the cone than this many section radii are the
    #: global look's; closer ones the local look's, unless the trajectory has turned between them
    apart_radii: float = 2.0
    #: the trajectory has turned between two rows when their chord is below this fraction of the
    #: way along the cone between them
    turned_chord: float = 0.9
    #: two close bands are separate sheets (a contact, not one sheet) when the way along the surface
    #: between them exceeds this many times their distance threshold
    sheet_way: float = 16.0
    #: the built-surface grid stops counting here: so many crossings are a fold, not the chords of
    #: flat triangles, and need no finer look
    crossings_enough: int = 200
    #: the tube certificate (:mod:`.certificate`) cuts the trajectory into intervals of this many
    #: section radii: their length is slack in its far test
    cert_step: float = 0.25
    #: ... its near window is this many times the arc whose chord reaches the far test's
    #: distance at the curvature bound: room for the far test to pass beyond the window
    cert_window: float = 1.05
    #: ... it takes the largest sampled curvature times this (the curvature between samples)
    cert_curvature_safety: float = 1.25
    #: ... and it leaves a profile to the full check where x'(p) falls below this share of its mean
    cert_pace: float = 0.05


#: The tolerances the check uses unless given others.
TOLERANCES = CheckTolerances()
