"""Drawing a stick in with another (the two-stick paradigm), in the physical world.

The hand holds a short stick; a longer one lies on the table beyond the hand's reach. Holding the
short stick in a *drawing grip* (across the fingers in the arm's plane, its tip below and ahead
of the hand, 5 cm from its back end: the very tool the executive imagined with,
``Imagination.imagine_draw``), the robot

1. puts the stick's tip beyond the far stick (on its far side from the robot), just above the
   table, and lowers it onto the table;
2. draws the tip toward the robot in short PMP reaches at table height: the tip presses on the
   far stick's far face and drags it along (a hook-less drag; contact and friction are the
   physics engine's);
3. watches the far stick after every step (its perceived pose): if it turned, the next press is
   off its centre toward the end that lags, which turns it back; if the tip slipped past it (it
   is no longer on the far side) or the stick did not move, the tip is lifted and put down
   beyond it again;
4. stops when the stick is at the target, or when the tip stops (it can come no closer, or
   slipped) and the PMP says the hand reaches the stick's middle (with the grasp's wrist
   orientation) from where the robot stands;
5. lays the drawing stick down out of the way: carried to where, rolled back level across the
   arm's plane (the way back of the drawing grip's roll), it lies wholly on the table clear of
   the drawn stick and the other objects, rolled there and lowered level to just above the
   table, ready to be let go.

The drawing grip is reached by manipulation, like the pushing grip (docs/decisions.md, "Grips by
manipulation"): the hand grasps the stick across from above DRAW_GRIP_FROM_END from one end,
lifts it, rolls the wrist so the stick lies in the arm's plane and pitches it forward and down.
Everything is contact simulation; nothing is written into the world's state.

The skill knows only the held stick, the stick to draw and where to, so a chain short → medium
→ long would be one draw per link; the executive plans one link only, because on the chapter's
table a longer chain is never needed (docs/decisions.md, "Drawing in").
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..pmp.katana import HOME, HOME_FOLDED, katana_chain
from ..pmp.relaxation import reach as pmp_reach
from .grip import LEVEL_ABOVE, PUT_DOWN_ABOVE, glide, held_across, lay_held_stick_level, turn_held_stick
from .reach import (
    ACROSS_FROM_ABOVE,
    GRASP_WITHIN,
    arm_base_pose,
    held_index,
    held_tool,
    object_pose,
    reach,
    stick_tip_position,
    tcp_pose,
)

DRAW_GRIP_FROM_END = 0.05  # the hand holds the drawing stick this far from its back end
# The drawing grip (docs/decisions.md, "Grips by manipulation"): the stick across the fingers
# (along the TCP's z axis), its tip toward −z, DRAW_GRIP_FROM_END from its back end: the tool the
# executive imagines with is the tip at DRAW_AXIS_IN_TCP · (length − DRAW_GRIP_FROM_END).
DRAW_AXIS_IN_TCP = (0.0, 0.0, -1.0)
DRAW_READY_SLOPE = math.radians(60.0)  # the stick's slope when the grip is taken
DRAW_READY_TIP = (0.58, 0.06)  # the tip then (m ahead of the arm's base, m above the table)
STEP = 0.03  # m the tip is drawn per reach
TIP_HEIGHT = 0.008  # the tip's centre this far above the table top while it draws
APPROACH_BEYOND = 0.035  # the tip comes down this far beyond the far face
LIFT = 0.05  # the tip's height above the table when it is carried over a stick
DONE_WITHIN = 0.02  # m from the target along the drawing direction: drawn
YAW_GAIN = 1.0  # m of press offset along the stick per radian it turned
YAW_TOLERANCE = math.radians(8.0)  # a drawn stick turned more than this is turned back
REACH_MARGIN = 0.05  # m beyond the drawn stick's middle the hand must reach for a draw that slipped to end
STALL = 0.004  # m: a tip that moved less than this in a step cannot come closer
MAX_PLACEMENTS = 5  # times the tip is put down beyond the stick (first + retries)
MAX_STEPS = 40
CARRY_SECONDS = 2.0  # s of a glide that carries the held stick aside (lay_aside)
ROLL_BACK_SECONDS = 1.5  # s of the glide that rolls the drawing stick back level (lay_aside)
ASIDE_CLEAR = 0.05  # m the laid stick keeps from the drawn stick and the other objects
ASIDE_MARGIN = 0.04  # m the laid stick keeps from the table's edges
GRASP_ACROSS = ACROSS_FROM_ABOVE  # the stick grasp's wrist field (TCP z along x)


@dataclass
class DrawResult:
    """The end of a draw: did the drawn stick get within the hand's reach; its path (the centre's
    (x, y) and yaw after each step); how far it moved; how often the tip was put down."""

    drawn: bool
    reason: str
    start: np.ndarray  # (3,) the drawn stick's centre before
    end: np.ndarray  # (3,) and after
    yaw_start: float
    yaw_end: float
    placements: int = 0
    steps: int = 0
    slips: int = 0
    path: list = field(default_factory=list)
    sim_seconds: float = 0.0

    @property
    def moved(self) -> float:
        return float(np.linalg.norm((self.end - self.start)[:2]))


class Drawer:
    """Draws ``target`` toward the robot with the held stick ``tool`` in a physical-world
    :class:`~gnosys_drake.diagram.GnosysDiagram` (built with ``mind=Mind()``)."""

    def __init__(self, gd, tool: str, target: str):
        if gd.world.kind != "physical":
            raise ValueError("the draw skill acts in the physical world (imagination uses the PMP's reach instead)")
        self.gd = gd
        self.scenario = gd.world.scenario
        names = self.scenario.object_names()
        self.tool, self.target = self.scenario.object(tool), self.scenario.object(target)
        self.tool_index, self.target_index = names.index(tool), names.index(target)
        self.top = self.scenario.table.height
        self.chain = katana_chain()

    # -- perception -------------------------------------------------------------------------

    def target_pose(self) -> tuple[np.ndarray, float]:
        X = object_pose(self.gd, self.target_index)
        R = X.rotation().matrix()
        return X.translation().copy(), math.atan2(R[1, 0], R[0, 0])

    def arm_base(self) -> np.ndarray:
        return arm_base_pose(self.gd.output("base_pose")).translation()

    def tip(self) -> np.ndarray:
        return stick_tip_position(self.gd)

    def hand_reaches(self, point, orientation=GRASP_ACROSS) -> bool:
        """The PMP's answer (the robot's own arm model, no physics): does the hand get to
        ``point`` (world) with the wrist field ``orientation`` from where the base stands, close
        enough for the fingers to close (the reach skill's GRASP_WITHIN: the wrist field can
        leave the 5-joint arm a millimetre or two short of its 1 mm "reached")?"""
        X_AW = arm_base_pose(self.gd.output("base_pose")).inverse()
        axis, direction = (np.asarray(v, float) for v in orientation)
        result = pmp_reach(
            self.chain,
            HOME,
            np.atleast_2d(X_AW @ np.asarray(point, float)),
            orientation=(axis, X_AW.rotation() @ direction),
        )
        return bool(result.reached[0] or result.distance[0] <= GRASP_WITHIN)

    def _frame(self, centre, yaw):
        """The drawn stick's axis u and its normal n pointing away from the robot."""
        u = np.array([math.cos(yaw), math.sin(yaw), 0.0])
        n = np.array([-u[1], u[0], 0.0])
        if np.dot(n, centre - self.arm_base()) < 0:
            n = -n
        return u, n

    # -- the grip ---------------------------------------------------------------------------

    def take_drawing_grip(self) -> None:
        """Turn the held stick into the drawing grip by moving the arm (no pose writes): the
        stick across the fingers in the arm's vertical plane, its tip (the end on the TCP's −z
        side, the farther from the hand) forward and DRAW_READY_SLOPE down, the hand raised
        ahead of the arm (skills/grip.py ``turn_held_stick``). The grasp that makes this the
        executive's imagined tool grips the stick DRAW_GRIP_FROM_END from one end
        (:func:`drawing_grasp_along`)."""
        gd = self.gd
        X_TS = held_across(gd, self.tool_index)
        half = self.tool.length / 2
        ends = [X_TS @ np.array([e, 0.0, 0.0]) for e in (half, -half)]
        tips = [v for v in ends if v[2] < 0.0]
        if not tips:
            raise RuntimeError(f"no end of the {self.tool.name} is on the TCP's −z side to draw with")
        tip_in_tcp = max(tips, key=np.linalg.norm)
        reach_len = float(np.linalg.norm(tip_in_tcp))
        X_WA = arm_base_pose(gd.output("base_pose"))
        X_AW = X_WA.inverse()
        slope = np.array([math.cos(DRAW_READY_SLOPE), 0.0, -math.sin(DRAW_READY_SLOPE)])  # arm frame
        tip = np.array([DRAW_READY_TIP[0], 0.0, (X_AW @ [0.0, 0.0, self.top + DRAW_READY_TIP[1]])[2]])
        result = pmp_reach(
            self.chain,
            np.asarray(gd.output("arm_position_measured"), float),
            np.atleast_2d(tip - reach_len * slope),
            orientation=(tip_in_tcp / reach_len, slope),
            retry_from=(HOME, HOME_FOLDED),
        )
        if not result.reached[0]:
            raise RuntimeError(
                f"the drawing grip is out of the arm's reach ({1000 * result.distance[0]:.0f} mm short) with the "
                f"{self.tool.name}'s tip {reach_len:.2f} m from the hand"
            )
        self._turn = turn_held_stick(gd, result.q[0])
        if held_index(gd) != self.tool_index:
            raise RuntimeError(f"the {self.tool.name} fell from the hand while turning into the drawing grip")
        gd.advance(0.2)

    # -- drawing ----------------------------------------------------------------------------

    def _press_point(self, centre, yaw, yaw0):
        """Where on the far face the tip presses: off the centre toward the lagging end by
        YAW_GAIN per radian turned (a push off the centre of friction turns the stick back)."""
        u, n = self._frame(centre, yaw)
        turned = _wrap(yaw - yaw0)
        # A positive turn moves the +u end toward +n (away from the robot) when n = +90° of u.
        sign = 1.0 if np.allclose(n, [-u[1], u[0], 0.0]) else -1.0
        half = self.target.length / 2 - 0.05
        offset = float(np.clip(sign * YAW_GAIN * turned, -half, half))
        return centre + offset * u + (self.target.thickness / 2) * n, n

    def _tip_to(self, point, z) -> object:
        return reach(self.gd, [point[0], point[1], z], close_gripper=False, grasp=False)

    def _put_down_beyond(self, yaw0) -> None:
        """Lift the tip, carry it over to beyond the far face, lower it onto the table."""
        centre, yaw = self.target_pose()
        p, n = self._press_point(centre, yaw, yaw0)
        tip = self.tip()
        if tip[2] < self.top + LIFT - 0.01:
            self._tip_to(tip, self.top + LIFT)
        beyond = p + APPROACH_BEYOND * n
        self._tip_to(beyond, self.top + LIFT)
        self._tip_to(beyond, self.top + TIP_HEIGHT)

    def draw(self, to, max_placements: int = MAX_PLACEMENTS) -> DrawResult:
        """Draw the target stick's centre toward ``to`` (world (x, y[, z])). The drawing grip must
        be taken (:meth:`take_drawing_grip`)."""
        gd = self.gd
        t0 = gd.context.get_time()
        to = np.asarray(to, float)[:2]
        start, yaw0 = self.target_pose()
        result = DrawResult(False, "", start, start, yaw0, yaw0)
        result.path.append((*start[:2], yaw0))
        stalled = False
        while result.placements < max_placements and result.steps < MAX_STEPS:
            self._put_down_beyond(yaw0)
            result.placements += 1
            stalled = False
            while result.steps < MAX_STEPS:
                centre, yaw = self.target_pose()
                if self._remaining(centre, to) <= DONE_WITHIN and abs(_wrap(yaw - yaw0)) <= YAW_TOLERANCE:
                    break
                p, n = self._press_point(centre, yaw, yaw0)
                direction = np.append(to - centre[:2], 0.0)
                norm = np.linalg.norm(direction)
                # Toward the target; once there (only turned), straight toward the robot.
                direction = direction / norm if norm > DONE_WITHIN else -n
                before_tip, before_centre = self.tip(), centre
                self._tip_to(p + STEP * direction, self.top + TIP_HEIGHT)
                result.steps += 1
                centre, yaw = self.target_pose()
                result.path.append((*centre[:2], yaw))
                tip = self.tip()
                _, n = self._frame(centre, yaw)
                # The tip must still be on the far side of the stick, pressing on it.
                beyond = np.dot(tip - centre, n)
                if beyond < self.target.thickness / 2 - 0.004 or tip[2] > self.top + 0.03:
                    result.slips += 1
                    break
                if np.linalg.norm((tip - before_tip)[:2]) < STALL:
                    stalled = True
                    break
                if np.linalg.norm((centre - before_centre)[:2]) < 0.2 * STEP:
                    # The tip moved but the stick did not: it is not pressing on it. Put it down again.
                    result.slips += 1
                    break
            centre, yaw = self.target_pose()
            # Wherever the tip stopped (stalled, slipped past, or out of steps), a stick the hand
            # now reaches is drawn: putting the tip down again only risks turning it (the stick
            # turned 8.6° and 10 cm off the arm's line slipped 5 times once within reach). Unless
            # the tip can come no closer, the hand must reach REACH_MARGIN beyond the middle, so
            # that the grasp is not made at the very edge of the arm's reach.
            reaches = self.hand_reaches(centre if stalled else centre + REACH_MARGIN * self._frame(centre, yaw)[1])
            done = self._remaining(centre, to) <= DONE_WITHIN or reaches
            if done and abs(_wrap(yaw - yaw0)) <= YAW_TOLERANCE:
                result.drawn = True
                break
            if stalled and not reaches:
                break  # the tip can come no closer and the hand does not reach: putting it down again cannot help
        result.end, result.yaw_end = self.target_pose()
        result.sim_seconds = gd.context.get_time() - t0
        if result.drawn:
            result.reason = f"the {self.target.name} is within the hand's reach ({result.moved:.2f} m drawn)"
        elif stalled and not self.hand_reaches(result.end):
            result.reason = (
                f"the {self.target.name} is still out of the hand's reach ({result.moved:.2f} m drawn) and the "
                f"{self.tool.name}'s tip can come no closer"
            )
        elif not self.hand_reaches(result.end):
            result.reason = (
                f"the {self.target.name} is still out of the hand's reach after {result.placements} tries "
                f"({result.moved:.2f} m drawn)"
            )
        else:
            result.reason = (
                f"the {self.target.name} turned {math.degrees(_wrap(result.yaw_end - yaw0)):.0f}° while being drawn"
            )
        return result

    def _remaining(self, centre, to) -> float:
        """How far (m, in the table's plane) the drawn stick's centre still is from ``to``."""
        return float(np.linalg.norm(to - centre[:2]))

    # -- after ------------------------------------------------------------------------------

    def lay_aside(self, avoid=()) -> None:
        """Lift the tip and lay the stick down where, let go, it lies flat and clear of the drawn
        stick and of the objects named in ``avoid``: the tip carried (at LIFT) to a spot whose
        posture, with the wrist rolled back by the drawing grip's roll, holds the stick level
        across the arm's plane wholly on the table (:meth:`_aside_posture`); rolled back there
        and lowered level to PUT_DOWN_ABOVE over the table (skills/grip.py
        ``lay_held_stick_level``). Let go in the drawing grip, its tip on the table at the grip's
        ~50° slope, the stick leaned on the open fingers and fell flat when the arm folded
        (2.06 mm into the table; docs/decisions.md). With no such spot, over the floor beside the
        robot."""
        tip = self.tip()
        self._tip_to(tip, self.top + LIFT)
        found = self._aside_posture(avoid)
        if found is not None:
            spot, q_rolled = found
            self._carry_to(spot, self.top + LIFT)
            # The roll turns the stick about the approach axis, from the arm's plane to across
            # it: its tip rises from LIFT all the way (the slope's sine times the roll's cosine).
            q = np.asarray(self.gd.output("arm_position_measured"), float)
            q_back = q.copy()
            q_back[4] = q_rolled[4]
            glide(self.gd, q, q_back, ROLL_BACK_SECONDS)
            down_to = self.top + self.tool.thickness / 2 + PUT_DOWN_ABOVE
            lay_held_stick_level(self.gd, self.chain, self.tool_index, self.tool.length, down_to + LEVEL_ABOVE)
            lay_held_stick_level(self.gd, self.chain, self.tool_index, self.tool.length, down_to)
            return
        # Over the floor, beside the chassis on the side with more room to the wall: a stick let
        # go over the table's edge would rest on it or slide off it where it may lie in the
        # base's way.
        X_WA = arm_base_pose(self.gd.output("base_pose"))
        left = X_WA.rotation().matrix()[:, 1]
        base = self.arm_base()
        half = self.scenario.playground.size / 2
        room = [min(half - abs((base + s * 0.6 * left)[k]) for k in (0, 1)) for s in (1.0, -1.0)]
        side = 1.0 if room[0] >= room[1] else -1.0
        over = base + side * 0.45 * left - 0.05 * X_WA.rotation().matrix()[:, 0]
        self._carry_to(over, base[2] + 0.10)

    def _carry_to(self, point, z) -> None:
        """Carry the held stick's tip to ``point`` at height ``z`` in a CARRY_SECONDS glide of the
        joints to the PMP's posture for it (skills/grip.py ``glide``), then settle there with a
        reach. The reach alone swung the arm 0.8 rad round in half a second, and the short stick,
        held by the fingers' friction, slipped out and fell flat onto the table (2.3 mm deep)."""
        gd = self.gd
        q0 = np.asarray(gd.output("arm_position_measured"), float)
        X_AW = arm_base_pose(gd.output("base_pose")).inverse()
        goal = X_AW @ np.array([point[0], point[1], z], float)
        result = pmp_reach(self.chain, q0, np.atleast_2d(goal), tool=held_tool(gd))
        if result.reached[0]:
            glide(gd, q0, result.q[0], CARRY_SECONDS)
        self._tip_to(point, z)

    def _aside_posture(self, avoid):
        """Among tip spots around the arm (at LIFT over the table), the one whose posture, with
        the wrist rolled back by the drawing grip's roll, puts the held stick (its perceived pose
        in the hand) wholly over the table ASIDE_MARGIN in from the edges and at least ASIDE_CLEAR
        from the drawn stick and the other objects, nearest the arm (then farthest from them);
        the PMP (the held stick as its tool) must reach the spot. (spot, rolled posture), or None if there is none."""
        lifted, rolled = getattr(self, "_turn", (None, None))
        if lifted is None:
            return None
        roll_back = float(lifted[4] - rolled[4])
        base = self.arm_base()
        X_WA = arm_base_pose(self.gd.output("base_pose"))
        forward = X_WA.rotation().matrix()[:, 0]
        heading = math.atan2(forward[1], forward[0])
        hx, hy = self.scenario.table.half_extents()
        cx, cy = self.scenario.table.center
        segments = [self._segment(self.target_index)]
        names = self.scenario.object_names()
        for name in avoid:
            if name in names and name not in (self.tool.name, self.target.name):
                segments.append(self._segment(names.index(name)))

        def on_table(p):
            return abs(p[0] - cx) <= hx - ASIDE_MARGIN and abs(p[1] - cy) <= hy - ASIDE_MARGIN

        tips = []
        for angle in np.radians(np.arange(-75.0, 76.0, 5.0)):
            for radius in (0.48, 0.52, 0.56, 0.60, 0.64, 0.68):
                a = heading + angle
                tip = base + radius * np.array([math.cos(a), math.sin(a), 0.0])
                tip[2] = self.top + LIFT
                if on_table(tip):
                    tips.append(tip)
        if not tips:
            return None
        tips = np.array(tips)
        X_AW = X_WA.inverse()
        local = np.array([X_AW @ t for t in tips])
        result = pmp_reach(self.chain, HOME, local, tool=held_tool(self.gd))
        X_TS = held_across(self.gd, self.tool_index)
        half = self.tool.length / 2
        lower, upper = self.chain.lower, self.chain.upper
        best = None
        for k in np.flatnonzero(result.reached):
            q = np.array(result.q[k], float)
            q[4] += roll_back
            if not (lower[4] <= q[4] <= upper[4]):
                continue
            X_WS = tcp_pose(self.gd, q) @ X_TS
            ends = [X_WS @ np.array([e * half, 0.0, 0.0]) for e in (-1.0, 1.0)]
            if not all(on_table(e) for e in ends):
                continue
            gap = min(_segment_distance(ends[0][:2], ends[1][:2], *seg) for seg in segments)
            # Nearest the arm first: a spot 0.60 m out that the PMP reached, the arm did not (the
            # hand stopped 18 cm up, the lowering with it, and the stick fell: 3.78 mm deep).
            key = (round(float(np.linalg.norm(tips[k][:2] - base[:2])), 3), -gap)
            if gap >= ASIDE_CLEAR and (best is None or key < best[0]):
                best = (key, tips[k], q)
        return None if best is None else (best[1], best[2])

    def _segment(self, index):
        spec = self.scenario.objects[index]
        X = object_pose(self.gd, index)
        if spec.type != "stick":
            p = X.translation()[:2]
            return p, p
        half = X.rotation().matrix()[:2, 0] * spec.length / 2
        return X.translation()[:2] - half, X.translation()[:2] + half


def draw_in(gd, tool: str, target: str, to, avoid=()) -> DrawResult:
    """The skill: holding ``tool``, take the drawing grip, draw ``target`` toward ``to``, lay the
    tool aside (still held; the caller lets go). See the module's docstring."""
    drawer = Drawer(gd, tool, target)
    drawer.take_drawing_grip()
    result = drawer.draw(to)
    drawer.lay_aside(avoid)
    return result


def _wrap(angle: float) -> float:
    """An angle in (−π/2, π/2]: a stick is the same stick turned by π."""
    return (angle + math.pi / 2) % math.pi - math.pi / 2


def _segment_distance(a, b, c, d) -> float:
    """Distance between segments ab and cd in the plane (sampled; the segments are short)."""
    s = np.linspace(0.0, 1.0, 21)[:, None]
    p = a + s * (b - a)
    q = c + s * (d - c)
    return float(np.min(np.linalg.norm(p[:, None, :] - q[None, :, :], axis=2)))
