"""Move benchmark (issue 4's acceptance, in full): 200 random free-space goals walked by the
Move skill in the PHYSICAL world (Drake simulation with contact, base velocity servo), from
200 random free-space starts, against an independent oracle (shortest paths on a 2 cm grid
of the base's free space), for several exploration seeds; plus the same 200 through the same
controller in the kinematic stand-in (:class:`~gnosys_drake.skills.move.KinematicBase`).

``run(quick)`` → ``{"move": {...}}``: kinematic 200 goals for seeds 0, 1, 2 and physical 200
for seed 0; quick mode: seed 0, 20 physical goals. Goal reached = within 5 cm; a path counts
if it is at most 1.15× the oracle's.

The acceptance world is the playground without its objects (:func:`acceptance_scenario`):
the table, the walls and the whole robot (base servo, arm and fingers held by their PD
servos), simulated with the physical world's own settings (2 ms SAP step, point contact).
The objects on the floor would be pushed by the base and are not in the free space the oracle
measures; the objects on the table cannot touch the base, and resting in contact they cost
almost half of every simulation step. ``run`` checks the latter on a few goals: with and
without the table's objects the base ends in the same place (``table_objects_check``).

The physical goals are walked with ``move``'s default ``stop_on_goal=True`` (the lead for the
base servo's lag and the still stop; docs/decisions.md, "Move"). :func:`run_physical` walks many
goals in parallel processes (each builds its diagram once;
every goal starts from a fresh context and a fresh copy of the learnt map, so the results do
not depend on the number of processes or the order); the Move test uses it too.
"""

from __future__ import annotations

import os
import time
from pathlib import Path

import numpy as np

from gnosys_drake._workers import process_pool
from gnosys_drake.diagram import build_diagram
from gnosys_drake.learning.spatial_map import CHAPTER_STEPS, learn_spatial_map
from gnosys_drake.skills.move import KinematicBase, move
from gnosys_drake.skills.spatial_map import SpatialMap
from gnosys_drake.world.free_space import BaseFreeSpace, grid_graph
from gnosys_drake.world.scenario import load_scenario


def _playground():
    here = Path(__file__).resolve()
    for root in (here.parents[1], Path.cwd()):
        path = root / "scenarios" / "playground.yaml"
        if path.exists():
            return load_scenario(path)
    raise FileNotFoundError("scenarios/playground.yaml")


def acceptance_scenario(scenario=None, table_objects: bool = False):
    """The playground (or ``scenario``) without the objects on the floor and, unless
    ``table_objects``, without those on the table (see the module docstring)."""
    sc = _playground() if scenario is None else scenario
    keep = ("table", "groove") if table_objects else ()
    return sc.with_objects([o for o in sc.objects if o.place in keep])


def goals_and_starts(free, n=200):
    """The acceptance test's ``n`` goals and starts: uniform in the free space (seed 2026)."""
    rng = np.random.default_rng(2026)
    pts = rng.uniform(-free.inner_half, free.inner_half, (20 * n, 2))
    pts = pts[free.is_free(np.c_[pts, np.zeros(len(pts))])]
    return pts[:n], pts[n : 2 * n]


def oracle_lengths(free, starts, goals):
    """Shortest start→goal path lengths on the 2 cm grid of the base's free space."""
    from scipy.sparse.csgraph import dijkstra

    A, cell = grid_graph(free)
    shortest = dijkstra(A, directed=False, indices=[cell(g) for g in goals])
    return np.array([shortest[k, cell(s)] for k, s in enumerate(starts)])


# ---- physical goals in worker processes ---------------------------------------------------
_WORKER: dict = {}


def _init_worker(scenario, map_arrays):
    _WORKER["scenario"] = scenario
    _WORKER["map"] = map_arrays
    _WORKER["gd"] = build_diagram(scenario, "physical")


def _walk(task):
    start, goal = task
    gd = _WORKER["gd"]
    sm = SpatialMap.from_arrays(_WORKER["map"])  # a fresh copy a goal
    gd.reset()
    gd.world.plant.SetPositions(gd.world.plant_context(gd.world_context), gd.world.pp.base, np.r_[start, 0.0])
    return move(gd, sm, goal)


def default_workers() -> int:
    """One process per core, at most 2 (the machine the project is measured on)."""
    return max(1, min(2, os.cpu_count() or 1))


