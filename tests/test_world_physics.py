"""The physical world behaves physically (issue 2's acceptance): pushes, traps, the base against
the table, grasp and release, magnetic coupling. Every check runs the Drake simulation."""

import numpy as np
import pytest
from arm_helpers import ArmOracle, push_rig

from gnosys_drake.diagram import build_diagram
from gnosys_drake.world.ports import object_positions
from gnosys_drake.world.scenario import Trap, load_scenario


@pytest.fixture(scope="module")
def oracle():
    return ArmOracle()


@pytest.fixture(scope="module")
def pmr(repo_root):
    return load_scenario(repo_root / "scenarios" / "push_move_reach.yaml")


def _ball_and_stick(scenario, ball_at, traps):
    ball = scenario.object("green_ball")
    from dataclasses import replace

    ball = replace(ball, pose=(scenario.table.groove_x(ball_at), 0.0, 0.0))
    stick = replace(scenario.object("blue_stick"), pose=(0.0, -0.45, 0.0))
    return scenario.with_traps(traps).with_objects([ball, stick])


def _push(scenario, oracle, side, speed, seconds):
    """Hold the stick with its tip 4 cm to one side (−1 left, +1 right) of the ball and drive
    the base along the groove at ``speed``; return the ball's x over time and the final state."""
    gd = build_diagram(scenario, "physical")
    table = scenario.table
    ball_x = scenario.object("green_ball").pose[0]
    tip = np.array([ball_x + side * 0.045, 0.0, table.groove_floor_z + 0.032])
    push_rig(gd, oracle, "blue_stick", tip)
    gd.advance(0.3)  # settle: the PD arm takes the stick's weight
    xs = []
    gd.command(base_velocity=[speed, 0.0, 0.0])
    steps = int(seconds / 0.05)
    for _ in range(steps):
        gd.advance(0.05)
        xs.append(object_positions(gd.output("object_poses_true"))[0].copy())
    gd.command(base_velocity=[0.0, 0.0, 0.0])
    gd.advance(0.6)
    return np.array(xs), object_positions(gd.output("object_poses_true"))[0], gd


def test_ball_pushed_over_a_trap_falls_in_and_stays(pmr, oracle):
    scenario = _ball_and_stick(pmr, 0.55, [Trap(at=0.68)])
    trap_x = scenario.trap_x()[0]
    _, final, gd = _push(scenario, oracle, side=-1, speed=0.12, seconds=2.2)
    assert abs(final[0] - trap_x) < 0.05, f"ball at x={final[0]:.3f}, trap at {trap_x:.3f}"
    assert final[2] < scenario.table.groove_floor_z - 0.02, "the ball must be down in the pit"
    gd.advance(1.0)
    later = object_positions(gd.output("object_poses_true"))[0]
    assert np.linalg.norm(later - final) < 0.01, "and stay there"


def test_ball_pushed_away_from_traps_goes_to_the_grooves_end(pmr, oracle):
    scenario = _ball_and_stick(pmr, 0.62, [Trap(at=0.35)])
    x_end = scenario.table.groove_x_range[1]
    xs, final, _ = _push(scenario, oracle, side=-1, speed=0.2, seconds=3.0)
    assert xs[-1][0] > xs[0][0] + 0.2, "the push moves the ball along the groove"
    assert final[0] > x_end - 0.03 - 0.001, f"ball at {final[0]:.3f}, the groove ends at {x_end:.3f}"
    assert abs(final[2] - (scenario.table.groove_floor_z + 0.025)) < 0.003, "still in the groove, on its floor"


def test_stick_moving_away_from_the_far_side_does_not_move_the_ball(pmr, oracle):
    scenario = _ball_and_stick(pmr, 0.5, [])
    start = scenario.object("green_ball").pose[0]
    xs, final, _ = _push(scenario, oracle, side=+1, speed=0.12, seconds=1.5)
    assert np.max(np.abs(xs[:, 0] - start)) < 0.005
    assert abs(final[0] - start) < 0.005


def test_base_stops_at_the_table(pmr):
    gd = build_diagram(pmr, "physical")
    gd.command(base_velocity=[0.0, 0.4, 0.0])
    gd.advance(1.5)
    y = gd.output("base_pose")[1]
    edge = -pmr.table.width / 2
    assert y < edge - 0.25, "the chassis (0.51 m long) cannot enter the table"
    assert y > edge - 0.26, "it drove up to the table and stopped there"


