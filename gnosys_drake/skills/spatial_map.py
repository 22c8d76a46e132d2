"""The spatial map the Move skill plans with: a learnt growing map of the places the base has
been, and navigation over it (the value field of 17.19/17.20, a greedy path, smoothing).

The map itself is learnt by the developmental phase in :mod:`gnosys_drake.learning.spatial_map`
(random exploration in the physical base world, section 17.4.1); this module is what acting and
imagining use of it. The free space it plans in is the one learnt in the same exploration
(:class:`~gnosys_drake.skills.occupancy.LearntFreeSpace`: the cells the base swept and the
contacts it felt), never the scenario's geometry; the table is known as free space only as far
as the base bumped into it (its perceived outline, :meth:`SpatialMap.perceive_table`, only
words the reason a goal on it is unreachable).

Navigation uses 17.19/17.20 with distance-discounted weights W_ij = γ^(‖s_i − s_j‖/ℓ) (ℓ = 2 cm)
instead of the learnt W_ij = 1 (``weights="length"``, the default; ``"learnt"`` is the
chapter's, kept as an option and measured beside it by ``bench sms``): the value then falls
with the length of a path, not its number of connections, so the greedy path (17.14's k_i)
takes the shorter way round the table. The
neuron path is then smoothed (the farthest waypoint reachable in a straight free line is taken
next) and ends with a straight final approach from the top of the value field to the goal,
which is how a discrete map gets within a few per cent of the true shortest path and within
millimetres of the goal (docs/decisions.md, "SMS").
"""

from __future__ import annotations

from contextlib import contextmanager
from dataclasses import dataclass, field

import numpy as np

from ..sms.growing_map import GrowingMap
from ..sms.value_field import DEFAULT_GAMMA, ValueGraph, extract_path, goal_reward
from .occupancy import LearntFreeSpace, OccupancyGrid

# The base's motor primitive: one move is at most 14 cm and 20° (the exploration's steps, and
# the Move skill's references along a path).
MAX_MOVE = 0.14
MAX_TURN = np.deg2rad(20.0)
# The value field's connection weights (docs/decisions.md, "The chapter's dynamics in the loop"):
# "length" W_ij = γ^(‖s_i − s_j‖/ℓ) (our deviation: the default, by measurement) or "learnt",
# the map's own W_ij of 17.16–17.20.
WEIGHT_KINDS = ("length", "learnt")
WEIGHTS = "length"
SPATIAL_FORMAT = 2  # 2: with the learnt free space (occupancy grid); 1 (older): the scenario's geometry


@dataclass
class Navigation:
    """Result of :meth:`SpatialMap.navigate`."""

    reachable: bool
    reason: str
    neurons: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    motors: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    waypoints: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    through_kept: int = 0  # objects named by :meth:`SpatialMap.keep` that the walk goes through

    @property
    def length(self) -> float:
        w = self.waypoints
        return float(np.sum(np.linalg.norm(np.diff(w, axis=0), axis=1))) if len(w) > 1 else 0.0


