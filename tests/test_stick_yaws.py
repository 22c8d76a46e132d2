"""Sticks at any yaw (issue 13: "a stick lying at yaw 0, ±45° and ±90° is grasped and used to
push"). The executive asks the PMP (``Imagination.pushing_grip``, skills/grip.py) how the hand
gets the stick into a grasp the pushing grip follows from: from the stick's stand, from a stand
along the table where it lies across the arm, or, when no grasp of it as it lies gives that grip
(a stick pointing at the arm), after turning it on the table (a ``regrasp`` step). Every yaw in
[−90°, 90°] gets a plan, from either side of the groove; the plans are acted physically."""

import math
from dataclasses import replace

import numpy as np
import pytest
from solve_helpers import example_scenario

from gnosys_drake.mind.executive import Executive
from gnosys_drake.mind.imagination import Imagination
from gnosys_drake.mind.solve import solve

LENGTH = 0.50  # m: the longest stick that lies at ±90° between the table's edge and the groove
STICK_Y = 0.33


def _turned(repo_root, yaw_deg: float, side: int = 1, x: float = 0.0):
    """Push–Move–Reach with its 0.50 m stick at ``yaw_deg``, its middle at (x, ∓0.33): ``side`` +1
    the table's −y half (the robot there as in the example), −1 the +y half (the robot at y
    +0.93 facing −y)."""
    s = example_scenario(repo_root, "push_move_reach")
    pose = (x, -side * STICK_Y, math.radians(yaw_deg))
    s = s.with_objects([replace(o, pose=pose, length=LENGTH) if o.type == "stick" else o for o in s.objects])
    if side < 0:
        s = replace(s, robot=replace(s.robot, pose=(0.0, 0.93, -math.pi / 2)))
    return s


def _stick_steps(plan):
    return [st for st in plan.steps if st.object == "blue_stick" and st.skill in ("grasp", "regrasp")]


@pytest.mark.parametrize("side", [1, -1])
def test_every_yaw_gets_a_pushing_plan(repo_root, learnt_memory, side):
    """A sweep in imagination: a stick at every yaw from −90° to 90° (15° apart), on either side
    of the groove, is grasped in a plan that pushes the ball with it; each grasp is one the PMP
    imagines giving the pushing grip (its tip on the TCP's −z side, GRIP_FROM_TIP or more from the
    hand), and a turn on the table comes first only where no grasp as it lies does."""
    counts = {"as it lies": 0, "from along the table": 0, "turned first": 0}
    for yaw in range(-90, 91, 15):
        s = _turned(repo_root, yaw, side)
        im = Imagination.from_memory(s, learnt_memory)
        plan = Executive(s, im).plan()
        assert plan.feasible, f"yaw {yaw}°: {plan.reason}"
        push = next(st for st in plan.steps if st.skill == "push")
        assert push.args["with"] == "blue_stick" and push.args["facing"] == side
        skills = [st.skill for st in _stick_steps(plan)]
        assert skills in (["grasp"], ["regrasp", "grasp"]), f"yaw {yaw}°: {skills}"
        stand = next(st for st in plan.steps if st.skill == "move").args["to"]
        way = im.pushing_grip(stand, s.object("blue_stick"))
        tip = way.grasp.tip_in_tcp
        assert way is not None and tip[2] < 0.0 and np.linalg.norm(tip) >= 0.34
        if skills[0] == "regrasp":
            counts["turned first"] += 1
            assert way.regrasp is not None and np.allclose(_stick_steps(plan)[0].args["stand"], way.stand)
        elif abs(stand[0] - s.object("blue_stick").pose[0]) > 0.11:
            counts["from along the table"] += 1
        else:
            counts["as it lies"] += 1
    print(f"side {side:+d}: {counts}")


@pytest.mark.parametrize("yaw", [90.0, -90.0])
def test_the_turn_is_imagined_from_straight_in_front(repo_root, yaw):
    """From the stand straight in front of a stick pointing at the arm no grasp gives the pushing
    grip; the turn on the table is imagined with the PMP and the robot's body alone
    (skills/grip.py ``plan_regrasp``): grasped along, swung at least 30° with the hand out, laid
    on the table's −y half off the groove, then grasped across for pushing from a stand along the
    table."""
    from gnosys_drake.skills.grip import plan_regrasp, plan_stick_grasp_at
    from gnosys_drake.world.plant import HOME_POSTURE

    s = _turned(repo_root, yaw)
    spec = s.object("blue_stick")
    z = s.table.height + spec.rest_height()
    c, u = np.array([0.0, -STICK_Y, z]), np.array([math.cos(math.radians(yaw)), math.sin(math.radians(yaw)), 0.0])
    stand = (0.0, -0.88, math.pi / 2)
    assert plan_stick_grasp_at(s, spec, c, u, z, stand, HOME_POSTURE, for_push=True) is None
    turn = plan_regrasp(s, spec, c, u, z, stand, HOME_POSTURE)
    assert turn is not None and turn.first.family == "along" and turn.then.family == "across"
    x, y, laid_yaw = turn.laid
    print(
        f"swing {math.degrees(turn.swing):+.0f}°, out {turn.out:.2f} m, laid ({x:.3f}, {y:.3f}) yaw "
        f"{math.degrees(laid_yaw):.0f}°, then from x = {turn.stand[0]:+.3f}"
    )
    assert abs(turn.swing) >= math.radians(30.0)
    for e in (LENGTH / 2, -LENGTH / 2):
        assert -0.6 < y + e * math.sin(laid_yaw) < -0.03, "the laid stick lies on the table's −y half"
    assert turn.then.tip_in_tcp[2] < 0.0 and np.linalg.norm(turn.then.tip_in_tcp) >= 0.34


# One sign end to end (CI's budget): the other sign's turn on the table and push are exercised by
# test_grip_manipulation.py's ``test_a_stick_pointing_at_the_arm_is_turned_on_the_table_and_pushes``.
@pytest.mark.parametrize("yaw", [-90.0])
def test_push_move_reach_with_the_stick_turned(repo_root, learnt_memory, yaw):
    """End to end through ``solve``: Push–Move–Reach with the stick pointing at the robot (90°: the
    grasp from a stand 0.1 m aside gives the pushing grip; 75°: none does, and the plan turns the
    stick on the table first). Solved at the first attempt, no state write, and the report's
    steps show the turn imagined beside real."""
    s = _turned(repo_root, yaw)
    report = solve(s, learnt_memory)
    p = report["physical"]
    print(report["outcome"], report["reason"], [st["skill"] for st in report["plan"]], p["failures"])
    assert report["outcome"] == "success", report["reason"]
    assert p["failed_attempts"] == 0 and p["resets"] == 0
