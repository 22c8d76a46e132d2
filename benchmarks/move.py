"""Move benchmark (issue 4's acceptance, in full): 200 random free-space goals walked by the
Move skill in the PHYSICAL world (Drake simulation with contact, base velocity servo), from
200 random free-space starts, against an independent oracle (shortest paths on a 2 cm grid
of the base's free space), for several exploration seeds; plus the same 200 through the same
controller in the kinematic stand-in (:class:`~gnosys_drake.skills.move.KinematicBase`).

``run(quick)`` → ``{"move": {...}}``: kinematic 200 goals for seeds 0, 1, 2 and physical 200
for seed 0 (a physical goal costs ~2 s of wall time); quick mode: seed 0, 20 physical goals.
The playground's floor objects are left out (the base would push them; they are not in the
free space the oracle measures). Goal reached = within 5 cm; a path counts if it is at most
1.15× the oracle's.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np


def _scenario():
    from gnosys_drake.world.scenario import load_scenario

    here = Path(__file__).resolve()
    for root in (here.parents[1], Path.cwd()):
        path = root / "scenarios" / "playground.yaml"
        if path.exists():
            sc = load_scenario(path)
            return sc.with_objects([o for o in sc.objects if o.place != "floor"])
    raise FileNotFoundError("scenarios/playground.yaml")


def _goals(free, n=200):
    rng = np.random.default_rng(2026)
    pts = rng.uniform(-free.inner_half, free.inner_half, (20 * n, 2))
    pts = pts[free.is_free(np.c_[pts, np.zeros(len(pts))])]
    return pts[:n], pts[n: 2 * n]


def _score(results, goals, oracle):
    err = np.array([np.linalg.norm(r.final_pose[:2] - g) for r, g in zip(results, goals)])
    ratio = np.array([r.path_length / o for r, o in zip(results, oracle)])
    ok = np.array([r.reached for r in results]) & (err <= 0.05)
    good = ok & (ratio <= 1.15)
    betas = np.concatenate([r.beta for r in results]) if results else np.zeros(0)
    return {"goals": len(results), "reached": int(ok.sum()), "reached_within_1_15": int(good.sum()),
            "max_ratio": float(ratio[ok].max()) if ok.any() else None,
            "mean_ratio": float(ratio[ok].mean()) if ok.any() else None,
            "max_error_m": float(err[ok].max()) if ok.any() else None,
            "beta_median": float(np.median(betas)) if len(betas) else None,
            "beta_min": float(betas.min()) if len(betas) else None,
            "contradictions": int(sum(r.contradictions for r in results)),
            "sim_seconds": float(sum(r.sim_seconds for r in results))}


def run(quick: bool = False) -> dict:
    from scipy.sparse.csgraph import dijkstra

    from gnosys_drake.diagram import build_diagram
    from gnosys_drake.learning.spatial_map import CHAPTER_STEPS, SpatialMap
    from gnosys_drake.skills.move import KinematicBase, move
    from gnosys_drake.world.free_space import BaseFreeSpace

    sc = _scenario()
    free = BaseFreeSpace(sc)
    starts, goals = _goals(free)
    from gnosys_drake.world.free_space import grid_graph

    A, cell = grid_graph(free)
    shortest = dijkstra(A, directed=False, indices=[cell(g) for g in goals])
    oracle = np.array([shortest[k, cell(s)] for k, s in enumerate(starts)])
    seeds = (0,) if quick else (0, 1, 2)
    n_phys = 20 if quick else 200
    out = {"seeds": {}, "physical_goals_per_seed": n_phys}
    gd = build_diagram(sc, "physical")
    for seed in seeds:
        sm0, info = SpatialMap.learn(sc, CHAPTER_STEPS, rng=np.random.default_rng(seed))
        sm = SpatialMap.from_arrays(sm0.to_arrays(), sc)
        t = time.perf_counter()
        kin = [move(KinematicBase(free, np.r_[s, 0.0]), sm, g) for s, g in zip(starts, goals)]
        kin_wall = time.perf_counter() - t
        sm = SpatialMap.from_arrays(sm0.to_arrays(), sc)
        phys = []
        t = time.perf_counter()
        n = n_phys if seed == seeds[0] else 0  # ~2 s of wall time a goal: first seed only
        for s, g in zip(starts[:n], goals[:n]):
            gd.reset()
            gd.world.plant.SetPositions(gd.world.plant_context(gd.world_context), gd.world.pp.base, np.r_[s, 0.0])
            phys.append(move(gd, sm, g))
        phys_wall = time.perf_counter() - t
        out["seeds"][str(seed)] = {
            "neurons": info["neurons"],
            "kinematic": {**_score(kin, goals, oracle), "wall_seconds": kin_wall},
            "physical": {**_score(phys, goals[:len(phys)], oracle[:len(phys)]), "wall_seconds": phys_wall},
        }
    return {"move": out}


if __name__ == "__main__":
    import json
    import sys

    print(json.dumps(run("--quick" in sys.argv), indent=2))
