"""SMS benchmark: the growing map's learning throughput against a published GNG from PyPI, the
value field's solve time against Dijkstra, and the spatial map at the chapter's budget.

- Throughput: :class:`~gnosys_drake.sms.growing_map.GrowingMap` and the reference ``minigng``
  (``MiniGNG.partial_fit``, Fritzke's algorithm in plain Python/numpy) learn the same uniform
  2-D samples with the same parameters (λ = 100, ε_b = 0.2, ε_n = 0.006, a_max = 50, α = 0.5,
  d = 0.995, 100 neurons). The reference comes with the ``bench`` extra (``make bench``,
  ``pip install gnosys_drake[bench]``); without it the benchmark stops with one error naming
  it before it runs (``ANCHORS``, :mod:`._anchors`), never a ``null``. Fair by construction:
  both are warm (our kernel loaded or compiled, the reference run once on other samples
  first), both learn the SAME first
  ``reference_samples`` samples from zero (the same growth from 2 to 100 neurons; a map's
  cost per sample grows with its size), timed as wall clock, ours and the reference in turn,
  median of ``REPEATS`` runs; ``speedup`` is the ratio of those two medians.
  ``samples_per_s`` is ours on all ``samples`` (mostly at the full 100 neurons, the slower
  case for us), also a median.
- Quality: mean quantization error on held-out samples over the hexagonal-lattice optimum
  0.3772·√(A/N), and the topographic error, after growth and an annealed fine-tuning pass.
- Value field: :meth:`ValueGraph.solve` (17.20, exact) against
  ``scipy.sparse.csgraph.dijkstra(graph, indices=goal)`` on the same learnt spatial map, graph
  structures built once for both, median of repeated solves.
- The chapter's forms beside the defaults (docs/decisions.md, "The chapter's dynamics in the
  loop"): navigation over the learnt W of 17.16–17.20 and over γ^(d/ℓ)
  (:func:`navigation_weights`), a Move's β against 17.13's s_k and against the plan's
  reference point (:func:`move_anticipation`), on the spatial map learnt below.
- Spatial map: exploration + learning at the chapter's 23,350 steps on the playground scenario,
  the exploration driven in the physical base world (:mod:`gnosys_drake.world.base_world`: the
  base on its joints, the walls and the table, bumps felt as contact forces): its neurons,
  topographic error (on positions drawn uniformly in the true free space), steps, bumps, plant
  steps, seconds and steps/s, the learnt free space's cover of the true one, beside the
  chapter's figures (Fig. 17.7/17.10: 933 neurons after 23,350 steps; the chapter gives no
  topographic error).
"""

from __future__ import annotations

import time

import numpy as np

from gnosys_drake.benchmarks._anchors import require
from gnosys_drake.learning.spatial_map import CHAPTER_NEURONS, CHAPTER_STEPS, learn_spatial_map
from gnosys_drake.skills.move import KinematicBase, move
from gnosys_drake.skills.spatial_map import SpatialMap, rollout
from gnosys_drake.sms.growing_map import GNGParams, GrowingMap
from gnosys_drake.sms.value_field import goal_reward
from gnosys_drake.world.examples import scenario_path
from gnosys_drake.world.free_space import BaseFreeSpace, grid_graph
from gnosys_drake.world.scenario import load_scenario

#: The published GNG the growing map is measured against (import name → distribution).
ANCHORS = {"minigng": "minigng==0.1.1"}
HEX = 0.3772  # mean distance to the centre of a unit-area regular hexagon (tests derive it)
PARAMS = dict(lam=100, eps_b=0.2, eps_n=0.006, max_age=50, alpha=0.5, decay=0.995)
REPEATS = 3


def _ours(X, nodes):
    """A map learnt from zero on X, and its samples/s (wall clock)."""

    g = GrowingMap(2, 0, 128, GNGParams(max_nodes=nodes, **PARAMS))
    t = time.perf_counter()
    g.fit(X)
    return g, len(X) / (time.perf_counter() - t)


def _reference_factory(nodes):
    """A function X → samples/s of minigng learning X from zero."""
    from minigng import MiniGNG

    def rate(X):
        np.random.seed(0)  # minigng draws its two first units from numpy's global generator
        ref = MiniGNG(
            n_epochs=1,
            sigma=PARAMS["lam"],
            max_units=nodes,
            eps_b=PARAMS["eps_b"],
            eps_n=PARAMS["eps_n"],
            max_edge_age=PARAMS["max_age"],
            alpha=PARAMS["alpha"],
            d=PARAMS["decay"],
            shuffle=False,
        )
        t = time.perf_counter()
        ref.partial_fit(X)
        return len(X) / (time.perf_counter() - t)

    return rate


