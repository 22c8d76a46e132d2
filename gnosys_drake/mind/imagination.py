"""The robot's internal models bound to one scenario: what the executive imagines with.

Everything here is the robot's own knowledge, never the physics engine: the PMP (can the hand,
or a held stick's tip, get there from that stand, and if not, how far short — case (b); is a
stick long enough to push with; can one stick draw another in), the
spatial map (can the body get to that stand, at what walking cost), the pushing SMS with its
learnt reward and trap experiences (where would pushing take the ball; does the robot know
that a trap swallows balls). Each call counts as one mental trial.
"""

from __future__ import annotations

import math
import time
from contextlib import contextmanager
from dataclasses import dataclass, field

import numpy as np

from ..learning.pushing import (
    END_MARGIN,
    ENERGY_SCALE,
    PushingMemory,
    end_stands,
    hand_reach_limits,
    stand_beside_table,
)
from ..pmp.katana import HOME, katana_chain
from ..pmp.kinematics import Tool
from ..pmp.relaxation import RelaxResult
from ..pmp.relaxation import reach as pmp_reach
from ..robot.memory import MemoryFileError
from ..skills import drag as drag_skill
from ..skills import draw as draw_skill
from ..skills import grip as grip_skill
from ..skills import move as move_skill
from ..skills import push as push_skill
from ..skills.reach import GRASP_WITHIN
from ..skills.spatial_map import SpatialMap
from ..world.plant import HOME_POSTURE
from ..world.scenario import ARM_MOUNT_XYZ, BASE_LENGTH, BASE_WIDTH, Scenario, _footprint_corners, _rect_overlap

# Floor stands: facing the point from all round (FLOOR_STAND_ANGLES headings), the arm's base
# this far from it, the point this far to either side of the arm; close in for a hand turned
# down, sideways offsets for the chassis beside a wall or the table (a ball 18 cm from a wall was
# "0.01 m beyond reach" from the old 3 × 16 × 3 set, and from a 5 × 24 × 5 one; this 7 × 24 × 9
# set is judged in one batched relaxation, 0.2 s a plan).
FLOOR_STAND_RADII = (0.15, 0.20, 0.25, 0.30, 0.34, 0.37, 0.40)
FLOOR_STAND_ANGLES = 24
FLOOR_STAND_OFFSETS = (0.0, -0.05, 0.05, -0.1, 0.1, -0.15, 0.15, -0.2, 0.2)
STAND_WALKS = 12  # stands the map puts nearest that best_stand plans a walk to
THROUGH_CHUNKS = 2  # further sets of STAND_WALKS stands tried for a walk round a kept object
DRAW_PAST_REACH = 0.20  # m a stick is drawn on past where the hand first reaches it (imagine_draw)
HAND_ROOM = draw_skill.DRAW_GRIP_FROM_END  # m of stick a grip needs behind the hand
# The hand field's weight in the pushing-posture relaxation: 100 times the tip's, so the hand keeps
# the learnt grip's place (to 1 %) and the tip's case-(b) residual is what the tool lacks.
HAND_HOLD = 100.0
DRAW_STEP = 0.02  # m between the imagined positions of a stick being drawn in
# How far the drawn stick may end from where it was imagined drawn to, and turned, with the push
# grasp that follows still planned from the ready posture (imagine_draw): the draw ends 1-2 cm
# off its place and turns a few degrees; at the place drawn to without it the plan flipped within
# 1 cm (two sticks: no grasp 1.4 cm off, a failed attempt and a walk of 8 cm).
DRAWN_MARGIN = 0.02
DRAWN_TURN = math.radians(5.0)
STAND_GAP = 0.025  # the chassis this far from the table when standing beside it
# m a pushing grasp may hold a stick off the learnt grip before a stand along the table that grasps
# it there is preferred (Imagination.pushing_grip): in seed 15's two_traps and groove_ball plans
# every grasp was at the learnt grip but two, 0.21 and 0.29 m off.
LEARNT_GRIP_SLACK = 0.05
# m off the learnt grip beyond which a pushing grasp is not taken at all (the next stand is
# asked, then a turn on the table): held so, sticks fell from the hand while turning into the
# pushing grip at 0.29 m (two_traps_019) and 0.21 m (groove_ball_020 of seed 15); at 0.13 m one held.
LEARNT_GRIP_FARTHEST = 0.15
FLOOR_OBJECT_CLEARANCE = 0.02  # m a walk keeps from the objects it sees lying on the floor
REACH_FAR = 1.0  # m: the gap given to a posture that strikes the table (never a reach)
# m the links from the elbow to the TCP keep from the chassis box: their radius. Judged on the posture
# the PMP takes from the folded arm (the Actor's start on the floor, :meth:`Imagination._stand_gaps`),
# 28 floor reaches put physically at their stands: the hand ended ≤ 1.5 mm from its point wherever
# the links kept ≥ 2.6 cm; 5.8–8.2 mm at 2.2 cm; 1.0 cm at 2.0 cm; 5.0–6.8 cm at < 0.7 cm, the wrist
# pressing on the chassis with 108 N. (Judged from HOME, 3 cm let through postures the folded start
# does not take: the hand stopped 5 cm from a ball, floor_reach_000 of seed 101; 5 cm was kept then.)
ARM_CHASSIS_CLEARANCE = 0.03
# A stand from which the world refused a reach (skills/reach.py "blocked") is not taken again for a
# point this close to the refused one, from a pose within BLOCKED_NEAR and BLOCKED_TURN of it.
BLOCKED_POINT = 0.03  # m
BLOCKED_NEAR = 0.03  # m
BLOCKED_TURN = math.radians(10.0)
# The arm's posture a reach on the floor starts from: the Actor unfolds the arm to the PMP's own
# start (HOME) after a walk, before it reaches (solve.py ``_unfold``), so the imagined posture is
# the physical one. From the folded arm the Actor walks with (HOME_POSTURE), the PMP's unfolding
# pressed the wrist on the chassis (108 N, the hand 5 cm from the ball: floor_reach_001 of seed
# 778), swung the fingers onto the table's top or into a wall (the hand 0.3-0.45 m short:
# floor_reach_002, 003 of seed 404), and imagined from it a ball 12 cm from a wall had no stand.
FLOOR_REACH_START = HOME
ARM_WALL_CLEARANCE = 0.03  # m the arm's joints keep from a wall's face (the links' radius)
ARM_TABLE_CLEARANCE = 0.05  # m the arm's link axes keep from the table it sees (the links are 2.8-3 cm in radius)


