"""Grasp planning for a stick lying on the table at any yaw, from its perceived pose.

The KATANA's fingers close along the TCP's y axis (the finger joints turn about the TCP's z), so a
held stick's axis must lie in the TCP's x–z plane; the approach axis x stays in the arm's
vertical plane (pan, then three lifts), and the wrist roll turns y and z about x. For a stick
lying horizontally that leaves two families of grasps the arm can make away from its own base
(docs/decisions.md, "Grips by manipulation"):

- *across*: the stick along the TCP's z axis, perpendicular to the arm's plane, the approach
  pitched down in that plane (the wrist field ``z → ±u``). The stick must be tangential to the
  arm where it is gripped: the grip point is the foot of the perpendicular from the pan axis to
  the stick's line (for a stick lying along the arm's reach no such point is on the stick);
- *along*: the stick in the arm's plane (pointing at the pan axis), the fingers closing
  horizontally across it, the approach at an angle to it (the wrist field ``y → ±n``, n the
  stick's horizontal normal).

(A vertical approach would take any yaw, but the KATANA points straight down only within about
0.25 m of its pan axis at table height: its wrist is 0.30 m behind the TCP.)

:func:`plan_stick_grasp` imagines each candidate with the PMP (from the measured arm) and keeps
the first whose grasp the arm reaches with the fingers across the stick; with ``for_push`` also
the pushing postures for the tip that grasp would give (skills/push.py). Nothing here reads the
scenario's poses: only the ``object_poses`` port, the measured arm and the base pose.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..pmp.katana import HOME, HOME_FOLDED, katana_chain
from ..pmp.relaxation import reach as pmp_reach
from ..world.plant import HOME_POSTURE
from .push_posture import GRIP_FROM_TIP, pushing_postures_reachable
from .reach import (
    GRASP_WITHIN,
    ReachResult,
    arm_base_pose,
    held_index,
    held_tool,
    object_pose,
    preshape,
    reach,
    release,
    stick_half_width,
    tcp_pose,
)

END_MARGIN = 0.06  # m: the grip point keeps this far from a stick's end (the fingers are 2 cm wide)
ACROSS_TOLERANCE = np.deg2rad(8.0)  # the fingers' closing line within this of perpendicular to the stick
# The fingers' closing line at most this steep (from the horizontal) for a stick lying on the table:
# at 71° (a grasp across 0.44 m from the pan axis, the approach 19° down) the lower finger pressed
# 1.5 N and the stick slipped out as the hand rose; at 77° (0.49 m, 13°: a generated two-stick
# layout's drawing stick) the hand closed on nothing three times; at 40–47° every grasp held.
CLOSING_STEEPEST = np.deg2rad(60.0)
# A grasp across whose closing line would be steeper than this is made with the approach pitched
# PITCHES down instead, where the PMP gets there so (the closing line is then 90° − pitch steep):
# asked for the stick across the fingers only, the PMP takes an approach nearly level far out, and
# the long stick drawn in to 0.38 m, grasped so at 55°, held through the turn into the pushing grip
# and fell from the hand at the first push (two_sticks_005 of seed 101). The arm's three lifts set
# the TCP's place and pitch in its plane; the wrist roll turns the fingers across the stick.
CLOSING_PITCHED = np.deg2rad(50.0)
# Tried in this order: 45° the middle of the grasps measured to hold (40–47°), 30° CLOSING_STEEPEST's
# limit. 0.45–0.50 m from the pan axis the PMP meets 40–45° exactly, 0.55 m 35° (the 0.33 m from
# shoulder to wrist is the limit).
PITCHES = np.deg2rad([45.0, 40.0, 35.0, 30.0])
ROLL_SECONDS = 1.0  # s the wrist takes to roll the fingers across the stick for a pitched grasp
GRASP_ABOVE = 0.05  # m the hand comes down from
GRASP_LIFT = 0.08  # m the hand lifts a grasped stick
TURN_ABOVE = 0.20  # m the hand lifts a grasped stick before turning it into another grip
TURN_CLEAR = 0.05  # m the hand rises above the grip's hand height before turning a stick into it
TURN_STEPS = 5  # joint-space waypoints from the rolled grasp posture to the grip's posture
TURN_STEP_SECONDS = 0.5
UNTWIST_RAISE = 0.15  # m the hand rises before rolling a stick back level (untwist_held_stick)
PUT_DOWN_ABOVE = 0.005  # m of air under a stick put down level before it is let go
LEVEL_ABOVE = 0.04  # m above that the stick is levelled first
LOWER_SPEED = 0.15  # m/s at which a levelled stick is lowered to be put down
LOWER_MIN_SECONDS = 0.5


@dataclass
class StickGrasp:
    """A planned grasp: ``at`` (world, the stick's axis where the hand closes), ``orientation``
    (the wrist field for the reach skill), ``along`` (the grip point along the stick's x axis from
    its centre), ``family`` ("across", "along", or "pitched": across with the approach pitched,
    ``orientation`` then the approach's field and ``roll_to`` the TCP z's direction), ``q`` the PMP's
    imagined grasp posture, and ``tip_in_tcp`` the hand→tip vector of the stick's end on the TCP's
    −z side (None if none)."""

    at: np.ndarray
    orientation: tuple
    along: float
    family: str
    q: np.ndarray
    tip_in_tcp: np.ndarray | None
    roll_to: tuple | None = None  # "pitched": where the wrist roll turns the TCP's z before the hand comes down
    closing: float = 0.0  # sin of the fingers' closing line's steepness from the horizontal

    @property
    def candidate(self) -> tuple:
        """This grasp as a candidate for :func:`plan_stick_grasp`'s ``only`` (planned again from
        what is perceived then)."""
        return (self.along, self.family, self.orientation, self.roll_to)


def stick_axis(gd, index: int) -> tuple[np.ndarray, np.ndarray]:
    """The perceived stick's centre and its horizontal unit axis (world)."""
    X = object_pose(gd, index)
    u = X.rotation().matrix()[:, 0].copy()
    u[2] = 0.0
    return X.translation().copy(), u / np.linalg.norm(u)


