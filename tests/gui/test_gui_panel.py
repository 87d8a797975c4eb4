"""The cone's task panel in the real FreeCAD GUI (panel_driver.py under Xvfb): inputs in any
order and picked with the panel's buttons, a law point dragged with the mouse, one recompute
after a pause in typing, Cancel restoring everything, the failure marker and the report
view's one line, the preferences page. Closed forms: frustum volumes pi h (r0^2 + r0 r1 + r1^2) / 3.
"""

import math

import pytest

from gui_runner import run_driver


def frustum(r0, r1, h):
    return math.pi * h * (r0 * r0 + r0 * r1 + r1 * r1) / 3.0


@pytest.fixture(scope="module")
def panel(tmp_path_factory):
    return run_driver(tmp_path_factory, "panel_driver.py")


def test_driver_ran_without_errors(panel):
    assert panel["errors"] == [], panel["_log"]


def test_the_command_is_enabled_only_for_usable_selections(panel):
    assert panel["active_on_a_box"] is False  # a solid alone: nothing to sweep
    assert panel["active_on_nothing"] is True  # opens the panel to pick in
    assert panel["active_on_a_section"] is True


def test_inputs_selected_in_reversed_order_make_the_cone(panel):
    """Profile (named so, drawn at the part's size: Length units), section, trajectory."""
    assert panel["reversed_made"] == 1
    assert panel["reversed_inputs"] == ["Path", "Ring", "Profile"]
    assert panel["reversed_units"] == "Length"
    assert panel["reversed_volume"] == pytest.approx(frustum(5.0, 2.5, 60.0), rel=1e-6)
    assert panel["after_undo"] == 0


def test_an_ambiguous_selection_asks_in_the_panel_and_the_pick_button_answers(panel):
    assert panel["ambiguous_question"] == "Other and Path could each be the trajectory: pick the trajectory"
    assert panel["ambiguous_made_before_pick"] == 0
    assert panel["pick_button_says"] == "Done"
    assert panel["ambiguous_made_after_pick"] == 1
    assert panel["ambiguous_listed"] == ["Path: Edge1"]
    assert panel["ambiguous_cone"] == ["Path", ["Edge1"], "Ring", "OK"]
    assert panel["ambiguous_volume"] == pytest.approx(math.pi * 25 * 60, rel=1e-6)


def test_an_empty_selection_opens_the_panel_and_cancel_removes_what_it_made(panel):
    assert panel["empty_made"] == 2
    assert panel["empty_after_cancel"] == 1


def test_dragging_the_profiles_end_point_gives_the_frustum_after_one_recompute(panel):
    assert panel["plot_points_before"] == [[0.0, 1.0], [1.0, 1.0]]
    (x0, y0), (x1, y1) = panel["plot_points_after"]
    assert (x0, y0, x1) == (0.0, 1.0, 1.0)  # the end stays at the trajectory's end
    assert y1 > 1.2  # dragged 40 px up
    assert panel["profile_points_property"] == panel["plot_points_after"]
    assert panel["recomputes_right_after_drag"] == 0
    assert panel["recomputes_after_pause"] == 1
    volume, exact = panel["volume_after_drag"]
    assert volume == pytest.approx(exact, rel=1e-6)
    assert exact == pytest.approx(frustum(5.0, 5.0 * y1, 60.0))


def test_points_are_added_by_double_click_removed_by_delete_and_typed_in_the_table(panel):
    assert panel["points_after_double_click"] == 3 and panel["table_rows"] == 3
    assert panel["points_after_delete"] == 2
    assert panel["first_point_after_table"] == [0.0, 0.8]


def test_typing_recomputes_once_after_the_pause_not_per_keystroke(panel):
    assert panel["recomputes_while_typing"] == 0
    assert panel["recomputes_after_typing"] == 1
    assert panel["scale_typed"] == 1.25


