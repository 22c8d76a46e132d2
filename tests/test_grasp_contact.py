"""Grasping by contact in the physical world (issue 13 item 1; world/grasp.py): the fingers close on
a stick, a ball in the groove and a cylinder and hold them as the arm lifts; a grasp command with
the fingers open, or fingers closed on air a centimetre or two from an object, holds nothing;
opening the fingers lets go and the object falls. A stick lying at yaw 0, ±45° and ±90° is
grasped across its axis by the grasp planned from its perceived pose (skills/grip.py). Every
check runs the Drake simulation with the Mind's PMP reaches; what the hand holds is judged from
the plant's contact results and the true poses."""

from dataclasses import replace

import numpy as np
import pytest

from gnosys_drake.diagram import build_diagram
from gnosys_drake.learning.pushing import end_stands
from gnosys_drake.mind.mind import Mind
from gnosys_drake.skills.grip import grasp_stick
from gnosys_drake.skills.reach import (
    ACROSS_FROM_ABOVE,
    GRASP_WITHIN,
    ball_half_gap,
    grasp_stick_across,
    preshape,
    reach,
    ready_approach,
    release,
)
from gnosys_drake.world.grasp import PRESS_THRESHOLD
from gnosys_drake.world.hand import GRASP_TOLERANCE, object_between_fingers
from gnosys_drake.world.scenario import load_scenario

DOWN = ((1.0, 0.0, 0.0), (0.0, 0.0, -1.0))  # the hand's approach axis (TCP x) pointing down
MOVE = {"close_gripper": False, "grasp": False}


def true_pose(gd, name):
    return gd.world.pp.object_pose(gd.world.plant_context(gd.world_context), name)


def true_tcp(gd):
    return gd.world.pp.tcp_frame.CalcPoseInWorld(gd.world.plant_context(gd.world_context))


def press_on(gd, name):
    """The two fingers' forces (N) on ``name`` along their pads' normals, from the contact results."""
    return gd.world.finger_presses(gd.world_context).get(name, np.zeros(2))


def assert_squeezed(gd, name, index):
    press = press_on(gd, name)
    print(f"{name}: the fingers press {press[0]:.2f} and {press[1]:.2f} N; {gd.world.grasp.reason}")
    assert int(gd.output("held_object")[0]) == index
    assert np.all(press >= PRESS_THRESHOLD), "both fingers squeeze it"
    assert gd.world.grasp.reason.startswith("squeezed") and name in gd.world.grasp.reason


def lift_and_check(gd, name, index, up, orientation):
    """Lift the hand to ``up``: the object must rise with it, at a fixed pose in the hand."""
    z0 = true_pose(gd, name).translation()[2]
    X_TO = true_tcp(gd).inverse() @ true_pose(gd, name)
    r = reach(gd, up, tool=None, orientation=orientation, **MOVE)
    X_TO_up = true_tcp(gd).inverse() @ true_pose(gd, name)
    rise = true_pose(gd, name).translation()[2] - z0
    moved = np.linalg.norm(X_TO_up.translation() - X_TO.translation())
    print(f"{name}: rose {1000 * rise:.0f} mm, moved {1000 * moved:.2f} mm in the hand")
    assert r.held == index
    assert rise > 0.06, "the object rose with the hand"
    assert moved < 2e-3, "held where the fingers closed"
    assert_squeezed(gd, name, index)


def let_go_and_check(gd, name, fall: float = 0.03):
    """Open the fingers: the hand lets go and the object falls (at least ``fall``)."""
    z = true_pose(gd, name).translation()[2]
    release(gd)
    gd.advance(0.4)
    assert gd.output("held_object")[0] == -1
    assert gd.world.grasp.events[-1][1] == "let go"
    assert true_pose(gd, name).translation()[2] < z - fall, "let go, it fell"


# ---- a stick: closed fingers hold it; an open hand or fingers closed on air hold nothing ------


@pytest.fixture(scope="module")
def pmr(repo_root):
    return load_scenario(repo_root / "scenarios" / "push_move_reach.yaml")


@pytest.fixture(scope="module")
def pmr_world(pmr):
    return build_diagram(pmr, "physical", mind=Mind())


def stick_at(gd):
    """The blue stick's axis straight in front of the arm (as perceived)."""
    p = np.asarray(gd.output("object_poses")).reshape(-1, 7)[1, :3]
    return np.array([gd.output("base_pose")[0], p[1], p[2]])


def test_closed_fingers_hold_a_stick_and_let_it_go_when_they_open(pmr, pmr_world):
    gd = pmr_world
    gd.reset()
    index = pmr.object_names().index("blue_stick")
    at = stick_at(gd)
    r = grasp_stick_across(gd, at, lift=0.0)
    assert r.held == index, "the fingers closed on the stick"
    assert_squeezed(gd, "blue_stick", index)
    lift_and_check(gd, "blue_stick", index, at + [0.0, 0.0, 0.10], ACROSS_FROM_ABOVE)
    let_go_and_check(gd, "blue_stick")


