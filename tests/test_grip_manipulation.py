"""Grips by manipulation (issue 13, items 1–2): a stick is grasped across its axis at whatever yaw
it is perceived to lie (pointing at the arm: after turning it on the table), and turned into the
pushing grip by moving the arm only — the world's
state is never written during the task (the guard of diagram.py and world/physical.py raises on
any write, which the last tests prove)."""

from dataclasses import replace

import numpy as np
import pytest
from pydrake.math import RigidTransform

from gnosys_drake.diagram import build_diagram
from gnosys_drake.robot.mind import Mind
from gnosys_drake.skills.grip import grasp_stick, plan_stick_grasp, regrasp
from gnosys_drake.skills.push import GroovePusher
from gnosys_drake.skills.reach import object_pose, tcp_pose
from gnosys_drake.world.physical import StateWriteDuringTask
from gnosys_drake.world.scenario import load_scenario


def _stick_at(repo_root, yaw_deg: float, y: float, length: float = 0.70):
    """Push–Move–Reach without its trap, the stick lying at ``yaw_deg`` with its middle at (0, y)."""
    s = load_scenario(repo_root / "scenarios" / "push_move_reach.yaml")
    objects = tuple(
        replace(o, pose=(0.0, y, np.radians(yaw_deg)), length=length) if o.type == "stick" else o for o in s.objects
    )
    return replace(s, objects=objects, traps=())


@pytest.mark.parametrize("yaw", [0.0, 45.0, -45.0])
def test_a_stick_at_any_yaw_is_grasped_across_and_pushes(repo_root, yaw):
    """Grasped across where the perceived stick is tangential to the arm, turned into the pushing
    grip by the wrist roll and the lifts, it pushes the ball along the groove as commanded; the
    whole task runs under the guard (no state write)."""
    s = _stick_at(repo_root, yaw, -0.45 if yaw == 0.0 else -0.30)
    gd = build_diagram(s, "physical", mind=Mind())
    k = s.object_names().index("blue_stick")
    gd.begin_task("the yaw test")
    r, grasp = grasp_stick(gd, k, for_push=True)
    assert grasp is not None and r.held == k, f"grasped the stick at yaw {yaw}°"
    # The fingers (closing along the TCP's y) are across the stick's axis.
    X_TS = tcp_pose(gd).inverse() @ object_pose(gd, k)
    assert abs(X_TS.rotation().matrix()[1, 0]) < np.sin(np.radians(10.0)), "the stick is across the fingers"
    pusher = GroovePusher(gd, "blue_stick", "green_ball")
    pusher.take_stick(in_hand=True)
    # The pushing grip: the stick in the arm's vertical plane (x = the base's x) sloping ~50° down
    # to its tip above the groove's floor.
    tip = object_pose(gd, k) @ np.array([pusher.tip_offset, 0.0, 0.0])
    back = object_pose(gd, k) @ np.array([-pusher.tip_offset, 0.0, 0.0])
    slope = np.degrees(np.arctan2(back[2] - tip[2], np.hypot(*(back - tip)[:2])))
    base_x = gd.output("base_pose")[0]
    print(
        f"yaw {yaw}°: {grasp.family} grasp {grasp.along:+.3f} m from the middle, tip "
        f"{np.linalg.norm(grasp.tip_in_tcp):.2f} m from the hand; in the grip the tip is "
        f"{1000 * (tip[0] - base_x):+.0f} mm off the arm's plane, "
        f"{1000 * (tip[2] - s.table.groove_floor_z):.0f} mm over the groove floor, slope {slope:.0f}°"
    )
    assert abs(tip[1] - s.table.center[1]) < 0.01 and abs(tip[0] - base_x) < 0.02, "the tip over the groove"
    assert 40.0 < slope < 60.0
    out = pusher.push(-1, 0.10)
    moved = s.table.groove_x(out.after) - s.table.groove_x(out.before)
    print(f"  pushed 0.10 m: the ball moved {moved:.3f} m")
    assert 0.07 < moved < 0.16, "the ball moves along the groove as the push commands"
    assert gd.world.resets == []
    gd.end_task()


