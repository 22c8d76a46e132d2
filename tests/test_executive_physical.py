"""Imagine, then act (issue 6), in the physical world: the example scenarios solved in the Drake
simulation from the learnt memory (Betty's hook and the two sticks: test_tool_paradigms.py,
test_two_sticks.py). A file of its own, so that the test workers share these long runs out."""

import numpy as np
import pytest
from solve_helpers import example_scenario as _scenario
from solve_helpers import strip_timing as _strip_timing

from gnosys_drake.mind.solve import solve

PENETRATION_BOUND_MM = 2.0  # issue 13 item 3: no object deeper into the table, groove or floor


@pytest.fixture(scope="module")
def push_move_reach(repo_root, learnt_memory):
    """One physical solve of Push–Move–Reach for every check of it here (~40 s)."""
    s = _scenario(repo_root, "push_move_reach")
    return s, solve(s, learnt_memory)


def test_push_move_reach_physically(push_move_reach):
    """Fig. 17.14 in the physical world: the ball ends in the closed gripper, above the table."""
    s, report = push_move_reach
    assert report["outcome"] == "success", report["reason"]
    final = report["final"]
    assert final["held"] == "green_ball"
    assert final["objects"]["green_ball"][2] > s.table.height + 0.03, "lifted above the table"
    assert report["physical"]["actions"] == len(report["plan"])
    assert report["physical"]["failed_attempts"] == 0, "the robot has experienced this trap: no failed attempt"
    # The pushing grip is reached by manipulation (docs/decisions.md, "Grips by manipulation"):
    # nothing is written into the world's state during the solve (the guard would raise).
    assert report["physical"]["resets"] == 0, report["physical"]["reset_what"]


def test_push_move_reach_reports_imagined_beside_real(push_move_reach):
    """Each step acted, its imagined outcome beside the physical one (mind/outcomes.py): the
    walks end where the map said, the push leaves the ball near where the pushing SMS
    anticipated, and the hand holds what the plan imagined after every step."""
    report = push_move_reach[1]
    steps = report["steps"]
    assert [s["skill"] for s in steps] == [s["skill"] for s in report["plan"]]
    assert all(s["attempt"] == 0 and "failed" not in s for s in steps)
    assert all(s["difference"]["held_as_imagined"] for s in steps if "held_as_imagined" in s["difference"])
    walks = [s["difference"] for s in steps if s["skill"] == "move"]
    assert walks and all(d["base_m"] < 0.02 and d["heading_deg"] < 3.0 for d in walks), walks
    (push,) = [s for s in steps if s["skill"] == "push"]
    assert push["difference"]["object_x_m"] < 0.05, push  # the anticipation error of one push episode


def test_push_move_reach_reports_its_deepest_penetration(push_move_reach):
    """The penetration measure (world/penetration.py, tests/test_penetration.py) over the solve."""
    physical = push_move_reach[1]["physical"]
    assert physical["max_penetration_mm"] > 0.0 and physical["max_penetration_object"] in ("blue_stick", "green_ball")


@pytest.mark.xfail(
    strict=True,
    reason="sticks touch static surfaces only by their support spheres: the pushing stick cuts the groove's lip",
)
def test_push_move_reach_keeps_objects_within_2mm(push_move_reach):
    assert push_move_reach[1]["physical"]["max_penetration_mm"] <= PENETRATION_BOUND_MM


def test_playground_reach_physically(repo_root, learnt_memory):
    """The walk to the red ball goes round it (and round the cylinders where it can): the hand
    gets to the ball where it lay, first time."""
    s = _scenario(repo_root, "playground")
    report = solve(s, learnt_memory)
    assert report["outcome"] == "success", report["reason"]
    assert report["physical"]["failed_attempts"] == 0, report["physical"]["failures"]
    assert report["physical"]["resets"] == 0, "a reach without a tool writes nothing into the world"
    ball = np.array(report["final"]["objects"]["red_ball"])
    assert np.hypot(*(ball[:2] - s.object("red_ball").pose[:2])) < 0.01, "the walk did not knock the ball"


@pytest.mark.parametrize("name", ["trap_case_1", "trap_case_2", "trap_case_3"])
def test_the_trap_cases_physically(repo_root, learnt_memory, name):
    """The chapter's three trap cases in the physical world: pushed away from the trap, the
    ball ends in the closed gripper, lifted, with no failed attempt (the robot has met traps)."""
    s = _scenario(repo_root, name)
    report = solve(s, learnt_memory)
    assert report["outcome"] == "success", report["reason"]
    assert report["final"]["held"] == "green_ball"
    assert report["final"]["objects"]["green_ball"][2] > s.table.height + 0.03
    assert report["physical"]["failed_attempts"] == 0, report["physical"]["failures"]
    assert report["physical"]["contradictions"] == 0
    assert report["physical"]["resets"] == 0, report["physical"]["reset_what"]  # the grip by manipulation


def test_stacking_physically(repo_root, learnt_memory):
    s = _scenario(repo_root, "stacking")
    a = solve(s, learnt_memory)
    assert a["outcome"] == "success", a["reason"]
    y, p = (np.array(a["final"]["objects"][n]) for n in ("yellow_cylinder", "purple_cylinder"))
    assert np.hypot(*(y[:2] - p[:2])) < 0.02 and abs(y[2] - p[2] - 0.09) < 0.01, "resting on the purple one"
    assert a["physical"]["resets"] == 0 and a["physical"]["reset_what"] == []
    b = solve(s, learnt_memory)
    assert _strip_timing(a) == _strip_timing(b), "same seed, same physical run"
