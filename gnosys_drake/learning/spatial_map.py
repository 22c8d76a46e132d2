"""The spatial map's developmental phase: learn where the base can go by random exploration.

The map and its navigation, which the Move skill and the imagination use, are
:class:`gnosys_drake.skills.spatial_map.SpatialMap`; this module learns one.

Exploration (section 17.4.1, issue 4): from its start pose the robot makes random moves of
at most 14 cm and 20° a step; a move whose swept footprint would touch the table or a wall
is not taken (the robot bumps and stays). The base is moved kinematically with the analytic
footprint test of :class:`~gnosys_drake.world.free_space.BaseFreeSpace` instead of through
the full contact dynamics: the exploration is 23,350 steps long, and the question asked of
physics ("would this move collide with the table?") has an exact geometric answer here.

Choices (docs/decisions.md, "SMS"):

* Sensation S = (x, y), the base position. The motor command M is a 2-D translation, and
  navigation is to places; a third, angular sensory dimension would spread the chapter's
  ~900 neurons over a 3-D space (about 10 per axis instead of ~30 per axis) for no use in
  moving. The heading still varies during exploration (±20° a step), so the map only learns
  positions the base reached at some heading.
* Motor M = the commanded translation (dx, dy) in the world frame, recorded also when the
  move bumped (then S(t+1) = S(t), the winner does not change, and no connection is made:
  the map learns that the command does nothing there).
* The map is a :class:`~gnosys_drake.sms.growing_map.GrowingMap` with the traversal rule
  (connections only between regions the robot moved between) and λ = 25: growth adds one
  neuron every 25 samples, so 23,350 steps give ~2 + 23,350/25 ≈ 936 neurons minus the few
  pruned, the chapter's 933 (which suggests the chapter used λ = 25 too).
"""

from __future__ import annotations

import time

import numpy as np

from ..skills.occupancy import LearntFreeSpace, OccupancyGrid
from ..skills.spatial_map import MAX_MOVE, MAX_TURN, SpatialMap
from ..sms.growing_map import GNGParams, GrowingMap
from ..world.base_world import BaseWorld
from ..world.ports import BASE_MAX_SPEED, BASE_MAX_TURN_RATE

CHAPTER_STEPS = 23_350
CHAPTER_NEURONS = 933

SPATIAL_GNG = GNGParams(
    eps_b=0.2,
    eps_n=0.006,
    lam=25,
    max_age=1000,
    alpha=0.5,
    decay=0.995,
    max_nodes=2048,
    eps_m=0.2,
    edge_rule="traversal",
    max_degree=32,
)
"""Fritzke's rates with λ = 25 (see the module doc) and the traversal rule; max_age = 100
departures because a traversal map has ~8-12 connections a neuron (a 2-D GNG ~6), so each
is taken less often."""