class SpatialMap:
    """A learnt spatial map with its navigation (value field + greedy path + smoothing)."""

    def __init__(
        self,
        growing_map: GrowingMap,
        free_space: LearntFreeSpace,
        gamma: float = DEFAULT_GAMMA,
        length_scale: float = 0.02,
        sigma_r: float | None = None,
        weights: str = WEIGHTS,
    ):
        if weights not in WEIGHT_KINDS:
            raise ValueError(f"weights must be one of {WEIGHT_KINDS}, got {weights!r}")
        self.weights = weights
        self.map = growing_map
        self.free = free_space
        self.gamma = gamma
        self.length_scale = length_scale
        e = growing_map.edges()
        lengths = np.linalg.norm(growing_map.sensory[e[:, 0]] - growing_map.sensory[e[:, 1]], axis=1)
        self.spacing = float(np.median(lengths)) if len(lengths) else 0.1
        self.sigma_r = sigma_r if sigma_r is not None else 0.5 * self.spacing
        # How far a goal may lie from the map's nearest neuron and still be approached by
        # a straight free line from it: two moves (beyond, the place was never explored).
        self.reach = 2.0 * MAX_MOVE
        self._graph = None
        self._version = None
        # Places where the base was blocked although the map said it could go (a changed
        # world): boxes (cx, cy, hx, hy, yaw) the planner treats as obstacles from then on.
        self.learnt_boxes = np.zeros((0, 5))
        # Movable objects the robot sees where it would walk (balls, cylinders, sticks on the
        # floor): boxes like the learnt ones, avoided by the plans but neither learnt nor saved.
        self.seen_boxes = np.zeros((0, 5))
        self.kept_xy = np.zeros((0, 2))  # objects a walk never goes through (:meth:`keep`)
        self.known = free_space
        # The table as perceived (center (2,), half extents (2,)), for the reasons only: what
        # is free round it is what the exploration learnt.
        self.table = None

    def stands_at(self, pose) -> None:
        """The base is sensed at ``pose`` (x, y, θ) touching nothing: the place under its
        footprint is free, and is learnt so (a start in a corner the exploration never swept
        at that heading)."""
        if self.free.grid is not None:
            self.free.grid.sweep(np.asarray(pose, float)[None], self.free.base_half)

    def perceive_table(self, table) -> None:
        """The table as the robot sees it (``scenario.table``): names a goal on it in reasons."""
        self.table = (np.array(table.center, float), 0.5 * np.array([table.length, table.width]))

    def learn_blocked(self, box) -> None:
        """Record a box (cx, cy, hx, hy, yaw) where the base was blocked; plans avoid it."""
        self.learnt_boxes = np.vstack([self.learnt_boxes, np.asarray(box, float).reshape(1, 5)])
        self._update_known()
        self._version = None  # the graph is rebuilt (connections may have gone)

    def see(self, boxes) -> None:
        """The movable objects seen now, boxes (cx, cy, hx, hy, yaw): plans go round them as
        round the fixed obstacles (the map's connections stay: the objects may be moved).
        Each call replaces what was seen before; ``to_arrays`` does not save them."""
        self.seen_boxes = np.asarray(boxes, float).reshape(-1, 5)
        self._update_known()

    @contextmanager
    def leaving(self, pose, clearance: float = 0.0):
        """Plan within this block as a base that stands at ``pose`` and leaves it: a seen object
        whose box (the object grown by the walk's clearance) the footprint there, ``clearance``
        larger on every side, already overlaps is shrunk, for the block, to the largest box round
        its centre that this footprint clears.
        The base evidently is there; without this, a robot started 1 cm from a cylinder (closer
        than the 2 cm clearance) could neither turn nor drive away from where it stood, and every
        walk from there was "no path" (floor_fetch_012 of seed 15, a stand 1 m away round the
        table). The rest of the box stays: the walk still goes round the object."""
        pose = np.asarray(pose, float)[:3]
        seen = self.seen_boxes

        def clears(boxes) -> bool:
            return bool(self.free.only(boxes).grown(clearance).is_free(pose[None])[0])

        if not len(seen) or clears(seen):
            yield
            return
        shrunk = seen.copy()
        for k, box in enumerate(seen):
            if clears(box[None]):
                continue
            # Bisection for the least shrink that frees the footprint (to 0.1 mm); at the bare
            # centre the object is touching the base, and the box goes to a point.
            lo, hi = 0.0, float(min(box[2], box[3]))
            for _ in range(16):
                mid = 0.5 * (lo + hi)
                trial = box.copy()
                trial[2:4] -= mid
                lo, hi = (lo, mid) if clears(trial[None]) else (mid, hi)
            shrunk[k, 2:4] -= hi
        self.see(shrunk)
        try:
            yield
        finally:
            self.see(seen)

    def keep(self, points) -> None:
        """The places (x, y) of seen objects that a walk goes through only when no way is left
        through the others (:meth:`navigate`): those the task still needs (a stack's target, the
        object to fetch). Each call replaces the last; ``to_arrays`` does not save them."""
        self.kept_xy = np.asarray(points, float).reshape(-1, 2)

    def _kept(self, boxes) -> np.ndarray:
        """Which of ``boxes`` are round a kept place (their centre within 2 cm of it)."""
        if not len(self.kept_xy) or not len(boxes):
            return np.zeros(len(boxes), bool)
        d = np.linalg.norm(boxes[:, None, :2] - self.kept_xy[None, :, :], axis=2)
        return np.any(d < 0.02, axis=1)

    def _update_known(self) -> None:
        boxes = np.vstack([self.learnt_boxes, self.seen_boxes])
        self.known = self.free.with_boxes([(b[:2], b[2:4], b[4]) for b in boxes])

    # ---- memory ---------------------------------------------------------------------
    def to_arrays(self) -> dict:
        """Everything needed to rebuild this map: the GrowingMap's arrays (prefixed
        ``map_``), the learnt blocked boxes and the navigation parameters (all numeric or
        unicode arrays, no pickling)."""
        out = {f"map_{k}": v for k, v in self.map.to_arrays().items()}
        out["learnt_boxes"] = self.learnt_boxes.copy()
        out["navigation"] = np.array([self.gamma, self.length_scale, self.sigma_r])
        out["spatial_format"] = np.array([SPATIAL_FORMAT])
        out.update(self.free.grid.to_arrays())
        out["free_base_half"] = self.free.base_half.copy()
        out["free_margin"] = np.array([self.free.margin])
        return out

    @classmethod
    def from_arrays(cls, arrays) -> "SpatialMap":
        """Rebuild a map saved by :meth:`to_arrays` (or :func:`learn_spatial_map_phase`): the
        growing map, the free space learnt with it and the places learnt blocked since."""
        fmt = int(np.asarray(arrays["spatial_format"]).ravel()[0]) if "spatial_format" in arrays else 1
        if fmt != SPATIAL_FORMAT:
            raise ValueError(
                f"a saved spatial map of format {fmt} (this gnosys_drake reads {SPATIAL_FORMAT}: the free space "
                "learnt by exploring); run `gnosys-drake learn` again"
            )
        try:
            g = GrowingMap.from_arrays({k[4:]: arrays[k] for k in arrays.keys() if k.startswith("map_")})
            gamma, length_scale, sigma_r = (float(v) for v in np.asarray(arrays["navigation"]))
            boxes = np.asarray(arrays["learnt_boxes"], dtype=float)
            grid = OccupancyGrid.from_arrays(arrays)
            free = LearntFreeSpace(grid, np.asarray(arrays["free_base_half"], float), float(arrays["free_margin"][0]))
        except KeyError as e:
            raise ValueError(f"not a saved spatial map: missing {e.args[0]!r}") from None
        if boxes.ndim != 2 or boxes.shape[1] != 5:
            raise ValueError(f"saved spatial map: learnt_boxes has shape {boxes.shape}, expected (n, 5)")
        sm = cls(g, free, gamma=gamma, length_scale=length_scale, sigma_r=sigma_r)
        for b in boxes:
            sm.learn_blocked(b)
        return sm

    # ---- navigation -----------------------------------------------------------------
    def graph(self) -> ValueGraph:
        if self._version != self.map.version:
            g = self.map
            nbr = g.neighbors
            if self.weights == "learnt":  # the chapter's: the map's own W_ij (1 for a learnt connection)
                W = np.where(nbr >= 0, g.weight, 0.0)
            else:
                j = np.maximum(nbr, 0)
                d = np.linalg.norm(g.sensory[:, None, :] - g.sensory[j], axis=2)
                W = np.where(nbr >= 0, self.gamma ** (d / self.length_scale), 0.0)
            self._graph = ValueGraph(nbr, W)
            self._version = g.version
        return self._graph

    def value_field(self, goal_xy) -> np.ndarray:
        """v* (17.20) for the spatial goal G = goal_xy (reward 17.19)."""
        R = goal_reward(self.map.sensory, self.map.active, goal_xy, self.sigma_r)
        return self.graph().solve(R, self.gamma)

    def navigate(self, start_xy, goal_xy, heading: float = 0.0, clearance: float = 0.005) -> Navigation:
        """Plan from ``start_xy`` to ``goal_xy`` with the base held at ``heading``.

        ``clearance``: the taut path keeps the base this far from the obstacles' corners
        (5 mm for an exact kinematic rollout; the Move skill asks for more, for the servo's
        tracking error).

        The path goes round the objects seen (:meth:`see`) where it can. Where they close
        every way (a cylinder in a passage beside the table), it may go through some (the
        base pushes them aside): they are given up cumulatively, the farthest from the goal
        first, until a way opens (so a walk may go through more of them than it must); those
        near the goal are kept longest: they are what the walk is for, or lie where the robot
        will work; objects at the places :meth:`keep` names are given up last of all. A goal where
        an object is seen lying is unreachable.
        """
        nav = self._navigate(start_xy, goal_xy, heading, clearance)
        goal_pose = np.r_[np.asarray(goal_xy, float)[:2], heading][None]
        if nav.reachable or not len(self.seen_boxes) or not self._seen_only().is_free(goal_pose)[0]:
            return nav
        seen = self.seen_boxes
        # The objects the task still needs (:meth:`keep`) are given up last: going through a
        # stack's target pushed it 0.87 m away (a generated floor_stack layout) where a walk round
        # the table's other side was free. Last, not never: a start or a goal within one's
        # clearance (a ball 0.3 m from where the robot starts) has no way that keeps it.
        far = np.linalg.norm(seen[:, :2] - np.asarray(goal_xy, float)[:2], axis=1)
        kept = self._kept(seen)
        order = np.lexsort((far, ~kept))
        near_first, kept_first = seen[order], kept[order]
        try:
            self.see([])
            through = self._navigate(start_xy, goal_xy, heading, clearance)
            if not through.reachable:
                return nav  # not for the objects: no way even through them all
            through.through_kept = int(kept.sum())
            for keep in range(len(seen) - 1, 0, -1):
                self.see(near_first[:keep])
                fewer = self._navigate(start_xy, goal_xy, heading, clearance)
                if fewer.reachable:
                    fewer.through_kept = int(kept_first[keep:].sum())
                    return fewer
            return through
        finally:
            self.see(seen)

    def _navigate(self, start_xy, goal_xy, heading, clearance) -> Navigation:
        start = np.asarray(start_xy, dtype=float)[:2]
        goal = np.asarray(goal_xy, dtype=float)[:2]
        free = self.free
        if not self.known.is_free(np.r_[goal, heading][None])[0]:
            if self.table is not None and np.all(np.abs(goal - self.table[0]) <= self.table[1]):
                why = f"the goal ({goal[0]:.2f}, {goal[1]:.2f}) is inside the table"
            elif np.any(np.abs(goal) > free.inner_half):
                why = f"the goal ({goal[0]:.2f}, {goal[1]:.2f}) is outside the playground (beyond where the base went)"
            elif not self._seen_only().is_free(np.r_[goal, heading][None])[0]:
                why = f"an object is seen lying at the goal ({goal[0]:.2f}, {goal[1]:.2f})"
            elif free.is_free(np.r_[goal, heading][None])[0]:
                why = f"the base was blocked at the goal ({goal[0]:.2f}, {goal[1]:.2f}) before: something stands there"
            else:
                why = (
                    f"the base does not fit at the goal ({goal[0]:.2f}, {goal[1]:.2f}): "
                    "it never went there (too close to the table, a wall or an obstacle it bumped into)"
                )
            return Navigation(False, "unreachable: " + why)
        g = self.map
        i_goal = g.winner(goal)
        if np.linalg.norm(g.sensory[i_goal] - goal) > self.reach:
            return Navigation(False, "unreachable: no neuron of the map is near the goal (a place never explored)")
        R = goal_reward(g.sensory, g.active, goal, self.sigma_r)
        base = self.graph()
        W = base.weights if not len(self.seen_boxes) else self._without_seen(base, heading)
        i_start = g.winner(start)
        # Plan, and where a connection of the plan turns out blocked for the base at this
        # heading, drop it and plan again (what bumping into it would teach the robot).
        for _ in range(64):
            graph = base if W is base.weights else ValueGraph(base.neighbors, W)
            v = graph.solve(R, self.gamma)
            neurons, motors = extract_path(v, base.neighbors, W, g.motor[:, :, : g.motor_dim], i_start)
            top = neurons[-1]
            if np.linalg.norm(g.sensory[top] - goal) > self.reach:
                return Navigation(
                    False, "unreachable: the map connects no path from the start to the goal", neurons, motors
                )
            pts = np.vstack([start, g.sensory[neurons], goal])
            way, blocked = self._smooth(pts, heading, clearance)
            if way is not None:
                return Navigation(True, "ok", neurons, motors, way)
            # blocked = index in pts of the waypoint that could not be left; the connection
            # from that neuron onward is the culprit (pts[0] is the start, not a neuron).
            k = max(min(blocked, len(neurons) - 1) - 1, 0)
            if k + 1 >= len(neurons):
                break
            a, b = neurons[k], neurons[k + 1]
            W = W.copy() if W is base.weights else W
            W[a, base.neighbors[a] == b] = 0.0
            W[b, base.neighbors[b] == a] = 0.0
        return Navigation(
            False, "unreachable: every path of the map is blocked for the base at this heading", neurons, motors
        )

    def _seen_only(self) -> LearntFreeSpace:
        return self.free.only(self.seen_boxes)  # what the seen objects alone block

    def _without_seen(self, base: ValueGraph, heading: float) -> np.ndarray:
        # The weights with the connections that the seen objects block for the base at this
        # heading cut: found one by one by the replanning loop they would cost a value field
        # each, and a ball in a passage blocks dozens of them. (Connections that clip the
        # table at this heading stay: the smoothing repairs them with a bend point.)
        g = self.map
        rows, slots = np.nonzero(base.neighbors >= 0)
        a, b = g.sensory[rows], g.sensory[base.neighbors[rows, slots]]
        reach = (
            np.linalg.norm(b - a, axis=1)[:, None]
            + np.linalg.norm(self.free.base_half)
            + np.linalg.norm(self.seen_boxes[:, 2:4], axis=1)[None, :]
        )
        near = (np.linalg.norm(0.5 * (a + b)[:, None, :] - self.seen_boxes[None, :, :2], axis=2) < reach).any(axis=1)
        h = np.full((int(near.sum()), 1), heading)
        blocked = np.zeros(len(rows), dtype=bool)
        blocked[near] = ~self._seen_only().segments_free(np.c_[a[near], h], np.c_[b[near], h])
        W = base.weights.copy()
        W[rows[blocked], slots[blocked]] = 0.0
        return W

    def _smooth(self, pts, heading, clearance=0.005):
        """Shortcut a waypoint path; returns (waypoints, None) or (None, index blocked at)."""
        # From each waypoint go straight to the farthest later one in sight. The map was
        # learnt at all headings, so a connection may clip a table corner for the base held
        # at this heading; such a step is repaired by a bend point beside it.
        # Neurons stand for places the base reached at SOME heading; those where it does not
        # fit at this one are dropped from the path (their neighbours carry it on).
        pts = np.asarray(pts, dtype=float)
        index = np.arange(len(pts))
        fits = self.known.is_free(np.c_[pts, np.full(len(pts), heading)])
        fits[0] = fits[-1] = True
        pts, index = list(pts[fits]), list(index[fits])
        out = [pts[0]]
        i = 0
        while i < len(pts) - 1:
            P = np.array([np.r_[p, heading] for p in pts[i + 1 :]])
            ok = self.known.segments_free(np.repeat(np.r_[pts[i], heading][None], len(P), axis=0), P)
            if ok.any():
                i = i + 1 + int(np.nonzero(ok)[0][-1])
                out.append(pts[i])
                continue
            bend = self._bend(pts[i], pts[i + 1], heading)
            if bend is None:
                return None, int(index[i + 1])
            pts.insert(i + 1, bend)
            index.insert(i + 1, index[i + 1])
        return self._tighten(np.array(out), heading, clearance), None

    def _tighten(self, way, heading, clearance=0.005, sweeps: int = 30):
        # String pulling: move each inner waypoint toward the middle of its neighbours as
        # far as the two segments stay free. The shortcut path bends at neurons, which lie a
        # few centimetres off the obstacle corners; pulled taut, it bends at the corners,
        # which is the true shortest path's shape (measured: worst path 1.23 -> 1.0x of the
        # grid oracle on a short path round a table corner).
        # Pulled against a corner, a waypoint would sit on the obstacle's boundary, and the
        # executed move (checked at other sample points) could graze it: keep 5 mm clear.
        clear = self.known.grown(clearance)
        way = way.copy()
        for _ in range(sweeps):
            moved = False
            for i in range(1, len(way) - 1):
                target = 0.5 * (way[i - 1] + way[i + 1])
                for a in (1.0, 0.5, 0.25, 0.125):
                    c = way[i] + a * (target - way[i])
                    if np.linalg.norm(c - way[i]) < 1e-4:
                        break
                    if clear.segment_free(np.r_[way[i - 1], heading], np.r_[c, heading]) and clear.segment_free(
                        np.r_[c, heading], np.r_[way[i + 1], heading]
                    ):
                        way[i] = c
                        moved = True
                        break
            if not moved:
                break
        return way

    def _bend(self, a, b, heading):
        # A point beside the middle of a→b (up to 3 neuron spacings off) from which both
        # halves are free.
        d = b - a
        n = np.array([-d[1], d[0]]) / max(np.linalg.norm(d), 1e-12)
        mid = 0.5 * (a + b)
        for off in np.linspace(0.01, 3.0 * self.spacing, 24):
            for sign in (1.0, -1.0):
                c = mid + sign * off * n
                if self.known.segment_free(np.r_[a, heading], np.r_[c, heading]) and self.known.segment_free(
                    np.r_[c, heading], np.r_[b, heading]
                ):
                    return c
        return None


def rollout(free_space, waypoints, heading: float = 0.0, max_move: float = MAX_MOVE):
    """Kinematic execution of a waypoint path in moves of at most ``max_move`` in ``free_space``
    (a test's or benchmark's oracle, :class:`~gnosys_drake.world.free_space.BaseFreeSpace`).

    A move whose swept footprint is not free is not taken (the base bumps and stays) and
    the rollout stops there. Returns (final position, travelled length, bumped).
    """
    pos = np.asarray(waypoints[0], dtype=float)[:2].copy()
    travelled = 0.0
    for w in np.asarray(waypoints, dtype=float)[1:, :2]:
        while np.linalg.norm(w - pos) > 1e-12:
            d = w - pos
            step = d if np.linalg.norm(d) <= max_move else d * max_move / np.linalg.norm(d)
            if not free_space.segment_free(np.r_[pos, heading], np.r_[pos + step, heading]):
                return pos, travelled, True
            pos = pos + step
            travelled += float(np.linalg.norm(step))
    return pos, travelled, False
