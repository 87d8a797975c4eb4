"""The real FreeCAD GUI under Xvfb: the workbench, the command on selected sketches, the task
panel, undo, a screenshot. The driver (gui_driver.py) runs inside FreeCAD and reports in JSON."""

import os

import pytest

from gui_runner import run_driver


@pytest.fixture(scope="module")
def gui_run(tmp_path_factory):
    return run_driver(tmp_path_factory, "gui_driver.py", os.environ.get("GENCONE_GUI_SHOT"))


def test_driver_ran_without_errors(gui_run):
    assert gui_run["errors"] == []


def test_workbench_activates_with_its_command(gui_run):
    assert gui_run["workbench"] == "GenCone"
    assert gui_run["command_registered"]


def test_command_builds_a_cone_from_selected_sketches(gui_run):
    assert gui_run["cones_after_command"] == 1
    assert gui_run["cone_valid"]
    # a quarter arc of radius 60 carrying a circle of radius 8: pi r^2 L
    assert abs(gui_run["cone_volume"] - 3.141592653589793 * 64 * 60 * 3.141592653589793 / 2) < 1.0
    assert gui_run["inputs_hidden"] == [False, False]
    assert gui_run["children"] == ["Trajectory", "Section"]
    assert gui_run["icon_exists"]


def test_a_selection_without_section_opens_the_panel_asking_for_it_and_creates_nothing(gui_run):
    assert gui_run["bad_selection_objects"] == 2
    assert gui_run["bad_selection_message"] == ["pick the section: a closed planar sketch or wire"]


def test_task_panel_ok_commits_and_cancel_reverts(gui_run):
    assert gui_run["task_panel_open"]
    assert gui_run["scale_after_ok"] == 0.5
    assert abs(gui_run["volume_after_ok"] - gui_run["cone_volume"] / 4) < 0.5
    assert gui_run["scale_after_cancel"] == 0.5
    assert gui_run["task_panel_closed"]


def test_undo_removes_the_cone_and_shows_the_inputs(gui_run):
    assert gui_run["cones_after_undo"] == 0
    assert gui_run["inputs_visible_after_undo"] == [True, True]


def test_screenshot_is_saved(gui_run):
    assert gui_run["screenshot"]
    with open(gui_run["_shot"], "rb") as f:
        assert f.read(8) == b"\x89PNG\r\n\x1a\n"


def test_junction_command_joins_two_selected_cones(gui_run):
    assert gui_run["junctions_after_command"] == 1
    assert gui_run["junction_valid"]
    assert gui_run["junction_children"] == ["GeneralizedCone", "SecondCone"]


def test_check_with_occ_command_reports_on_the_selected_cone(gui_run):
    assert gui_run["check_enabled_on_a_sketch"] is False and gui_run["check_enabled_on_a_cone"] is True
    assert len(gui_run["check_message"]) == 1 and "OCC's checks and GenCone's validity check pass" in gui_run["check_message"][0]


def test_branched_cone_command_builds_from_the_selected_tree_and_section(gui_run):
    assert gui_run["branched_after_command"] == 1
    assert gui_run["branched_valid"] is True
    assert gui_run["branched_children"] == ["Tree", "TreeSection"]
    assert gui_run["branched_icon"] is True
    assert gui_run["branched_after_undo"] == 0


def test_branched_cone_command_takes_a_section_per_branch(gui_run):
    """Three branches in 3D, then three circles: one section per branch, in the branches' order."""
    assert gui_run["branched_3d"] == [1, True, ["Ring0", "Ring1", "Ring2"]]