def candidate_grasps(gd, index: int) -> list[tuple[float, str, tuple]]:
    """(grip point along the stick, family, wrist field) to try, best first, for the perceived
    stick ``index`` and the arm where the base now stands (:func:`candidate_grasps_at`)."""
    c, u = stick_axis(gd, index)
    pan = arm_base_pose(gd.output("base_pose")).translation()
    return candidate_grasps_at(gd.world.scenario.objects[index], c, u, pan)


def candidate_grasps_at(spec, c, u, pan) -> list[tuple[float, str, tuple]]:
    """(grip point along the stick, family, wrist field) to try, best first, for a stick ``spec``
    whose axis passes through ``c`` along the horizontal unit ``u`` (world), the arm's pan axis at
    ``pan``: across where an end is GRIP_FROM_TIP away, across at the tangential point (both
    senses of z), along at the middle and where an end is GRIP_FROM_TIP away (both senses of y),
    and, when the tangential point is off the stick, across at the stick's point nearest to it."""
    c, u, pan = (np.asarray(v, float) for v in (c, u, pan))
    n = np.array([-u[1], u[0], 0.0])
    half = spec.length / 2 - END_MARGIN
    out = []
    s_foot = float(np.dot((pan - c)[:2], u[:2]))
    # First where an end is the learnt pushing grip's GRIP_FROM_TIP from the hand (a 0.70 m
    # stick's middle), if the stick is near enough tangential there for the fingers to close
    # across it (plan_stick_grasp checks); the pushing SMS learnt its pushes with that grip.
    # |L/2 − G| either side of the middle: a stick shorter than 2G is gripped beyond its middle,
    # away from the tip (at the middle a 0.51 m stick's tip was 0.26 m out, too short a lever
    # for the pushing grip, and no grasp across was found for pushing with it).
    learnt = learnt_grip(spec)
    for s in sorted({learnt, -learnt}, key=lambda v: abs(v - s_foot)):
        if abs(s - s_foot) > 1e-6:
            out += [(s, "across", ((0.0, 0.0, 1.0), tuple(sign * u))) for sign in (1.0, -1.0)]
    if abs(s_foot) <= half:
        out += [(s_foot, "across", ((0.0, 0.0, 1.0), tuple(sign * u))) for sign in (1.0, -1.0)]
    # Along: at the middle, and where either end is the pushing grip's GRIP_FROM_TIP away.
    offsets = [0.0] + [e * float(np.clip(GRIP_FROM_TIP - spec.length / 2, 0.0, half)) for e in (1.0, -1.0)]
    for s in dict.fromkeys(offsets):
        out += [(s, "along", ((0.0, 1.0, 0.0), tuple(sign * n))) for sign in (1.0, -1.0)]
    if abs(s_foot) > half:
        s = float(np.clip(s_foot, -half, half))
        out += [(s, "across", ((0.0, 0.0, 1.0), tuple(sign * u))) for sign in (1.0, -1.0)]
    return out


def learnt_grip(spec) -> float:
    """How far from a stick's middle the learnt pushing grip holds it (GRIP_FROM_TIP from an end,
    kept END_MARGIN from the other)."""
    return float(np.clip(abs(spec.length / 2 - GRIP_FROM_TIP), 0.0, spec.length / 2 - END_MARGIN))


def plan_stick_grasp(gd, index: int, for_push: bool = False, toward=None, only=None) -> StickGrasp | None:
    """The first candidate grasp (:func:`candidate_grasps`) that the PMP reaches from the measured
    arm within GRASP_WITHIN, its fingers' closing line across the stick (ACROSS_TOLERANCE); with
    ``for_push``, also one whose tip (the end on the TCP's −z side, at least the pushing grip's
    GRIP_FROM_TIP from the hand) gives pushing postures the PMP reaches. ``toward`` (world): the
    tool will be made longer that way (a stick to be joined to this one's end): the tip is then
    the point ``toward``, which must be on the TCP's −z side. ``only``: the candidates to try
    instead of :func:`candidate_grasps`. None if there is no such grasp."""
    c, u = stick_axis(gd, index)
    return plan_stick_grasp_at(
        gd.world.scenario,
        gd.world.scenario.objects[index],
        c,
        u,
        object_pose(gd, index).translation()[2],
        gd.output("base_pose"),
        gd.output("arm_position_measured"),
        for_push,
        toward,
        only,
    )