def _throughput(X, n_ref, nodes, repeats=REPEATS):
    """(our map on X, our samples/s on X, ours and the reference's on X[:n_ref], reference)."""
    import importlib.metadata as md

    _ours(X[-1000:], nodes)  # warm-up: loads or compiles the kernel
    ref = _reference_factory(nodes)
    ref(X[-2000:])  # warm-up on other samples
    ours_same, ref_same = [], []
    for _ in range(repeats):  # in turn, so both see the same machine load
        ours_same.append(_ours(X[:n_ref], nodes)[1])
        ref_same.append(ref(X[:n_ref]))
    runs = [_ours(X, nodes) for _ in range(repeats)]
    g = runs[-1][0]
    return (
        g,
        float(np.median([r for _, r in runs])),
        float(np.median(ours_same)),
        float(np.median(ref_same)),
        f"minigng {md.version('minigng')}",
    )


def _value_vs_dijkstra(sm, repeats):
    import scipy.sparse as sp
    from scipy.sparse.csgraph import dijkstra

    g = sm.map
    graph = sm.graph()
    R = goal_reward(g.sensory, g.active, [1.0, 1.0], sm.sigma_r)
    goal = int(np.argmax(R))
    e = g.edges()
    d = np.linalg.norm(g.sensory[e[:, 0]] - g.sensory[e[:, 1]], axis=1)
    n = g.capacity
    A = sp.csr_matrix((np.r_[d, d], (np.r_[e[:, 0], e[:, 1]], np.r_[e[:, 1], e[:, 0]])), shape=(n, n))
    graph.solve(R, sm.gamma)
    dijkstra(A, indices=goal)

    def median_ms(f):
        ts = []
        for _ in range(repeats):
            t = time.perf_counter()
            f()
            ts.append(time.perf_counter() - t)
        return 1e3 * float(np.median(ts))

    return (median_ms(lambda: graph.solve(R, sm.gamma)), median_ms(lambda: dijkstra(A, indices=goal)))


def _spatial_map():
    sc = load_scenario(scenario_path("playground.yaml"))
    t = time.perf_counter()
    sm, info = learn_spatial_map(sc, CHAPTER_STEPS, rng=np.random.default_rng(1))
    seconds = time.perf_counter() - t
    truth = BaseFreeSpace(sc)  # the benchmark's oracle (the robot never reads it)
    rng = np.random.default_rng(2026)
    pts = rng.uniform(-truth.inner_half, truth.inner_half, (20_000, 2))
    P = np.c_[pts, np.zeros(len(pts))]
    true_free = truth.is_free(P)
    learnt_free = sm.free.is_free(P)
    report = {
        "steps": info["steps"],
        "neurons": info["neurons"],
        "topographic_error": sm.map.topographic_error(pts[true_free]),
        "bumps": info["bumps"],
        "plant_steps": info["plant_steps"],
        "explore_seconds": info["explore_seconds"],
        "steps_per_second": info["steps_per_second"],
        "seconds": seconds,
        "learnt_free_of_true_free": float(learnt_free[true_free].mean()),
        "learnt_free_not_true_free": int(np.sum(learnt_free & ~true_free)),
        "chapter": {"steps": CHAPTER_STEPS, "neurons": CHAPTER_NEURONS},
    }
    return sm, report


def navigation_weights(sm, scenario, goals: int = 200, seed: int = 2026) -> dict:
    """The value field's connection weights, chapter against deviation (docs/decisions.md, "The
    chapter's dynamics in the loop"): navigation over the same learnt map with the learnt W_ij
    (17.16–17.20, ``weights="learnt"``) and with γ^(d/ℓ) (``"length"``), on ``goals`` random
    start/goal pairs of the true free space, each plan rolled out kinematically (the test's
    protocol, ``tests/test_sms_spatial_map.py``). Per kind: ``reached`` (rate), the path over
    the grid oracle's shortest (``path_ratio_max``, ``path_ratio_median``), the greedy climb's
    own neuron path before smoothing (``neuron_path_ratio_median``), planning ms per goal."""
    from scipy.sparse.csgraph import dijkstra

    truth = BaseFreeSpace(scenario)  # the oracle (the robot never reads it)
    rng = np.random.default_rng(seed)
    pts = rng.uniform(-truth.inner_half, truth.inner_half, (20 * goals, 2))
    pts = pts[truth.is_free(np.c_[pts, np.zeros(len(pts))])]
    starts, ends = pts[:goals], pts[goals : 2 * goals]
    A, cell = grid_graph(truth)
    shortest = dijkstra(A, directed=False, indices=[cell(g) for g in ends])
    out = {"goals": int(len(ends))}
    arrays = sm.to_arrays()
    for kind in ("learnt", "length"):
        m = SpatialMap.from_arrays(arrays)
        m.weights = kind
        m._version = None
        reached, ratios, raw, t = 0, [], [], time.perf_counter()
        for k, (a, b) in enumerate(zip(starts, ends)):
            nav = m.navigate(a, b, heading=0.0)
            if not nav.reachable:
                continue
            best = shortest[k, cell(a)]
            poly = np.vstack([a, m.map.sensory[nav.neurons], b])
            raw.append(float(np.sum(np.linalg.norm(np.diff(poly, axis=0), axis=1))) / best)
            end, travelled, bumped = rollout(truth, nav.waypoints, heading=0.0)
            if bumped or np.linalg.norm(end - b) > 0.05:
                continue
            reached += 1
            ratios.append(travelled / best)
        out[kind] = {
            "reached": reached / len(ends),
            "path_ratio_max": float(np.max(ratios)) if ratios else None,
            "path_ratio_median": float(np.median(ratios)) if ratios else None,
            "neuron_path_ratio_median": float(np.median(raw)) if raw else None,
            "plan_ms": 1e3 * (time.perf_counter() - t) / len(ends),
        }
    return out