@pytest.mark.parametrize("yaw", [90.0, -90.0])
def test_a_stick_pointing_at_the_arm_is_turned_on_the_table_and_pushes(repo_root, yaw):
    """A stick pointing at the arm's pan axis (yaw ±90° straight in front) has no point where it is
    tangential to the arm, and no grasp of it gives the pushing grip. It is turned by manipulation
    (skills/grip.py ``regrasp``): grasped along, swung round the pan axis lifted, laid down level
    and let go; the robot walks along the table to where it lies across the arm, grasps it again
    across and pushes with it. All under the guard (no state write)."""
    s = _stick_at(repo_root, yaw, -0.33, length=0.50)
    # At the stand beside the table a plan walks to for a stick (the chassis 2.5 cm from the edge).
    s = replace(s, robot=replace(s.robot, pose=(0.0, -0.88, np.pi / 2)))
    gd = build_diagram(s, "physical", mind=Mind())
    k = s.object_names().index("blue_stick")
    gd.begin_task("the yaw test")
    assert plan_stick_grasp(gd, k, for_push=True) is None, "no pushing grip from straight in front"
    turn = regrasp(gd, k)
    assert turn.first.family == "along"
    assert gd.output("held_object")[0] == -1, "let go"
    X = object_pose(gd, k)
    u = X.rotation().matrix()[:, 0]
    laid_yaw = np.degrees(np.arctan2(u[1], u[0]))
    off = np.hypot(*(X.translation()[:2] - turn.laid[:2]))
    turned = abs((laid_yaw - np.degrees(turn.laid[2]) + 90.0) % 180.0 - 90.0)
    print(
        f"yaw {yaw}°: swung {np.degrees(turn.swing):+.0f}° with the hand {100 * turn.out:.0f} cm out; laid at "
        f"{np.round(X.translation()[:2], 3)}, yaw {laid_yaw:.1f}° ({1000 * off:.0f} mm, {turned:.1f}° from the "
        f"imagined); the base walked to x = {gd.output('base_pose')[0]:+.3f}"
    )
    assert abs(X.translation()[2] - (s.table.height + 0.01)) < 0.005 and abs(u[2]) < 0.05, "lying flat on the table"
    assert off < 0.04 and turned < 5.0, "where the turn was imagined"
    assert abs(gd.output("base_pose")[0] - turn.stand[0]) < 0.01
    r, grasp = grasp_stick(gd, k, for_push=True)
    assert grasp is not None and grasp.family == "across" and r.held == k
    pusher = GroovePusher(gd, "blue_stick", "green_ball")
    pusher.take_stick(in_hand=True)
    out = pusher.push(-1, 0.10)
    moved = s.table.groove_x(out.after) - s.table.groove_x(out.before)
    print(f"  pushed 0.10 m: the ball moved {moved:.3f} m")
    assert 0.07 < moved < 0.16, "the ball moves along the groove as the push commands"
    assert gd.world.resets == []
    gd.end_task()


def test_a_write_of_the_state_during_a_task_raises(repo_root):
    """Between learning episodes an experimenter may put things back (counted); once a task runs,
    every write raises: a pose, a posture, a fresh context, or a write past PhysicalWorld."""
    s = load_scenario(repo_root / "scenarios" / "push_move_reach.yaml")
    gd = build_diagram(s, "physical", mind=Mind())
    world = gd.world
    pusher = GroovePusher(gd, "blue_stick", "green_ball")
    pusher.take_stick()  # the pushing phase's start: an experimenter's reset, allowed and counted
    assert len(world.resets) == 2 and "pushing phase" in world.resets[0]
    pusher.place_ball(0.4)
    assert len(world.resets) == 3
    gd.begin_task("a test task")
    gd.advance(0.05)  # simulation is fine
    ball = world.pp.object_pose(world.plant_context(gd.world_context), "green_ball")
    with pytest.raises(StateWriteDuringTask, match="green_ball.*only by simulation"):
        world.reset_object(gd.world_context, "green_ball", ball, "a test")
    with pytest.raises(StateWriteDuringTask, match="robot"):
        world.reset_robot(gd.world_context, "a test", base=[0.0, -0.9, np.pi / 2])
    with pytest.raises(StateWriteDuringTask, match="fresh context"):
        gd.reset()
    # A write that goes round PhysicalWorld is caught by the next advance.
    ctx = world.plant_context(gd.world_context)
    world.pp.set_object_pose(ctx, "green_ball", RigidTransform(ball.rotation(), ball.translation() + [0.01, 0.0, 0.0]))
    with pytest.raises(StateWriteDuringTask, match="written between two advances"):
        gd.advance(0.02)
    assert len(world.resets) == 3, "the refused writes are not counted, nor made"
    gd.end_task()
    gd.reset()  # after the task, a fresh context is allowed again
    assert world.resets == []