def plan_stick_grasp_at(
    scenario, spec, c, u, axis_z: float, base_pose, q0, for_push: bool = False, toward=None, only=None
) -> StickGrasp | None:
    """:func:`plan_stick_grasp` for a stick ``spec`` whose axis passes through ``c`` along the
    horizontal unit ``u`` at height ``axis_z``, the base at ``base_pose`` (x, y, θ) and the arm at
    ``q0``: as perceived now (the Actor's grasp) or as imagined (the executive's). Nothing but the
    stick's perceived pose, the table and the robot's own body. A grasp across whose fingers would
    close steeper than CLOSING_PITCHED is made with the approach pitched down instead where the PMP
    gets there so (:func:`pitched_variants`: the same grip point, the same tip)."""
    c, u = np.asarray(c, float), np.asarray(u, float)
    X_WA = arm_base_pose(base_pose)
    cands = candidate_grasps_at(spec, c, u, X_WA.translation()) if only is None else list(only)
    args = (scenario, spec, c, u, axis_z, X_WA, np.asarray(q0, float), for_push, toward)
    grasp = _first_grasp(*args, cands)
    if grasp is not None and grasp.family == "across" and grasp.closing > np.sin(CLOSING_PITCHED):
        pitched = _first_grasp(*args, pitched_variants(grasp, X_WA.translation()))
        if pitched is not None:
            return pitched
    return grasp


def pitched_variants(grasp: StickGrasp, pan) -> list[tuple]:
    """The candidates (as :func:`candidate_grasps_at`'s, with the TCP z's direction as a fourth
    item) of the grasp across ``grasp`` made with the approach pitched PITCHES down in the arm's
    plane through the grip, the wrist rolled so that the fingers close across the stick as in
    ``grasp`` (the same TCP z: the same tip)."""
    radial = (np.asarray(grasp.at, float) - np.asarray(pan, float)) * [1.0, 1.0, 0.0]
    radial /= np.linalg.norm(radial)
    return [(grasp.along, "pitched", approach_field(radial, p), grasp.orientation[1]) for p in PITCHES]


def _first_grasp(scenario, spec, c, u, axis_z, X_WA, q0, for_push, toward, cands) -> StickGrasp | None:
    """The first of ``cands`` ((s, family, wrist field[, roll_to])) whose grasp the PMP reaches from
    ``q0`` within GRASP_WITHIN, its fingers across the stick, their closing line no steeper than
    CLOSING_STEEPEST (and, ``for_push``, with a tip that gives pushing postures); None if none. A
    "pitched" candidate's field sets the approach; the wrist roll turns the TCP's z to ``roll_to``."""
    if not cands:
        return None
    X_AW = X_WA.inverse()
    R_WA = X_WA.rotation().matrix()
    chain = katana_chain()
    targets = np.array([X_AW @ (c + cand[0] * u + [0.0, 0.0, 0.002]) for cand in cands])
    fields = np.array([np.concatenate([cand[2][0], X_AW.rotation() @ np.asarray(cand[2][1])]) for cand in cands])
    result = pmp_reach(chain, q0, targets, orientation=fields, retry_from=(HOME, HOME_FOLDED))
    for k, (s, family, field, *rest) in enumerate(cands):
        if result.distance[k] > GRASP_WITHIN:
            continue
        q = result.q[k]
        roll_to = rest[0] if rest else None
        if roll_to is not None:
            q = roll_across(chain, q, R_WA, roll_to)
            if q is None:
                continue
        R_WT = R_WA @ chain.state(q).R_tcp[0]
        # The wrist field must hold (a field 180° off is an equilibrium of the PMP too).
        if np.dot(R_WT @ np.asarray(field[0]), field[1]) < np.cos(ACROSS_TOLERANCE):
            continue
        closing = R_WT[:, 1]
        if abs(np.dot(closing, u)) > np.sin(ACROSS_TOLERANCE):
            continue
        # Far out the approach is nearly level and the fingers close along a steep line: the
        # lower one, pre-shaped round the stick, lands on the table above the stick's lower half.
        if abs(closing[2]) > np.sin(CLOSING_STEEPEST):
            continue
        # The stick's ends in the imagined grasp's TCP frame (the TCP on its axis); the tip is the
        # one on −z, if it is far enough from the hand for the pushing grip.
        tip = None
        if toward is not None:
            v = R_WT.T @ (np.asarray(toward, float) - (c + s * u))
            tip = v if v[2] < 0.0 else None
        else:
            for e in (spec.length / 2, -spec.length / 2):
                v = R_WT.T @ ((e - s) * u)
                if v[2] < 0.0 and np.linalg.norm(v) >= GRIP_FROM_TIP - 0.01 and (tip is None or v[2] < tip[2]):
                    tip = v
        if for_push and (tip is None or not pushing_postures_reachable(scenario, tip)):
            continue
        at = c + s * u
        at[2] = axis_z
        return StickGrasp(at, field, s, family, q, tip, roll_to, float(abs(closing[2])))
    return None


def approach_field(radial, pitch: float) -> tuple:
    """The wrist field of a pitched grasp: the TCP's x (the approach) along the horizontal unit
    ``radial`` (world, away from the pan axis), ``pitch`` below the horizontal."""
    r = np.asarray(radial, float)
    return ((1.0, 0.0, 0.0), tuple(np.cos(pitch) * r - np.sin(pitch) * np.array([0.0, 0.0, 1.0])))


