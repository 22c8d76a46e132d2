"""Magnets as forces (issue 13 item 4; world/magnets.py): magnetic ends a few centimetres apart
are drawn together by the attraction and bond where they touch; plain sticks are not; a bonded
pair lifted by one stick holds; pulled apart it holds below the break load and separates above.
Every check runs the Drake simulation of the physical world."""

from dataclasses import replace

import numpy as np
import pytest
from pydrake.math import RigidTransform

from gnosys_drake.diagram import build_diagram
from gnosys_drake.world.magnets import BREAK_MOMENT, BREAK_PULL, attraction
from gnosys_drake.world.scenario import load_scenario

LENGTH = 0.35  # the sticks of the 2 × 0.35 m tool


@pytest.fixture(scope="module")
def pmr(repo_root):
    return load_scenario(repo_root / "scenarios" / "push_move_reach.yaml")


def _pair(pmr, magnetic=True):
    base = pmr.object("blue_stick")
    a = replace(base, name="stick_a", length=LENGTH, magnetic=magnetic, color="red", pose=(-0.2, -0.45, 0.0))
    b = replace(base, name="stick_b", length=LENGTH, magnetic=magnetic, color="red", pose=(0.2, -0.45, 0.0))
    return pmr.with_objects([pmr.object("green_ball"), a, b])


def _laid_end_to_end(pmr, gap, magnetic=True):
    """The two sticks on the table in a line, ``gap`` (m) between their facing ends."""
    gd = build_diagram(_pair(pmr, magnetic), "physical")
    pp, ctx = gd.world.pp, gd.world.plant_context(gd.world_context)
    X_a = pp.object_pose(ctx, "stick_a")
    pp.set_object_pose(ctx, "stick_b", X_a @ RigidTransform([LENGTH + gap, 0.0, 0.0]))
    return gd, pp, ctx


def _faces_gap(pp, ctx) -> float:
    X_a, X_b = pp.object_pose(ctx, "stick_a"), pp.object_pose(ctx, "stick_b")
    return float(np.linalg.norm(X_a @ [LENGTH / 2, 0.0, 0.0] - X_b @ [-LENGTH / 2, 0.0, 0.0]))


def test_the_force_law_falls_with_distance_and_ends_within_range():
    values = [attraction(d) for d in (0.0, 0.01, 0.02, 0.03, 0.045, 0.05, 0.2)]
    assert values[0] == pytest.approx(3.0) and all(x > y for x, y in zip(values[:5], values[1:6]))
    assert values[5] == 0.0 and values[6] == 0.0
    # 3 cm away the pull (0.48 N) beats a 50 g stick's friction on the table (0.25 N).
    assert values[3] > 0.5 * 0.05 * 9.81


@pytest.mark.parametrize("gap", [0.02, 0.03])
def test_magnetic_ends_a_few_centimetres_apart_are_drawn_together_and_bond(pmr, gap):
    gd, pp, ctx = _laid_end_to_end(pmr, gap)
    gd.advance(0.5)
    print(f"{1000 * gap:.0f} mm apart: events {gd.world.magnet_events}")
    assert gd.world.joined == {("stick_a", "stick_b")}
    assert _faces_gap(pp, ctx) < 0.001, "drawn together until the faces touch"
    join = gd.world.magnet_events[0]
    assert join["event"] == "join" and join["gap"] < 0.001 and join["angle"] < np.deg2rad(1.5)


def test_plain_sticks_are_not_drawn_nor_bonded(pmr):
    gd, pp, ctx = _laid_end_to_end(pmr, 0.02, magnetic=False)
    gd.advance(0.5)
    assert not gd.world.joined and gd.world.magnet_events == []
    assert _faces_gap(pp, ctx) == pytest.approx(0.02, abs=2e-4), "nothing pulls them"


def test_ends_beyond_range_stay_apart(pmr):
    gd, pp, ctx = _laid_end_to_end(pmr, 0.06)
    gd.advance(0.5)
    assert not gd.world.joined and _faces_gap(pp, ctx) == pytest.approx(0.06, abs=2e-4)


def _generalized_pull(gd, force):
    """Pull the two sticks' centres apart along a's axis, ``force`` (N) each, through the plant's
    applied generalized force input (free in this diagram: a test's hand on the sticks)."""
    pp, plant = gd.world.pp, gd.world.plant
    ctx = gd.world.plant_context(gd.world_context)
    axis = pp.object_pose(ctx, "stick_a").rotation().matrix()[:, 0]
    tau = np.zeros(plant.num_velocities())
    for name, sign in (("stick_a", -1.0), ("stick_b", 1.0)):
        start = pp.object_joints[name].velocity_start() + 3  # [ω, v]: the force follows the torque
        tau[start : start + 3] = sign * force * axis
    plant.get_applied_generalized_force_input_port().FixValue(ctx, tau)