def run_physical(scenario, map_arrays, starts, goals, workers: int | None = None):
    """``move`` to ``goals[k]`` from ``starts[k]`` (heading 0) in the physical world of
    ``scenario`` with the spatial map ``map_arrays`` (:meth:`SpatialMap.to_arrays`), in
    ``workers`` processes (spawned; 1 = in this process). Returns the MoveResults in order."""
    workers = default_workers() if workers is None else int(workers)
    tasks = list(zip(np.asarray(starts, float), np.asarray(goals, float)))
    if workers <= 1 or len(tasks) <= 1:
        _init_worker(scenario, map_arrays)
        try:
            return [_walk(t) for t in tasks]
        finally:
            _WORKER.clear()

    with process_pool(workers, initializer=_init_worker, initargs=(scenario, map_arrays)) as ex:
        return list(ex.map(_walk, tasks, chunksize=1))


def _cpu_seconds() -> float:
    """CPU time of this process and of its finished children (the worker processes)."""
    import resource

    me, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime + kids.ru_utime + kids.ru_stime


def _score(results, goals, oracle):
    err = np.array([np.linalg.norm(r.final_pose[:2] - g) for r, g in zip(results, goals)])
    ratio = np.array([r.path_length / o for r, o in zip(results, oracle)])
    ok = np.array([r.reached for r in results]) & (err <= 0.05)
    good = ok & (ratio <= 1.15)
    betas = np.concatenate([r.beta for r in results]) if results else np.zeros(0)
    return {
        "goals": len(results),
        "reached": int(ok.sum()),
        "reached_within_1_15": int(good.sum()),
        "max_ratio": float(ratio[ok].max()) if ok.any() else None,
        "mean_ratio": float(ratio[ok].mean()) if ok.any() else None,
        "max_error_m": float(err[ok].max()) if ok.any() else None,
        "beta_median": float(np.median(betas)) if len(betas) else None,
        "beta_min": float(betas.min()) if len(betas) else None,
        "contradictions": int(sum(r.contradictions for r in results)),
        "sim_seconds": float(sum(r.sim_seconds for r in results)),
    }


def run(quick: bool = False) -> dict:
    sc = acceptance_scenario()
    free = BaseFreeSpace(sc)
    starts, goals = goals_and_starts(free)
    oracle = oracle_lengths(free, starts, goals)
    seeds = (0,) if quick else (0, 1, 2)
    n_phys = 20 if quick else 200
    workers = default_workers()
    out = {"seeds": {}, "physical_goals_per_seed": n_phys, "physical_workers": workers}
    for seed in seeds:
        sm0, info = learn_spatial_map(sc, CHAPTER_STEPS, rng=np.random.default_rng(seed))
        arrays = sm0.to_arrays()
        t = time.perf_counter()
        kin = [
            move(KinematicBase(free, np.r_[s, 0.0]), SpatialMap.from_arrays(arrays), g) for s, g in zip(starts, goals)
        ]
        kin_wall = time.perf_counter() - t
        entry = {"neurons": info["neurons"], "kinematic": {**_score(kin, goals, oracle), "wall_seconds": kin_wall}}
        if seed == seeds[0]:  # ~1 s of CPU a physical goal: first seed only
            n = n_phys
            cpu0 = _cpu_seconds()
            t = time.perf_counter()
            phys = run_physical(sc, arrays, starts[:n], goals[:n], workers)
            wall = time.perf_counter() - t
            cpu = _cpu_seconds() - cpu0
            # CPU seconds (this process and the workers, start-up included): on an idle
            # machine with `workers` cores the wall time is about cpu / workers.
            entry["physical"] = {
                **_score(phys, goals[:n], oracle[:n]),
                "wall_seconds": wall,
                "wall_seconds_per_goal": wall / n,
                "cpu_seconds": cpu,
                "cpu_seconds_per_goal": cpu / n,
            }
            if not quick:  # the table's objects change nothing for the base (module docstring)
                k = 4
                with_objects = run_physical(acceptance_scenario(table_objects=True), arrays, starts[:k], goals[:k], 1)
                entry["table_objects_check"] = {
                    "goals": k,
                    "max_final_pose_difference_m": float(
                        max(np.linalg.norm(a.final_pose[:2] - b.final_pose[:2]) for a, b in zip(with_objects, phys[:k]))
                    ),
                }
        out["seeds"][str(seed)] = entry
    return {"move": out}


if __name__ == "__main__":
    import json
    import sys

    print(json.dumps(run("--quick" in sys.argv), indent=2))