def floor_object_boxes(
    scenario: Scenario, object_poses=None, held: str | None = None, clearance: float = FLOOR_OBJECT_CLEARANCE
) -> np.ndarray:
    """Boxes (cx, cy, hx, hy, yaw) round the objects lying on the floor, ``clearance`` larger
    on every side: what a walk goes round (the spatial map knows the fixed world; the
    movable objects are seen, and a base that walks through them knocks them away).

    ``object_poses``: the world's perceived ``object_poses`` vector (an object counts when it
    lies lower than half the table's height); None: the scenario's own places
    (``place: floor``). ``held``: the object in the hand, never an obstacle."""
    boxes = []
    for k, spec in enumerate(scenario.objects):
        if spec.name == held:
            continue
        if object_poses is None:
            if spec.place != "floor":
                continue
            x, y, yaw = spec.pose
        else:
            x, y, z, qw, qx, qy, qz = np.asarray(object_poses, float)[7 * k : 7 * k + 7]
            if z > 0.5 * scenario.table.height:
                continue
            yaw = math.atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))
        hx, hy = spec.footprint_half_extents()
        boxes.append((x, y, hx + clearance, hy + clearance, yaw))
    return np.array(boxes, float).reshape(-1, 5)


def goal_places(scenario: Scenario, positions=None, held: str | None = None) -> np.ndarray:
    """Where the objects the goal names lie (x, y; ``positions`` name → xyz, else the scenario's
    poses), but the one held: a walk never goes through them (skills/spatial_map.py ``keep``)."""
    goal = scenario.goal
    names = [] if goal is None else [n for n in (goal.object, goal.target) if n and n != held]
    if positions is None:
        return np.array([scenario.object(n).pose[:2] for n in names], float).reshape(-1, 2)
    return np.array([positions[n][:2] for n in names], float).reshape(-1, 2)


@dataclass
class Stand:
    pose: tuple  # (x, y, θ) of the base
    walk_neurons: int  # Dist_iter of the walk there from the current pose
    walk_length: float
    reach_distance: float  # PMP: how far short of the target the hand ends (0 = reached)
    through_kept: int = 0  # objects the goal names that the walk there goes through (Navigation)


@dataclass(frozen=True)
class PushingPosture:
    """The pushing grip as the pushing SMS learnt it (skills/push.py), in the world: the base at
    ``stand`` beside the table facing it; the tip in the groove (``tips[0]``) and lifted out of
    it (``tips[1]``); the hand ``GRIP_FROM_TIP`` behind the tip along the stick's ``slope``
    (``hands``); ``axis_tcp`` the stick's direction in the hand's (TCP) frame in that grip."""

    stand: tuple
    tips: np.ndarray
    hands: np.ndarray
    slope: np.ndarray
    axis_tcp: np.ndarray


@dataclass
class ImaginedDraw:
    """A stick drawn in by another in imagination (PMP only). ``drawn``: where its centre can be
    drawn to, the hand reaching it there (None: nowhere); ``behind``: how far short of the
    stick's far side the held stick's tip ends (0: it gets behind it); ``hand_short``: how far
    the hand stays from the drawn stick's middle at the last place the tip can draw it to."""

    drawn: np.ndarray | None
    behind: float
    hand_short: float
    groove_between: bool = False  # the groove lies between the stick and the arm: not drawn over it


@dataclass
class ImaginedGrip:
    """How the hand gets a stick lying on the table into a grasp the pushing grip follows from
    (skills/grip.py): from ``stand`` (the base's pose) by ``grasp``; if ``regrasp`` is set, only
    after turning the stick on the table by it, acted from ``first_stand``."""

    stand: tuple
    grasp: object  # skills.grip.StickGrasp
    regrasp: object = None  # skills.grip.Regrasp
    first_stand: tuple | None = None


@dataclass
class ImaginedPush:
    end: int  # −1 / +1: the groove end the ball was pushed to (0: none)
    path: list  # the ball's x, push by push
    lost: bool  # the ball passed over a trap the robot knows swallows balls
    lost_at: float | None = None  # the trap's x
    pushes: int = 0


