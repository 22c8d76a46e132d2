"""The four manipulations of Fig. 17.4, physically, in the Drake simulation, by PMP reaches
(gnosys_drake.skills.reach): (a) stack a cylinder on another, (b) grasp a stick with a given
wrist orientation, (c) reach a ball with the stick, (d) bring the end of a held magnetic stick
to another's so that they couple. Nothing is teleported by the skill; a test may place the robot
(its start pose in the scenario) where the arm can do the task."""

from dataclasses import replace

import numpy as np
import pytest
from arm_helpers import true_pose
from pydrake.math import RigidTransform

from gnosys_drake.diagram import build_diagram
from gnosys_drake.robot.mind import Mind
from gnosys_drake.skills.reach import (
    held_tool,
    object_pose,
    preshape,
    reach,
    release,
    stick_half_width,
    stick_tip_position,
    tcp_pose,
)
from gnosys_drake.world.scenario import _check_robot, load_scenario

DOWN = ((1.0, 0.0, 0.0), (0.0, 0.0, -1.0))  # the hand's approach axis (TCP x) pointing down
# Fingers across a stick lying along the world x axis: the normal of the fingers' closing plane
# (TCP z) along the stick.
ACROSS_X = ((0.0, 0.0, 1.0), (1.0, 0.0, 0.0))


def with_robot(scenario, pose):
    new = replace(scenario, robot=replace(scenario.robot, pose=tuple(pose)))
    _check_robot(new, new.source)
    return new


def test_a_stack_the_yellow_cylinder_on_the_purple_one(repo_root):
    scenario = load_scenario(repo_root / "scenarios" / "stacking.yaml")
    # The scenario's robot (arm 0.35 m from the yellow cylinder) cannot point its hand straight
    # down at the floor that far out (the wrist would need 0.37 m from the shoulder; the arm has
    # 0.33): stand it with both cylinders 0.22-0.27 m in front of the arm.
    scenario = with_robot(scenario, (-1.15, 0.82, -np.pi / 2))
    gd = build_diagram(scenario, "physical", mind=Mind())
    yellow, purple = scenario.object("yellow_cylinder"), scenario.object("purple_cylinder")
    Y, P = np.array(yellow.pose[:2]), np.array(purple.pose[:2])
    grip = yellow.height - 0.02  # the TCP (fingertips) 2 cm below the cylinder's top
    move = dict(orientation=DOWN, close_gripper=False, grasp=False)
    assert reach(gd, [*Y, grip + 0.08], **move).reached
    r = reach(gd, [*Y, grip], orientation=DOWN)
    assert r.reached and r.held == 0, "grasped from above"
    assert reach(gd, [*Y, 0.22], **move).held == 0
    place = purple.height + 0.004 + grip  # the yellow's bottom 4 mm above the purple's top
    assert reach(gd, [*P, place + 0.06], **move).reached
    r = reach(gd, [*P, place], **move)
    assert r.reached and r.error < 0.005
    release(gd)
    assert reach(gd, [*P, place + 0.08], **move).held == -1
    gd.advance(0.5)
    y, p = true_pose(gd, 0), true_pose(gd, 1)
    offset = y.translation() - p.translation()
    print(
        f"stacked: {1000 * np.hypot(*offset[:2]):.1f} mm off the axis, height error "
        f"{1000 * (offset[2] - (purple.height + yellow.height) / 2):.1f} mm"
    )
    assert np.hypot(*offset[:2]) < 0.01, "centred on the purple cylinder"
    assert abs(offset[2] - (purple.height + yellow.height) / 2) < 0.003, "resting on its top"
    assert y.rotation().matrix()[2, 2] > np.cos(np.deg2rad(3)), "upright"


@pytest.fixture(scope="module")
def stick_grasp(repo_root):
    """(b): grasp the blue stick 0.10 m from its centre, fingers across it; then lift it."""
    scenario = load_scenario(repo_root / "scenarios" / "push_move_reach.yaml")
    gd = build_diagram(scenario, "physical", mind=Mind())
    top = scenario.table.height
    at = np.array([0.10, scenario.object("blue_stick").pose[1]])
    index = scenario.object_names().index("blue_stick")
    reach(gd, [*at, top + 0.06], orientation=ACROSS_X, close_gripper=False, grasp=False)
    preshape(gd, stick_half_width(scenario.object("blue_stick")))  # the fingers round the stick
    grasp = reach(gd, [*at, top + 0.012], orientation=ACROSS_X)
    R = tcp_pose(gd).rotation().matrix()
    lift = reach(gd, [*at, top + 0.25], tool=None, orientation=ACROSS_X, close_gripper=False, grasp=False)
    return dict(
        gd=gd,
        scenario=scenario,
        index=index,
        grasp=grasp,
        R=R,
        lift=lift,
        stick_z=true_pose(gd, index).translation()[2],
    )


def test_b_grasp_a_stick_with_a_given_wrist_orientation(stick_grasp):
    g = stick_grasp
    assert g["grasp"].held == g["index"], "held_object says the hand holds the blue stick"
    assert g["grasp"].error < 0.005
    R = g["R"]
    # The fingers close across the stick: their closing direction (TCP y) is normal to it, and the
    # closing plane's normal (TCP z) lies along it. The 5-joint arm cannot point the hand straight
    # down this far out, so the approach leans toward the stick (about 20°) and TCP z is a few
    # degrees off the stick's axis.
    across = np.rad2deg(np.arcsin(abs(R[0, 1])))
    along = np.rad2deg(np.arccos(abs(R[0, 2])))
    print(f"grasp: closing direction {across:.1f}° off normal to the stick, TCP z {along:.1f}° off its axis")
    assert across < 2.0 and along < 10.0
    # The grasp holds: the stick went up with the hand.
    assert g["lift"].held == g["index"]
    assert g["stick_z"] > g["scenario"].table.height + 0.2