@pytest.mark.parametrize("share", [0.8, 1.2])
def test_a_bonded_pair_pulled_apart_holds_below_the_break_load_and_separates_above(pmr, share):
    gd, pp, ctx = _laid_end_to_end(pmr, 0.02)
    gd.advance(0.4)
    assert gd.world.joined
    target = share * BREAK_PULL
    measured = []
    for k in range(30):  # ramp the pull over 0.2 s, then hold it (longer than BREAK_HOLD)
        _generalized_pull(gd, target * min(1.0, (k + 1) / 20))
        gd.advance(0.01)
        measured += [load.pull for load in gd.world.bond_loads(gd.world_context).values()]
    print(
        f"pull {target:.0f} N: the bond's measured pull up to {max(measured):.1f} N; "
        f"events {[(e['event'], round(e['t'], 2)) for e in gd.world.magnet_events]}"
    )
    if share < 1.0:
        assert gd.world.joined, "held"
        assert measured[-1] == pytest.approx(target, rel=0.03), "the bond's load, measured, is the pull"
        assert _faces_gap(pp, ctx) < 0.001
    else:
        assert not gd.world.joined and gd.world.magnet_events[-1]["event"] == "break"
        assert gd.world.magnet_events[-1]["pull"] > BREAK_PULL
        gd.advance(0.05)
        assert _faces_gap(pp, ctx) > 0.01, "torn apart"


def test_a_bonded_pair_lifted_by_one_stick_holds(pmr):
    """The 2 × 0.35 m tool held by one stick 0.1 m from its free end, the other held out by the
    bond alone, lifted 10 cm by the arm: the bond holds, the tool keeps its shape."""
    from arm_helpers import ArmOracle

    gd = build_diagram(_pair(pmr), "physical")
    pp, ctx = gd.world.pp, gd.world.plant_context(gd.world_context)
    point = np.array([-0.05, -0.45, pmr.table.height + 0.05])
    q, gap = ArmOracle().closest(pp.base_pose(ctx), point)
    assert gap < 1e-4
    gd.command(arm_position=q)
    gd.advance(1.5)
    X_WT = pp.tcp_frame.CalcPoseInWorld(ctx)
    # a in the hand, its +x end 0.075 m beyond the hand; b placed touching it, end to end.
    X_Wa = RigidTransform(X_WT.translation() - [LENGTH / 2 - 0.1, 0.0, 0.0])
    pp.set_object_pose(ctx, "stick_b", X_Wa @ RigidTransform([LENGTH, 0.0, 0.0]))
    # Into the closed hand (that posture's TCP z lies along x): the fingers squeeze it (world/grasp.py).
    gd.world.reset_grip(gd.world_context, "stick_a", X_Wa, "the test")
    gd.command(gripper=[1.0], grasp=[1.0])
    gd.world.supervise(gd.world_context)
    assert gd.world.joined and gd.output("held_object")[0] == 1
    X_ab = pp.object_pose(ctx, "stick_a").inverse() @ pp.object_pose(ctx, "stick_b")
    # Straight up: of the postures that put the TCP 10 cm higher, the one nearest the grasp's in
    # joint space (the interpolation then keeps the hand's orientation; another branch of the
    # 5-joint arm's IK turns the wrist by a radian on the way and swings the far end down onto
    # the table: 4.6 N m, docs/decisions.md, "Full collision geometry at threshold 0.3").
    ups = [ArmOracle().closest(pp.base_pose(ctx), point + [0.0, 0.0, 0.10], seed=s) for s in range(6)]
    q_up, gap = min((up for up in ups if up[1] < 1e-4), key=lambda up: float(np.linalg.norm(up[0] - q)))
    assert gap < 1e-4
    peak = 0.0
    for k in range(150):  # the posture changes over 1 s, as a reach's would (a step would jerk it)
        gd.command(arm_position=q + (q_up - q) * min(1.0, (k + 1) / 100))
        gd.advance(0.01)
        peak = max([peak] + [load.moment for load in gd.world.bond_loads(gd.world_context).values()])
    X_ab2 = pp.object_pose(ctx, "stick_a").inverse() @ pp.object_pose(ctx, "stick_b")
    rise = pp.object_pose(ctx, "stick_b").translation()[2] - X_Wa.translation()[2]
    print(f"lifted {100 * rise:.1f} cm; peak bending {peak:.2f} N m (breaks above {BREAK_MOMENT:.1f} N m)")
    assert gd.world.joined and [e["event"] for e in gd.world.magnet_events] == ["join"], "held"
    assert np.linalg.norm(X_ab2.translation() - X_ab.translation()) < 1e-3, "the tool kept its shape"
    assert rise > 0.05 and peak < BREAK_MOMENT
    assert gd.world.peak_bond_load["held_pull"] < BREAK_PULL
    # Held still, the level tool's joint carries b's weight across its axis, not along it: the
    # end faces' contact is the joint's (magnets.py ``bond_load``); counted as a push on b, it
    # read as pull the links held against: 1.37 N here, 15–16 N through Betty's hook's push step, 53 N
    # while pushing the ball, where it broke the bond (docs/decisions.md).
    gd.advance(0.5)
    pulls = [load.pull for load in gd.world.bond_loads(gd.world_context).values()]
    print(f"held still: pull {pulls} N")
    assert all(abs(p) < 0.5 for p in pulls), pulls  # b's weight ~1 N, the tool level