def test_opening_the_gripper_alone_lets_go(pmr, pmr_world):
    """The grasp command still high: the fingers opening is enough to lose the object."""
    gd = pmr_world
    gd.reset()
    at = stick_at(gd)
    assert grasp_stick_across(gd, at, lift=0.08).held == pmr.object_names().index("blue_stick")
    z = true_pose(gd, "blue_stick").translation()[2]
    gd.command(gripper=[0.0])
    gd.advance(0.4)
    assert gd.mind.get(gd.mind_context, "grasp")[0] == 1.0
    assert gd.output("held_object")[0] == -1
    assert "let go" in gd.world.grasp.events[-1][3]
    assert true_pose(gd, "blue_stick").translation()[2] < z - 0.03


def test_a_grasp_command_with_open_fingers_holds_nothing(pmr, pmr_world):
    gd = pmr_world
    gd.reset()
    at = stick_at(gd)
    reach(gd, at + [0.0, 0.0, 0.05], tool=None, orientation=ACROSS_FROM_ABOVE, **MOVE)
    # The hand where it grips the stick, the grasp command raised, the fingers left open (pre-shaped).
    preshape(gd, 0.015)
    r = reach(gd, at + [0.0, 0.0, 0.002], tool=None, orientation=ACROSS_FROM_ABOVE, close_gripper=False, grasp=True)
    assert r.distance <= 0.03 and gd.mind.get(gd.mind_context, "grasp")[0] == 1.0
    assert r.held == -1
    z = true_pose(gd, "blue_stick").translation()[2]
    assert reach(gd, at + [0.0, 0.0, 0.10], tool=None, orientation=ACROSS_FROM_ABOVE, **MOVE).held == -1
    assert abs(true_pose(gd, "blue_stick").translation()[2] - z) < 0.003, "the stick stayed on the table"
    assert gd.world.grasp.events == []


def test_fingers_closed_on_air_near_a_stick_hold_nothing(pmr, pmr_world):
    """The hand 1.5 cm above the stick (within the mental world's 2 cm: that rule would hold
    it), the fingers closing on air: nothing is held, nothing is lifted."""
    gd = pmr_world
    gd.reset()
    at = stick_at(gd)
    thickness = pmr.object("blue_stick").thickness
    above = at + [0.0, 0.0, thickness / 2 + 0.015]
    assert 0.015 < GRASP_TOLERANCE, "the mental world's rule would hold the stick from here"
    reach(gd, above + [0.0, 0.0, 0.04], tool=None, orientation=ACROSS_FROM_ABOVE, **MOVE)
    r = reach(gd, above, tool=None, orientation=ACROSS_FROM_ABOVE)
    assert r.distance <= GRASP_WITHIN and gd.mind.get(gd.mind_context, "gripper")[0] == 1.0, "closed, on air"
    assert r.held == -1
    assert np.all(press_on(gd, "blue_stick") < PRESS_THRESHOLD)
    assert gd.world.grasp.reason.startswith("closed, nothing squeezed")
    z = true_pose(gd, "blue_stick").translation()[2]
    assert reach(gd, above + [0.0, 0.0, 0.08], tool=None, orientation=ACROSS_FROM_ABOVE, **MOVE).held == -1
    assert abs(true_pose(gd, "blue_stick").translation()[2] - z) < 0.003


# ---- a stick at any yaw, grasped as planned from its perceived pose --------------------------


def _stick_at(repo_root, yaw_deg: float, y: float, length: float):
    s = load_scenario(repo_root / "scenarios" / "push_move_reach.yaml")
    objects = tuple(
        replace(o, pose=(0.0, y, np.radians(yaw_deg)), length=length) if o.type == "stick" else o for o in s.objects
    )
    return replace(s, objects=objects, traps=())


@pytest.mark.parametrize(
    ("yaw", "y", "length"),
    [(0.0, -0.45, 0.70), (45.0, -0.30, 0.70), (-45.0, -0.30, 0.70), (90.0, -0.33, 0.50), (-90.0, -0.33, 0.50)],
)
def test_a_stick_at_any_yaw_is_squeezed_and_lifted(repo_root, yaw, y, length):
    """Grasped as planned from its perceived pose, across where it is tangential to the arm or
    along the arm's plane (±90°), the stick is squeezed by both fingers and lifted. (Yaw 0 and
    ±45° are turned into the pushing grip and push in tests/test_grip_manipulation.py.)"""
    s = _stick_at(repo_root, yaw, y, length)
    gd = build_diagram(s, "physical", mind=Mind())
    k = s.object_names().index("blue_stick")
    z0 = true_pose(gd, "blue_stick").translation()[2]
    r, plan = grasp_stick(gd, k, for_push=abs(yaw) < 80.0)
    assert plan is not None and r.held == k, f"grasped at yaw {yaw}°"
    assert_squeezed(gd, "blue_stick", k)
    assert true_pose(gd, "blue_stick").translation()[2] > z0 + 0.06, "lifted"
    assert gd.world.grasp.events[0][1] == "hold"


# ---- a ball in the groove ---------------------------------------------------------------------


