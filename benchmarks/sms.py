"""SMS benchmark: the growing map's learning throughput against a published GNG from PyPI, the
value field's solve time against Dijkstra, and the spatial map at the chapter's budget.

- Throughput: :class:`~gnosys_drake.sms.growing_map.GrowingMap` and the reference ``minigng``
  (``MiniGNG.partial_fit``, Fritzke's algorithm in plain Python/numpy) learn the same uniform
  2-D samples with the same parameters (λ = 100, ε_b = 0.2, ε_n = 0.006, a_max = 50, α = 0.5,
  d = 0.995, 100 neurons). The reference is installed for the benchmark only
  (``pip install minigng``); when it is missing its fields are ``null`` and
  ``reference`` says so.
- Quality: mean quantization error on held-out samples over the hexagonal-lattice optimum
  0.3772·√(A/N), and the topographic error, after growth and an annealed fine-tuning pass.
- Value field: :meth:`ValueGraph.solve` (17.20, exact) against
  ``scipy.sparse.csgraph.dijkstra(graph, indices=goal)`` on the same learnt spatial map, graph
  structures built once for both, median of repeated solves.
- Spatial map: exploration + learning at the chapter's 23,350 steps on the playground scenario.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

HEX = 0.3772  # mean distance to the centre of a unit-area regular hexagon (tests derive it)
PARAMS = dict(lam=100, eps_b=0.2, eps_n=0.006, max_age=50, alpha=0.5, decay=0.995)


def _ours(X, nodes):
    from gnosys_drake.sms.growing_map import GNGParams, GrowingMap

    g = GrowingMap(2, 0, 128, GNGParams(max_nodes=nodes, **PARAMS))
    g.fit(X[:1000])  # warm-up: loads or compiles the kernel
    g = GrowingMap(2, 0, 128, GNGParams(max_nodes=nodes, **PARAMS))
    t = time.perf_counter()
    g.fit(X)
    return g, len(X) / (time.perf_counter() - t)


def _reference(X, nodes):
    try:
        from minigng import MiniGNG
    except ImportError:
        return "minigng (not installed: pip install minigng)", None
    np.random.seed(0)  # minigng draws its two first units from numpy's global generator
    ref = MiniGNG(n_epochs=1, sigma=PARAMS["lam"], max_units=nodes, eps_b=PARAMS["eps_b"],
                  eps_n=PARAMS["eps_n"], max_edge_age=PARAMS["max_age"],
                  alpha=PARAMS["alpha"], d=PARAMS["decay"], shuffle=False)
    t = time.perf_counter()
    ref.partial_fit(X)
    import importlib.metadata as md

    return f"minigng {md.version('minigng')}", len(X) / (time.perf_counter() - t)


def _value_vs_dijkstra(sm, repeats):
    import scipy.sparse as sp
    from scipy.sparse.csgraph import dijkstra

    from gnosys_drake.sms.value_field import goal_reward

    g = sm.map
    graph = sm.graph()
    R = goal_reward(g.sensory, g.active, [1.0, 1.0], sm.sigma_r)
    goal = int(np.argmax(R))
    e = g.edges()
    d = np.linalg.norm(g.sensory[e[:, 0]] - g.sensory[e[:, 1]], axis=1)
    n = g.capacity
    A = sp.csr_matrix((np.r_[d, d], (np.r_[e[:, 0], e[:, 1]], np.r_[e[:, 1], e[:, 0]])),
                      shape=(n, n))
    graph.solve(R, sm.gamma)
    dijkstra(A, indices=goal)

    def median_ms(f):
        ts = []
        for _ in range(repeats):
            t = time.perf_counter()
            f()
            ts.append(time.perf_counter() - t)
        return 1e3 * float(np.median(ts))

    return (median_ms(lambda: graph.solve(R, sm.gamma)),
            median_ms(lambda: dijkstra(A, indices=goal)))


def _spatial_map():
    try:
        from gnosys_drake.learning.spatial_map import CHAPTER_STEPS, SpatialMap
        from gnosys_drake.world.scenario import load_scenario
    except ImportError:
        return None, None, None
    here = Path(__file__).resolve()
    for root in (here.parents[1], Path.cwd()):
        path = root / "scenarios" / "playground.yaml"
        if path.exists():
            break
    else:
        return None, None, None
    t = time.perf_counter()
    sm, info = SpatialMap.learn(load_scenario(path), CHAPTER_STEPS, rng=np.random.default_rng(1))
    return sm, info["neurons"], time.perf_counter() - t


def run(quick: bool = False) -> dict:
    rng = np.random.default_rng(0)
    nodes = 100
    n = 50_000 if quick else 200_000
    X = rng.random((n, 2))
    g, rate = _ours(X, nodes)
    ref_name, ref_rate = _reference(X[: (5_000 if quick else 20_000)], nodes)
    g.fit(rng.random((n // 2, 2)), anneal_to=0.01)
    held = rng.random((20_000, 2))
    qe = g.quantization_error(held) / (HEX * np.sqrt(1.0 / g.n_nodes))
    sm, neurons, seconds = _spatial_map()
    vf_ms = dj_ms = None
    if sm is not None:
        vf_ms, dj_ms = _value_vs_dijkstra(sm, 50 if quick else 500)
    return {"sms": {
        "samples": n,
        "samples_per_s": rate,
        "reference": ref_name,
        "reference_samples_per_s": ref_rate,
        "speedup": None if ref_rate is None else rate / ref_rate,
        "qe_over_hex_optimum": float(qe),
        "topographic_error": g.topographic_error(held),
        "value_field_ms": vf_ms,
        "dijkstra_ms": dj_ms,
        "value_field_over_dijkstra": None if vf_ms is None else vf_ms / dj_ms,
        "spatial_map_neurons": neurons,
        "spatial_map_seconds": seconds,
    }}


if __name__ == "__main__":
    import json

    print(json.dumps(run(), indent=2))