def roll_across(chain, q, R_WA, direction) -> np.ndarray | None:
    """``q`` with its wrist roll turned so that the TCP's z points along ``direction`` (world,
    horizontal: a stick's axis, so that the fingers, closing along the TCP's y, close across it),
    as near as a roll can (within ACROSS_TOLERANCE) and within the joint's limits; None if not.
    The roll turns about the TCP's x (the approach): neither the TCP's place nor its approach
    changes, nor does a PMP relaxation with an approach field turn it."""
    d = np.asarray(direction, float)
    R = R_WA @ chain.state(q).R_tcp[0]
    delta = float(np.arctan2(-np.dot(d, R[:, 1]), np.dot(d, R[:, 2])))
    best = None
    for sign in (1.0, -1.0):  # the joint's sense about the TCP's x, found by FK
        cand = np.asarray(q, float).copy()
        cand[4] = np.remainder(cand[4] + sign * delta + np.pi, 2 * np.pi) - np.pi
        if not chain.lower[4] <= cand[4] <= chain.upper[4]:
            continue
        z = (R_WA @ chain.state(cand).R_tcp[0])[:, 2]
        if np.dot(z, d) >= np.cos(ACROSS_TOLERANCE) and (best is None or np.dot(z, d) > best[0]):
            best = (float(np.dot(z, d)), cand)
    return None if best is None else best[1]


def grasp_stick(
    gd, index: int, for_push: bool = False, toward=None, only=None
) -> tuple[ReachResult | None, StickGrasp | None]:
    """Plan (:func:`plan_stick_grasp`) and make the grasp: the hand comes GRASP_ABOVE over the
    grip point with the planned wrist field, goes down to 2 mm above the stick's axis and closes;
    if it then holds something it lifts GRASP_LIFT. (None, None) if no grasp is planned."""
    plan = plan_stick_grasp(gd, index, for_push, toward, only)
    if plan is None:
        return None, None
    r = close_on_stick(gd, index, plan)
    if r.held >= 0:
        reach(gd, plan.at + [0.0, 0.0, GRASP_LIFT], **grasp_hold(plan))
    return r, plan


def grasp_hold(plan: StickGrasp) -> dict:
    """The reach keywords that move the hand with ``plan``'s wrist field, the fingers as they are."""
    return {"tool": None, "orientation": plan.orientation, "close_gripper": False, "grasp": False}


def close_on_stick(gd, index: int, plan: StickGrasp) -> ReachResult:
    """The grasp ``plan`` made: the hand comes GRASP_ABOVE over the grip point with the planned
    wrist field; a "pitched" grasp then rolls the wrist so that the fingers lie across the stick
    (:func:`roll_across`, from the measured arm: the roll moves neither the hand nor its
    approach); the fingers are pre-shaped round the stick, the hand goes down to 2 mm above its
    axis and closes. Returns the closing reach's result (``held``: what the hand holds)."""
    reach(gd, plan.at + [0.0, 0.0, GRASP_ABOVE], **grasp_hold(plan))
    if plan.roll_to is not None:
        q = np.array(gd.output("arm_position_measured"))
        rolled = roll_across(katana_chain(), q, arm_base_pose(gd.output("base_pose")).rotation().matrix(), plan.roll_to)
        if rolled is not None:  # else the hand comes down as it is, and the closing says what it met
            glide(gd, q, rolled, ROLL_SECONDS)
    preshape(gd, stick_half_width(gd.world.scenario.objects[index]))
    return reach(gd, plan.at + [0.0, 0.0, 0.002], tool=None, orientation=plan.orientation)


def held_across(gd, index: int):
    """X_TS, the held stick ``index`` in the TCP frame (perceived), checked to lie across the
    fingers (its axis within 25° of the TCP's x–z plane); RuntimeError otherwise."""
    name = gd.world.scenario.objects[index].name
    if held_index(gd) != index:
        raise RuntimeError(f"the {name} is not in the hand")
    X_TS = tcp_pose(gd).inverse() @ object_pose(gd, index)
    axis = X_TS.rotation().matrix()[:, 0]
    if abs(axis[1]) > np.sin(np.deg2rad(25.0)):
        raise RuntimeError(
            f"the {name} is not held across the fingers (its axis "
            f"{np.degrees(np.arcsin(min(1.0, abs(axis[1])))):.0f}° off the plane they close across)"
        )
    return X_TS


def turn_held_stick(gd, q_grip) -> tuple[np.ndarray, np.ndarray]:
    """Turn a stick held across the fingers into the grip of the arm posture ``q_grip`` by moving
    the arm only: lift the hand TURN_ABOVE (the wrist as it is, the stick level) to swing it
    clear of the table (and TURN_CLEAR above the grip's hand), then roll the wrist to
    ``q_grip``'s roll (the stick then lies in the arm's vertical plane) while pitching into
    ``q_grip``, in one glide. Returns the lifted posture and the rolled one (the lifted with
    ``q_grip``'s roll; :func:`untwist_held_stick` goes back through them)."""
    z_world = tcp_pose(gd).rotation().matrix()[:, 2]
    up = tcp_pose(gd).translation() + [0.0, 0.0, TURN_ABOVE]
    # At least TURN_CLEAR above the grip's own hand: from there the tool slopes down no more
    # steeply than in the grip, so its far end stays above the table until it is in the groove.
    # (A 0.60 m joined tool rolled from TURN_ABOVE alone hung to the table top; dragged, its
    # far stick loaded the magnetic bond with 4.9 N and 1.45 N·m and the bond broke.)
    up[2] = max(up[2], tcp_pose(gd, q_grip).translation()[2] + TURN_CLEAR)
    reach(gd, up, tool=None, orientation=((0.0, 0.0, 1.0), z_world), close_gripper=False, grasp=False)
    lifted = np.array(gd.output("arm_position_measured"))
    rolled = lifted.copy()
    rolled[4] = q_grip[4]
    # Roll and pitch together: rolled first, the stick would hang from the hand at ~75°.
    glide(gd, lifted, q_grip, (2 + TURN_STEPS) * TURN_STEP_SECONDS)
    return lifted, rolled