@pytest.mark.parametrize("at", [0.733, 0.85])
def test_closed_fingers_hold_a_ball_in_the_groove(pmr, at):
    """The ball in the groove toward its +x end (0.733: at the edge of the zone where the hand
    reaches it, x = 0.36 m), the robot at that end's stand; the approach with the lean of the
    ready posture (skills/reach.py ready_approach), the fingers pre-shaped to fit into the
    groove (ball_half_gap) and closing across it."""
    ball = replace(pmr.object("green_ball"), pose=(pmr.table.groove_x(at), 0.0, 0.0))
    s = replace(pmr, traps=()).with_objects([ball, pmr.object("blue_stick")])
    s = replace(s, robot=replace(s.robot, pose=end_stands(s)[1]))
    gd = build_diagram(s, "physical", mind=Mind())
    gd.advance(0.3)
    p = np.asarray(gd.output("object_poses"))[:3]
    assert p[2] < s.table.height, "the ball lies in the groove"
    orient = ready_approach(gd, p)
    assert orient is not None
    reach(gd, p + [0.0, 0.0, 0.06], orientation=orient, **MOVE)
    # Fully open, the fingers rest on the groove's lips and close above the ball: nothing held.
    preshape(gd, ball_half_gap(ball, s.table, in_groove=True))
    r = reach(gd, p, orientation=orient, corrections=1)
    assert r.held == 0, "the fingers closed on the ball"
    assert_squeezed(gd, "green_ball", 0)
    lift_and_check(gd, "green_ball", 0, p + [0.0, 0.0, 0.12], orient)
    let_go_and_check(gd, "green_ball")


def test_fully_open_fingers_on_the_grooves_lips_hold_nothing(pmr):
    """Without the pre-shape the open fingers land on the lips beside the ball: a grasp by
    proximity would have tied the ball to the hand (TCP within 2 cm); by contact nothing holds."""
    ball = replace(pmr.object("green_ball"), pose=(pmr.table.groove_x(0.85), 0.0, 0.0))
    s = replace(pmr, traps=()).with_objects([ball, pmr.object("blue_stick")])
    s = replace(s, robot=replace(s.robot, pose=end_stands(s)[1]))
    gd = build_diagram(s, "physical", mind=Mind())
    gd.advance(0.3)
    p = np.asarray(gd.output("object_poses"))[:3]
    orient = ready_approach(gd, p)
    reach(gd, p + [0.0, 0.0, 0.06], orientation=orient, **MOVE)
    r = reach(gd, p, orientation=orient, corrections=1)
    poses = np.asarray(gd.output("object_poses_true"))
    assert object_between_fingers(s, true_tcp(gd), poses) == 0, "the proximity rule would hold the ball"
    assert r.held == -1
    print(gd.world.grasp.reason)
    assert gd.world.grasp.reason.startswith("closed, nothing squeezed")
    assert np.all(press_on(gd, "green_ball") < PRESS_THRESHOLD)


# ---- a cylinder on the floor ------------------------------------------------------------------


def test_closed_fingers_hold_a_cylinder(repo_root):
    scenario = load_scenario(repo_root / "scenarios" / "stacking.yaml")
    # Stand with the cylinder 0.22 m in front of the arm, where the hand can point down at it
    # (as tests/test_reach_manipulations.py's stacking does).
    scenario = replace(scenario, robot=replace(scenario.robot, pose=(-1.15, 0.82, -np.pi / 2)))
    gd = build_diagram(scenario, "physical", mind=Mind())
    yellow = scenario.object("yellow_cylinder")
    Y = np.array(yellow.pose[:2])
    grip = yellow.height - 0.02
    reach(gd, [*Y, grip + 0.08], orientation=DOWN, **MOVE)
    r = reach(gd, [*Y, grip], orientation=DOWN)
    assert r.held == 0
    assert_squeezed(gd, "yellow_cylinder", 0)
    lift_and_check(gd, "yellow_cylinder", 0, [*Y, grip + 0.12], DOWN)
    let_go_and_check(gd, "yellow_cylinder")


# ---- a ball on the floor ----------------------------------------------------------------------


def test_closed_fingers_hold_a_ball_on_the_floor(repo_root):
    """The playground's red ball on the floor 0.25 m in front of the arm, grasped as the Actor
    grasps a ball that is not in the groove (mind/solve.py): the PMP's free wrist, the fingers
    pre-shaped just wider than the ball."""
    s = load_scenario(repo_root / "scenarios" / "playground.yaml")
    s = replace(s, robot=replace(s.robot, pose=(1.0, 0.63, np.pi / 2)))
    gd = build_diagram(s, "physical", mind=Mind())
    gd.advance(0.3)
    k = s.object_names().index("red_ball")
    p = np.asarray(gd.output("object_poses")).reshape(-1, 7)[k, :3]
    reach(gd, p + [0.0, 0.0, 0.06], **MOVE)
    preshape(gd, ball_half_gap(s.object("red_ball"), s.table, in_groove=False))
    r = reach(gd, p, corrections=1)
    assert r.held == k
    assert_squeezed(gd, "red_ball", k)
    lift_and_check(gd, "red_ball", k, p + [0.0, 0.0, 0.12], None)
    let_go_and_check(gd, "red_ball", fall=0.05)
