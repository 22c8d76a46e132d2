"""Pushing the ball along the groove with a held stick, in the physical world.

The robot stands beside the table facing it and holds a stick in a *pushing grip*: the stick
slopes down from the hand (at :data:`STICK_TILT`) so that its tip dips into the groove. A push
is the chapter's motor primitive (Fig. 17.5): put the stick into the groove on one side of the
ball (``side`` −1: left of it, at smaller x; +1: right of it), slide it along the groove by a
signed ``displacement``, lift it out. The slide is made by walking the base along the table
with the arm held still, so the tip sweeps exactly along the groove; a push toward the ball
moves it about as far as the stick goes, a push away from it leaves it where it is, and a ball
pushed over a trap falls in. The arm's postures come from the PMP (the robot's own inverse
model), the motion from the physics engine.

Sensation for the pushing SMS: the ball's place along the groove (fraction 0…1); motor: the
stick's side and its signed displacement (metres along x).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix

from ..pmp.katana import katana_chain
from ..world.ports import object_positions
from .grip import LEVEL_ABOVE, PUT_DOWN_ABOVE, held_across, lay_held_stick_level, turn_held_stick, untwist_held_stick

# The pushing grip and postures (push_posture.py, which grip.py imports too), also named here.
from .push_posture import GRIP_FROM_TIP as GRIP_FROM_TIP
from .push_posture import LIFT as LIFT
from .push_posture import PUSH_TIP_IN_TCP as PUSH_TIP_IN_TCP
from .push_posture import STICK_TILT as STICK_TILT
from .push_posture import TIP_ABOVE_GROOVE, push_slope, pushing_postures, pushing_stand_y
from .push_posture import pushing_postures_reachable as pushing_postures_reachable
from .reach import object_pose

TIP_CLEARANCE = 0.010  # gap between the stick's side and the ball when the stick goes in
PUSH_SPEED = 0.2  # m/s, the base's speed while pushing
TRAVEL_SPEED = 0.35  # m/s, the base's speed while repositioning
SETTLE = 0.2  # s to let the arm settle after a posture change
IN_OUT_SECONDS = 0.3  # s over which the stick is eased into the groove and out of it (_ease)
# A pushed ball rolls on after the stick stops (its damping time constant is about 0.25 s: it
# still moves 6 cm/s 0.15 s after the slide and ends up ~2 cm further). Perception reads the
# push's result once the ball is at rest, so that a push's outcome does not depend on how long
# the next push's repositioning happens to take, and the next push starts from a ball at rest.
# The ball is seen through the camera's noisy frames (σ 3 mm, 25 Hz) as the perception filter
# averages them (robot/perception_filter.py): the estimate of a ball lying still moves by about
# 1 mm between two looks three frames apart, so two looks REST_CHECK apart that differ by less
# than REST_MOVE say the ball is at rest (slower than ~15 mm/s: it stops within ~4 mm).
REST_MOVE = 0.002  # m between two looks
REST_CHECK = 0.12  # s between two looks at the ball (three camera frames)
REST_MIN, REST_MAX = 0.06, 1.2  # s: the shortest and the longest wait after a slide
# The base coasts ~7 mm after a drive stops (its velocity servo lags), so the stick put in (or
# brought back along the groove) beside the ball sometimes bumps it: the push's "before" is read
# once the ball is at rest again, or a bump would count as the push's own move.
PLACED_MIN = 0.04  # s: the shortest wait after the stick is placed
PLACED_LOOK = 0.3  # s the robot looks at a ball the experimenter put back (7 camera frames)


def pushing_facing(scenario, y: float) -> int:
    """The side of the table a robot at ``y`` pushes from, as the sign of the y it faces: +1
    (it stands on the −y side, facing +y) or −1 (on the +y side, facing −y). The stand on the
    robot's own side of the groove line: it holds the stick there, and the pushing stand on the
    other side is a walk round the table away (docs/decisions.md, "Pushing from either side")."""
    return -1 if y > scenario.table.center[1] else 1


@dataclass
class PushOutcome:
    before: float  # ball's groove fraction when the stick is in place, before it slides
    after: float  # … and after the slide
    side: int
    displacement: float
    lost: bool  # the ball fell into a trap
    sim_seconds: float


class GroovePusher:
    """Pushes with a held stick in a physical-world :class:`~gnosys_drake.diagram.GnosysDiagram`."""

    def __init__(self, gd, stick: str, ball: str, stand_y: float | None = None, joined=(), facing: int = 1):
        """``stick`` the held stick; ``joined`` the names of sticks coupled end to end with it
        (skills/couple.py): the tool is then all of them, its tip the end farthest along the
        held stick's axis, and the grip stays GRIP_FROM_TIP from that tip. ``facing``: the side
        of the table it pushes from (:func:`pushing_facing`; +1 the −y side, where pushing was
        learnt). The pushes are the same in either case: the side of the ball and the
        displacement are along the groove's x, and the base slides along x facing the table."""
        self.facing = -1 if facing < 0 else 1
        self.gd = gd
        self.scenario = gd.world.scenario
        self.stick = self.scenario.object(stick)
        self.ball = ball
        self.ball_index = self.scenario.object_names().index(ball)
        self.stick_index = self.scenario.object_names().index(stick)
        # The joined sticks' poses in the held stick's frame, as perceived now (they are rigid).
        X_WS = object_pose(gd, self.stick_index)
        self.joined = {n: X_WS.inverse() @ object_pose(gd, self.scenario.object_names().index(n)) for n in joined}
        self.tip_offset = self._tip_offset()
        table = self.scenario.table
        self.stand_y = stand_y if stand_y is not None else pushing_stand_y(self.scenario, self.facing)
        self.heading = self.facing * np.pi / 2  # the base's θ at the stand: facing the table
        self.chain = katana_chain()
        self.groove_z = table.groove_floor_z
        self.tip_z = self.groove_z + TIP_ABOVE_GROOVE
        self.direction = push_slope(self.facing)
        self.q_low, self.q_high = self._postures()
        self.down_side = 0  # the side of the ball the stick is in the groove on; 0 = lifted

    # -- postures ---------------------------------------------------------------------------

    def _postures(self, tip_in_tcp=None):
        """The arm's joint angles with the tip in the groove, and lifted out of it
        (:func:`pushing_postures` at this pusher's stand)."""
        return pushing_postures(self.gd, tip_in_tcp, self.stand_y, self.facing)

    # -- taking the stick -------------------------------------------------------------------

    def take_stick(self, in_hand: bool = False) -> None:
        """Get the stick into the pushing grip, the tip lifted above the groove at the ball.

        ``in_hand=False`` (the pushing phase's initial condition, an experimenter's reset between
        learning episodes, counted): the robot is put beside the ball holding the stick in the
        grip. ``in_hand=True`` (after the reach skill grasped the stick across from above): the
        grip is reached by manipulation only (:meth:`turn_into_grip`), then the base walks to
        the ball; nothing is written into the world's state.
        """
        gd = self.gd
        world, pp = gd.world, gd.world.pp
        x = self.ball_x()
        if in_hand:
            self.turn_into_grip()
            # The pushing grip is made for the base at the pushing stand (stand_y, facing the
            # table): where the walk to the stick ended (2 cm off, say) the tip would meet the
            # ball off its centre line and push it a third as far as the pushing SMS expects.
            self._drive_to_stand(x, TRAVEL_SPEED)
            gd.command(arm_position=self.q_high, base_velocity=[0.0, 0.0, 0.0])
            self.down_side = 0
            gd.advance(SETTLE)
            return
        ctx = world.plant_context(gd.world_context)
        why = "the pushing phase's start"
        world.reset_robot(gd.world_context, why, base=[x, self.stand_y, self.heading], arm=self.q_high)
        X_WS = pp.tcp_frame.CalcPoseInWorld(ctx) @ self._grip_in_tcp()
        # Into the closed hand: the fingers closed on it, held by their squeeze (world/grasp.py).
        world.reset_grip(gd.world_context, self.stick.name, X_WS, why)
        for name, X_SJ in self.joined.items():  # a joined tool is put in the grip as one piece
            world.reset_object(gd.world_context, name, X_WS @ X_SJ, why)
        gd.command(arm_position=self.q_high, gripper=[1.0], grasp=[1.0], base_velocity=[0.0, 0.0, 0.0])
        gd.world.supervise(gd.world_context)
        if gd.output("held_object")[0] != self.stick_index:
            raise RuntimeError("the hand did not close on the stick")
        self.down_side = 0
        gd.advance(SETTLE)

    def turn_into_grip(self) -> None:
        """From a grasp of the stick from the table (skills/grip.py: its axis in the TCP's x–z
        plane, across the fingers), turn it into the pushing grip by moving the arm: lift it
        TURN_ABOVE, roll the wrist so the stick lies in the arm's vertical plane, then pitch the
        hand through TURN_STEPS joint waypoints into the lifted pushing posture (the tip swings
        down and forward, above the table). The postures are made for where the hand really
        holds the tool: the hand→tip vector is perceived (the held stick's pose relative to the
        TCP), the tip being the tool's end on the TCP's −z side, the farthest from the hand."""
        gd = self.gd
        if gd.output("held_object")[0] != self.stick_index:
            raise RuntimeError(f"the pushing grip needs the {self.stick.name} in the hand")
        X_TS = held_across(gd, self.stick_index)
        ends = self._tool_ends()
        tips = [(float(np.linalg.norm(X_TS @ [e, 0.0, 0.0])), e) for e in ends if (X_TS @ [e, 0.0, 0.0])[2] < 0.0]
        if not tips:
            raise RuntimeError(f"no end of the {self.stick.name} is on the TCP's −z side to push with")
        _, self.tip_offset = max(tips)
        tip_in_tcp = X_TS @ np.array([self.tip_offset, 0.0, 0.0])
        self.q_low, self.q_high = self._postures(tip_in_tcp)
        self._turn = turn_held_stick(gd, self.q_high)
        if gd.output("held_object")[0] != self.stick_index:
            raise RuntimeError(f"the {self.stick.name} fell from the hand while turning into the pushing grip")

    def _tool_ends(self) -> list[float]:
        """The tool's ends along the held stick's x axis (its frame): a lone stick's ±length/2;
        with joined sticks, their ends too."""
        ends = [self.stick.length / 2, -self.stick.length / 2]
        for name, X_SJ in self.joined.items():
            half = self.scenario.object(name).length / 2
            ends += [float((X_SJ @ np.array([e, 0.0, 0.0]))[0]) for e in (half, -half)]
        return ends

    def _grip_in_tcp(self) -> RigidTransform:
        """The stick's pose in the TCP frame in the pushing grip (from the low posture's FK)."""
        pp = self.gd.world.pp
        ctx = pp.plant.CreateDefaultContext()
        pp.set_base_pose(ctx, [0.0, self.stand_y, self.heading])
        pp.set_arm_positions(ctx, self.q_low)
        X_WT_low = pp.tcp_frame.CalcPoseInWorld(ctx)
        tip = np.array([0.0, self.scenario.table.center[1], self.tip_z])
        return X_WT_low.inverse() @ self._stick_pose(tip)

    def _tip_offset(self) -> float:
        """Where the tool's tip is along the held stick's x axis, from its centre: a lone stick's
        +x end (length/2); with joined sticks, the end of the tool farthest from the centre."""
        ends = [self.stick.length / 2, -self.stick.length / 2]
        for name, X_SJ in self.joined.items():
            half = self.scenario.object(name).length / 2
            ends += [float((X_SJ @ np.array([e, 0.0, 0.0]))[0]) for e in (half, -half)]
        return max(ends, key=lambda x: (abs(round(x, 6)), x))

    def _stick_pose(self, tip) -> RigidTransform:
        x_axis = self.direction
        z_axis = np.cross(x_axis, [1.0, 0.0, 0.0])
        z_axis /= np.linalg.norm(z_axis)
        R = RotationMatrix(np.column_stack([x_axis, np.cross(z_axis, x_axis), z_axis]))
        # The tool's tip is the held stick's +x side (a lone stick: its +x end); if it is the −x
        # side, the stick is turned half round its z axis so that side points to the tip.
        if self.tip_offset < 0:
            R = R @ RotationMatrix.MakeZRotation(np.pi)
        return RigidTransform(R, np.asarray(tip) - abs(self.tip_offset) * x_axis)

    # -- perception -------------------------------------------------------------------------

    def ball_position(self) -> np.ndarray:
        return object_positions(self.gd.output("object_poses"))[self.ball_index]

    def ball_x(self) -> float:
        return float(self.ball_position()[0])

    def ball_fraction(self) -> float:
        return float(self.scenario.table.groove_fraction(self.ball_x()))

    def ball_lost(self) -> bool:
        return bool(self.ball_position()[2] < self.groove_z - 0.01)

    # -- motion -----------------------------------------------------------------------------

    def _drive_to_stand(self, x: float, speed: float) -> None:
        """Drive the base to (x, stand_y) facing the table (θ = ±π/2), in world-frame velocity."""
        self._servo(np.array([x, self.stand_y, self.heading]), np.ones(3), speed)

    def _drive_to(self, x: float, speed: float) -> None:
        """Drive the base along x only (no sideways or turning command): a slide of the stick."""
        self._servo(np.array([x, 0.0, 0.0]), np.array([1.0, 0.0, 0.0]), speed)

    def _servo(self, goal, axes, speed: float) -> None:
        # A P servo on the perceived base pose, for the axes set in ``axes`` (the others get no
        # command), until within 3 mm / 2 mm / 0.3° of the goal.
        gd = self.gd
        for _ in range(int(20.0 / 0.02)):
            error = goal - np.asarray(gd.output("base_pose"), float)[:3]
            error[2] = (error[2] + np.pi) % (2 * np.pi) - np.pi
            error *= axes
            if np.all(np.abs(error) < [0.003, 0.002, 0.005]):
                break
            v = np.clip(8.0 * error[:2], -speed, speed)
            w = np.clip(4.0 * error[2], -0.5, 0.5)
            gd.command(base_velocity=[v[0], v[1], w])
            gd.advance(0.02)
        gd.command(base_velocity=[0.0, 0.0, 0.0])

    def put_down(self) -> None:
        """Before letting go: lift the tip out of the groove and turn the stick back the way
        :meth:`turn_into_grip` turned it, level across the arm's plane, down to 5 mm above the
        table (let go in the pushing grip it would fall back onto the arm). Only after a grip
        taken by manipulation; otherwise just :meth:`lift`."""
        self.lift()
        turn = getattr(self, "_turn", None)
        if turn is None:
            return
        down_to = self.scenario.table.height + self.stick.thickness / 2 + PUT_DOWN_ABOVE
        untwist_held_stick(self.gd, *turn, down_to=None)
        # Rolled back, the stick is not quite level in the hand (Push–Move–Reach's 0.70 m stick:
        # 9.9°, its low end 12 cm below the high one), and a reach lowered it 0.5 m in 0.6 s, so its
        # low end struck the table 2.2 mm deep, and Betty's hook's joined tool slipped from the
        # fingers on the way down and fell (7.3 mm). Levelled, lowered in glides at LOWER_SPEED
        # (docs/decisions.md, "Full contact geometry of tools").
        self._lay_level(down_to + LEVEL_ABOVE)
        self._lay_level(down_to)

    def _lay_level(self, z: float) -> None:
        lay_held_stick_level(self.gd, self.chain, self.stick_index, self.stick.length, z)

    def _ease(self, q_from, q_to) -> None:
        """Command the arm from ``q_from`` to ``q_to`` along a cosine ramp over IN_OUT_SECONDS, then
        let it settle. Stepped, the put-in swung the tip down at ~2 m/s past its posture onto the
        groove's near lip, and the lift out of the groove tore the stick from the fingers when
        its tip caught under the lip (trap_case_2: the stick fell across the groove, and the ball's
        grasp missed twice beside it; docs/decisions.md, "Full contact geometry of tools")."""
        gd = self.gd
        q_from, q_to = np.asarray(q_from, float), np.asarray(q_to, float)
        steps = max(1, int(round(IN_OUT_SECONDS / 0.02)))
        for k in range(1, steps + 1):
            s = 0.5 - 0.5 * np.cos(np.pi * k / steps)
            gd.command(arm_position=(1.0 - s) * q_from + s * q_to)
            gd.advance(0.02)
        gd.advance(SETTLE)

    def lift(self) -> None:
        if self.down_side:
            self._ease(self.q_low, self.q_high)
            self.down_side = 0

    def push(self, side: int, displacement: float) -> PushOutcome:
        """Put the stick in on ``side`` of the ball and slide it by ``displacement`` (m along x).

        A stick already in the groove on that side slides to its start without being lifted
        (it stays on its side of the ball); otherwise it is lifted, carried and put in.
        """
        gd = self.gd
        t0 = gd.context.get_time()
        side = -1 if side < 0 else 1
        offset = self.scenario.object(self.ball).radius + self.stick.thickness / 2 + TIP_CLEARANCE
        lo, hi = self.scenario.table.groove_x_range
        start_x = float(np.clip(self.ball_x() + side * offset, lo + 0.01, hi - 0.01))
        if self.down_side != side:
            self.lift()
            self._drive_to(start_x, TRAVEL_SPEED)
            self._ease(self.q_high, self.q_low)
            self.down_side = side
        else:
            # Along the groove on the ball's own side: approach it no faster than a push.
            self._drive_to(start_x, PUSH_SPEED)
        self._wait_for_ball(PLACED_MIN)
        before = self.ball_fraction()
        start_x = gd.output("base_pose")[0]
        end_x = float(np.clip(start_x + displacement, lo + 0.005, hi - 0.005))
        self._drive_to(end_x, PUSH_SPEED)
        self._wait_for_ball()
        lost = self.ball_lost()
        if lost:
            self.lift()
        return PushOutcome(before, self.ball_fraction(), side, displacement, lost, gd.context.get_time() - t0)

    def _wait_for_ball(self, min_wait: float = REST_MIN) -> None:
        """Advance until the ball is at rest (its perceived place moves less than REST_MOVE in
        REST_CHECK, in any direction: a ball falling into a trap is still moving), between
        ``min_wait`` and REST_MAX seconds."""
        gd = self.gd
        gd.advance(min_wait)
        p = self.ball_position()
        waited = min_wait
        while waited < REST_MAX:
            gd.advance(REST_CHECK)
            waited += REST_CHECK
            q = self.ball_position()
            if np.linalg.norm(q - p) < REST_MOVE:
                break
            p = q

    def reset(self) -> None:
        """The world back to its initial state (a fresh context), the stick not yet taken: an
        exploration episode that starts here depends on nothing that happened before it."""
        self.gd.reset()
        self.down_side = 0

    def place_ball(self, at: float) -> None:
        """The experimenter puts the ball back in the groove at fraction ``at`` (between trials)."""
        self.lift()
        gd = self.gd
        table = self.scenario.table
        radius = self.scenario.object(self.ball).radius
        gd.world.reset_object(
            gd.world_context,
            self.ball,
            RigidTransform([table.groove_x(at), table.center[1], table.groove_floor_z + radius + 0.0005]),
            "the experimenter puts the ball back",
        )
        # The robot sees the ball at its new place some camera frames later (25 Hz, and the
        # perception filter's mean restarts there): look before the next push reads it.
        gd.advance(PLACED_LOOK)
