"""The two-stick paradigm in the physical world (issue 6): the short stick in reach draws the long
one in (skills/draw.py: contact and friction by Drake's SAP solver, the drawing grip reached by
manipulation, nothing teleported), then the long stick pushes the ball to where the hand gets it."""

import math
from dataclasses import replace

import numpy as np
import pytest
from arm_helpers import true_pose

from gnosys_drake.diagram import build_diagram
from gnosys_drake.mind.solve import ARM_FOLD_SECONDS, solve
from gnosys_drake.pmp.kinematics import Tool
from gnosys_drake.robot.mind import Mind
from gnosys_drake.skills.draw import (
    DRAW_AXIS_IN_TCP,
    DRAW_GRIP_FROM_END,
    Drawer,
    _segment_distance,
    _wrap,
)
from gnosys_drake.skills.grip import grasp_for_drawing, grasp_stick
from gnosys_drake.skills.reach import held_tool, object_pose, reach, release, tcp_pose
from gnosys_drake.world.plant import HOME_POSTURE
from gnosys_drake.world.scenario import _check_robot, load_scenario

PENETRATION_BOUND_MM = 2.0  # issue 13 item 3: no object deeper into the table, groove or floor


def _scenario(repo_root, name="two_sticks"):
    return load_scenario(repo_root / "scenarios" / f"{name}.yaml")


# The scenario's own layout is drawn inside test_two_sticks_solved_physically; this one is the harder
# layout, to keep the suite within CI's budget.
@pytest.mark.parametrize("long_pose", [(0.10, -0.115, 0.15)], ids=["turned_and_off_centre"])
def test_the_short_stick_draws_the_long_one_within_reach(repo_root, long_pose):
    s = _scenario(repo_root)
    # The robot at the stand the executive plans for the short stick (beside the table's −y edge).
    s = replace(s, robot=replace(s.robot, pose=(0.0, -0.88, math.pi / 2)))
    if long_pose is not None:  # turned 8.6° and 10 cm off the arm's line: pressed off its middle
        s = replace(s, objects=tuple(replace(o, pose=long_pose) if o.name == "long_stick" else o for o in s.objects))
    _check_robot(s, s.source)
    gd = build_diagram(s, "physical", mind=Mind())
    names = s.object_names()
    i_short, i_long = names.index("short_stick"), names.index("long_stick")
    # As the Actor grasps a drawing tool: across, 5 cm from an end (skills/grip.py).
    r, grasp = grasp_for_drawing(gd, i_short, DRAW_GRIP_FROM_END)
    assert grasp is not None and r.held == i_short, "grasped across, near its end"
    drawer = Drawer(gd, "short_stick", "long_stick")
    before = true_pose(gd, i_long).translation()
    assert not drawer.hand_reaches(before), "the long stick starts beyond the hand's reach"

    gd.begin_task("the draw")  # the grip and the draw write nothing into the world's state
    drawer.take_drawing_grip()
    # The grip the hand made is the tool the executive imagined the draw with.
    imagined = Tool.stick(0.30, grasp_from_tip=0.30 - DRAW_GRIP_FROM_END, axis_tcp=DRAW_AXIS_IN_TCP).tip_in_tcp
    made = held_tool(gd).tip_in_tcp
    print(f"drawing tool tip in the TCP: imagined {np.round(imagined, 3)}, made {np.round(made, 3)}")
    assert np.linalg.norm(made - imagined) < 0.015
    result = drawer.draw([0.0, -0.48, s.table.height])
    print(f"the short stick held by contact: {gd.world.grasp.reason}; holds and let-gos {gd.world.grasp.events}")
    after = true_pose(gd, i_long).translation()
    print(
        f"drawn {result.moved:.3f} m in {result.steps} steps, {result.placements} placements, {result.slips} slips, "
        f"turned {math.degrees(_wrap(result.yaw_end - result.yaw_start)):.1f}°, {result.sim_seconds:.1f} s simulated"
    )
    assert result.drawn, result.reason
    assert before[1] - after[1] > 0.2, "the long stick came toward the robot (true poses)"
    assert abs(math.degrees(_wrap(result.yaw_end - result.yaw_start))) < 8.0, "and did not turn"
    assert abs(after[2] - before[2]) < 0.005, "it stayed lying on the table"
    assert drawer.hand_reaches(object_pose(gd, i_long).translation()), "the PMP now says the hand reaches it"

    # Lay the short stick aside, let go: it must fall clear of the drawn stick, on the table.
    drawer.lay_aside(avoid=names)
    release(gd)
    gd.advance(0.6)
    X_short, X_long = true_pose(gd, i_short), true_pose(gd, i_long)
    assert X_short.translation()[2] > s.table.height, "the short stick lies on the table"
    assert np.linalg.norm((X_long.translation() - after)[:2]) < 0.01, "letting go did not disturb the long stick"

    def seg(X, L):
        axis = X.rotation().matrix()[:2, 0] * L / 2
        return X.translation()[:2] - axis, X.translation()[:2] + axis

    gap = _segment_distance(*seg(X_short, 0.30), *seg(X_long, 0.70))
    assert gap > 0.03, f"the short stick fell {gap:.3f} m from the long one"
    gd.end_task()
    depth, when, which = gd.world.max_penetration(gd.world_context)
    print(f"deepest penetration {1000 * depth:.2f} mm ({which}, at {when:.2f} s)")

    # The hand now grasps the long stick across, from above, where it lies, as the Actor grasps a
    # stick to push with (skills/grip.py: across its axis at its perceived yaw).
    reach(gd, tcp_pose(gd).translation() + [0.0, 0.0, 0.08], close_gripper=False, grasp=False)
    gd.command(arm_position=np.array(HOME_POSTURE, float), gripper=[0.0])  # from the ready posture, as the Actor
    gd.advance(ARM_FOLD_SECONDS)
    r, grasp = grasp_stick(gd, i_long, for_push=True)
    assert grasp is not None and r.held == i_long, "grasped the drawn stick"