def move_anticipation(sm, scenario, goals: int = 60, seed: int = 2026) -> dict:
    """What a Move's β (17.12) compares the base with, chapter against deviation: 17.13's s_k on
    the spatial map (``move(anticipation="chapter")``) and the plan's reference point
    (``"reference"``, the default), over ``goals`` kinematic walks (:class:`KinematicBase` in the
    true free space, nothing in the way: every contradiction is a false one). Per kind: goals
    reached, contradictions, β's median and 10th percentile, and (chapter) how far s_k lay from
    the reference point."""

    truth = BaseFreeSpace(scenario)
    rng = np.random.default_rng(seed)
    pts = rng.uniform(-truth.inner_half, truth.inner_half, (20 * goals, 2))
    pts = pts[truth.is_free(np.c_[pts, np.zeros(len(pts))])]
    starts, ends = pts[:goals], pts[goals : 2 * goals]
    arrays = sm.to_arrays()
    out = {"goals": int(len(ends))}
    for kind in ("chapter", "reference"):
        t = time.perf_counter()
        res = [
            move(KinematicBase(truth, np.r_[a, 0.0]), SpatialMap.from_arrays(arrays), b, anticipation=kind)
            for a, b in zip(starts, ends)
        ]
        beta = np.concatenate([r.beta for r in res])
        off = [np.linalg.norm(r.anticipated - r.reference, axis=1) for r in res if len(r.anticipated)]
        out[kind] = {
            "reached": float(np.mean([r.reached for r in res])),
            "contradictions": int(sum(r.contradictions for r in res)),
            "beta_median": float(np.median(beta)),
            "beta_p10": float(np.percentile(beta, 10)),
            "anticipated_off_reference_cm_median": float(100 * np.median(np.concatenate(off))) if off else None,
            "seconds": time.perf_counter() - t,
        }
    return out


def run(quick: bool = False) -> dict:
    require("sms", ANCHORS)
    rng = np.random.default_rng(0)
    nodes = 100
    n = 50_000 if quick else 200_000
    X = rng.random((n, 2))
    n_ref = 5_000 if quick else 20_000
    g, rate, same_rate, ref_rate, ref_name = _throughput(X, n_ref, nodes)
    g.fit(rng.random((n // 2, 2)), anneal_to=0.01)
    held = rng.random((20_000, 2))
    qe = g.quantization_error(held) / (HEX * np.sqrt(1.0 / g.n_nodes))
    sm, spatial = _spatial_map()
    vf_ms, dj_ms = _value_vs_dijkstra(sm, 50 if quick else 500)

    playground = load_scenario(scenario_path("playground.yaml"))
    weights = navigation_weights(sm, playground, 50 if quick else 200)
    move_beta = move_anticipation(sm, playground, 20 if quick else 60)
    return {
        "sms": {
            "samples": n,
            "samples_per_s": rate,
            "reference": ref_name,
            "reference_samples": n_ref,
            "reference_samples_per_s": ref_rate,
            "samples_per_s_on_reference_samples": same_rate,
            "speedup": same_rate / ref_rate,
            "qe_over_hex_optimum": float(qe),
            "topographic_error": g.topographic_error(held),
            "value_field_ms": vf_ms,
            "dijkstra_ms": dj_ms,
            "value_field_over_dijkstra": vf_ms / dj_ms,
            "spatial_map_neurons": spatial["neurons"],
            "spatial_map_seconds": spatial["seconds"],
            "spatial_map": spatial,
            # 17.16–17.20 over the learnt W (the chapter) beside γ^(d/ℓ) (the default).
            "navigation_weights": weights,
            # A move's β against 17.13's s_k (the chapter) beside the reference point (the default).
            "move_anticipation": move_beta,
        }
    }


if __name__ == "__main__":
    import json

    print(json.dumps(run(), indent=2))