def explore(
    world,
    start_pose,
    steps: int,
    rng: np.random.Generator,
    grid: OccupancyGrid | None = None,
    base_half=None,
    max_move: float = MAX_MOVE,
    max_turn: float = MAX_TURN,
):
    """Random exploration in ``world`` (a :class:`~gnosys_drake.world.base_world.BaseWorld`):
    returns poses (steps, 3), commands (steps, 2), bumped (steps,).

    The base is holonomic (two prismatic joints and a revolute one), so the direction it
    travels in and the way it faces are two random walks: each step the travel direction
    turns by a random angle in ±max_turn and the base drives a random distance in
    [0, max_move] along it, while its body turns by another random angle in ±max_turn.
    The move is driven in the world (:func:`drive`); when the bumper feels contact the base
    stops. A move that bumped is tried again without the body's turn (the rest of the
    translation alone, from where it stopped); if that bumps too, the travel direction is
    drawn anew, uniformly: the bump-and-turn walk of a robot vacuum.

    Why (docs/decisions.md, "Move"): the first version tied the travel direction to the
    body's heading (a differential drive). In the passages at the table's ends (0.65 m for a
    0.51 × 0.50 m base, 14 cm of slack) the base cannot turn between facing along and across
    the passage (that needs its half-diagonal, 0.357 m, of clearance on both sides), so a base
    that entered facing the wall could only creep along it: seed 0 bumped on 18 k of 23 k
    moves and its map reached 96 of 200 test goals. With the travel direction free of the
    heading, a new direction after a bump points along the passage about half the time; and
    without the translation-only retry, the random turns (a passage admits only ±20° about
    facing along or across it) bumped so often that the middle of a passage was still rarely
    crossed (seed 4: 7 visits; paths round the other side, up to 4× the shortest).
    Bias toward rarely visited cells after a bump was tried and was worse (it pulled the
    walk into corners). Every seed tried (0–9) covers the playground (docs/decisions.md).

    ``commands[t]`` is the translation (dx, dy) commanded after sensing ``poses[t]``, in the
    world frame: the spatial SMS's 2-D translation motor command. ``poses[t + 1]`` is where
    the base was sensed after it (short of the command where it bumped). With ``grid``, the
    footprint (``base_half``) at every sensed pose without a bump is swept into it, and the
    contact points of every bump are felt into it.
    """
    world.reset(start_pose)  # the experimenter puts the robot at its start
    half = np.asarray(base_half if base_half is not None else 0.5 * np.asarray(world.scenario.robot.base_size), float)
    turn = rng.uniform(-max_turn, max_turn, steps)
    spin = rng.uniform(-max_turn, max_turn, steps)
    length = rng.uniform(0.0, max_move, steps)
    redraw = rng.uniform(-np.pi, np.pi, steps)
    poses = np.empty((steps, 3))
    cmd = np.empty((steps, 2))
    bumped = np.zeros(steps, dtype=bool)
    swept = _Sweeps(grid, half)
    pose = world.pose()
    direction = pose[2]
    for t in range(steps):
        poses[t] = pose
        direction += turn[t]
        cmd[t] = length[t] * np.cos(direction), length[t] * np.sin(direction)
        target = np.array([pose[0] + cmd[t, 0], pose[1] + cmd[t, 1]])
        hit = drive(world, np.r_[cmd[t], spin[t]], swept)
        if hit:  # the move did not fit: the rest of the translation, without turning
            now = world.pose()
            hit = drive(world, np.r_[target - now[:2], 0.0], swept)
        if hit:
            bumped[t] = True
            direction = redraw[t]
        pose = world.pose()
        pose[2] = (pose[2] + np.pi) % (2 * np.pi) - np.pi
    swept.flush()
    return poses, cmd, bumped


STOP_STEPS = 2  # time steps of zero command after a bump: the base comes to rest
FORCE_DELAY = 1  # the bumper's reading after a step is the contact of the pose a step before


def drive(world, delta, swept=None) -> bool:
    """Drive the base by ``delta`` (dx, dy, dθ) in the world frame: the velocity servo commanded
    delta / T for T = the move at the base's top speed or turn rate (whole time steps), the
    bumper read every step. On a bump (contact force above ``BUMP_FORCE``) the command drops to
    zero for ``STOP_STEPS`` steps and the contact points are felt. Returns True on a bump.
    ``swept`` (a :class:`_Sweeps`) gets every sensed pose with its bumper reading."""
    delta = np.asarray(delta, float)
    h = world.time_step
    T = max(float(np.hypot(delta[0], delta[1])) / BASE_MAX_SPEED, abs(float(delta[2])) / BASE_MAX_TURN_RATE)
    n = max(int(np.ceil(T / h - 1e-9)), 1)
    v = delta / (n * h)
    poses, forces, bumped = world.drive(v, n)
    if swept is not None:
        swept.observe(poses, world.last_touched)
    if not bumped:
        return False
    if swept is not None:
        swept.feel(world.contact_points())
    poses, forces, _ = world.drive(np.zeros(3), STOP_STEPS, stop_on_bump=False)
    if swept is not None:
        swept.observe(poses, world.last_touched)
    return True


class _Sweeps:
    """Sensed poses and contact points, written into the grid in batches.

    A pose is known free once the bumper's reading for it came back zero: the plant's contact
    results are sampled, and the reading after a step is the contact where the base was when
    the step began, i.e. at the pose sensed a step before (``FORCE_DELAY``; measured: a base
    driven at the table at 0.5 m/s read 0 N after the step that took it 9 mm into the table, and
    289 N the step after). A pose whose reading felt any contact (a contact pair, whatever its
    force: backing out of an overlap reads 0 N) overlapped something, and is not swept."""

    def __init__(self, grid, half, batch: int = 4096):
        self.grid, self.half = grid, half
        self.poses = np.empty((batch, 3))
        self.k = 0
        self.pending: list = []
        self.felt = []

    def observe(self, poses, touched) -> None:
        if self.grid is None:
            return
        for pose, touch in zip(poses, touched):
            self.pending.append(pose)
            if len(self.pending) > FORCE_DELAY:
                judged = self.pending.pop(0)
                if not touch:
                    self.poses[self.k] = judged
                    self.k += 1
                    if self.k == len(self.poses):
                        self._write()

    def feel(self, points) -> None:
        if self.grid is not None and len(points):
            self.felt.append(points)

    def _write(self) -> None:
        self.grid.sweep(self.poses[: self.k], self.half)
        self.k = 0

    def flush(self) -> None:
        if self.grid is None:
            return
        if self.k:
            self._write()
        if self.felt:
            self.grid.feel(np.vstack(self.felt))
            self.felt = []


