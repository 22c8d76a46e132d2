"""Pushing from either side of the groove (issue 15, item 2): Push–Move–Reach with the stick and
the robot on the table's +y side. Pushing was learnt from the −y side only; the push from +y,
facing −y, is the same motor primitive turned half round the groove's line (docs/decisions.md,
"Pushing from either side"), and the walks after it cost what the spatial map says from there."""

import math
from dataclasses import replace

import numpy as np
import pytest
from solve_helpers import example_scenario as _scenario

from gnosys_drake.mind.executive import Executive
from gnosys_drake.mind.imagination import Imagination
from gnosys_drake.mind.solve import solve
from gnosys_drake.world.scenario import Trap

STICK_Y = 0.45
ROBOT_Y = 0.93


def _plus_y(repo_root, trap: float | None = None):
    """Push–Move–Reach mirrored: the blue stick at y = +0.45, the robot at y = +0.93 facing −y
    (the scenario's own validation checks the poses); ``trap`` moves the trap (groove fraction)."""
    s = _scenario(repo_root, "push_move_reach")
    s = s.with_objects([replace(o, pose=(0.0, STICK_Y, 0.0)) if o.name == "blue_stick" else o for o in s.objects])
    s = replace(s, robot=replace(s.robot, pose=(0.0, ROBOT_Y, -math.pi / 2)))
    return s if trap is None else s.with_traps([Trap(at=trap)])


def _push_step(plan):
    return next(st for st in plan.steps if st.skill == "push")


@pytest.mark.parametrize("trap, end", [(None, -1), (0.25, 1)])
def test_the_plan_pushes_from_plus_y(repo_root, learnt_memory, trap, end):
    """In imagination: the stick is grasped from the +y side and the ball pushed from there,
    away from the trap (the scenario's at 0.75: left; moved to 0.25: right)."""
    s = _plus_y(repo_root, trap)
    plan = Executive(s, Imagination.from_memory(s, learnt_memory)).plan()
    assert plan.outcome == "feasible", plan.reason
    assert plan.steps[0].skill == "move" and plan.steps[0].args["to"][1] > s.table.center[1]
    push = _push_step(plan)
    assert push.args["facing"] == -1 and push.args["to_end"] == end
    x, y, heading = push.args["stand"]
    assert y > s.table.center[1] + s.table.width / 2 and math.isclose(heading, -math.pi / 2)
    assert "+y side" in plan.reason


def test_the_learnt_side_is_kept(repo_root, learnt_memory):
    """The example as it is (stick and robot on −y): the plan pushes from −y, where it learnt."""
    s = _scenario(repo_root, "push_move_reach")
    push = _push_step(Executive(s, Imagination.from_memory(s, learnt_memory)).plan())
    assert push.args["facing"] == 1 and push.args["stand"][1] < s.table.center[1]


def test_the_walks_from_plus_y_are_the_spatial_maps(repo_root, learnt_memory):
    """The default reward carried to the +y side by the walks' energy (17.21): a factor per
    neuron from the spatial map, near 1 in this room (its two sides are alike, not the same),
    and exactly 1 on the side pushing was learnt from."""
    s = _plus_y(repo_root)
    im = Imagination.from_memory(s, learnt_memory)
    assert np.all(im.walk_transfer(1) == 1.0)
    f = im.walk_transfer(-1)
    assert f.shape == im.pushing.default_reward.shape
    assert np.all(np.isfinite(f)) and np.all((f > 0.8) & (f < 1.25))


def test_the_pushing_postures_are_the_same_from_either_side(repo_root):
    """The symmetry itself: the PMP finds the same joint angles for the grip from +y, facing −y,
    as from −y (the arm works in its own frame; the stand is the −y one turned half round)."""
    from gnosys_drake.diagram import build_diagram
    from gnosys_drake.skills.push import pushing_postures

    gd = build_diagram(_plus_y(repo_root), "physical")
    low, high = pushing_postures(gd, facing=1)
    low_p, high_p = pushing_postures(gd, facing=-1)
    assert np.allclose(low, low_p, atol=1e-3) and np.allclose(high, high_p, atol=1e-3)


# Physically the layout with a trap (pushed to +1, away from it); the plan for both layouts is
# checked in test_the_plan_pushes_from_plus_y (CI's budget).
@pytest.mark.parametrize("trap, end", [(0.25, 1)])
def test_push_move_reach_from_plus_y_physically(repo_root, learnt_memory, trap, end):
    """In the physical world: the ball ends in the closed gripper, lifted, at the first attempt,
    pushed from the +y side toward the end away from the trap; nothing written into the world."""
    s = _plus_y(repo_root, trap)
    report = solve(s, learnt_memory)
    assert report["outcome"] == "success", report["reason"]
    physical = report["physical"]
    assert physical["failed_attempts"] == 0, physical["failures"]
    assert physical["resets"] == 0, physical["reset_what"]
    final = report["final"]
    assert final["held"] == "green_ball"
    ball = np.array(final["objects"]["green_ball"])
    assert ball[2] > s.table.height + 0.03, "lifted above the table"
    assert np.sign(ball[0] - s.table.center[0]) == end, "pushed the way away from the trap"
    push = next(st for st in report["plan"] if st["skill"] == "push")
    assert push["facing"] == -1