@dataclass
class Imagination:
    scenario: Scenario
    spatial: SpatialMap
    pushing: PushingMemory
    trials: int = 0
    started: float = field(default_factory=time.perf_counter)

    @classmethod
    def from_memory(cls, scenario: Scenario, memory) -> "Imagination":
        try:
            spatial = SpatialMap.from_arrays(memory.get("spatial_map").arrays)
            pushing = PushingMemory.from_memory(memory)
        except (KeyError, ValueError, IndexError) as exc:
            # A memory of another layout (an older gnosys_drake, or a phase never run).
            message = exc.args[0] if exc.args else exc.__class__.__name__
            raise MemoryFileError(
                f"the memory cannot be used by this gnosys_drake ({message}); run `gnosys-drake learn` again"
            ) from None
        return cls(scenario, spatial, pushing)

    def __post_init__(self):
        self.chain = katana_chain()
        # Where the base fits: the free space learnt by exploring (skills/occupancy.py), never
        # the scenario's geometry; the table is perceived, and names a goal on it in reasons.
        self.free = self.spatial.free
        self.spatial.perceive_table(self.scenario.table)
        self.spatial.stands_at(self.scenario.robot.pose)  # where the robot stands (sensed) is free
        self.stands_at_ends = end_stands(self.scenario)
        self.reach_limits = hand_reach_limits(self.scenario, self.stands_at_ends)
        self.stand_y = stand_beside_table(self.scenario)  # the −y side's, where pushing was learnt
        self.spatial.see(floor_object_boxes(self.scenario))
        self.spatial.keep(goal_places(self.scenario))
        self._walk_transfer = {}
        self._carried: str | None = None  # the object imagined in the hand (:meth:`carrying`)
        # (stand pose, point) where the physical arm was stopped short of a reach the PMP made:
        # the world's word, kept across replans (:meth:`refuse_stand`).
        self.blocked: list[tuple[tuple, np.ndarray]] = []

    # -- the PMP ----------------------------------------------------------------------------

    def relax_from(
        self, base_pose, points, tool=None, orientation=None, hand_target=None, weights=None, start=None, record=False
    ) -> RelaxResult:
        """One batched PMP relaxation from HOME (or ``start``: (n,) or (N, n) postures) toward
        ``points`` (N, 3, world) with the base at ``base_pose`` ((3,), or (N, 3): one stand per
        point): the arm's own model, in the arm's frame. ``tool``: a :class:`Tool` or tip offsets
        in the TCP frame (3,)/(N, 3); ``orientation``: (axis in the TCP frame, direction in the
        world), each (3,) or (N, 3); ``hand_target`` (N, 3, world) for the hand field;
        ``weights`` the fields' (5,)/(N, 5). Counts as one mental trial."""
        self.trials += 1
        # One base pose (3,) for every point, or one per point (N, 3): a batch of stands.
        x, y, th = np.atleast_2d(np.asarray(base_pose, float)).T
        c, s = np.cos(th), np.sin(th)
        ax, ay = x + c * ARM_MOUNT_XYZ[0], y + s * ARM_MOUNT_XYZ[0]

        def local(points):
            P = np.atleast_2d(np.asarray(points, float))
            dx, dy = P[:, 0] - ax, P[:, 1] - ay
            return np.stack([c * dx + s * dy, -s * dx + c * dy, P[:, 2] - ARM_MOUNT_XYZ[2]], axis=1)

        fields = {}
        if orientation is not None:
            axis, d = (np.atleast_2d(np.asarray(v, float)) for v in orientation)
            d_local = np.stack([c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1], d[:, 2]], axis=1)
            axis, d_local = np.broadcast_arrays(axis, d_local)
            fields["orientation"] = np.concatenate([axis, d_local], axis=1)
        if hand_target is not None:
            fields["hand_target"] = local(hand_target)
        if weights is not None:
            fields["weights"] = weights
        return pmp_reach(
            self.chain, HOME if start is None else start, local(points), tool=tool, record=record, **fields
        )

    def arm_strikes_table(self, base_pose, q) -> np.ndarray:
        """(N,) whether the arm in postures ``q`` (N, n), with the base at ``base_pose`` ((3,) or
        one per posture (N, 3)), passes
        through the table as perceived (its top and the space under it, grown by
        ARM_TABLE_CLEARANCE): the PMP's kinematic chain knows no obstacles, so a floor object
        beside the table is "reached" by a posture whose forearm is in the table top (the
        physical arm then pushes the base back and misses). Sampled along each link's axis,
        from the shoulder's joint origins to the TCP."""
        st = self.chain.state(np.atleast_2d(q))
        joints = np.concatenate([st.origins, st.p_tcp[:, None, :]], axis=1)  # (N, n+1, 3), arm frame
        t = np.linspace(0.0, 1.0, 6)[None, None, :, None]
        pts = (joints[:, :-1, None, :] * (1.0 - t) + joints[:, 1:, None, :] * t).reshape(len(joints), -1, 3)
        x, y, th = (v[:, None] for v in np.atleast_2d(np.asarray(base_pose, float)).T)  # (1|N, 1)
        c, s = np.cos(th), np.sin(th)
        wx = x + c * ARM_MOUNT_XYZ[0] + c * pts[..., 0] - s * pts[..., 1]
        wy = y + s * ARM_MOUNT_XYZ[0] + s * pts[..., 0] + c * pts[..., 1]
        wz = pts[..., 2] + ARM_MOUNT_XYZ[2]
        table = self.scenario.table
        hx, hy = table.half_extents()
        m = ARM_TABLE_CLEARANCE
        inside = (
            (np.abs(wx - table.center[0]) < hx + m) & (np.abs(wy - table.center[1]) < hy + m) & (wz < table.height + m)
        )
        return inside.any(axis=1)

    def arm_strikes_walls(self, base_pose, trajectory) -> np.ndarray:
        """(N,) whether the arm, unfolding along ``trajectory`` ((K, N, n) postures) with the base
        at ``base_pose`` ((N, 3)), passes through a wall of the playground (its links' axes, from
        the shoulder to the TCP, within ARM_WALL_CLEARANCE of a wall's face, below its top; every
        recorded posture). The PMP's chain knows no walls:
        from the folded arm the hand swings up and forward before it comes down, and 0.32 m from a
        wall it went 6 cm into it; the physical wrist stayed folded and the hand stopped 0.32 m
        short of its point over a ball (floor_reach_010 of seed 303)."""
        qs = np.asarray(trajectory, float)
        k, n, dof = qs.shape
        st = self.chain.state(qs.reshape(-1, dof))
        joints = np.concatenate([st.origins[:, 1:], st.p_tcp[:, None, :]], axis=1)
        t = np.linspace(0.0, 1.0, 4)[None, None, :, None]
        pts = (joints[:, :-1, None, :] * (1.0 - t) + joints[:, 1:, None, :] * t).reshape(k, n, -1, 3)
        x, y, th = (np.asarray(base_pose, float).reshape(-1, 3)[:, i][None, :, None] for i in range(3))
        c, s = np.cos(th), np.sin(th)
        wx = x + c * ARM_MOUNT_XYZ[0] + c * pts[..., 0] - s * pts[..., 1]
        wy = y + s * ARM_MOUNT_XYZ[0] + s * pts[..., 0] + c * pts[..., 1]
        wz = pts[..., 2] + ARM_MOUNT_XYZ[2]
        ground = self.scenario.playground
        face = ground.size / 2 - ground.wall_thickness / 2 - ARM_WALL_CLEARANCE
        inside = (np.maximum(np.abs(wx), np.abs(wy)) > face) & (wz < ground.wall_height + ARM_WALL_CLEARANCE)
        table = self.scenario.table
        hx, hy = table.half_extents()
        m = ARM_TABLE_CLEARANCE
        inside |= (
            (np.abs(wx - table.center[0]) < hx + m) & (np.abs(wy - table.center[1]) < hy + m) & (wz < table.height + m)
        )
        return inside.any(axis=(0, 2))

    def arm_strikes_chassis(self, q) -> np.ndarray:
        """(N,) whether the arm in postures ``q`` (N, n) folds into the robot's own chassis: a
        point of the links from the elbow to the TCP within ARM_TABLE_CLEARANCE of the chassis
        box (the robot's body, known in its own arm frame). Close in, the PMP reached a ball on the
        floor 0.2 m from the pan axis with the wrist in the chassis' front: the physical wrist
        pressed on it with 90 N and the hand stayed 5 cm from the ball."""
        st = self.chain.state(np.atleast_2d(q))
        joints = np.concatenate([st.origins[:, 2:], st.p_tcp[:, None, :]], axis=1)  # elbow → TCP
        t = np.linspace(0.0, 1.0, 6)[None, None, :, None]
        pts = (joints[:, :-1, None, :] * (1.0 - t) + joints[:, 1:, None, :] * t).reshape(len(joints), -1, 3)
        m = ARM_CHASSIS_CLEARANCE
        front = BASE_LENGTH / 2 - ARM_MOUNT_XYZ[0]  # the chassis' front, ahead of the pan axis
        inside = (pts[..., 0] < front + m) & (np.abs(pts[..., 1]) < BASE_WIDTH / 2 + m) & (pts[..., 2] < m)
        return inside.any(axis=1)

    def hand_reach(self, base_pose, points, tool: Tool | None = None, orientation=None) -> np.ndarray:
        """PMP relaxations (batched) toward ``points`` (N, 3) from the base at ``base_pose``;
        the distance by which each ends short of its point (0 when reached). ``orientation``:
        (axis in the TCP frame, direction in the world) for the wrist field, e.g. the hand down."""
        result = self.relax_from(base_pose, points, tool=tool, orientation=orientation)
        return np.where(result.reached, 0.0, result.distance)

    # -- tools: is a stick long enough to push with; can one stick draw another in -------------

    @property
    def pushing_posture(self) -> PushingPosture:
        """The learnt pushing grip (skills/push.py ``GroovePusher``) for this table: the hand is
        where the PMP puts it for the tip in the groove, as the skill's own posture, and the
        stick's direction in the TCP frame is read off that posture (its forward model)."""
        posture = self.__dict__.get("_pushing_posture")
        if posture is None:
            table = self.scenario.table
            stand = (table.center[0], self.stand_y, math.pi / 2)
            tip = np.array([table.center[0], table.center[1], table.groove_floor_z + push_skill.TIP_ABOVE_GROOVE])
            tips = np.array([tip, tip + [0.0, 0.0, push_skill.LIFT]])
            tilt = push_skill.STICK_TILT
            slope = np.array([0.0, math.cos(tilt), -math.sin(tilt)])  # hand → tip, facing +y
            hands = tips - push_skill.GRIP_FROM_TIP * slope
            # The grip the hand makes (skills/push.py PUSH_TIP_IN_TCP: the stick across the
            # fingers, its tip toward the TCP's −z), turned onto the slope.
            grip_axis = np.asarray(push_skill.PUSH_TIP_IN_TCP, float)
            q_low = self.relax_from(stand, hands[:1], orientation=(grip_axis / np.linalg.norm(grip_axis), slope)).q[0]
            # The slope in the arm's frame is the world's turned by −θ = −π/2: (y, −x, z).
            axis_tcp = self.chain.rotation(q_low).T @ np.array([slope[1], -slope[0], slope[2]])
            posture = PushingPosture(stand, tips, hands, slope, axis_tcp)
            self.__dict__["_pushing_posture"] = posture
        return posture

    def push_shortfall(self, lengths) -> np.ndarray:
        """For each stick length (m; a lone stick or sticks joined end to end), how far short of
        the pushing posture its tip ends (0: it reaches it), by one batched PMP relaxation of arm
        + tool from the pushing stand, for the tip in the groove and lifted out of it.

        The tool is the stick held where the pushing grip holds it: GRIP_FROM_TIP from its tip,
        or, on a stick too short for that, HAND_ROOM from its back end. The fields: the tip to
        the pushing posture's tip (17.1), the stick along the learnt slope (wrist field), and the
        hand to the learnt grip's place (the hand field, HAND_HOLD times stiffer), since the
        pushing SMS learnt its pushes with the hand there. At the case-(b) equilibrium of a short
        tool the tip's residual is what the tool lacks (docs/decisions.md, "Tool need")."""
        P = self.pushing_posture
        L = np.atleast_1d(np.asarray(lengths, float))
        grip = np.clip(np.minimum(push_skill.GRIP_FROM_TIP, L - HAND_ROOM), 0.0, None)
        n = len(L)
        if n == 0:
            return np.zeros(0)
        result = self.relax_from(
            P.stand,
            np.tile(P.tips, (n, 1)),
            tool=np.repeat(grip[:, None] * P.axis_tcp, 2, axis=0),
            orientation=(P.axis_tcp, P.slope),
            hand_target=np.tile(P.hands, (n, 1)),
            weights=(1.0, 1.0, 1.0, 0.0, HAND_HOLD),
        )
        return np.where(result.reached, 0.0, result.distance).reshape(n, 2).max(axis=1)

    def imagine_draw(self, stand_pose, tool_length: float, centre, thickness: float, drawn=None) -> ImaginedDraw:
        """Draw the stick lying at ``centre`` (3,) toward the robot at ``stand_pose`` with a held
        stick of ``tool_length`` in the drawing grip (skills/draw.py), by one batched PMP
        relaxation over the draw's path: does the tip get behind the stick (APPROACH_BEYOND past
        its far face, lifted and down on the table); to which places along the line toward the
        arm can the tip press it on (its far face, at the drawing height), one after the other;
        and at which of them does the hand reach the stick's middle with the grasp's wrist field.
        The stick is drawn DRAW_PAST_REACH beyond the first such place, or to the last; given the
        drawn stick's spec ``drawn``, to the place nearest that one where the push grasp that
        follows is planned with margin (:meth:`push_grasp_with_margin`), if there is one."""
        table = self.scenario.table
        top = table.height
        x, y, th = stand_pose
        arm = np.array([x + math.cos(th) * ARM_MOUNT_XYZ[0], y + math.sin(th) * ARM_MOUNT_XYZ[0]])
        centre = np.asarray(centre, float)
        toward = arm - centre[:2]
        u = np.append(toward / np.linalg.norm(toward), 0.0)  # the drawing direction, toward the arm
        n = -u  # the stick's far side, away from the robot
        hx, hy = table.half_extents()
        path = [centre]
        while True:
            p = path[-1] + DRAW_STEP * u
            # The drawn stick stays on the table, its middle short of the arm.
            if abs(p[0] - table.center[0]) > hx - 0.03 or abs(p[1] - table.center[1]) > hy - 0.03:
                break
            if np.linalg.norm(arm - p[:2]) < 0.1:
                break
            # Nor is it drawn over the groove (it would fall in): it stays on its own side.
            if (
                abs(p[1] - table.center[1]) < 0.5 * (table.groove_width + thickness)
                or (p[1] - table.center[1]) * (centre[1] - table.center[1]) < 0.0
            ):
                break
            path.append(p)
        path = np.array(path)
        K = len(path)
        crossing = (centre[1] - table.center[1]) * (arm[1] - table.center[1]) < 0.0
        press = path + 0.5 * thickness * n
        press[:, 2] = top + draw_skill.TIP_HEIGHT
        beyond = centre + (0.5 * thickness + draw_skill.APPROACH_BEYOND) * n
        beyond_low = np.array([beyond[0], beyond[1], top + draw_skill.TIP_HEIGHT])
        beyond_high = np.array([beyond[0], beyond[1], top + draw_skill.LIFT])
        targets = np.vstack([beyond_high, beyond_low, press, path])
        tool_tip = Tool.stick(
            tool_length,
            grasp_from_tip=tool_length - draw_skill.DRAW_GRIP_FROM_END,
            axis_tcp=draw_skill.DRAW_AXIS_IN_TCP,
        ).tip_in_tcp
        tips = np.zeros((len(targets), 3))
        tips[: K + 2] = tool_tip
        axis, direction = (np.asarray(v, float) for v in draw_skill.GRASP_ACROSS)
        weights = np.tile([1.0, 0.0, 1.0, 0.0, 0.0], (len(targets), 1))
        weights[K + 2 :, 1] = 1.0  # the grasp's wrist field for the hand's reaches only
        result = self.relax_from(stand_pose, targets, tool=tips, orientation=(axis, direction), weights=weights)
        short = np.where(result.reached, 0.0, result.distance)
        behind = float(max(short[0], short[1]))
        pressed = short[2 : K + 2] <= 0.0
        hand = short[K + 2 :]
        run = K if pressed.all() else int(np.argmin(pressed))  # the places the tip draws it to in turn
        if behind > 0.0 or run == 0:
            return ImaginedDraw(None, behind, float(hand[0]), crossing)
        ok = np.flatnonzero(hand[:run] <= GRASP_WITHIN)
        if len(ok) == 0:
            return ImaginedDraw(None, behind, float(hand[run - 1]), crossing)
        # Drawn DRAW_PAST_REACH beyond the first place the hand reaches it (or as far as the tip
        # can): held across, the drawing tip presses on right up to the table's edge, where the
        # stick would be too near the arm for the grasp across it and the pushing grip.
        k = ok[ok <= ok[0] + int(round(DRAW_PAST_REACH / DRAW_STEP))][-1]
        if drawn is not None:
            # Nearest the place first, and on toward the arm before back at the same distance.
            for j in sorted(ok, key=lambda j: (abs(j - k), -j)):
                if self.push_grasp_with_margin(stand_pose, drawn, path[j]):
                    k = j
                    break
        return ImaginedDraw(path[k], behind, float(hand[k]), crossing)

    def push_grasp_with_margin(self, stand_pose, spec, centre) -> bool:
        """Whether the push grasp of the stick ``spec`` (skills/grip.py ``plan_stick_grasp_at``,
        ``for_push``, from the ready posture at ``stand_pose``) is planned with the stick's centre
        at ``centre`` and at DRAWN_MARGIN from it either way along x and y, and turned DRAWN_TURN
        either way: where a drawn stick may end (the Actor grasps it where it perceives it)."""
        z = self.scenario.table.height + spec.rest_height()
        stand_pose = tuple(float(v) for v in stand_pose)
        c = np.array([centre[0], centre[1], z])
        d = DRAWN_MARGIN
        places = [(0.0, 0.0, 0.0), (d, 0.0, 0.0), (-d, 0.0, 0.0), (0.0, d, 0.0), (0.0, -d, 0.0)]
        places += [(0.0, 0.0, DRAWN_TURN), (0.0, 0.0, -DRAWN_TURN)]
        for dx, dy, turn in places:
            yaw = spec.pose[2] + turn
            u = np.array([math.cos(yaw), math.sin(yaw), 0.0])
            at = c + [dx, dy, 0.0]
            if (
                grip_skill.plan_stick_grasp_at(self.scenario, spec, at, u, z, stand_pose, HOME_POSTURE, for_push=True)
                is None
            ):
                return False
        return True

    def pushing_grip(self, stand_pose, spec) -> ImaginedGrip | None:
        """How to grasp the stick ``spec`` (its perceived pose) so that the pushing grip follows by
        moving the arm (skills/grip.py, the PMP from the ready posture the Actor grasps from):
        from ``stand_pose``; else from a stand 0.1 m along the table, or one where it lies
        across the arm 0.32–0.40 m out; else
        after turning it on the table (a regrasp, from ``stand_pose``). None: no way found. A
        grasp found so off the learnt grip gives way to one at it from the stand along the table
        where the stick is tangential to the arm there (:meth:`_learnt_grip_stand`)."""
        self.trials += 1
        x, y, yaw = spec.pose
        z = self.scenario.table.height + spec.rest_height()
        c = np.array([x, y, z])
        u = np.array([math.cos(yaw), math.sin(yaw), 0.0])
        stand_pose = tuple(float(v) for v in stand_pose)
        args = (self.scenario, spec, c, u, z)
        # The stands 0.1 m either way along the table (where candidate_stands puts the
        # robot for an object on the table), then those where the stick lies across the arm.
        nearby = [(stand_pose[0] + d, stand_pose[1], stand_pose[2]) for d in (-0.1, 0.1)]
        tangential = grip_skill.regrasp_stands(*args[:4], stand_pose)[: grip_skill.REGRASP_STANDS]
        hx = self.scenario.table.half_extents()[0]
        nearby = [p for p in nearby if abs(p[0] - self.scenario.table.center[0]) <= hx]
        for k, stand in enumerate([stand_pose, *nearby, *tangential]):
            if k and not self.free.is_free(np.array([stand]))[0]:
                continue
            grasp = grip_skill.plan_stick_grasp_at(*args, stand, HOME_POSTURE, for_push=True)
            if grasp is None:
                continue
            found = ImaginedGrip(tuple(float(v) for v in stand), grasp)
            if self._at_learnt_grip(spec, grasp):
                return found
            found = self._learnt_grip_stand(spec, c, u, z, stand_pose) or found
            if abs(abs(found.grasp.along) - grip_skill.learnt_grip(spec)) <= LEARNT_GRIP_FARTHEST:
                return found
        turn = grip_skill.plan_regrasp(*args, stand_pose, HOME_POSTURE)
        if turn is None or not self.free.is_free(np.array([turn.stand]))[0]:
            return None
        return ImaginedGrip(tuple(turn.stand), turn.then, turn, stand_pose)

    def _learnt_grip_stand(self, spec, c, u, z: float, stand_pose) -> ImaginedGrip | None:
        """The grasp for the pushing grip at the learnt grip (:meth:`_at_learnt_grip`) from the
        stand along the table where the stick is tangential to the arm there (skills/grip.py
        ``tangential_shift``, as the drawing grasp walks), if the hand finds it; else None. Held
        0.06 m from its end (0.30 m from its middle), a 0.73 m stick fell from the hand as it
        turned into the pushing grip; grasped 0.14 m from its middle it held (two_traps_019 of
        seed 15); every other pushing grasp of that set's two_traps and groove_ball plans was at
        the learnt grip but one."""
        hx = self.scenario.table.half_extents()[0]
        learnt = grip_skill.learnt_grip(spec)
        for s in dict.fromkeys((learnt, -learnt)):
            shift = grip_skill.tangential_shift(stand_pose, c, u, s)
            stand = (stand_pose[0] + shift, stand_pose[1], stand_pose[2])
            if shift == 0.0 or abs(stand[0] - self.scenario.table.center[0]) > hx:
                continue
            if not self.free.is_free(np.array([stand]))[0]:
                continue
            grasp = grip_skill.plan_stick_grasp_at(self.scenario, spec, c, u, z, stand, HOME_POSTURE, for_push=True)
            if grasp is not None and self._at_learnt_grip(spec, grasp):
                return ImaginedGrip(tuple(float(v) for v in stand), grasp)
        return None

    @staticmethod
    def _at_learnt_grip(spec, grasp) -> bool:
        """Whether ``grasp`` holds the stick where the pushing grip was learnt with (skills/grip.py
        ``learnt_grip``: GRIP_FROM_TIP from an end), within LEARNT_GRIP_SLACK."""
        return abs(abs(grasp.along) - grip_skill.learnt_grip(spec)) <= LEARNT_GRIP_SLACK

    def coupling_grip(self, stand_pose, spec, toward):
        """Whether the hand can grasp the stick ``spec`` (as perceived) from ``stand_pose`` as the
        Actor grasps a stick to couple it (skills/grip.py ``plan_stick_grasp_at`` with the far end
        ``toward`` (3,) of the stick it joins on the TCP's −z side, and, as the joined tool pushes
        next, pushing postures for that tip): the grasp, or None. Asked without the pushing
        postures, a grasp of magnetic_sticks_002 (seed 15) was found from the stick's own stand
        where the Actor, asking with them, found none three times."""
        self.trials += 1
        x, y, yaw = spec.pose
        z = self.scenario.table.height + spec.rest_height()
        c, u = np.array([x, y, z]), np.array([math.cos(yaw), math.sin(yaw), 0.0])
        return grip_skill.plan_stick_grasp_at(
            self.scenario, spec, c, u, z, tuple(float(v) for v in stand_pose), HOME_POSTURE, True, toward
        )

    def drawing_grip(self, stand_pose, spec):
        """Whether the hand can grasp the stick ``spec`` (as perceived) for the drawing grip from
        ``stand_pose`` (skills/grip.py ``plan_drawing_grasp_at``: across, DRAW_GRIP_FROM_END from
        an end, after the small walk along the table that makes it tangential there): the grasp,
        or None."""
        self.trials += 1
        x, y, yaw = spec.pose
        z = self.scenario.table.height + spec.rest_height()
        c, u = np.array([x, y, z]), np.array([math.cos(yaw), math.sin(yaw), 0.0])
        found = grip_skill.plan_drawing_grasp_at(
            self.scenario, spec, c, u, z, tuple(stand_pose), HOME_POSTURE, draw_skill.DRAW_GRIP_FROM_END
        )
        return None if found is None else found[1]

    def drag_nearer(self, stand_pose, spec):
        """Whether the hand can drag the stick ``spec`` (as perceived) nearer on the table from
        ``stand_pose`` (skills/drag.py ``plan_drag``: grasped across with the approach pitched,
        pulled along the arm's radial to DRAG_TO from the pan axis): the :class:`Drag` (its
        ``laid`` is where the stick is imagined to lie after), or None."""
        self.trials += 1
        x, y, yaw = spec.pose
        z = self.scenario.table.height + spec.rest_height()
        c, u = np.array([x, y, z]), np.array([math.cos(yaw), math.sin(yaw), 0.0])
        return drag_skill.plan_drag(self.scenario, spec, c, u, z, tuple(float(v) for v in stand_pose), HOME_POSTURE)

    # -- the spatial map --------------------------------------------------------------------

    def walk(self, start_pose, goal_pose):
        """The spatial map's walk from ``start_pose`` to ``goal_pose`` as the Move skill plans it
        (skills/move.py ``walk_navigation``: at the heading it travels at, turning where it can):
        judged at a fixed 0°, a start by the table's corner that only its own heading fits in had
        no path at all."""
        self.trials += 1
        return move_skill.walk_navigation(self.spatial, start_pose, goal_pose[:2])

    def candidate_stands(self, point) -> list[tuple]:
        """Base poses from which the arm might reach ``point``: facing it from all round at
        arm's length (on the floor), or beside the table facing it (objects on the table)."""
        px, py = point[0], point[1]
        table = self.scenario.table
        hx, hy = table.half_extents()
        cx, cy = table.center
        poses = []
        on_table = abs(px - cx) <= hx + 1e-6 and abs(py - cy) <= hy + 1e-6
        if on_table:
            d_side = hy + BASE_LENGTH / 2 + STAND_GAP
            d_end = hx + BASE_LENGTH / 2 + STAND_GAP
            for sx in np.clip(px + np.array([-0.1, 0.0, 0.1]), cx - hx, cx + hx):
                poses.append((sx, cy - d_side, math.pi / 2))
                poses.append((sx, cy + d_side, -math.pi / 2))
            for sy in np.clip(py + np.array([-0.1, 0.0, 0.1]), cy - hy, cy + hy):
                poses.append((cx - d_end, sy, 0.0))
                poses.append((cx + d_end, sy, math.pi))
        else:
            # Facing the point with the arm's base (ARM_MOUNT ahead of the chassis centre) at a
            # distance r from it.
            # ... or with the point off to one side of the arm (room for the chassis near walls).
            for r in FLOOR_STAND_RADII:
                for a in np.linspace(0, 2 * math.pi, FLOOR_STAND_ANGLES, endpoint=False):
                    d = r + ARM_MOUNT_XYZ[0]
                    for o in FLOOR_STAND_OFFSETS:
                        poses.append(
                            (px - d * math.cos(a) - o * math.sin(a), py - d * math.sin(a) + o * math.cos(a), a)
                        )
        free = self.free.is_free(np.array(poses, float).reshape(-1, 3))
        return [p for p, ok in zip(poses, free) if ok and self._clear_of_floor_objects(p)]

    @contextmanager
    def carrying(self, name: str):
        """Imagine with the hand holding ``name``: it lies nowhere, so the stands and walks of the
        carry do not go round where it lay (a stack's target 0.3 m from the object to put on it
        had every stand round it refused for the object the hand would by then hold)."""
        saved, before = self.spatial.seen_boxes.copy(), self._carried
        self._carried = name
        self.spatial.see(floor_object_boxes(self.scenario, held=name))
        try:
            yield
        finally:
            self.spatial.see(saved)
            self._carried = before

    def _clear_of_floor_objects(self, pose, margin: float = FLOOR_OBJECT_CLEARANCE) -> bool:
        """The chassis at ``pose`` keeps ``margin`` from every object lying on the floor (the
        spatial map knows the fixed world; movable objects are seen, not mapped), but the one
        carried (:meth:`carrying`)."""
        base = _footprint_corners(pose[0], pose[1], pose[2], BASE_LENGTH / 2 + margin, BASE_WIDTH / 2 + margin)
        for spec in self.scenario.objects:
            if spec.place != "floor" or spec.name == self._carried:
                continue
            hx, hy = spec.footprint_half_extents()
            if _rect_overlap(base, _footprint_corners(spec.pose[0], spec.pose[1], spec.pose[2], hx, hy)):
                return False
        return True

    def off_table(self, point) -> bool:
        """Whether ``point`` lies outside the table's footprint as perceived (on the floor)."""
        table = self.scenario.table
        hx, hy = table.half_extents()
        return abs(point[0] - table.center[0]) > hx or abs(point[1] - table.center[1]) > hy

    def refuse_stand(self, pose, point) -> None:
        """The world stopped the arm short of ``point`` from the base at ``pose``, a reach the PMP
        made: that stand does not reach that point (:meth:`_stand_gaps`)."""
        self.blocked.append((tuple(float(v) for v in pose), np.asarray(point, float)[:3].copy()))

    def _refused(self, poses, point) -> np.ndarray:
        """(N,) whether the world refused a reach near ``point`` from near each of ``poses``."""
        out = np.zeros(len(poses), bool)
        for pose, at in self.blocked:
            if np.linalg.norm(at - np.asarray(point, float)[:3]) > BLOCKED_POINT:
                continue
            turn = np.abs((poses[:, 2] - pose[2] + math.pi) % (2 * math.pi) - math.pi)
            out |= (np.hypot(poses[:, 0] - pose[0], poses[:, 1] - pose[1]) < BLOCKED_NEAR) & (turn < BLOCKED_TURN)
        return out

    def _stand_gaps(self, poses, point, tool, orientation, via=None) -> np.ndarray:
        """How far short of ``point`` the PMP leaves the hand from each of ``poses``, in one batched
        relaxation (one stand per point); a posture that folds into the chassis, or (for a point
        off the table, on the floor) passes through the table, does not count as reaching it (its
        distance then is at least REACH_FAR), nor a stand the world refused (:meth:`refuse_stand`).

        On the floor the reach is imagined as the Actor makes it: from FLOOR_REACH_START, through
        ``via`` (the approach's points, executive.py ``approach_points``), each relaxation's
        unfolding judged against the walls and the table (:meth:`arm_strikes_walls`), its end
        against the table, the last one's against the chassis too (the one the arm holds: passing
        2-3 cm above the chassis on the way, the physical arm went on to grasp the ball,
        floor_reach_009 of seed 202)."""
        poses = np.asarray(poses, float).reshape(-1, 3)
        n = len(poses)
        if orientation is not None:
            orientation = tuple(np.repeat(np.asarray(v, float)[None], n, axis=0) for v in orientation)
        off_table = self.off_table(point)
        start, struck = None, np.zeros(n, bool)
        if off_table:
            start = np.repeat(np.asarray(FLOOR_REACH_START, float)[None], n, axis=0)
            for p in via or ():
                moved = self.relax_from(
                    poses,
                    np.repeat(np.asarray(p, float)[None, :3], n, axis=0),
                    tool=tool,
                    orientation=orientation,
                    start=start,
                    record=True,
                )
                struck |= self.arm_strikes_table(poses, moved.q) | self.arm_strikes_walls(poses, moved.trajectory.q)
                start = moved.q
        points = np.repeat(np.asarray(point, float)[None, :3], n, axis=0)
        result = self.relax_from(poses, points, tool=tool, orientation=orientation, start=start, record=off_table)
        if off_table:
            struck |= self.arm_strikes_walls(poses, result.trajectory.q)
        gaps = np.where(result.reached, 0.0, result.distance)
        struck |= self.arm_strikes_chassis(result.q) | self._refused(poses, point)
        if off_table:
            struck |= self.arm_strikes_table(poses, result.q)
        return np.where(struck, np.maximum(gaps, REACH_FAR), gaps)

    def reaching_stands(self, from_pose, poses, points, tolerance: float) -> list[Stand]:
        """Of ``poses``, the stands from which the PMP ends within ``tolerance`` of every one of
        ``points`` (one batched relaxation per point, :meth:`_stand_gaps`: a posture that folds
        into the chassis does not count) and to which the body can walk from
        ``from_pose``: nearest walk first (stable: the order of ``poses``)."""
        if not len(poses):
            return []
        gaps = np.max([self._stand_gaps(poses, p, None, None) for p in points], axis=0)
        stands = []
        for pose in (poses[k] for k in np.nonzero(gaps <= tolerance)[0]):
            nav = self.walk(from_pose, pose)
            if nav.reachable:
                stands.append(Stand(tuple(pose), int(len(nav.neurons)), float(nav.length), 0.0))
        return sorted(stands, key=lambda st: st.walk_neurons)

    def best_stand(self, from_pose, point, tool: Tool | None = None, orientation=None, via=None) -> Stand | None:
        """Where to stand to reach ``point``: among the stands the body can walk to, one from
        which the PMP reaches it with the shortest walk; if none reaches, the one whose PMP ends
        closest (``reach_distance`` > 0: the case-(b) residual). None: nowhere to stand. ``via``:
        the points the hand goes through before ``point`` (on the floor, :meth:`_stand_gaps`)."""
        poses = self.candidate_stands(point)
        if not poses:
            return None
        gaps = self._stand_gaps(poses, point, tool, orientation, via)
        reached = np.nonzero(gaps == 0)[0]
        if self.off_table(point):
            # On the floor the base may not arrive facing a stand's way (beside walls and objects:
            # below): the stands the PMP ends within the grasp's reach of count too, the exact ones
            # first (their sort), or a ball whose exact stands all faced a corner had none
            # (floor_reach_016 of seed 303).
            reached = np.nonzero(gaps <= GRASP_WITHIN)[0]
        order = reached if len(reached) else np.argsort(gaps, kind="stable")[:3]
        if len(order) > STAND_WALKS:
            # Walks only to the STAND_WALKS stands the map puts nearest (one value field from
            # here, 17.20: the graph's distances are the same both ways), not to every one; on
            # the floor, the next nearest ones if the base can arrive at none of those (all 12
            # nearest faced a wall's corner the base cannot turn in, floor_reach_007 of seed 404).
            v = self.spatial.value_field(np.asarray(from_pose, float)[:2])
            near = np.array([v[self.spatial.map.winner(np.asarray(poses[k][:2]))] for k in order])
            order = order[np.argsort(-near, kind="stable")]
            if self.off_table(point):
                # A stand whose walk goes through an object the goal names is kept only until the
                # next THROUGH_CHUNKS sets of stands offer none that goes round: with stands
                # allowed the walk's 2 cm from floor objects, the 12 nearest to a stack's
                # cylinder all lay beyond its target (tests/test_generated_layouts.py).
                through, left = None, THROUGH_CHUNKS
                for at in range(0, len(order), STAND_WALKS):
                    found = self._walked_stands(from_pose, poses, order[at : at + STAND_WALKS], gaps, point)
                    if found is None:
                        continue
                    if not found.through_kept:
                        return found
                    through = through or found
                    left -= 1
                    if left < 0:
                        break
                return through
            order = order[:STAND_WALKS]
        return self._walked_stands(from_pose, poses, order, gaps, point)

    def _walked_stands(self, from_pose, poses, order, gaps, point) -> Stand | None:
        """Of the stands ``order`` (indices into ``poses``), the best the body can walk to (and, on
        the floor, arrive at facing its way): least reach distance first (``gaps``), then walks not
        through an object the goal names, then the shortest walk."""
        stands = []
        for k in order:
            nav = self.walk(from_pose, poses[k])
            if nav.reachable:
                stands.append(
                    Stand(poses[k], int(len(nav.neurons)), float(nav.length), float(gaps[k]), int(nav.through_kept))
                )
        # A walk that goes through an object the goal names (a stack's target) only if no other
        # stand is as good (skills/spatial_map.py ``keep``); stable: the candidates' order.
        stands.sort(key=lambda st: (st.reach_distance, st.through_kept, st.walk_neurons))
        if not self.off_table(point):
            return stands[0] if stands else None
        # A stand on the floor faces its point from anywhere round it, near walls and objects too:
        # the best one the base can arrive at facing that way (the Move skill's own plan of legs;
        # beside the table it always can). Asked best first: the plan of legs costs a walk or more.
        for stand in stands:
            why = move_skill.arrival_blocked(self.spatial, from_pose, stand.pose[:2], stand.pose[2])
            if why is None:
                return stand
        return None

    # -- pushing ----------------------------------------------------------------------------

    def graspable_end(self, x: float) -> int:
        lo, hi = self.reach_limits
        return -1 if x <= lo - END_MARGIN else (1 if x >= hi + END_MARGIN else 0)

    def trap_knowledge(self) -> float | None:
        """How far from a trap's centre the robot has seen balls vanish, or None if it has never
        met a trap (then it does not expect traps to matter)."""
        hw = self.pushing.experiences.capture_halfwidth()
        return None if hw is None else hw + 0.01

    def pushing_facing(self, pose) -> int:
        """The side of the table to push from for a robot at ``pose`` (skills/push.py
        :func:`~gnosys_drake.skills.push.pushing_facing`): +1 the −y side, −1 the +y side."""
        return push_skill.pushing_facing(self.scenario, float(pose[1]))

    def pushing_stand(self, x: float, facing: int = 1) -> tuple:
        """The base's pose at the pushing stand beside the groove's ``x``, on the side ``facing``
        says (the −y one is where the pushing SMS was learnt; the +y one its half turn)."""
        return (float(x), stand_beside_table(self.scenario, facing), facing * math.pi / 2)

    def walk_transfer(self, facing: int) -> np.ndarray:
        """Per pushing neuron, the factor that carries the learnt default reward (walks from the
        −y stand) over to pushing from the side ``facing``: the energy of 17.21 is
        R_net·exp(−Dist_iter/125), so a trial whose walk to the end on the neuron's side costs
        Δ more neurons from that side's stand earns exp(−Δ/125) as much. Dist_iter from the
        spatial map, from both sides' stands at the neuron's x (1 on the learnt side).

        The pushes themselves transfer unchanged (docs/decisions.md, "Pushing from either
        side"); only the walks after them depend on the side."""
        model = self.pushing.model
        if facing > 0:
            return np.ones(len(model.sensory))
        factor = self._walk_transfer.get(facing)
        if factor is None:
            cx = self.scenario.table.center[0]
            lo, hi = self.scenario.table.groove_x_range
            xs = np.linspace(lo, hi, 9)  # the walks change slowly along the table
            diff = {}
            for end in (-1, 1):
                goal = self.stands_at_ends[end]
                d = []
                for x in xs:
                    here = [self.walk(self.pushing_stand(x, f), goal) for f in (1, facing)]
                    if not all(n.reachable for n in here):
                        d.append(np.inf if here[0].reachable else -np.inf)
                        continue
                    d.append(len(here[1].neurons) - len(here[0].neurons))
                diff[end] = np.interp(model.sensory, xs, np.clip(d, -1e6, 1e6))
            end = np.where(model.sensory < cx, -1, 1)
            delta = np.where(end < 0, diff[-1], diff[1])
            factor = np.exp(-np.clip(delta, -4 * ENERGY_SCALE, 50 * ENERGY_SCALE) / ENERGY_SCALE)
            self._walk_transfer[facing] = factor
        return factor

    def push_reward(self, traps_x, toward: int | None = None, facing: int = 1) -> np.ndarray:
        """The reward over the pushing SMS's neurons that drives its value field: the default
        reward with the experiences relevant to ``traps_x`` (17.22), or, ``toward`` an end,
        only that end's learnt (positive) default reward. The physical push uses the same
        reward as the imagined one, so both go to the same end. ``facing``: the side pushed
        from; the positive (walk) part of the default reward is carried over to it by
        :meth:`walk_transfer`."""
        default = self.pushing.default_reward
        if facing < 0:
            default = np.where(default > 0.0, default * self.walk_transfer(facing), default)
        if toward is None:
            fr = [self.scenario.table.groove_fraction(t) for t in traps_x]
            return self.pushing.experiences.reward(default, fr)
        side = np.sign(self.pushing.model.sensory - self.scenario.table.center[0])
        return np.where(side == toward, np.maximum(default, 0.0), 0.0)

    def imagine_push(
        self, ball_x: float, traps_x, toward: int | None = None, max_pushes: int = 80, facing: int = 1
    ) -> ImaginedPush:
        """Push the ball in imagination by the value field (default reward + relevant trap
        experiences), or toward one end (``toward``: only that end's learnt reward), from the
        side of the table ``facing`` says. The ball moves where the pushing SMS anticipates; it
        is lost where it passes over a trap whose effect the robot has experienced."""
        self.trials += 1
        model = self.pushing.model
        values = model.value_field(self.push_reward(traps_x, toward, facing))
        policy = model.planned_commands(values)
        hw = self.trap_knowledge()
        x = float(ball_x)
        path = [x]
        for _ in range(max_pushes):
            end = self.graspable_end(x)
            if end:
                return ImaginedPush(end, path, False, None, len(path) - 1)
            plan = model.plan(x, values, policy)
            if plan is None:
                break
            nxt = plan.anticipated_x
            if hw is not None:
                for t in traps_x:
                    lo, hi = min(x, nxt), max(x, nxt)
                    if lo <= t + hw and hi >= t - hw:
                        path.append(t)
                        return ImaginedPush(0, path, True, t, len(path) - 1)
            if abs(nxt - x) < 1e-4:
                break
            x = nxt
            path.append(x)
        return ImaginedPush(self.graspable_end(x), path, False, None, len(path) - 1)

    @property
    def seconds(self) -> float:
        return time.perf_counter() - self.started
