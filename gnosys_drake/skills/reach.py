"""Reach: the PMP arm (+ tool) model driving the arm, in whichever world the diagram has.

:func:`reach` starts a PMP relaxation in the :class:`~gnosys_drake.mind.mind.Mind` (from the
World's measured arm angles) and advances the diagram until it is over. In the mental world the
arm follows the PMP exactly; in the physical world the PD-driven arm tracks the PMP's
``joint_angles`` as they unfold, and the skill waits until it has settled. At equilibrium the
gripper closes and the grasp command rises (if asked and the target was reached).

Targets and directions are in the world frame; the PMP works in the arm's base frame
(``katana_base``), which the skill gets from the perceived base pose.

Tools: with ``tool="held"`` (the default) the controlled point is the tip of the stick the hand
holds, computed from perception (``held_object`` and the held object's pose relative to the
TCP), so it is wherever along the stick the hand closed; holding nothing (or a ball or a
cylinder) the controlled point is the hand (TCP).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.common.eigen_geometry import Quaternion
from pydrake.math import RigidTransform, RotationMatrix

from ..pmp.katana import HOME
from ..pmp.kinematics import Tool
from ..pmp.relaxation import OUT_OF_REACH, REACHED, RELAXING, STATUS_NAMES
from ..pmp.relaxation import reach as relax
from ..world.plant import FINGER_PAD_THICKNESS, gripper_for_opening
from ..world.scenario import ARM_MOUNT_XYZ

# Physical settling after the PMP's τ: the PD arm is "there" when its measured joints moved less
# than SETTLE_STILL in one check.
SETTLE_STILL = 2e-4  # rad per check
SETTLE_CHECK = 0.02  # s
SETTLE_MAX = 0.6  # s
# Re-perceiving a held object once the arm is still: 8 camera frames (0.32 s at 25 Hz) put its
# pose in the hand within σ/√8 (1.1 mm, 0.35°: 2 mm at a 0.35 m stick's tip).
PERCEIVE_FRAMES = 8
PERCEIVE_MAX = 0.5  # s
# Time the fingers take to close (physical world).
GRIP_SECONDS = 0.25
# The fingers close over about 2 cm (world/hand.py): an equilibrium this close to the target is
# close enough to grasp, even when competing fields (a wrist orientation the 5-joint arm cannot
# give exactly there) leave the PMP a few millimetres short of its 1 mm "reached".
GRASP_WITHIN = 0.005
# Closed-loop corrections (physical world) stop once the perceived miss is below this.
CORRECT_BELOW = 0.001  # m
# A reach whose PMP got there but whose controlled point, perceived once the arm is still, ended
# farther than this from the target was stopped by something (the wrist pressing on the chassis:
# 5.0 cm off, 108 N): "blocked", never "reached". Issue 15's bar for a place reached.
REACHED_WITHIN = 0.02  # m
BLOCKED = "blocked"
# A corrected reach whose aim (past the target) was out of reach, the controlled point this close
# to the target itself, reached it: within the PMP's own grasp tolerance.
CORRECT_WITHIN = GRASP_WITHIN
# A grasp stops where the hand meets the object (physical world): the hand is blocked when its
# measured TCP lags the PMP's commanded one by more than BLOCKED_LAG and moved less than
# BLOCKED_STILL in the last supervision (10 ms). A ball in the groove is grasped with the pads
# above its widest (``ball_half_gap``): the TCP stops ~3 cm above the ball's centre, the PMP's
# target, and the PD arm, driven on, pressed the 50 g ball 3.6–4.9 mm into the groove's floor
# (20 N; docs/decisions.md, "Full contact geometry of tools"). Blocked, the arm is held where
# it is and the fingers close there; no correction is aimed past the target (the miss is
# contact, not the sag of a loaded arm).
BLOCKED_LAG = 0.006  # m
BLOCKED_STILL = 0.0005  # m per 10 ms


@dataclass
class ReachResult:
    """The end of one reach.

    ``status`` "reached" or "out_of_reach" (the PMP's equilibrium, case a or b), or "blocked"
    (physical world: the PMP reached, but the arm stopped with its controlled point more than
    REACHED_WITHIN from the target: something in the world holds it back); ``residual``
    (3, world frame) the PMP's x_T − x at equilibrium: for a target beyond reach, the direction
    and distance from the closest reachable point to the target; ``distance`` its length;
    ``point`` (3, world) the controlled point (TCP or tool tip) as perceived at the end (in the
    physical world where the PD arm actually is); ``target`` (3, world); ``seconds`` simulated
    time the reach took (relaxation, settling, closing the gripper); ``q`` the measured joint
    angles at the end; ``tool_tip`` (3) the controlled point in the TCP frame (zeros: the hand);
    ``held`` the index of the object in the hand at the end (−1: none); ``stopped_on_contact``
    the hand was stopped on its way by contact (``stop_on_contact``) and closed there.
    """

    status: str
    residual: np.ndarray
    distance: float
    point: np.ndarray
    target: np.ndarray
    seconds: float
    q: np.ndarray
    tool_tip: np.ndarray
    held: int
    stopped_on_contact: bool = False

    @property
    def reached(self) -> bool:
        return self.status == STATUS_NAMES[REACHED]

    @property
    def error(self) -> float:
        """How far the perceived controlled point ended from the target (m)."""
        return float(np.linalg.norm(self.target - self.point))


# ---- frames from perception ----------------------------------------------------------------------


def arm_base_pose(base_pose) -> RigidTransform:
    """X_WA, the arm's base frame (``katana_base``) in the world, from the base pose (x, y, θ)."""
    x, y, theta = np.asarray(base_pose, float)
    return RigidTransform(RotationMatrix.MakeZRotation(theta), [x, y, 0.0]) @ RigidTransform(list(ARM_MOUNT_XYZ))


def tcp_pose(gd, q=None) -> RigidTransform:
    """X_WT, the TCP in the world, from the perceived base pose and arm angles (or ``q``)."""
    chain = gd.mind.chain
    q = gd.output("arm_position_measured") if q is None else q
    st = chain.state(np.asarray(q, float))
    X_AT = RigidTransform(RotationMatrix(st.R_tcp[0]), st.p_tcp[0])
    return arm_base_pose(gd.output("base_pose")) @ X_AT


def ready_approach(gd, target) -> tuple[tuple, tuple] | None:
    """The wrist field for grasping at ``target`` (world) as the PMP relaxes to it from the ready
    posture: ((1, 0, 0), the TCP's approach axis in the world), or None if the PMP does not reach it.

    Relaxing from wherever the arm happens to be (say a pre-grasp just above a ball in the groove)
    can end in another posture of the redundant arm: near the limit of reach, one with the hand
    level and the gripper's body on the table's top, 4.8 cm short of the ball (measured). The
    graspable zones were judged from the ready posture (learning/pushing.py
    ``hand_reach_limits``), which leans the approach down (18° at 0.35 m inside the end, more
    further in), so holding that lean makes the physical grasp the one the robot judged possible.
    """
    X_WA = arm_base_pose(gd.output("base_pose"))
    r = relax(gd.mind.chain, HOME, (X_WA.inverse() @ np.asarray(target, float))[None, :])
    if not bool(r.reached[0]):
        return None
    approach = X_WA.rotation() @ gd.mind.chain.state(r.q[0]).R_tcp[0][:, 0]
    return (1.0, 0.0, 0.0), tuple(float(v) for v in approach)


def object_pose(gd, index: int) -> RigidTransform:
    v = np.asarray(gd.output("object_poses")).reshape(-1, 7)[index]
    return RigidTransform(Quaternion(v[3:] / np.linalg.norm(v[3:])), v[:3])


def held_index(gd) -> int:
    return int(round(gd.output("held_object")[0]))


def stick_end(gd, end: int | None = None) -> tuple[int, int] | None:
    """(held stick's index, which end: −1/+1 along its x axis) of the stick in the hand, or None.
    ``end`` None picks the end farther from the hand."""
    index = held_index(gd)
    if index < 0:
        return None
    spec = gd.world.scenario.objects[index]
    if spec.type != "stick":
        return None
    if end is None:
        p_OT = object_pose(gd, index).inverse() @ tcp_pose(gd).translation()
        end = -1 if p_OT[0] > 0 else 1
    return index, int(end)


def held_tool(gd, end: int | None = None) -> Tool | None:
    """The stick the hand holds as a PMP :class:`Tool` (its tip: end ``end``, default the farther
    from the hand), from the held object's perceived pose relative to the TCP; None when the hand
    holds no stick."""
    found = stick_end(gd, end)
    if found is None:
        return None
    index, end = found
    spec = gd.world.scenario.objects[index]
    X_TO = tcp_pose(gd).inverse() @ object_pose(gd, index)
    return Tool(X_TS=X_TO.GetAsMatrix4(), p_S_tip=np.array([end * spec.length / 2, 0.0, 0.0]))


def stick_tip_position(gd, end: int | None = None) -> np.ndarray | None:
    """World position of the held stick's tip (end ``end``, default the farther), or None."""
    found = stick_end(gd, end)
    if found is None:
        return None
    index, end = found
    spec = gd.world.scenario.objects[index]
    return object_pose(gd, index) @ np.array([end * spec.length / 2, 0.0, 0.0])


# ---- the skill ---------------------------------------------------------------------------------


def _mind(gd):
    mind = gd.mind
    if not hasattr(mind, "start_reach"):
        raise TypeError("reach needs the diagram built with mind=Mind() (gnosys_drake.mind.mind)")
    return mind


def reach(
    gd,
    target,
    tool="held",
    orientation=None,
    close_gripper: bool = True,
    grasp: bool = True,
    tip_end: int | None = None,
    hand_target=None,
    trace: list | None = None,
    grasp_within: float = GRASP_WITHIN,
    corrections: int = 0,
    stop_on_contact: bool | None = None,
) -> ReachResult:
    """Reach ``target`` (world frame) with the PMP, in the world that ``gd`` has.

    ``tool``: "held" (the held stick's tip if the hand holds a stick, else the hand), None (the
    hand), a :class:`Tool` or a tip offset (3,) in the TCP frame. ``tip_end`` chooses the held
    stick's end (−1/+1 along the stick's x axis; default the end farther from the hand).
    ``orientation``: (axis in the TCP frame, direction in the world frame), e.g.
    ``((1, 0, 0), (0, 0, -1))`` for the hand pointing down (the TCP's x axis is its approach
    direction), or None. ``hand_target`` (world): with a tool, where the hand (TCP) should end
    while the tip goes to ``target`` (the composite PMP's hand field); tip and hand together set
    the held stick's line. ``close_gripper`` / ``grasp``: at equilibrium, if the target was
    reached (or the PMP ended within ``grasp_within`` of it), close the fingers and raise the
    grasp command (the world then ties what is between the fingers). ``trace``, a list,
    receives (t, commanded q, measured q) every 10 ms of the relaxation.
    ``corrections`` (physical world): after the arm settles, reach again up to this many times,
    aimed past the target by the perceived miss (the PD arm sags under a load), while the miss
    exceeds CORRECT_BELOW. In the physical world a reach the PMP made whose perceived controlled
    point ends farther than REACHED_WITHIN from ``target`` is "blocked" (unless contact on the
    object to grasp stopped it, below). ``stop_on_contact`` (default: a grasp with the empty hand
    in the physical world at a point in the groove): if the hand is blocked on its way
    (BLOCKED_LAG), hold the arm there and close the fingers (``ReachResult.stopped_on_contact``),
    instead of driving the PD arm on into what blocks it.
    """
    _mind(gd)  # a clear error for a diagram without a Mind, before anything moves
    t_start = gd.context.get_time()
    target = np.asarray(target, float)
    X_WA = arm_base_pose(gd.output("base_pose"))
    X_AW = X_WA.inverse()
    from_held = isinstance(tool, str)
    if from_held:
        if tool != "held":
            raise ValueError(f"tool must be 'held', None, a Tool or a tip offset, got {tool!r}")
        tool = held_tool(gd, tip_end)
        from_held = tool is not None
    tip = np.zeros(3) if tool is None else (tool.tip_in_tcp if isinstance(tool, Tool) else np.asarray(tool, float))
    ori = None
    if orientation is not None:
        axis, direction = (np.asarray(v, float) for v in orientation)
        ori = np.concatenate([axis, X_AW.rotation() @ direction])
    hand_w = None if hand_target is None else np.asarray(hand_target, float)
    aim, aim_hand = target, hand_w
    physical = gd.world.kind == "physical"
    if stop_on_contact is None:
        stop_on_contact = physical and tool is None and close_gripper and held_index(gd) < 0 and _in_groove(gd, target)
    runs = 1 + (corrections if physical else 0)
    blocked = False
    for attempt in range(runs):
        hand = None if aim_hand is None else X_AW @ aim_hand
        status, blocked = _relax(gd, X_AW @ aim, tip, ori, hand, trace, stop_on_contact and physical)
        if physical:
            _settle(gd)
        if blocked:
            status = status.copy()
            status[0] = REACHED  # the hand is at the object: close the fingers where it met it
            break
        if attempt == runs - 1 or status[0] != REACHED:
            break
        # Closed loop: aim past the target by what the PD arm (sagging under load) fell short.
        q = np.array(gd.output("arm_position_measured"))
        miss = target - _controlled_point(gd, from_held, tip, tip_end, q)
        if np.linalg.norm(miss) < CORRECT_BELOW:
            break
        aim = aim + miss
        if aim_hand is not None:
            aim_hand = aim_hand + (hand_w - tcp_pose(gd, q).translation())
    code = int(status[0])
    if (code == REACHED or status[4] <= grasp_within) and (close_gripper or grasp):
        values = {}
        if close_gripper:
            values["gripper"] = [1.0]
        if grasp:
            values["grasp"] = [1.0]
        gd.command(**values)
        gd.advance(GRIP_SECONDS if gd.world.kind == "physical" else 0.02)
    q = np.array(gd.output("arm_position_measured"))
    point = _controlled_point(gd, from_held, tip, tip_end, q)
    name = STATUS_NAMES[code if code in (REACHED, OUT_OF_REACH) else OUT_OF_REACH]
    if physical and code == REACHED and not blocked and np.linalg.norm(target - point) > REACHED_WITHIN:
        # (A grasp stopped by contact on its object, ``stop_on_contact``, is at the object: the pads
        # meet a groove ball ~3 cm above its centre, the target, and that is where they close.)
        name = BLOCKED
    elif physical and attempt > 0 and code == OUT_OF_REACH and np.linalg.norm(target - point) <= CORRECT_WITHIN:
        # A correction aims past the target by the miss: its PMP may end 1 mm short of that aim
        # ("out of reach") with the hand at the target itself (floor_reach_011 of seed 404, twice).
        name = STATUS_NAMES[REACHED]
    return ReachResult(
        status=name,
        residual=X_WA.rotation() @ status[1:4],
        distance=float(status[4]),
        point=point,
        target=target,
        seconds=gd.context.get_time() - t_start,
        q=q,
        tool_tip=tip,
        held=held_index(gd),
        stopped_on_contact=blocked,
    )


ACROSS_FROM_ABOVE = ((0.0, 0.0, 1.0), (1.0, 0.0, 0.0))
"""The wrist field of a grip across a stick lying along the world's x, from above: the TCP's
z axis (the held stick's line; the fingers close along the TCP's y) along x, the approach
coming down to it. For any yaw, skills/grip.py plans the grasp."""


PRESHAPE_CLEAR = 0.005  # m between a pre-shaped pad and the object it goes round (preshape)
PRESHAPE_SECONDS = 0.2  # s the fingers take to pre-shape
STICK_THICKNESS = 0.02  # m, the sticks' section (world/scenario.py's default), for grasp_stick_across


def stick_half_width(spec_or_thickness) -> float:
    """How far a stick lying flat reaches either side of its axis along any line across it
    (its square section's half-diagonal, m): the fingers' closing line leans with the approach
    (by 50° for a grasp across at a 40° lean), so the pads must clear the section's corners."""
    t = getattr(spec_or_thickness, "thickness", spec_or_thickness)
    return float(t) / np.sqrt(2.0)


def preshape(gd, half_width: float, clear: float = PRESHAPE_CLEAR) -> None:
    """Close the open fingers until their pads are ``half_width`` + ``clear`` either side of the
    TCP (the grasp command low), before the hand goes down round an object: fully open (pads
    41 mm out), the lower finger of a leaning grasp meets the table, or a groove's lips, before
    the TCP reaches the object, and the fingers then close on air beside it (docs/decisions.md,
    "Grasping by contact")."""
    gd.command(gripper=[gripper_for_opening(half_width + clear)], grasp=[0.0])
    gd.advance(PRESHAPE_SECONDS if gd.world.kind == "physical" else 0.02)


def ball_half_gap(spec, table, in_groove: bool) -> float:
    """The pre-shape's half gap (without PRESHAPE_CLEAR) for a ball: on the floor (or the table)
    just wider than the ball; in the groove as wide as the pads fit into it with PRESHAPE_CLEAR
    to its walls. A groove's 5 mm gaps beside a ball are narrower than the 8 mm pads: the pads go
    in above the ball's widest and close on it there, the fingers across the groove (measured:
    5.6–5.7 N each, the forces within 20° of horizontal; docs/decisions.md "Grasping by
    contact"). Fully open, the fingers rest on the groove's lips and close above the ball."""
    if not in_groove:
        return float(spec.radius)
    return min(float(spec.radius), table.groove_width / 2 - FINGER_PAD_THICKNESS - 2 * PRESHAPE_CLEAR)


def grasp_stick_across(
    gd, at, lift: float = 0.08, above: float = 0.05, thickness: float = STICK_THICKNESS
) -> ReachResult:
    """Grip a stick lying along x across from above at ``at`` (world; the stick's axis height):
    the hand comes ``above`` over it, pre-shapes the fingers round a stick of ``thickness``, goes
    down to 2 mm above and closes; if it then holds something it lifts ``lift``. Returns the
    closing reach's result (``held`` says what the hand holds: the caller judges whether it is
    the stick it meant)."""
    at = np.asarray(at, float)
    hold = {"tool": None, "orientation": ACROSS_FROM_ABOVE, "close_gripper": False, "grasp": False}
    reach(gd, at + [0.0, 0.0, above], **hold)
    preshape(gd, stick_half_width(thickness))
    r = reach(gd, at + [0.0, 0.0, 0.002], tool=None, orientation=ACROSS_FROM_ABOVE)
    if r.held >= 0:
        reach(gd, at + [0.0, 0.0, lift], **hold)
    return r


def _in_groove(gd, point) -> bool:
    """``point`` (world) lies in the table's groove, below the top: where a ball is grasped with
    the pads above its widest (the default of ``stop_on_contact``; elsewhere a grasp's hand
    reaches its target)."""
    table = gd.world.scenario.table
    x0, x1 = table.groove_x_range
    return bool(
        x0 <= point[0] <= x1 and abs(point[1] - table.center[1]) < table.groove_width / 2 and point[2] < table.height
    )


def _relax(gd, target_arm, tip, ori, hand_arm, trace, stop_on_contact=False):
    """One PMP relaxation (arm base frame) from the measured arm; (the PMP's status at its end,
    whether the hand was blocked: ``stop_on_contact`` then held the arm where it stopped)."""
    mind = gd.mind
    mind.start_reach(gd.mind_context, target_arm, tool=tip, orientation=ori, hand_target=hand_arm)
    last = [None]
    blocked = [False]
    commanded_path = []  # (commanded q, its TCP) every supervision of this relaxation

    def until(g):
        if trace is not None:
            trace.append(
                (
                    g.context.get_time(),
                    g.mind.get(g.mind_context, "arm_position"),
                    np.array(g.output("arm_position_measured")),
                )
            )
        if not stop_on_contact:
            return False
        q = np.array(g.output("arm_position_measured"))
        at = tcp_pose(g, q).translation()
        q_cmd = np.array(g.mind.get(g.mind_context, "arm_position"))
        commanded = tcp_pose(g, q_cmd).translation()
        commanded_path.append((q_cmd, commanded))
        moved = np.inf if last[0] is None else float(np.linalg.norm(at - last[0]))
        last[0] = at
        if np.linalg.norm(commanded - at) > BLOCKED_LAG and moved < BLOCKED_STILL:
            # Hold the command the arm had when its TCP was where it stopped: the PD then pulls
            # it to the contact and no farther (held at the measured angles, the PD's gravity
            # sag would lean the arm's weight on the object: 2.7 mm into the groove's floor).
            q_hold = min(commanded_path, key=lambda c: float(np.linalg.norm(c[1] - at)))[0]
            g.mind.hold_arm(g.mind_context, q_hold)
            blocked[0] = True
            return True
        return False

    gd.advance(mind.tau, until=until if (trace is not None or stop_on_contact) else None)
    status = np.array(mind.get(gd.mind_context, "reach_status"), float)
    while not blocked[0] and status[0] == RELAXING:  # the last supervision step may end a hair before τ
        gd.advance(0.01)
        status = np.array(mind.get(gd.mind_context, "reach_status"), float)
    return status, blocked[0]


def _controlled_point(gd, from_held, tip, tip_end, q) -> np.ndarray:
    if from_held and stick_end(gd, tip_end) is not None:
        # The held stick's real tip (physically, where the grasp truss actually holds it).
        return stick_tip_position(gd, tip_end)
    return tcp_pose(gd, q) @ tip


def _settle(gd) -> None:
    """Advance until the PD arm has come to rest on the PMP's final posture (or SETTLE_MAX);
    then, holding something, until the robot has re-perceived it (:func:`perceive_held`)."""
    last = np.array(gd.output("arm_position_measured"))
    waited = 0.0
    while waited < SETTLE_MAX:
        gd.advance(SETTLE_CHECK)
        waited += SETTLE_CHECK
        q = np.array(gd.output("arm_position_measured"))
        # Still is enough: a loaded PD arm keeps a small steady error (gravity on a held stick).
        if np.max(np.abs(q - last)) < SETTLE_STILL:
            break
        last = q
    perceive_held(gd)


def perceive_held(gd, frames: int = PERCEIVE_FRAMES, longest: float = PERCEIVE_MAX) -> None:
    """Hold still until the perception filter's estimate of the held object averages ``frames``
    camera frames since the hand stopped (or ``longest`` s): while the hand moves the filter
    trusts only the last few noisy frames (mind/perception_filter.py), and the tool's tip, 0.35 m
    from the hand, is off by 0.35 m × the grip's perceived angle."""
    index = held_index(gd)
    if gd.perception is None or index < 0:
        return
    waited = 0.0
    while gd.output("object_frames")[index] < frames and waited < longest:
        gd.advance(SETTLE_CHECK)
        waited += SETTLE_CHECK


def release(gd, open_gripper: bool = True) -> None:
    """Let go: lower the grasp command and open the fingers."""
    values = {"grasp": [0.0]}
    if open_gripper:
        values["gripper"] = [0.0]
    gd.command(**values)
    gd.advance(GRIP_SECONDS if gd.world.kind == "physical" else 0.02)
