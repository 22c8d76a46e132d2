"""The Move skill: walk the base to a place with the spatial map (issue 4).

``move(gd, spatial_map, goal_xy, heading=None)`` plans with the map — reward 17.19 on the goal,
value field 17.20, the greedy climb of 17.14 (k_i = argmax_j W_ij v_j) and the map's smoothing
(:meth:`SpatialMap.navigate`) — and executes the plan in the world ``gd`` through its
``base_velocity`` command and ``base_pose`` perception, the same way in every world:

* the physical world (``build_diagram(scenario, "physical")``): the base's velocity servo in the
  Drake simulation, with contact; the base stops against anything in its way;
* the mental world (``build_diagram(scenario, "mental")``): the base moves kinematically where
  it is commanded, i.e. where the map anticipates (the mental world does not know what the map
  does not);
* :class:`KinematicBase`: the same commands integrated against an analytic free space, a
  fast stand-in used to roll the controller out over many goals (benchmarks/move.py).

Execution (docs/decisions.md, "Move"). The plan is a polyline at a held heading. A reference
point runs along it with a trapezoidal speed profile (cruise ``CRUISE_SPEED``, acceleration
``ACCEL``); the command is the reference's velocity (with ``stop_on_goal``, in the physical
world, its speed taken ``LAG_LEAD`` ahead, for the base's servo lag) plus ``K_POS`` times the
position error, and ``K_HEADING`` times the heading error, every ``CONTROL_PERIOD``; the final
approach ends within ``SETTLE_TOLERANCE`` of the goal (with ``stop_on_goal``, only with the
base nearly still, ``SETTLE_SPEED``); it is on by default (the Move acceptance and the
executive's walks), off only to measure what it gives. Each move of the SMS is
the reference advancing ``MAX_MOVE`` (14 cm) along the path; after it, β (17.12) compares the
anticipated sensation — where the plan said the base would be, the reference point — with the
sensed base position (σ_β = ``SIGMA_BETA`` = 5 cm: a normal move, tracked within ~1 cm, gives
β ≥ 0.98; a move that achieved half its length gives β ≈ 0.4; a blocked one β ≈ 0).

A contradiction (β < ``SURPRISE`` = 0.5) means the world is not as the map says. The robot
stops; records the blocked place (a thin box at the leading edge of its footprint, across the
direction it could not go) in the map, which removes every connection whose move would cross
it; explores with ``EXPLORE_MOVES`` random moves (the exploration of
:func:`~gnosys_drake.learning.spatial_map.explore`, executed in the world, each move learnt by
the growing map: neurons grow where the world now has room, bumps add more blocked boxes); and
plans again from where it is. After ``MAX_CONTRADICTIONS`` it gives up.

Heading. The map plans positions at one held heading. The base is 0.51 × 0.50 m, so in any
heading that is a multiple of 90° it fits the same places; turning needs its half-diagonal,
0.357 m, of clearance all round, which the 0.65 m passages at the table's ends do not give.
The base travels at the multiple of 90° nearest its heading (turning there first where it has
room, else it keeps its heading). With ``heading`` given, the base turns to it at the goal if
it has room there, else at the start (if the whole path fits that heading), else at the
nearest place of the map from which a straight line at the final heading reaches the goal
(a "turning place": e.g. backing away from the table, turning, and driving up to it facing
it). A goal where the base does not fit at that heading, or that no turning place serves, is
unreachable, and nothing moves.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from gnosys_drake.sms.dynamics import SMSDynamics, SMSParams, bifurcation
from gnosys_drake.world.ports import BASE_MAX_SPEED, BASE_MAX_TURN_RATE
from gnosys_drake.world.scenario import BASE_LENGTH, BASE_WIDTH

from .spatial_map import MAX_MOVE, MAX_TURN, Navigation, SpatialMap

CONTROL_PERIOD = 0.05  # s between commands
CRUISE_SPEED = 0.40  # m/s (the base's limit is 0.5)
ACCEL = 0.8  # m/s²
TURN_SPEED = 0.8  # rad/s (the base's limit is 1.0)
TURN_ACCEL = 2.0  # rad/s²
K_POS = 4.0  # 1/s, position feedback
K_HEADING = 4.0  # 1/s, heading feedback
SIGMA_BETA = 0.05  # m, 17.12's width for a move
SURPRISE = 0.5  # β below this is a contradiction
EXPLORE_MOVES = 30  # random moves after a contradiction
MAX_CONTRADICTIONS = 12
SETTLE_TOLERANCE = 0.005  # m, the final approach ends this close (or after SETTLE_TIME)
SETTLE_SPEED = 0.01  # m/s, ... and this slow (a base still moving would overshoot)
SETTLE_TIME = 1.5  # s
LAG_LEAD = 0.08  # s, the physical base's lag: the reference's speed is commanded this much ahead
GOAL_TOLERANCE = 0.05  # m: reached
HEADING_TOLERANCE = np.deg2rad(3.0)
BLOCK_DEPTH = 0.03  # m, thickness of a learnt blocked box
CORNER_SPEED_FRACTION = 0.2  # of the cruise speed, at a right-angle bend (cos of the bend)
CLEARANCE = 0.02  # m kept from obstacle corners by the taut path (servo tracking error)
# The anticipated sensation a move's β compares the base with (docs/decisions.md, "The chapter's
# dynamics in the loop"): "reference" (where the plan's reference point is: S + M, our
# deviation, the default by measurement) or "chapter" (17.13's s_k: the neuron the map's
# motor-modulated connections lead to from the move's start under the move's command).
ANTICIPATIONS = ("reference", "chapter")
ANTICIPATION = "reference"
DEPARTURE_NEURONS = 40  # places near a start that cannot turn, tried as places to turn (plan_legs)
DEPARTURE_RADIUS = 0.6  # m: how far the base drives on at its own heading to find one


def _unit(d):
    d = np.asarray(d, float)
    n = np.linalg.norm(d)
    return d / n if n > 1e-12 else d


def _wrap(a):
    return (np.asarray(a) + np.pi) % (2 * np.pi) - np.pi


@dataclass
class MoveResult:
    """What :func:`move` did. ``neurons`` are the map's neurons on the paths planned and
    driven (in order; after a replanning the new plan's follow), so ``len(result.neurons)`` is
    the walking cost Dist_iter of 17.21. ``beta`` has one entry per move (14 cm of plan or an
    exploration move)."""

    reached: bool
    reason: str
    goal: np.ndarray
    heading: float | None
    start_pose: np.ndarray
    final_pose: np.ndarray
    path_length: float = 0.0  # m travelled (sensed)
    planned_length: float = 0.0  # m of the first plan
    neurons: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    sim_seconds: float = 0.0
    beta: np.ndarray = field(default_factory=lambda: np.zeros(0))
    contradictions: int = 0
    exploration_moves: int = 0
    plans: int = 0
    # With anticipation="chapter": the anticipated place (17.13's s_k) of every move, beside
    # the reference point where the plan put it and the sensed place β compared it with (n, 2).
    anticipated: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    reference: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    sensed: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))

    @property
    def dist_iter(self) -> int:
        return int(len(self.neurons))

    @property
    def error(self) -> float:
        return float(np.linalg.norm(self.final_pose[:2] - self.goal))


class KinematicBase:
    """A world stand-in with the diagram's ``command`` / ``advance`` / ``output("base_pose")``:
    the commanded base velocity (bounded as in the worlds) integrated every 10 ms; a step whose
    pose is not free in ``free_space`` slides along the obstacle (one axis dropped) or is not
    taken, as the physical base slides along or stops at what it touches."""

    kind = "kinematic"
    period = 0.01

    def __init__(self, free_space, pose):
        self.free = free_space
        self.pose = np.asarray(pose, float).copy()
        self.velocity = np.zeros(3)
        self.time = 0.0

    def command(self, base_velocity=None, **_):
        if base_velocity is not None:
            lim = np.array([BASE_MAX_SPEED, BASE_MAX_SPEED, BASE_MAX_TURN_RATE])
            self.velocity = np.clip(np.asarray(base_velocity, float), -lim, lim)

    def advance(self, duration):
        n = max(int(round(duration / self.period)), 1)
        for _ in range(n):
            step = self.period * self.velocity
            # A blocked step slides along the obstacle (one axis at a time), as in contact.
            for d in (step, step * [1, 0, 1], step * [0, 1, 1], step * [0, 0, 1]):
                if self.free.is_free((self.pose + d)[None])[0]:
                    self.pose = self.pose + d
                    break
        self.time += n * self.period
        return self.time

    def output(self, name):
        if name != "base_pose":
            raise KeyError(name)
        return self.pose.copy()


def _time(gd) -> float:
    sim = getattr(gd, "simulator", None)
    return sim.get_context().get_time() if sim is not None else gd.time


class _Driver:
    """Commands, perception and the β of each move, on one world."""

    def __init__(self, gd, result: MoveResult, stop_on_goal: bool = True, dynamics: SMSDynamics | None = None):
        self.gd = gd
        self.dynamics = dynamics  # 17.13 on the spatial map (anticipation="chapter"), else None
        self.anticipated: list = []
        self.references: list = []
        self.sensed: list = []
        self.stop_on_goal = stop_on_goal
        self.result = result
        self.betas: list[float] = []
        self.last = np.asarray(gd.output("base_pose"), float)[:2].copy()
        # Only the physical base lags its command; the mental world and the kinematic
        # stand-in move exactly as commanded (a lead there would only make them lag behind).
        world = getattr(gd, "world", None)
        physical = getattr(world, "kind", None) == "physical"
        self.lead = LAG_LEAD if physical and stop_on_goal else 0.0

    def pose(self) -> np.ndarray:
        p = np.asarray(self.gd.output("base_pose"), float).copy()
        self.result.path_length += float(np.linalg.norm(p[:2] - self.last))
        self.last = p[:2].copy()
        return p

    def step(self, v):
        self.gd.command(base_velocity=np.asarray(v, float))
        self.gd.advance(CONTROL_PERIOD)

    def stop(self, seconds=0.2):
        self.gd.command(base_velocity=np.zeros(3))
        self.gd.advance(seconds)
        return self.pose()

    def beta(self, anticipated, sensed, start=None) -> float:
        """17.12 for one move: ``anticipated`` is the reference point; with the chapter's
        anticipation it is 17.13's s_k from the move's ``start`` under its command instead."""
        if self.dynamics is not None and start is not None:
            dyn = self.dynamics
            if dyn.version != dyn.map.version:
                dyn.refresh()  # the map learnt (exploration moves) since
            k, s_k = dyn.anticipate(dyn.bottom_up(start), np.asarray(anticipated) - np.asarray(start))
            self.references.append(np.asarray(anticipated, float).copy())
            self.anticipated.append(s_k)
            self.sensed.append(np.asarray(sensed, float).copy())
            anticipated = s_k
        b = bifurcation(anticipated, sensed, SIGMA_BETA)
        self.betas.append(b)
        return b

    def follow(self, way, heading, settle=True):
        """Drive along the polyline ``way`` at ``heading``. Returns (ok, pose, anticipated):
        ok False on a contradiction (then anticipated is where the base should have been)."""
        way = np.asarray(way, float)
        seg = np.diff(way, axis=0)
        lens = np.linalg.norm(seg, axis=1)
        cum = np.r_[0.0, np.cumsum(lens)]
        L = float(cum[-1])

        def at(s):
            k = int(np.clip(np.searchsorted(cum, s, side="right") - 1, 0, max(len(lens) - 1, 0)))
            if len(lens) == 0 or lens[k] == 0:
                return way[min(k + 1, len(way) - 1)], np.zeros(2)
            u = seg[k] / lens[k]
            return way[k] + (s - cum[k]) * u, u

        # Speed at each vertex: slower where the path bends (the base would cut the corner).
        vc = np.full(len(way), CRUISE_SPEED)
        vc[-1] = 0.0
        for k in range(1, len(way) - 1):
            if lens[k - 1] > 0 and lens[k] > 0:
                cosa = float(seg[k - 1] @ seg[k] / (lens[k - 1] * lens[k]))
                vc[k] = CRUISE_SPEED * max(cosa, CORNER_SPEED_FRACTION)

        def vmax(s):
            ahead = cum > s
            return float(np.min(np.sqrt(vc[ahead] ** 2 + 2 * ACCEL * (cum[ahead] - s)))) if ahead.any() else 0.0

        def speed(s, v):  # the reference's speed over the next period, from speed v at s
            w = min(CRUISE_SPEED, v + ACCEL * CONTROL_PERIOD, vmax(s) + 1e-3)
            return min(w, (L - s) / CONTROL_PERIOD)

        s, v = 0.0, speed(0.0, 0.0)
        next_move = min(MAX_MOVE, L)
        pose = self.pose()
        prev = pose
        move_start = pose[:2].copy()  # where the base was sensed when this move began
        while s < L - 1e-9:
            ref, _ = at(s)  # where the base should be now
            _, u = at(min(s + 0.5 * v * CONTROL_PERIOD, L))
            s_next = min(L, s + v * CONTROL_PERIOD)
            v_next = speed(s_next, v) if s_next < L - 1e-9 else 0.0
            # Lead (physical world): the base's velocity lags its command (servo time constant
            # m/kd = 20.8 kg / 300 N·s/m ≈ 0.07 s, plus the command held a period), so the
            # speed commanded is the reference's LAG_LEAD ahead: the base slows in time and
            # stops on the goal instead of overshooting by 1–1.5 cm and coming back.
            lead = v + self.lead * (v_next - v) / CONTROL_PERIOD
            cmd = np.r_[lead * u + K_POS * (ref - pose[:2]), K_HEADING * _wrap(heading - pose[2])]
            self.step(cmd)
            s, v = s_next, v_next
            ref, _ = at(s)
            prev, pose = pose, self.pose()
            if s >= next_move - 1e-9:
                if self.beta(ref, pose[:2], move_start) < SURPRISE:
                    return False, self.stop(), ref
                next_move = min(next_move + MAX_MOVE, L)
                move_start = pose[:2].copy()
        if settle:
            goal = way[-1]
            t0 = _time(self.gd)
            while (
                np.linalg.norm(goal - pose[:2]) > SETTLE_TOLERANCE
                or abs(_wrap(heading - pose[2])) > HEADING_TOLERANCE
                or (self.stop_on_goal and np.linalg.norm(pose[:2] - prev[:2]) > SETTLE_SPEED * CONTROL_PERIOD)
            ) and _time(self.gd) - t0 < SETTLE_TIME:
                self.step(np.r_[K_POS * (goal - pose[:2]), K_HEADING * _wrap(heading - pose[2])])
                prev, pose = pose, self.pose()
            pose = self.stop(0.1)
        return True, pose, way[-1]

    def turn(self, heading):
        """Turn in place to ``heading`` (the short way), holding the position."""
        pose = self.pose()
        hold = pose[:2].copy()
        start = pose[2]
        delta = float(_wrap(heading - start))
        ang, w = 0.0, 0.0
        sign = np.sign(delta)
        while abs(ang) < abs(delta) - 1e-9:
            w = min(
                TURN_SPEED,
                w + TURN_ACCEL * CONTROL_PERIOD,
                np.sqrt(2 * TURN_ACCEL * max(abs(delta) - abs(ang), 0.0)) + 1e-3,
            )
            ang = sign * min(abs(delta), abs(ang) + w * CONTROL_PERIOD)
            ref = start + ang
            self.step(np.r_[K_POS * (hold - pose[:2]), sign * w + K_HEADING * _wrap(ref - pose[2])])
            pose = self.pose()
        t0 = _time(self.gd)
        while abs(_wrap(heading - pose[2])) > HEADING_TOLERANCE and _time(self.gd) - t0 < SETTLE_TIME:
            self.step(np.r_[K_POS * (hold - pose[:2]), K_HEADING * _wrap(heading - pose[2])])
            pose = self.pose()
        return self.stop(0.1)


def _turn_free(free, xy, a, b) -> bool:
    return free.segment_free(np.r_[xy, a], np.r_[xy, a + _wrap(b - a)])


def travel_heading(known, pose) -> float:
    """The heading the base walks at from ``pose``: its own turned to a multiple of 90° (paths
    along the playground's axes), the nearest it can turn to in place, else its own. Only the
    nearest tried, a base left at 202° by the table's corner (180° blocked there) walked on at
    202°, and no stand across the table fitted it at that heading."""
    own = float(pose[2])
    axes = _wrap(np.arange(4) * (np.pi / 2))
    for aligned in axes[np.argsort(np.abs(_wrap(axes - own)), kind="stable")]:
        if _turn_free(known, pose[:2], own, float(aligned)):
            return float(aligned)
    return own


def arrival_blocked(sm: SpatialMap, pose, goal, heading) -> str | None:
    """Why the base, walking from ``pose``, could not arrive at ``goal`` facing ``heading``, or
    None if it can: the cheap case first (it turns at the goal from the heading it travels at),
    else the whole :func:`plan_legs` (a turning place elsewhere). Used by the imagination."""
    pose = np.asarray(pose, float)
    goal = np.asarray(goal, float)[:2]
    travel = travel_heading(sm.known, pose)
    final = float(_wrap(heading))
    if sm.known.is_free(np.r_[goal, final][None])[0] and _turn_free(sm.known, goal, travel, final):
        return None
    legs, _, why = plan_legs(sm, pose, goal, heading)
    return why if legs is None else None


def plan_legs(sm: SpatialMap, pose, goal, heading):
    """Legs [("turn", θ) | ("path", waypoints, θ)], the neurons, and a reason if none. The
    imagination asks it too, through :func:`arrival_blocked` (mind/imagination.py
    ``best_stand``) and :func:`walk_navigation`: a stand the base cannot arrive at facing its
    heading is not one to plan with.

    A base that cannot turn to any axis where it stands (beside an object, by the table's corner)
    and finds no way at its own heading first drives straight at that heading to a place nearby
    where it can turn (the nearest of DEPARTURE_NEURONS neurons within DEPARTURE_RADIUS), then
    plans from there. Objects seen closer to the start than the walk's clearance are shrunk to
    what the base clears there (:meth:`SpatialMap.leaving`)."""
    pose = np.asarray(pose, float)
    with sm.leaving(pose, CLEARANCE):
        return _plan_legs_leaving(sm, pose, goal, heading)


def _plan_legs_leaving(sm: SpatialMap, pose, goal, heading):
    legs, nav, why = _plan_legs_from(sm, pose, goal, heading)
    if legs is not None or travel_heading(sm.known, pose) != float(pose[2]) or "inside" in why or "outside" in why:
        return legs, nav, why
    known, own = sm.known, float(pose[2])
    # The leg out keeps the servo's clearance, unless the start itself lacks it (a base started
    # 1 cm from the table's corner, where it can neither turn nor keep 2 cm): the base is there.
    leaving = known.grown(CLEARANCE)
    if not leaving.is_free(pose[None])[0]:
        leaving = known
    g = sm.map
    idx = np.nonzero(g.active)[0]
    near = g.sensory[idx]
    d = np.linalg.norm(near - pose[:2], axis=1)
    for k in np.argsort(d)[:DEPARTURE_NEURONS]:
        p = near[k]
        if d[k] > DEPARTURE_RADIUS:
            break
        if not leaving.segment_free(np.r_[pose[:2], own], np.r_[p, own]):
            continue
        at = np.r_[p, own]
        if travel_heading(known, at) == own:
            continue
        rest, nav2, _ = _plan_legs_from(sm, at, goal, heading)
        if rest is not None:
            return [("path", np.vstack([pose[:2], p]), own)] + rest, nav2, None
    return legs, nav, why


def walk_navigation(sm: SpatialMap, pose, goal) -> Navigation:
    """The walk :func:`plan_legs` makes from ``pose`` to ``goal`` (any final heading) as one
    :class:`Navigation`: its main path's neurons, every leg's waypoints (the imagination's walk)."""
    legs, nav, why = plan_legs(sm, np.asarray(pose, float), np.asarray(goal, float)[:2], None)
    if legs is None:
        return Navigation(False, why)
    way = np.vstack([leg[1] for leg in legs if leg[0] == "path"])
    return Navigation(True, "ok", nav.neurons, nav.motors, way, nav.through_kept)


def _plan_legs_from(sm: SpatialMap, pose, goal, heading):
    known = sm.known
    here = pose[:2]
    travel = travel_heading(known, pose)
    legs = [("turn", travel)] if abs(_wrap(travel - pose[2])) > HEADING_TOLERANCE else []
    final = travel if heading is None else float(_wrap(heading))
    if heading is not None and not known.is_free(np.r_[goal, final][None])[0]:
        nav = sm.navigate(here, goal, heading=travel, clearance=CLEARANCE)
        why = (
            nav.reason
            if not nav.reachable
            else (
                f"unreachable: the base does not fit at the goal ({goal[0]:.2f}, {goal[1]:.2f}) "
                f"facing {np.rad2deg(final):.0f}°"
            )
        )
        return None, None, why
    nav = sm.navigate(here, goal, heading=travel, clearance=CLEARANCE)
    if nav.reachable and (heading is None or _turn_free(known, goal, travel, final)):
        tail = [] if heading is None or abs(_wrap(final - travel)) <= HEADING_TOLERANCE else [("turn", final)]
        return legs + [("path", nav.waypoints, travel)] + tail, nav, None
    if not nav.reachable and (heading is None or "inside" in nav.reason or "outside" in nav.reason):
        return None, None, nav.reason
    if heading is not None and _turn_free(known, here, pose[2], final):
        nav2 = sm.navigate(here, goal, heading=final, clearance=CLEARANCE)
        if nav2.reachable:
            return [("turn", final), ("path", nav2.waypoints, final)], nav2, None
    if not nav.reachable:
        return None, None, nav.reason
    # A turning place: the nearest neuron from which the goal is a straight line at the
    # final heading and where the base can turn from the travel heading to it.
    g = sm.map
    idx = np.nonzero(g.active)[0]
    cand = g.sensory[idx]
    order = np.argsort(np.linalg.norm(cand - goal, axis=1))[:300]
    for p in cand[order]:
        if _turn_free(known, p, travel, final) and known.segment_free(np.r_[p, final], np.r_[goal, final]):
            nav3 = sm.navigate(here, p, heading=travel, clearance=CLEARANCE)
            if nav3.reachable:
                return (
                    legs + [("path", nav3.waypoints, travel), ("turn", final), ("path", np.vstack([p, goal]), final)],
                    nav3,
                    None,
                )
    return (
        None,
        None,
        (
            f"unreachable: the base cannot turn to face {np.rad2deg(final):.0f}° "
            "anywhere it could then drive straight to the goal"
        ),
    )


def _blocked_box(pose, anticipated):
    """A thin box across the direction the base could not go, at its footprint's leading edge."""
    d = np.asarray(anticipated, float) - pose[:2]
    phi = float(np.arctan2(d[1], d[0]))
    rel = phi - pose[2]
    bx, by = 0.5 * BASE_LENGTH, 0.5 * BASE_WIDTH
    ahead = bx * abs(np.cos(rel)) + by * abs(np.sin(rel))
    across = bx * abs(np.sin(rel)) + by * abs(np.cos(rel))
    c = pose[:2] + (ahead + 0.5 * BLOCK_DEPTH + 0.005) * np.array([np.cos(phi), np.sin(phi)])
    return np.array([c[0], c[1], 0.5 * BLOCK_DEPTH, across, phi])


def _explained(sm: SpatialMap, box) -> bool:
    """Is a blocked box explained by what the robot knows (it overlaps the table, a wall or a
    place already learnt blocked)? Then the block was a tracking error against known
    geometry, not a changed world."""
    c, h, yaw = box[:2], box[2:4], box[4]
    corners = c + np.array([[sx * h[0], sy * h[1]] for sx in (-1, 1) for sy in (-1, 1)]) @ np.array(
        [[np.cos(yaw), np.sin(yaw)], [-np.sin(yaw), np.cos(yaw)]]
    )
    if np.any(np.abs(corners) > sm.free.inner_half):
        return True
    probe = sm.known.with_boxes([])
    probe.base_half = h
    return not probe.is_free(np.r_[c, yaw][None])[0]


def _learn_block(sm: SpatialMap, pose, anticipated) -> int:
    """Record the blocked place and remove the map's connections that cross it; returns the
    number removed, or −1 when the block is explained by known geometry (nothing learnt)."""
    box = _blocked_box(pose, anticipated)
    grazing = not sm.known.grown(0.01).segment_free(pose, np.r_[anticipated, pose[2]])
    if grazing or _explained(sm, box):
        return -1
    sm.learn_blocked(box)
    only = sm.free.only([box])
    e = sm.map.edges()
    if len(e) == 0:
        return 0
    s = sm.map.sensory
    th = np.full(len(e), pose[2])
    blocked = ~only.segments_free(np.c_[s[e[:, 0]], th], np.c_[s[e[:, 1]], th])
    return sm.map.remove_edges(e[blocked])


def _explore(drv: _Driver, sm: SpatialMap, moves: int, rng) -> None:
    """Random moves in the world (as in the map's exploration), each learnt by the map."""
    pose = drv.pose()
    direction = rng.uniform(-np.pi, np.pi)
    g = sm.map
    g.break_sequence()
    for _ in range(moves):
        direction += rng.uniform(-MAX_TURN, MAX_TURN)
        length = rng.uniform(0.3, 1.0) * MAX_MOVE
        cmd = length * np.array([np.cos(direction), np.sin(direction)])
        target = pose[:2] + cmd
        g.learn(pose[:2], cmd)
        if not sm.known.segment_free(np.r_[pose[:2], pose[2]], np.r_[target, pose[2]]):
            direction = rng.uniform(-np.pi, np.pi)  # the map already knows this bumps
            drv.result.exploration_moves += 1
            continue
        ok, pose, ant = drv.follow(np.vstack([pose[:2], target]), pose[2], settle=False)
        drv.result.exploration_moves += 1
        if not ok:
            _learn_block(sm, pose, ant)
            direction = rng.uniform(-np.pi, np.pi)
        pose = drv.stop(0.05)
    g.learn(pose[:2], np.zeros(2))
    g.break_sequence()


def move(
    gd,
    spatial_map: SpatialMap,
    goal_xy,
    heading: float | None = None,
    rng: np.random.Generator | None = None,
    stop_on_goal: bool = True,
    anticipation: str = ANTICIPATION,
) -> MoveResult:
    """Walk the base of world ``gd`` to ``goal_xy`` (facing ``heading`` if given).

    ``gd`` is a :class:`~gnosys_drake.diagram.GnosysDiagram` (physical or mental) or a
    :class:`KinematicBase`. ``rng`` drives the exploration after a contradiction (default: a
    generator seeded 0). The map learns in place (blocked places, exploration moves).

    ``stop_on_goal``: in the physical world, command the reference's speed ``LAG_LEAD`` ahead
    (the base servo's lag), and in every world end the final approach only with the base still
    (the mental and kinematic bases are still as soon as the command is), so the physical base
    stops on the goal (0.1–0.3 mm) instead of overshooting 1–1.5 cm, coming back and stopping a
    few millimetres off (docs/decisions.md, "Move"). False: the plain servo.

    ``anticipation``: what a move's β (17.12) compares the sensed base with: ``"reference"``
    (the plan's reference point) or ``"chapter"`` (17.13's s_k on the spatial map; the
    anticipated and reference places are then in the result).
    """
    if anticipation not in ANTICIPATIONS:
        raise ValueError(f"anticipation must be one of {ANTICIPATIONS}, got {anticipation!r}")
    rng = np.random.default_rng(0) if rng is None else rng
    goal = np.asarray(goal_xy, float)[:2].copy()
    t0 = _time(gd)
    start = np.asarray(gd.output("base_pose"), float).copy()
    result = MoveResult(False, "", goal, heading, start, start.copy())
    dynamics = None
    if anticipation == "chapter":
        # 17.10–17.13 at the map's scales: σ_s half a neuron spacing, σ_m half a move.
        dynamics = SMSDynamics(spatial_map.map, SMSParams.for_scales(spatial_map.spacing, MAX_MOVE))
    drv = _Driver(gd, result, stop_on_goal, dynamics)
    spatial_map.stands_at(start)  # where the base stands is free: it is there
    neurons = []
    while True:
        pose = drv.pose()
        legs, nav, why = plan_legs(spatial_map, pose, goal, heading)
        if legs is None:
            result.reason = (
                why if result.contradictions == 0 else (f"{why} (after {result.contradictions} contradictions)")
            )
            break
        result.plans += 1
        if result.plans == 1:
            result.planned_length = nav.length
        neurons.append(nav.neurons)
        ok = True
        for leg in legs:
            if leg[0] == "turn":
                pose = drv.turn(leg[1])
                continue
            ok, pose, anticipated = drv.follow(leg[1], leg[2])
            if not ok:
                break
        if ok:
            err = float(np.linalg.norm(pose[:2] - goal))
            result.reached = err <= GOAL_TOLERANCE and (
                heading is None or abs(_wrap(heading - pose[2])) <= HEADING_TOLERANCE + 0.02
            )
            result.reason = "reached" if result.reached else f"stopped {err:.3f} m from the goal"
            break
        result.contradictions += 1
        if result.contradictions > MAX_CONTRADICTIONS:
            result.reason = f"failed: the world contradicted the map {result.contradictions} times"
            break
        if _learn_block(spatial_map, pose, anticipated) >= 0:
            _explore(drv, spatial_map, EXPLORE_MOVES, rng)
        else:  # grazed the table or a wall: back off a little from it and plan again
            drv.follow(np.vstack([pose[:2], pose[:2] - 0.03 * _unit(anticipated - pose[:2])]), pose[2], settle=False)
    result.final_pose = drv.pose()
    result.neurons = np.concatenate(neurons) if neurons else np.zeros(0, np.int64)
    result.beta = np.array(drv.betas)
    result.anticipated = np.array(drv.anticipated).reshape(-1, 2)
    result.reference = np.array(drv.references).reshape(-1, 2)
    result.sensed = np.array(drv.sensed).reshape(-1, 2)
    result.sim_seconds = _time(gd) - t0
    return result