def test_grasped_stick_follows_the_hand_and_stays_where_released(pmr, oracle):
    gd = build_diagram(pmr, "physical")
    pp = gd.world.pp
    ctx = gd.world.plant_context(gd.world_context)
    stick = pmr.object("blue_stick")
    base = pp.base_pose(ctx)
    grasp_point = np.array([stick.pose[0], stick.pose[1], pmr.table.height + 0.05])
    q, gap = oracle.closest(base, grasp_point)
    assert gap < 1e-4
    # Reach above the stick with the arm, then put the stick into the closed hand, across the
    # fingers (its axis along the TCP's z): they squeeze it and the grasp ties it (world/grasp.py).
    gd.command(arm_position=q)
    gd.advance(1.5)
    X_WT = pp.tcp_frame.CalcPoseInWorld(ctx)
    from pydrake.math import RigidTransform, RotationMatrix

    across = RigidTransform(RotationMatrix.MakeYRotation(-np.pi / 2))  # the stick's x along the TCP's z
    gd.world.reset_grip(gd.world_context, "blue_stick", X_WT @ across, "the test")
    gd.command(gripper=[1.0], grasp=[1.0])
    gd.advance(0.05)
    index = pmr.object_names().index("blue_stick")
    assert gd.output("held_object")[0] == index
    X_TS = X_WT.inverse() @ pp.object_pose(ctx, "blue_stick")
    # Carry it: lift the arm and swing it round (up: swung down, the stick would press into the
    # table, which it touches with its full shape).
    q_up = q + np.array([0.8, 0.3, 0.0, 0.0, 0.0])
    gd.command(arm_position=q_up)
    gd.advance(1.5)
    gd.command(base_velocity=[0.0, 0.0, 0.0])
    gd.advance(0.5)
    X_WT2 = pp.tcp_frame.CalcPoseInWorld(ctx)
    X_TS2 = X_WT2.inverse() @ pp.object_pose(ctx, "blue_stick")
    assert np.linalg.norm(X_TS2.translation() - X_TS.translation()) < 2e-3, "held rigidly"
    moved = np.linalg.norm(X_WT2.translation() - X_WT.translation())
    assert moved > 0.2, "the hand moved"
    released_at = pp.object_pose(ctx, "blue_stick").translation()
    gd.command(grasp=[0.0], gripper=[0.0])
    gd.advance(1.5)
    assert gd.output("held_object")[0] == -1
    landed = pp.object_pose(ctx, "blue_stick").translation()
    assert landed[2] < released_at[2] - 0.1, "released, it falls"
    gd.advance(1.0)
    assert np.linalg.norm(pp.object_pose(ctx, "blue_stick").translation() - landed) < 0.005, "and stays"


def _sticks_scenario(pmr, magnetic):
    from dataclasses import replace

    base = pmr.object("blue_stick")
    a = replace(base, name="stick_a", length=0.3, magnetic=magnetic, color="red", pose=(-0.2, -0.45, 0.0))
    b = replace(base, name="stick_b", length=0.3, magnetic=magnetic, color="red", pose=(0.2, -0.45, 0.0))
    return pmr.with_objects([replace(pmr.object("green_ball")), a, b])


@pytest.mark.parametrize("magnetic", [True, False])
def test_magnetic_sticks_couple_and_others_do_not(pmr, magnetic):
    from pydrake.math import RigidTransform

    scenario = _sticks_scenario(pmr, magnetic)
    gd = build_diagram(scenario, "physical")
    pp = gd.world.pp
    ctx = gd.world.plant_context(gd.world_context)
    # Lay b end to end with a, 2 mm apart on the table (as a PMP placement would leave them).
    X_a = pp.object_pose(ctx, "stick_a")
    pp.set_object_pose(ctx, "stick_b", X_a @ RigidTransform([0.3 + 0.002, 0.0, 0.0]))
    gd.advance(0.1)
    assert bool(gd.world.joined) == magnetic
    # Flick a sideways: joined, b slides along with it as one stick; not joined, b stays put.
    b_before = pp.object_pose(ctx, "stick_b").translation()
    pp.object_joints["stick_a"].set_translational_velocity(ctx, [0.0, 1.5, 0.0])
    gd.advance(0.8)
    rel = pp.object_pose(ctx, "stick_a").inverse() @ pp.object_pose(ctx, "stick_b")
    b_moved = np.linalg.norm(pp.object_pose(ctx, "stick_b").translation() - b_before)
    if magnetic:
        assert np.linalg.norm(rel.translation() - [0.3, 0.0, 0.0]) < 3e-3, "joined end to end, one long stick"
        assert b_moved > 0.03
    else:
        assert b_moved < 1e-3
        assert np.linalg.norm(rel.translation() - [0.302, 0.0, 0.0]) > 0.03


def test_base_drives_all_round_the_table(pmr):
    """A waypoint loop round the table in the physical world: the base fits in every gap."""
    gd = build_diagram(pmr, "physical")
    hx, hy = pmr.table.half_extents()
    cx, cy = 0.33, 0.40  # the gaps to the walls are 0.65 m (ends) and 0.85 m (sides)
    loop = [
        (hx + cx, -(hy + cy)),
        (hx + cx, hy + cy),
        (-(hx + cx), hy + cy),
        (-(hx + cx), -(hy + cy)),
        (0.0, -(hy + cy)),
    ]
    visited = []
    for wx, wy in loop:
        for _ in range(200):
            x, y, _ = gd.output("base_pose")
            error = np.array([wx - x, wy - y])
            if np.linalg.norm(error) < 0.03:
                break
            v = 1.5 * error
            v *= min(1.0, 0.45 / np.linalg.norm(v))
            gd.command(base_velocity=[v[0], v[1], 0.0])
            gd.advance(0.05)
        visited.append(gd.output("base_pose")[:2].copy())
    for (wx, wy), got in zip(loop, visited):
        assert np.hypot(wx - got[0], wy - got[1]) < 0.05, f"did not get to ({wx:.2f}, {wy:.2f}): {got}"