@pytest.fixture(scope="module")
def two_sticks_report(repo_root, learnt_memory):
    return solve(_scenario(repo_root), learnt_memory)


def test_two_sticks_solved_physically(repo_root, two_sticks_report):
    """Imagine, then act: move, grasp the short stick, draw the long one in, swap sticks, push the
    ball to an end, walk there, grasp it: the ball ends in the closed gripper, above the table."""
    s = _scenario(repo_root)
    report = two_sticks_report
    assert report["outcome"] == "success", report["reason"]
    skills = [(st["skill"], st["object"]) for st in report["plan"]]
    assert skills[:5] == [
        ("move", None),
        ("grasp", "short_stick"),
        ("push", "long_stick"),
        ("release", "short_stick"),
        ("grasp", "long_stick"),
    ]
    assert "draw_to" in report["plan"][2]
    final = report["final"]
    assert final["held"] == "green_ball"
    assert final["objects"]["green_ball"][2] > s.table.height + 0.03, "lifted above the table"
    assert report["physical"]["actions"] == len(report["plan"]) and report["physical"]["failed_attempts"] == 0
    long_start = np.array(s.object("long_stick").pose[:2])
    assert np.linalg.norm(np.array(final["objects"]["long_stick"][:2]) - long_start) > 0.2, "the long stick was used"
    assert report["physical"]["resets"] == 0, report["physical"]["reset_what"]  # the grips by manipulation


def test_two_sticks_keeps_objects_within_2mm(two_sticks_report):
    """Both sticks touch the table with their full shapes; the long one pushes without cutting the
    groove's lip and is put down level, the short one is laid aside level after the draw (not let
    go at the drawing grip's slope, where it fell flat: 2.06 mm)."""
    physical = two_sticks_report["physical"]
    print(f"two_sticks: deepest {physical['max_penetration_mm']:.3f} mm ({physical['max_penetration_object']})")
    assert two_sticks_report["physical"]["max_penetration_mm"] <= PENETRATION_BOUND_MM, two_sticks_report["physical"]