def learn_spatial_map(
    scenario,
    steps: int = CHAPTER_STEPS,
    rng: np.random.Generator | None = None,
    params: GNGParams = SPATIAL_GNG,
    capacity: int = 2048,
    start_pose=None,
    world: BaseWorld | None = None,
):
    """Explore ``steps`` random moves from the scenario's start pose and learn the map.

    Returns ``(spatial_map, info)`` with ``info`` = {"steps", "neurons", "bumps",
    "explore_seconds", "learn_seconds"}.
    """
    if rng is None:
        raise ValueError("pass a seeded numpy.random.Generator (rng=...)")
    world = BaseWorld(scenario) if world is None else world
    half = 0.5 * np.asarray(scenario.robot.base_size, float)  # the base's own size: self-knowledge
    grid = OccupancyGrid()
    start = scenario.robot.pose if start_pose is None else start_pose
    t0 = time.perf_counter()
    poses, cmd, bumped = explore(world, start, steps, rng, grid, half)
    t1 = time.perf_counter()
    g = GrowingMap(2, 2, capacity, params).fit(poses[:, :2], cmd)
    # A move is at most 14 cm; with both ends quantized, a true move-connection is
    # shorter than two moves. Longer ones date from the sparse early map.
    pruned = g.remove_edges_longer_than(3.0 * MAX_MOVE)
    # Dead neurons: a unit that wins none of the sensations explored stands for no place
    # the robot has been. Early in learning a pair of units can be dragged across the
    # table by the growth step (an insertion between two units connected round a corner)
    # and strand there, connected only to each other (seeds 1, 3, 4: 1-2 units).
    wins = np.bincount(g.nearest_two(poses[:, :2])[0], minlength=g.capacity)
    dead = np.nonzero(g.active & (wins == 0))[0]
    pairs = [(i, j) for i in dead for j in g.neighbors[i][g.neighbors[i] >= 0]]
    g.remove_edges(np.array(pairs, dtype=np.int64).reshape(-1, 2))
    t2 = time.perf_counter()
    info = {
        "steps": steps,
        "neurons": g.n_nodes,
        "bumps": int(bumped.sum()),
        "long_connections_pruned": pruned,
        "dead_neurons_pruned": int(len(dead)),
        "plant_steps": int(world.steps),
        "explore_seconds": t1 - t0,
        "steps_per_second": steps / max(t1 - t0, 1e-9),
        "learn_seconds": t2 - t1,
        "swept_cells": int(np.count_nonzero(grid.swept)),
        "felt_cells": int(np.count_nonzero(grid.felt)),
    }
    return SpatialMap(g, LearntFreeSpace(grid, half)), info


BUDGETS = {"small": 3_000, "paper": CHAPTER_STEPS}
"""Exploration steps of :func:`learn_spatial_map_phase`: ``small`` for tests (well under a
second; a coarse map of ~120 neurons), ``paper`` the chapter's 23,350."""


def learn_spatial_map_phase(scenario, budget: str = "paper", rng: np.random.Generator | None = None, progress=None):
    """The developmental phase that learns the spatial map (``gnosys-drake learn``).

    Returns ``(arrays, params)`` for ``Memory.put("spatial_map", arrays, params, seed)``:
    ``arrays`` rebuild the map with :meth:`SpatialMap.from_arrays` (``arrays, scenario``);
    ``params`` records the budget, steps, neurons, bumps, connections pruned and seconds.
    ``progress(done, total)`` is called after the exploration and after the learning.
    """
    if budget not in BUDGETS:
        raise ValueError(f"budget must be one of {', '.join(BUDGETS)}, got {budget!r}")
    if rng is None:
        raise ValueError("pass a seeded numpy.random.Generator (rng=...)")
    steps = BUDGETS[budget]
    if progress is not None:
        progress(0, 2)
    sm, info = learn_spatial_map(scenario, steps, rng=rng)
    if progress is not None:
        progress(2, 2)
    params = {
        "budget": budget,
        "scenario": scenario.name,
        **{k: (float(v) if isinstance(v, float) else int(v)) for k, v in info.items()},
    }
    return sm.to_arrays(), params