GLIDE_PERIOD = 0.02  # s between the joint commands of a glide


def glide(gd, q_from, q_to, seconds: float) -> None:
    """Command the arm from ``q_from`` to ``q_to`` along a minimum-jerk profile (17.4's TBG
    shape, ξ = 6s⁵ − 15s⁴ + 10s³) sampled every GLIDE_PERIOD, then hold ``q_to``. Stepped
    commands (the whole roll at once, the pitch in five jumps) swung a joined tool's far stick
    with 4.3 N of shear and 1.46 N·m at the magnetic bond, which broke it (BREAK_MOMENT 1.2 N·m)."""
    q_from, q_to = np.asarray(q_from, float), np.asarray(q_to, float)
    n = max(1, int(round(seconds / GLIDE_PERIOD)))
    for k in range(1, n + 1):
        s = k / n
        xi = s**3 * (10.0 - 15.0 * s + 6.0 * s**2)
        gd.command(arm_position=(1.0 - xi) * q_from + xi * q_to)
        gd.advance(GLIDE_PERIOD)
    gd.advance(TURN_STEP_SECONDS / 2)  # the PD arm catches up


def untwist_held_stick(gd, lifted, rolled, down_to: float | None) -> None:
    """The way back of :func:`turn_held_stick`: from the grip's posture pitch back to ``rolled``,
    roll back to ``lifted`` (the stick level, across the arm's plane, as it was grasped), then
    lower the hand until the stick's axis is at ``down_to`` (world z): put down where it can be
    let go lying flat, instead of falling from the grip onto the arm or off the table. With
    ``down_to`` None the hand stays where the roll back left it (the caller lowers it)."""
    # First straight up, the stick as it is: its tip was beside the pushed ball in the groove,
    # and the way back to the rolled posture would sweep it through the ball.
    hand = tcp_pose(gd)
    reach(
        gd,
        hand.translation() + [0.0, 0.0, UNTWIST_RAISE],
        tool=None,
        orientation=((0.0, 0.0, 1.0), tuple(hand.rotation().matrix()[:, 2])),
        close_gripper=False,
        grasp=False,
    )
    q = np.array(gd.output("arm_position_measured"))
    glide(gd, q, rolled, TURN_STEPS * TURN_STEP_SECONDS)
    # Raised first: in the rolled posture the stick hangs steeply and its lower end is on the table.
    hand = tcp_pose(gd)
    z_world = tuple(hand.rotation().matrix()[:, 2])
    reach(
        gd,
        hand.translation() + [0.0, 0.0, UNTWIST_RAISE],
        tool=None,
        orientation=((0.0, 0.0, 1.0), z_world),
        close_gripper=False,
        grasp=False,
    )
    q = np.array(gd.output("arm_position_measured"))
    q_back = q.copy()
    q_back[4] = lifted[4]
    glide(gd, q, q_back, 2 * TURN_STEP_SECONDS)
    if down_to is None:
        return
    hand = tcp_pose(gd)
    z_world = tuple(hand.rotation().matrix()[:, 2])
    at = hand.translation().copy()
    at[2] = down_to
    reach(gd, at, tool=None, orientation=((0.0, 0.0, 1.0), z_world), close_gripper=False, grasp=False)


def lay_held_stick_level(gd, chain, index: int, length: float, z: float) -> None:
    """Bring the held stick ``index`` (of ``length``) level with its axis at height ``z``
    (world), where it is: the PMP's tool field puts its far end at ``z`` while the hand field
    keeps the hand over where it is, at the height that puts the stick's axis there too (both
    from the perceived pose of the stick in the hand); the arm glides to the posture the PMP
    imagines, at LOWER_SPEED. Lowered in one fast reach instead, a stick hanging 9.9° in the hand
    struck the table with its low end 2.2 mm deep, and a joined tool slipped from the fingers
    (docs/decisions.md, "Full contact geometry of tools")."""
    X_WS = object_pose(gd, index)
    p_WT = tcp_pose(gd).translation()
    centre, u = X_WS.translation(), X_WS.rotation().matrix()[:, 0]
    beside = centre + float(np.dot(p_WT - centre, u)) * u  # the axis' point next to the hand
    far = max((-1, 1), key=lambda e: float(np.linalg.norm(centre + e * length / 2 * u - p_WT)))
    tip = centre + far * length / 2 * u
    hand = p_WT + [0.0, 0.0, z - beside[2]]
    X_AW = arm_base_pose(gd.output("base_pose")).inverse()
    q0 = np.asarray(gd.output("arm_position_measured"), float)
    result = pmp_reach(
        chain,
        q0,
        np.atleast_2d(X_AW @ np.array([tip[0], tip[1], z])),
        tool=held_tool(gd, far),
        hand_target=np.atleast_2d(X_AW @ hand),
    )
    seconds = max(LOWER_MIN_SECONDS, abs(z - beside[2]) / LOWER_SPEED)
    glide(gd, q0, result.q[0], seconds)


