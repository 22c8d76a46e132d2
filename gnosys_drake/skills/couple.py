"""Couple: bring the end of the held stick to the end of another lying on the table, physically.

The hand holds stick X (grasped from above, fingers across it); stick Y lies on the table. The
skill

1. carries X toward Y by walking the base (the arm keeps its posture, so X keeps the yaw and
   roll it was grasped with: a 5-joint arm cannot slide a stick sideways and keep it aligned),
   until X's end facing Y is CARRY_GAP (1 cm) short of Y's end facing X;
2. puts X end to end with Y by two PMP reaches of the held stick's end (from 1.5 cm above, then
   onto it), the hand field keeping the stick on the line of Y, then re-aimed by the held
   end's perceived sideways offset from that line;
3. watches: it lifts the hand and compares, by the perceived object poses only, whether Y went up
   with X at the same relative pose (a rigid join) or stayed where it lay.

Whether the ends hold together is the world's business (magnetic ends join in the physical
world, others do not); the skill only observes it. The play phase
(:mod:`gnosys_drake.learning.play`) uses the same motions to find *which* objects join; the
executive's ``couple`` step uses them to make one long tool of two short sticks.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix

from .reach import held_index, object_pose, perceive_held, reach, tcp_pose

APPROACH_GAP = 0.0015  # m left between the two ends when the reach puts them together
# The carry leaves the ends this far apart along the line; the reaches close the rest. Carried to
# APPROACH_GAP itself, the base's servo (2 mm tolerance) and the grip's pitch changing on the
# walk left the held end up to 2.8 mm *past* the other's end, above it: the reach down set it on
# the other's end corner and pushed that stick 12 mm away, so plain pairs' ends never met within
# ENDS_MET (12.9–17.2 mm) once the held stick's box touched the table, and play learnt no rule
# (docs/decisions.md, "Full collision geometry at threshold 0.3"). 1 cm short: 2.3–3.0 mm plain,
# 1.3–1.5 mm magnetic (drawn together).
CARRY_GAP = 0.01  # m
APPROACH_ABOVE = 0.015  # m: the first reach stops this far above the final pose
OBSERVE_LIFT = 0.05  # m the hand lifts to see whether the other stick comes along
DRIVE_SPEED = 0.2  # m/s, the base's speed while carrying the held stick
# A rigid join, seen in poses: the other stick rose with the hand by at least this share of the
# hand's rise, and its pose relative to the held stick changed by less than JOIN_KEPT.
# The change is judged on perceived poses (camera σ 3 mm, 1°, averaged by the perception
# filter): a rigid join changes it by 1.5–1.8 mm in truth, but its perceived value carries
# ~2.4 mm of noise per axis (the other stick's centre is 0.3 m from the held one's: 0.3 m × the
# held stick's perceived angle, before and after), 9 mm seen once; 12 mm keeps a rigid join
# from being refused, and a stick that hangs from a weak join turns by centimetres.
# The held pair also turns in the grip as it is lifted: a rigid join's other stick rose 53–70 %
# of the hand's 4.9 cm in the physical world (0.7 without noise, 0.53–0.59 with the grips that
# noisy perception gives), a stick left on the table 0 %.
JOIN_FOLLOW = 0.45
JOIN_KEPT = 0.012  # m
# The ends met when the reaches left them this close (they aim at APPROACH_GAP): only then does
# a failure to join say anything about the sticks; a grip that slid leaves them centimetres apart.
# 6 mm: held by contact (its pose in the hand set by the fingers' squeeze, not a weld where it
# lay), a stick's end came to 5.2 mm of the other's and the refusal was not taken as evidence
# (two more attempts); the ends of sticks that do join are drawn together from farther.
ENDS_MET = 0.006  # m
# The reach onto the table leaves the held end off the other's line sideways: the executive's
# couple of two plain sticks (Betty's hook layout) ended 8.8 mm off across the line (its
# controlled point, forward kinematics of the measured arm, 1.3 mm in the PMP), the held stick's
# perceived pose in the hand within 1 mm of its true one. So up to SIDE_CORRECTIONS reaches
# re-aim by the perceived sideways offset of the held end while it exceeds SIDE_WITHIN.
SIDE_CORRECTIONS = 2
SIDE_WITHIN = 0.002  # m


@dataclass
class CoupleOutcome:
    """What one attempt to put the held stick end to end with another did.

    ``held``/``other`` the two sticks' names, ``held_end``/``other_end`` which end of each met
    (−1/+1 along the stick's x axis); ``miss`` (m) how far apart the two ends were after the
    reaches; ``hand_rise`` and ``other_rise`` (m) how far the hand and the other stick went up
    when the hand lifted; ``relative_change`` (m) how much the other stick's position in the held
    stick's frame changed meanwhile; ``joined`` the verdict from those poses; ``X_HO`` the other
    stick's pose in the held stick's frame after the lift (the joined tool's shape).
    """

    held: str
    other: str
    held_end: int
    other_end: int
    miss: float
    hand_rise: float
    other_rise: float
    relative_change: float
    joined: bool
    X_HO: RigidTransform


def facing_ends(X_WH: RigidTransform, X_WO: RigidTransform) -> tuple[int, int]:
    """(end of H facing O, end of O facing H), each −1/+1 along the stick's own x axis."""
    d = X_WO.translation() - X_WH.translation()
    eh = 1 if (X_WH.rotation().matrix()[:, 0] @ d) >= 0 else -1
    eo = 1 if (X_WO.rotation().matrix()[:, 0] @ -d) >= 0 else -1
    return eh, eo


def end_to_end_pose(
    X_WO: RigidTransform, length_o: float, other_end: int, length_h: float, held_end: int, gap: float = APPROACH_GAP
) -> RigidTransform:
    """Where the held stick H must be for its end ``held_end`` to meet the other stick O's end
    ``other_end``, collinear with O (H continues O beyond that end) and ``gap`` apart."""
    # H lies beyond O's end, pointing away from O: H's touching end faces back toward O, so H's
    # x axis is O's x axis when the touching ends are opposite (−1 meets +1), reversed otherwise.
    flip = RotationMatrix() if held_end == -other_end else RotationMatrix.MakeZRotation(np.pi)
    X_OH = RigidTransform(flip, [other_end * (length_o / 2 + length_h / 2 + gap), 0.0, 0.0])
    return X_WO @ X_OH


def drive_base_by(gd, delta_xy, speed: float = DRIVE_SPEED, tolerance: float = 0.002) -> None:
    """Walk the base by ``delta_xy`` (world frame) without turning: a P servo on the perceived
    base pose, in 20 ms steps (the base's own velocity servo stops it against obstacles)."""
    start = np.array(gd.output("base_pose"), float)
    goal = start[:2] + np.asarray(delta_xy, float)
    for _ in range(int(10.0 / 0.02)):
        pose = np.array(gd.output("base_pose"), float)
        error = goal - pose[:2]
        if np.linalg.norm(error) < tolerance:
            break
        v = 6.0 * error
        n = np.linalg.norm(v)
        if n > speed:
            v *= speed / n
        gd.command(base_velocity=[v[0], v[1], 2.0 * (start[2] - pose[2])])
        gd.advance(0.02)
    gd.command(base_velocity=[0.0, 0.0, 0.0])
    gd.advance(0.1)


def bring_end_to_end(gd, other: str, above: float | None = APPROACH_ABOVE) -> tuple[int, int, float]:
    """Carry the held stick to ``other`` and put the facing ends together (steps 1 and 2 of the
    module's doc); ``above`` None skips the reach to just above the final pose (the held end
    then comes down onto the other's straight from the carrying height). Returns (held end,
    other end, the ends' perceived distance at the end)."""
    scenario = gd.world.scenario
    names = scenario.object_names()
    ih, io = held_index(gd), names.index(other)
    if ih < 0 or scenario.objects[ih].type != "stick":
        raise ValueError("bring_end_to_end needs a stick in the hand")
    held, spec_o = scenario.objects[ih], scenario.object(other)
    X_WH, X_WO = object_pose(gd, ih), object_pose(gd, io)
    eh, eo = facing_ends(X_WH, X_WO)
    goal = end_to_end_pose(X_WO, spec_o.length, eo, held.length, eh)
    # 1. Carry: the base walks the held stick over to CARRY_GAP short of its goal (horizontal
    #    offset only).
    carry = end_to_end_pose(X_WO, spec_o.length, eo, held.length, eh, gap=CARRY_GAP)
    drive_base_by(gd, (carry.translation() - X_WH.translation())[:2])
    perceive_held(gd)  # the carry moved the hand: see the held stick in it again (8 frames)
    # 2. Two reaches of the held stick's end; the hand target keeps the grasp's place along the
    #    stick, so tip and hand together set the stick's line.
    X_WH = object_pose(gd, ih)
    X_HT = X_WH.inverse() @ tcp_pose(gd)
    end_h = np.array([eh * held.length / 2, 0.0, 0.0])
    for lift, corrections in ((above, 0), (0.0, 1)) if above else ((0.0, 1),):
        X = RigidTransform([0.0, 0.0, lift]) @ goal
        reach(
            gd,
            X @ end_h,
            tip_end=eh,
            hand_target=(X @ X_HT).translation(),
            close_gripper=False,
            grasp=False,
            corrections=corrections,
        )
    # 3. Close sideways: aim past the goal by how far the held end stands off the other's line,
    #    across it and level (along the line the gap is the reach's to close).
    across = X_WO.rotation().matrix()[:, 1] * np.array([1.0, 1.0, 0.0])
    across /= np.linalg.norm(across)
    aim, aim_hand = goal @ end_h, (goal @ X_HT).translation()
    for _ in range(SIDE_CORRECTIONS):
        side = float(across @ (goal @ end_h - object_pose(gd, ih) @ end_h))
        if abs(side) < SIDE_WITHIN:
            break
        aim, aim_hand = aim + side * across, aim_hand + side * across
        reach(gd, aim, tip_end=eh, hand_target=aim_hand, close_gripper=False, grasp=False)
    X_WH, X_WO = object_pose(gd, ih), object_pose(gd, io)
    miss = float(np.linalg.norm(X_WH @ end_h - X_WO @ np.array([eo * spec_o.length / 2, 0.0, 0.0])))
    return eh, eo, miss


def observe_join(gd, other: str, lift: float = OBSERVE_LIFT) -> tuple[float, float, float, bool, RigidTransform]:
    """Lift the hand by ``lift`` and see whether ``other`` comes along with the held stick.

    Returns (hand rise, other's rise, change of other's position in the held stick's frame,
    joined, other's pose in the held stick's frame after the lift): judged from poses only.
    """
    scenario = gd.world.scenario
    ih, io = held_index(gd), scenario.object_names().index(other)
    hand0 = tcp_pose(gd).translation()
    X_HO0 = object_pose(gd, ih).inverse() @ object_pose(gd, io)
    other0 = object_pose(gd, io).translation()
    reach(gd, hand0 + [0.0, 0.0, lift], tool=None, close_gripper=False, grasp=False)
    gd.advance(0.2)
    hand_rise = float(tcp_pose(gd).translation()[2] - hand0[2])
    other_rise = float(object_pose(gd, io).translation()[2] - other0[2])
    X_HO = object_pose(gd, ih).inverse() @ object_pose(gd, io)
    change = float(np.linalg.norm(X_HO.translation() - X_HO0.translation()))
    joined = hand_rise > 0.5 * lift and other_rise > JOIN_FOLLOW * hand_rise and change < JOIN_KEPT
    return hand_rise, other_rise, change, bool(joined), X_HO


def level_held_stick(gd, hand_at, axis) -> None:
    """Bring the hand, fingers across the held stick, to ``hand_at`` (world) with the closing
    plane's normal along ``axis`` (the stick's direction as it lay): the posture it was gripped
    in, so the stick hangs level along that line again (whatever a previous motion did to it)."""
    reach(
        gd,
        np.asarray(hand_at, float),
        tool=None,
        orientation=((0.0, 0.0, 1.0), tuple(float(v) for v in axis)),
        close_gripper=False,
        grasp=False,
    )


def couple(gd, other: str, above: float | None = APPROACH_ABOVE, level=None) -> CoupleOutcome:
    """Put the held stick's end to ``other``'s end on the table, lift, and watch (the skill).
    ``level`` (hand_at, axis): first :func:`level_held_stick`."""
    held = gd.world.scenario.objects[held_index(gd)].name
    if level is not None:
        level_held_stick(gd, *level)
    eh, eo, miss = bring_end_to_end(gd, other, above)
    hand_rise, other_rise, change, joined, X_HO = observe_join(gd, other)
    return CoupleOutcome(held, other, eh, eo, miss, hand_rise, other_rise, change, joined, X_HO)