def test_the_other_laws_show_and_edit_in_the_same_plot(panel):
    assert panel["other_laws"] == {"Twist": ["twist", 2, True], "Profile 2": ["profile", 2, True],
                                   "Orientation about N": ["orientation", 2, True]}
    points = panel["twist_points"]
    assert len(points) == 3 and points[0] == [0.0, 0.0] and points[-1] == [1.0, 0.0]


def test_cancel_restores_everything_even_after_a_command_ran(panel):
    """Fit all (a command) ran while the panel was open: the panel's changes stayed in its own
    transaction, and Cancel took them all back."""
    assert "GeneralizedCone" in panel["objects_before_cancel"]
    assert panel["cancel_restores"] == [0, 0, 1.0]


def test_a_failure_keeps_the_shape_says_one_line_and_marks_its_place(panel):
    # the fold is all along the arc: the check reports one place on it, and the marker is there
    status = panel["failed_status"]
    assert status.startswith("local-overlap: the section reaches the centre of curvature at p=")
    (place,) = panel["failed_places"]
    assert 0.0 < place < 1.0
    assert float(status.split("p=")[1].split(" ")[0]) == pytest.approx(place, abs=1e-4)
    assert panel["failed_volume_kept"] is True
    assert "Invalid" in panel["failed_state"]  # FreeCAD's failed-feature state: the tree marks it
    text = panel["report_text"]
    lines = [line.split("  ", 1)[-1] for line in text.splitlines() if "the section reaches the centre" in line]
    if panel["freecad_version"] >= 1:
        # FreeCAD 1.x prints its own "<label>: <message>" (the exception's line for developers,
        # "pyException: ...", is held back)
        assert [line.split(": local-overlap")[0] for line in lines] == ["Bent"], text
    else:
        assert [line.split(": local-overlap")[0] for line in lines] == ["GenCone error: Bent"], text
    assert "Traceback" not in text
    assert panel["marker_shown"] is True
    assert panel["failed_icon"] == "GenCone_Cone_failed.svg" and panel["fixed_icon"] == "GenCone_Cone.svg"
    assert panel["findings_listed"] == 1 and panel["marker_chosen"] == 0
    assert panel["marker_gone_when_fixed"] is True


def test_preferences_give_new_cones_their_defaults_and_have_a_page(panel):
    assert panel["preference_defaults"] == [0.0005, "RotationMinimizing"]
    assert panel["preferences_page"] == [True, ["angularTolerance", "frameMode", "livePreview", "tolerance"]]


def test_the_help_button_opens_a_shipped_file(panel):
    assert panel["help_file"] is True


def test_the_junction_panel_edits_the_tension_with_one_recompute_and_cancel_restores(panel):
    """A line and a tangent arc joined to a straight cone (the path the old junction refused)."""
    assert panel["junction_names"] == ["Bend", "Straight"]
    assert panel["junction_recomputes_at_once"] == 0 and panel["junction_recomputes_after_pause"] == 1
    assert panel["junction_tension"] == [0.5, "OK", True]
    assert panel["junction_after_cancel"] == [1.0, True]


def test_the_busy_bar_shows_only_once_recomputes_take_over_half_a_second(panel):
    """A fast cone's recompute shows no bar; a 1.2 s one shows it from the second recompute on
    (the panel learns from the first), and it is gone afterwards."""
    assert panel["busy_on_a_fast_recompute"] is False
    first, second, threshold = panel["busy_on_slow_recomputes"]
    assert (first, second, threshold) == (False, True, 0.5)
    assert panel["busy_hidden_after"] is True


def test_edges_are_added_and_removed_in_the_panel(panel):
    """A line and a tangent arc of one object: the cone on the line alone gets the arc added
    (volume pi r^2 (40 + 20 pi / 2), Pappus on the arc), then loses the line; Cancel restores."""
    edges, status, ratio = panel["edges_added"]
    assert edges == ["Edge1", "Edge2"] and status == "OK"
    assert ratio == pytest.approx(1.0, rel=1e-6)
    assert panel["edges_after_remove"] == ["Edge2"]
    assert panel["edges_after_cancel"] == ["Edge1"]