def tangential_shift(base_pose, c, u, s: float) -> float:
    """How far (m, along the world's x) the base walks so that the stick whose axis passes through
    ``c`` along the horizontal unit ``u`` is tangential to the arm at its point ``s`` along it
    (the foot of the perpendicular from the pan axis): for a stick lying within 30° of x, beside
    the table's sides; 0 otherwise (a walk along x would not turn it across the arm)."""
    u = np.asarray(u, float)
    if abs(u[0]) <= np.cos(np.deg2rad(30.0)):
        return 0.0
    pan = arm_base_pose(base_pose).translation()
    s_foot = float(np.dot((pan - np.asarray(c, float))[:2], u[:2]))
    return (s - s_foot) / u[0]


def plan_drawing_grasp_at(scenario, spec, c, u, axis_z: float, base_pose, q0, from_end: float):
    """The drawing grasp (:func:`grasp_for_drawing`) imagined: (the walk along x that makes the
    stick tangential at the grip, the :class:`StickGrasp` from there) for the grip ``from_end``
    from the end nearer the tangential point, else the other; None if the PMP finds neither."""
    c, u = np.asarray(c, float), np.asarray(u, float)
    pan = arm_base_pose(base_pose).translation()
    s_foot = float(np.dot((pan - c)[:2], u[:2]))
    g = spec.length / 2 - from_end
    for s in sorted((g, -g), key=lambda v: abs(v - s_foot)):
        # z along +u for a grip on the +u side: the tip (the −u end) is then on the TCP's −z side.
        field = ((0.0, 0.0, 1.0), tuple(np.sign(s) * u))
        shift = tangential_shift(base_pose, c, u, s)
        stand = np.asarray(base_pose, float) + [shift, 0.0, 0.0]
        plan = plan_stick_grasp_at(scenario, spec, c, u, axis_z, stand, q0, only=[(s, "across", field)])
        if plan is not None:
            return shift, plan
    return None


def grasp_for_drawing(gd, index: int, from_end: float) -> tuple[ReachResult | None, StickGrasp | None]:
    """Grasp a stick across from above ``from_end`` from one of its ends, with its other end on
    the TCP's −z side (the drawing grip's tool, skills/draw.py). The grip point must be where
    the stick is tangential to the arm: for a stick lying roughly along the table's edge (world
    x) the base first walks along x until it is (and back once the stick is lifted), so the
    fingers close across the stick (:func:`plan_drawing_grasp_at`). Returns as :func:`grasp_stick`."""
    spec = gd.world.scenario.objects[index]
    c, u = stick_axis(gd, index)
    z = object_pose(gd, index).translation()[2]
    q0 = gd.output("arm_position_measured")
    found = plan_drawing_grasp_at(gd.world.scenario, spec, c, u, z, gd.output("base_pose"), q0, from_end)
    if found is None:
        return None, None
    shift, plan = found
    start_x = float(gd.output("base_pose")[0])
    if shift:
        walk_along_x(gd, start_x + shift)
    r, plan = grasp_stick(gd, index, only=[plan.candidate])
    if shift:
        walk_along_x(gd, start_x)
    return r, plan


WALK_SPEED = 0.2  # m/s, the base's speed for the small walks along x that place the arm


def walk_along_x(gd, x: float) -> None:
    """Drive the base along the world's x to ``x`` (a P servo on the perceived base pose, no
    sideways or turning command), within 3 mm."""
    for _ in range(int(10.0 / 0.02)):
        error = x - float(gd.output("base_pose")[0])
        if abs(error) < 0.003:
            break
        gd.command(base_velocity=[float(np.clip(8.0 * error, -WALK_SPEED, WALK_SPEED)), 0.0, 0.0])
        gd.advance(0.02)
    gd.command(base_velocity=[0.0, 0.0, 0.0])
    gd.advance(0.1)


# ---- turning a stick on the table by manipulation (a regrasp) ----------------------------------

# A stick pointing at the arm (yaw ±90° from a stand beside the table) has no point where it is
# tangential to the arm, and no grasp of it gives the pushing grip (docs/decisions.md, "Grips by
# manipulation", "Sticks at any yaw"). It is turned on the table by the arm: grasped as it can be,
# lifted, swung about the pan axis by REGRASP_SWINGS with the hand OUT along its radial, laid down
# and let go; the robot then walks along the table to a stand from which it lies across the arm.
REGRASP_SWINGS = np.deg2rad([45.0, -45.0, 35.0, -35.0, 55.0, -55.0])  # rad, tried in this order
REGRASP_OUT = tuple(np.arange(0.0, 0.145, 0.02))  # m the hand may go out along its radial before laying
LAY_MARGIN = 0.025  # m a laid stick's corners keep inside the table's edges and off the groove's lips
LAY_ABOVE = 0.004  # m above where it was gripped: the hand lets go of the laid stick this high
LAY_OVER = 0.04  # m above that the hand comes, the stick level, before it goes down
SWING_SECONDS = 2.0  # s for the pan's swing (a glide)
REGRASP_RISE = 0.08  # m the empty hand rises after letting go, its wrist as it was
REGRASP_STANDS = 6  # stands along the table tried for the grasp again (regrasp_stands)
REGRASP_REACH = (0.32, 0.40)  # m from the pan axis to where the stick is grasped again across