def test_c_reach_the_ball_with_the_stick(stick_grasp):
    g = stick_grasp
    gd, scenario = g["gd"], g["scenario"]
    tool = held_tool(gd)  # the stick's far end, from the held pose: 0.45 m from the hand
    assert tool is not None and 0.42 < np.linalg.norm(tool.tip_in_tcp) < 0.48
    ball = object_pose(gd, 0).translation()  # as the robot perceives it: where it aims
    ball_true = true_pose(gd, 0).translation()
    target = np.array([ball[0] - 0.05, 0.0, scenario.table.groove_floor_z + 0.035])  # beside the ball, in the groove
    # Above the groove first, the stick sloping 45° down toward it (tip and hand fields), so it
    # comes down into the groove instead of sweeping across the table top; then the tip alone.
    slope = np.array([0.0, np.cos(np.pi / 4), -np.sin(np.pi / 4)])
    above = target + [0.0, 0.0, 0.10]
    r = reach(gd, above, hand_target=above - np.linalg.norm(tool.tip_in_tcp) * slope, close_gripper=False, grasp=False)
    assert r.reached and r.held == g["index"]
    r = reach(gd, target, close_gripper=False, grasp=False)
    tip = stick_tip_position(gd)
    moved = np.linalg.norm(true_pose(gd, 0).translation() - ball_true)
    print(f"stick tip {1000 * np.linalg.norm(tip - target):.1f} mm from the target; ball moved {1000 * moved:.1f} mm")
    assert r.reached and np.linalg.norm(tip - target) < 0.01
    assert moved < 0.005, "the stick did not knock the ball"


def test_d_magnetic_sticks_couple_end_to_end(repo_root):
    scenario = load_scenario(repo_root / "scenarios" / "magnetic_sticks.yaml")
    # Grasp b 0.10 m to the side of the arm (as in (b)); the base then carries it 0.2 m along x,
    # so the arm's pan, hence the stick's yaw and roll in the hand, is the same at both ends of
    # the transport (a 5-joint arm cannot translate a stick 0.2 m sideways and keep it aligned
    # within the magnets' 4°).
    scenario = with_robot(scenario, (0.15, -0.93, np.pi / 2))
    gd = build_diagram(scenario, "physical", mind=Mind())
    names = scenario.object_names()
    ia, ib = names.index("red_stick_a"), names.index("red_stick_b")
    top = scenario.table.height
    b = np.array(scenario.object("red_stick_b").pose[:2])
    reach(gd, [*b, top + 0.06], orientation=ACROSS_X, close_gripper=False, grasp=False)
    preshape(gd, stick_half_width(scenario.object("red_stick_b")))  # the fingers round the stick
    assert reach(gd, [*b, top + 0.012], orientation=ACROSS_X).held == ib
    reach(gd, [*b, top + 0.05], tool=None, orientation=ACROSS_X, close_gripper=False, grasp=False)
    gd.command(base_velocity=[-0.1, 0.0, 0.0])
    gd.advance(2.0)
    gd.command(base_velocity=[0.0, 0.0, 0.0])
    gd.advance(0.3)
    # Where b must be: end to end with a (b's −x end on a's +x end, 1.5 mm apart).
    length_a, length_b = scenario.object("red_stick_a").length, scenario.object("red_stick_b").length
    X_AB = RigidTransform([(length_a + length_b) / 2, 0.0, 0.0])
    # The experimenter's goal, from the true poses (a test of the magnets, not of perception).
    X_WB_goal = true_pose(gd, ia) @ RigidTransform([0.0015, 0.0, 0.0]) @ X_AB
    X_BT = true_pose(gd, ib).inverse() @ tcp_pose(gd)
    end_b = np.array([-length_b / 2, 0.0, 0.0])
    # From 1.5 cm above, to 3 mm above it (corrected), then set down: held by contact the fingers
    # wrap the stick's sides down to the table. The carry brings b's end within the magnets'
    # range of a's, whose end is drawn up to b's: the ends meet tilted, and the bond lays them
    # flush (world/magnets.py; held at the pose they met in, the pair lay on the table as a tent,
    # its centre 2.7 mm off end to end).
    for lift, corrections in ((0.015, 0), (0.003, 1), (0.0, 0)):
        X = RigidTransform([0.0, 0.0, lift]) @ X_WB_goal
        r = reach(
            gd,
            X @ end_b,
            tip_end=-1,
            hand_target=(X @ X_BT).translation(),
            close_gripper=False,
            grasp=False,
            corrections=corrections,
        )
        assert r.reached
    # Joined when the ends met; the set-down's bending (b's far end, tilted in the fingers, on
    # the table) may tear the fresh bond and the magnets join the touching ends again at rest:
    # the join is judged once the pair lies still.
    assert gd.world.magnet_events and gd.world.magnet_events[0]["event"] == "join", "the magnets joined"
    release(gd)
    gd.advance(0.5)
    assert gd.world.joined == {("red_stick_a", "red_stick_b")}, "joined, lying on the table"
    error = X_AB.inverse() @ true_pose(gd, ia).inverse() @ true_pose(gd, ib)
    print(
        f"coupled: {1000 * np.linalg.norm(error.translation()):.2f} mm, "
        f"{np.rad2deg(error.rotation().ToAngleAxis().angle()):.2f}° from end to end"
    )
    assert gd.output("held_object")[0] == -1
    assert np.linalg.norm(error.translation()) < 0.002, "one long stick, resting on the table"
