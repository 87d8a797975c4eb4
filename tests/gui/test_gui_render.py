"""The exact view in the real FreeCAD GUI under Xvfb (render_driver.py): GenCone's ray-traced
picture covers the pixels FreeCAD's own tessellated view covers, from the same camera, in
orthographic and perspective views, and the command shows it."""

import os

import pytest

from gui_runner import run_driver


@pytest.fixture(scope="module")
def render_run(tmp_path_factory):
    return run_driver(tmp_path_factory, "render_driver.py")


def test_driver_ran_without_errors(render_run):
    assert render_run["errors"] == [], render_run["errors"]
    assert render_run["cone_ok"]


@pytest.mark.parametrize("key", ["coverage", "coverage_perspective"])
def test_the_exact_view_covers_the_pixels_freecads_view_covers(render_run, key):
    tess, exact, both, either = render_run[key]
    assert tess > 2000 and exact > 2000
    # the silhouettes differ only along their outlines (FreeCAD's edges and antialiasing: 0.92
    # to 0.95 on FreeCAD 0.20 and 1.0); a view 10% too wide would lose about 0.2 (estimated)
    assert both / either > 0.9, render_run[key]


def test_the_picture_has_the_size_asked_for(render_run):
    assert render_run["sizes"] == [[480, 320], [480, 320]]


def test_the_command_shows_the_picture_at_the_views_size(render_run):
    assert render_run["command_active"] is True
    shown, size, view = render_run["command_window"]
    assert shown and size == view


def test_the_windows_shadows_box_renders_again_with_shadows(render_run):
    box, rewritten, size = render_run["shadows_again"]
    assert box and rewritten and size == render_run["command_window"][2]


def test_other_objects_are_refused_by_name(render_run):
    assert render_run["bad_object"] == "render_exact_view draws GeneralizedCone and BranchedCone objects, not Spine"