@dataclass
class Regrasp:
    """A planned turn of a stick on the table: ``first`` the grasp that lifts it, the pan's
    ``swing`` (rad) with the hand ``out`` (m) along its radial, the hand's place ``lay_at`` and
    wrist field ``lay_orientation`` to let go, the stick's pose as laid ``laid`` ((x, y, yaw)),
    the base's ``stand`` ((x, y, θ)) to grasp it again from, and ``then``, that grasp (for the
    pushing grip). Made by :func:`plan_regrasp`, acted by :func:`regrasp`."""

    first: StickGrasp
    swing: float
    out: float
    lay_at: np.ndarray
    lay_orientation: tuple
    laid: tuple
    stand: tuple
    then: StickGrasp


def _rot_z(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def laid_on_table(scenario, spec, c, u, margin: float = LAY_MARGIN) -> bool:
    """Does a stick with its axis through ``c`` along ``u`` lie on the table top, on one side of
    the groove, its corners ``margin`` inside the edges and off the groove's lips?"""
    table = scenario.table
    hx, hy = table.half_extents()
    n = np.array([-u[1], u[0], 0.0])
    corners = np.array([c + a * spec.length / 2 * u + b * spec.thickness / 2 * n for a in (1, -1) for b in (1, -1)])
    dx, dy = corners[:, 0] - table.center[0], corners[:, 1] - table.center[1]
    off_groove = np.abs(dy) > table.groove_width / 2 + margin
    return bool(
        np.all(np.abs(dx) < hx - margin)
        and np.all(np.abs(dy) < hy - margin)
        and np.all(off_groove)
        and (np.all(dy > 0) or np.all(dy < 0))
    )


def regrasp_stands(scenario, spec, c, u, base_pose) -> list[tuple]:
    """Stands beside the table (the base's y and θ kept, x along the table's side) from which the
    stick at ``c`` along ``u`` is tangential to the arm at a point of it REGRASP_REACH away from
    the pan axis, the most comfortable first (nearest to REGRASP_REACH's middle: at 0.43–0.44 m the
    KATANA's grasp across left one finger pressing 1.5 N, and the stick slipped out as the hand
    rose to turn it into the pushing grip)."""
    x0, y0, th = (float(v) for v in base_pose)
    pan = arm_base_pose(base_pose).translation()
    hx = scenario.table.half_extents()[0]
    cx = scenario.table.center[0]
    lo, hi = REGRASP_REACH
    out = []
    if abs(u[0]) < 0.2:
        return out
    half = spec.length / 2 - END_MARGIN
    for s in np.arange(-half, half + 1e-9, 0.02):
        g = np.asarray(c, float) + s * np.asarray(u, float)
        # The pan axis on the stick's normal through g: (g − p)·u = 0, p at the pan's y.
        px = g[0] + (g[1] - pan[1]) * u[1] / u[0]
        rho = float(np.hypot(g[0] - px, g[1] - pan[1]))
        x = px - (pan[0] - x0)  # the base's x for that pan (the arm's mount is ahead of the base)
        if lo <= rho <= hi and abs(x - cx) <= hx:
            out.append((abs(rho - 0.5 * (lo + hi)), (float(x), y0, th)))
    return [p for _, p in sorted(out)]


def plan_regrasp(scenario, spec, c, u, axis_z: float, base_pose, q0, prefer=None) -> Regrasp | None:
    """Imagine turning the stick (:class:`Regrasp`) with the PMP and the robot's own body only:
    a first grasp from ``base_pose`` (the arm at ``q0``); for each swing of REGRASP_SWINGS
    (``prefer``, a swing, first) the least hand OUT that lays the stick on the table
    (:func:`laid_on_table`), where the PMP lays it with the grasp's wrist field turned by the
    swing; and from the nearest stand along the table (:func:`regrasp_stands`) a grasp for the
    pushing grip (:func:`plan_stick_grasp_at`). None if no swing gives one."""
    c, u = np.asarray(c, float), np.asarray(u, float)
    first = plan_stick_grasp_at(scenario, spec, c, u, axis_z, base_pose, q0)
    if first is None:
        return None
    X_WA = arm_base_pose(base_pose)
    pan = X_WA.translation()
    radial = (first.at - pan) * [1.0, 1.0, 0.0]
    radial /= np.linalg.norm(radial)
    swings = list(REGRASP_SWINGS)
    if prefer is not None:
        swings.sort(key=lambda d: abs(d - prefer) > 1e-6)
    chain = katana_chain()
    for swing in swings:
        R = _rot_z(swing)
        for out in REGRASP_OUT:
            # The held stick goes out along the radial, then round the pan axis: every point p of
            # it to pan + R (p − pan + out·radial).
            c2 = pan + R @ (c - pan + out * radial)
            c2[2] = c[2]
            u2 = R @ u
            if laid_on_table(scenario, spec, c2, u2):
                break
        else:
            continue
        lay = pan + R @ (first.at - pan + out * radial)
        lay[2] = first.at[2] + 0.002 + LAY_ABOVE
        field = (first.orientation[0], tuple(R @ np.asarray(first.orientation[1], float)))
        q_swung = np.asarray(first.q, float).copy()
        q_swung[0] += swing
        X_AW = X_WA.inverse()
        result = pmp_reach(
            chain,
            q_swung,
            np.array([X_AW @ (lay + [0.0, 0.0, LAY_OVER]), X_AW @ lay]),
            orientation=np.concatenate([field[0], X_AW.rotation() @ np.asarray(field[1])]),
        )
        if np.max(result.distance) > GRASP_WITHIN:
            continue
        for stand in regrasp_stands(scenario, spec, c2, u2, base_pose)[:REGRASP_STANDS]:
            then = plan_stick_grasp_at(scenario, spec, c2, u2, axis_z, stand, HOME_POSTURE, for_push=True)
            if then is not None:
                yaw = float(np.arctan2(u2[1], u2[0]))
                return Regrasp(first, float(swing), out, lay, field, (float(c2[0]), float(c2[1]), yaw), stand, then)
    return None


def regrasp(gd, index: int, prefer=None) -> Regrasp:
    """Turn the stick ``index`` on the table by manipulation (:func:`plan_regrasp`, planned again
    from what is perceived now; ``prefer`` the swing imagined): grasp it, swing it lifted round
    the pan axis, lay it down level and let go, fold the arm and walk along the table to the
    stand from which it lies across the arm. The world changes by simulation only. Returns the
    plan acted; RuntimeError (in words) if none is found or the hand does not hold the stick."""
    name = gd.world.scenario.objects[index].name
    c, u = stick_axis(gd, index)
    spec = gd.world.scenario.objects[index]
    axis_z = object_pose(gd, index).translation()[2]
    plan = plan_regrasp(
        gd.world.scenario,
        spec,
        c,
        u,
        axis_z,
        gd.output("base_pose"),
        gd.output("arm_position_measured"),
        prefer,
    )
    if plan is None:
        raise RuntimeError(f"no way to turn the {name} on the table into a pushing grip was found from here")
    first = plan.first
    r, got = grasp_stick(gd, index, only=[first.candidate])
    if got is None or r.held != index:
        raise RuntimeError(f"the hand did not close on the {name} to turn it ({r.status if r else 'no grasp'})")
    q = np.array(gd.output("arm_position_measured"))
    q_swung = q.copy()
    q_swung[0] += plan.swing
    glide(gd, q, q_swung, SWING_SECONDS)
    hold = {"tool": None, "orientation": plan.lay_orientation, "close_gripper": False, "grasp": False}
    reach(gd, plan.lay_at + [0.0, 0.0, LAY_OVER], **hold)
    reach(gd, plan.lay_at, **hold)
    if held_index(gd) != index:
        raise RuntimeError(f"the {name} fell from the hand while it was turned")
    let_go_and_fold(gd, hold, REGRASP_RISE)
    # Where it lies now, perceived: the stand is chosen again for that (laid, the stick was 25 mm
    # along its axis from the imagined place: its lower end met the table first and it pivoted
    # level in the fingers), the imagined one if none of the new ones gives the pushing grip.
    c2, u2 = stick_axis(gd, index)
    z2 = object_pose(gd, index).translation()[2]
    for stand in regrasp_stands(gd.world.scenario, spec, c2, u2, gd.output("base_pose"))[:REGRASP_STANDS]:
        if plan_stick_grasp_at(gd.world.scenario, spec, c2, u2, z2, stand, HOME_POSTURE, for_push=True) is not None:
            plan.stand = stand
            break
    walk_to_stand(gd, plan.stand)
    return plan


def let_go_and_fold(gd, hold: dict, rise: float) -> None:
    """Let go of what the hand laid on the table, raise the empty hand ``rise`` (the reach keywords
    ``hold``: its wrist as it was) clear of it, and fold the arm to the walking posture."""
    release(gd)
    gd.advance(0.3)
    reach(gd, tcp_pose(gd).translation() + [0.0, 0.0, rise], **hold)
    gd.command(arm_position=np.array(HOME_POSTURE, float), gripper=[0.0])
    gd.advance(1.0)


def walk_to_stand(gd, pose, speed: float = WALK_SPEED) -> None:
    """Drive the base to ``pose`` (x, y, θ) beside the table (a P servo on the perceived base
    pose, world-frame velocity), within 3 mm / 2 mm / 0.3°: a short walk along the table's side."""
    goal = np.asarray(pose, float)
    for _ in range(int(15.0 / 0.02)):
        error = goal - np.asarray(gd.output("base_pose"), float)[:3]
        error[2] = (error[2] + np.pi) % (2 * np.pi) - np.pi
        if np.all(np.abs(error) < [0.003, 0.002, 0.005]):
            break
        v = np.clip(8.0 * error[:2], -speed, speed)
        gd.command(base_velocity=[v[0], v[1], float(np.clip(4.0 * error[2], -0.5, 0.5))])
        gd.advance(0.02)
    gd.command(base_velocity=[0.0, 0.0, 0.0])
    gd.advance(0.1)
