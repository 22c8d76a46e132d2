"""The Move skill (issue 4): navigation by the spatial map, executed in the kinematic stand-in
and in the physical world (the acceptance: 200 random free-space goals, against the grid
oracle), in the mental world, heading at arrival, world change.

The kinematic test walks all 200; the physical test the first 24 of them (all 200 physically
are `gnosys-drake bench move`'s). The physical walks run in the playground without its
objects (the table, the walls and the whole robot, the physical world's own settings: see
benchmarks/move.py, which it shares with this test), two goals at a time in worker
processes: ~1 s of CPU a goal, so about 12 s of wall time for the 24 on an idle 2-core
machine."""

import pickle
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from scipy.sparse.csgraph import dijkstra

from gnosys_drake.benchmarks.move import acceptance_scenario, run_physical
from gnosys_drake.diagram import build_diagram
from gnosys_drake.skills.move import KinematicBase, move
from gnosys_drake.skills.spatial_map import SpatialMap
from gnosys_drake.world.free_space import BaseFreeSpace, grid_graph  # grid: the oracle
from gnosys_drake.world.scenario import Obstacle, RobotStart, load_scenario

SCENARIO = Path(__file__).resolve().parents[1] / "scenarios" / "playground.yaml"


@pytest.fixture(scope="module")
def setting(chapter_spatial_map_pickle):
    sc = load_scenario(SCENARIO)
    sm, _ = pickle.loads(chapter_spatial_map_pickle)  # CHAPTER_STEPS, seed 0
    free = BaseFreeSpace(sc)
    A, cell = grid_graph(free)
    rng = np.random.default_rng(2026)
    pts = rng.uniform(-free.inner_half, free.inner_half, (4000, 2))
    pts = pts[free.is_free(np.c_[pts, np.zeros(len(pts))])]
    starts, goals = pts[:200], pts[200:400]
    shortest = dijkstra(A, directed=False, indices=[cell(g) for g in goals])
    oracle = np.array([shortest[k, cell(s)] for k, s in enumerate(starts)])
    return sc, sm, starts, goals, oracle


def _score(results, goals, oracle):
    ok = [k for k, r in enumerate(results) if r.reached and np.linalg.norm(r.final_pose[:2] - goals[k]) <= 0.05]
    ratios = np.array([results[k].path_length / oracle[k] for k in ok])
    return len(ok), ratios


def test_200_goals_through_the_controller_kinematic(setting):
    sc, sm, starts, goals, oracle = setting
    free = BaseFreeSpace(sc)  # the stand-in world's truth; the map plans in the free space it learnt
    results = []
    for s, g in zip(starts, goals):
        world = KinematicBase(free, np.r_[s, 0.0])
        results.append(move(world, sm, g))
    reached, ratios = _score(results, goals, oracle)
    assert reached >= 198, reached
    assert np.sum(ratios > 1.15) <= 200 - 198 - (200 - reached), ratios.max()
    betas = np.concatenate([r.beta for r in results])
    assert np.median(betas) > 0.99 and np.mean(betas > 0.9) > 0.98
    assert all(r.contradictions == 0 for r in results)


PHYSICAL_GOALS = 24  # of the 200: the full 200 physical walks are `gnosys-drake bench move`'s


def test_goals_physical_world(setting):
    """The first PHYSICAL_GOALS of the 200 walked in the physical world, held to the kinematic
    acceptance's rate (≥ 99 % reached, ≤ 1 % longer than 1.15× the oracle): the physical walk
    adds the base servo's lag and the still stop to what the kinematic test checks on all 200,
    and costs ~1 s of CPU a goal, so the whole 200 (≈ 3 min here) are left to the benchmark."""
    sc, sm, starts, goals, oracle = setting
    n = PHYSICAL_GOALS
    # Every goal from a fresh context and a fresh copy of the map (a contradiction would
    # teach it), so the result does not depend on how the goals are shared among processes.
    results = run_physical(acceptance_scenario(sc), sm.to_arrays(), starts[:n], goals[:n])
    reached, ratios = _score(results, goals[:n], oracle[:n])
    allowed = n // 100 + 1  # ≥ 99 %, at least one spare, as 198 of 200
    assert reached >= n - allowed, [(k, r.reason) for k, r in enumerate(results) if not r.reached]
    assert np.sum(ratios > 1.15) <= allowed - (n - reached), ratios.max()
    assert all(r.dist_iter > 0 and r.sim_seconds > 0 for r in results)
    assert all(r.contradictions == 0 for r in results)
    betas = np.concatenate([r.beta for r in results])
    assert np.median(betas) > 0.95 and betas.min() > 0.5


def test_mental_world_goes_where_the_map_anticipates(setting):
    sc, sm, *_ = setting
    sm = SpatialMap.from_arrays(sm.to_arrays())
    gd = build_diagram(sc, "mental")
    r = move(gd, sm, [1.1, 1.1])
    assert r.reached and r.error < 0.01 and r.beta.min() > 0.95
    assert abs(r.path_length - r.planned_length) < 0.05


def test_beta_against_the_chapters_anticipation(setting):
    """anticipation="chapter": each move's β (17.12) compares the base with 17.13's s_k, the
    neuron the map's motor-modulated connections lead to from the move's start under the
    move's command; an option beside the reference point (docs/decisions.md)."""
    from gnosys_drake.sms.dynamics import bifurcation

    sc, sm, starts, goals, _ = setting
    free = BaseFreeSpace(sc)
    for s, g in list(zip(starts, goals))[:3]:
        r = move(KinematicBase(free, np.r_[s, 0.0]), SpatialMap.from_arrays(sm.to_arrays()), g, anticipation="chapter")
        assert len(r.anticipated) == len(r.reference) == len(r.beta) > 0
        # Every anticipation is a neuron's place (of the map as learnt, until the first
        # contradiction: then the exploration moves the neurons), within a move or so of where
        # the plan put the base.
        first = int(np.argmax(r.beta < 0.5)) if np.any(r.beta < 0.5) else len(r.beta) - 1
        d = np.linalg.norm(r.anticipated[: first + 1, None, :] - sm.map.sensory[None, sm.map.active], axis=2)
        assert np.all(d.min(axis=1) < 1e-12)
        assert np.all(np.linalg.norm(r.anticipated - r.reference, axis=1) < 0.2)
        # β is 17.12 on the anticipated place and the sensed one (σ_β 5 cm).
        want = [np.exp(-np.sum((a - b) ** 2) / (2 * 0.05**2)) for a, b in zip(r.anticipated, r.sensed)]
        np.testing.assert_allclose(r.beta, want, rtol=1e-12)
        assert bifurcation(r.anticipated[0], r.sensed[0], 0.05) == pytest.approx(r.beta[0])
    r = move(KinematicBase(free, np.r_[starts[0], 0.0]), SpatialMap.from_arrays(sm.to_arrays()), goals[0])
    assert len(r.anticipated) == 0 and len(r.beta) > 0  # the default: the reference point
    with pytest.raises(ValueError, match="anticipation"):
        move(KinematicBase(free, np.r_[starts[0], 0.0]), sm, goals[0], anticipation="s_k")


def test_goal_inside_the_table_is_unreachable_without_moving(setting):
    sc, sm, *_ = setting
    sm = SpatialMap.from_arrays(sm.to_arrays())
    sm.perceive_table(sc.table)
    world = KinematicBase(BaseFreeSpace(sc), sc.robot.pose)
    r = move(world, sm, sc.table.center)
    assert not r.reached and "unreachable" in r.reason and "inside the table" in r.reason
    assert r.path_length == 0.0 and r.sim_seconds == 0.0 and len(r.beta) == 0


def test_arrive_facing_a_heading(setting):
    sc, sm, *_ = setting
    sm = SpatialMap.from_arrays(sm.to_arrays())
    hx, hy = sc.table.half_extents()
    free = BaseFreeSpace(sc)
    # Beside the table's long side, facing it (+y): room to turn there.
    world = KinematicBase(free, sc.robot.pose)
    r = move(world, sm, [0.3, -(hy + 0.27)], heading=np.pi / 2)
    assert r.reached and abs(r.final_pose[2] - np.pi / 2) < 0.05
    # In the passage at the table's +x end, facing the table (−x) from 2 cm off it: no room
    # to turn there (0.65 m gap, 0.357 m half-diagonal): it turns elsewhere and drives in.
    world = KinematicBase(free, np.r_[0.0, -(hy + 0.4), 0.3])
    goal = [hx + 0.255 + 0.02, 0.1]
    r = move(world, sm, goal, heading=np.pi)
    assert r.reached and abs(abs(r.final_pose[2]) - np.pi) < 0.05, r.reason
    # Facing 45° there the base does not fit at all.
    r = move(world, sm, goal, heading=np.pi / 4)
    assert not r.reached and "does not fit" in r.reason


@pytest.mark.parametrize("world", ["kinematic", "physical"])
def test_world_change_beta_drops_explores_and_adapts(setting, world):
    sc, sm0, *_ = setting
    sm = SpatialMap.from_arrays(sm0.to_arrays())
    # A box that closes the passage at the table's −x end.
    changed = replace(sc, robot=RobotStart(pose=(-1.1, -1.0, 0.0))).with_obstacles(
        [Obstacle("box", (-1.12, 0.0), (0.55, 0.3, 0.3))]
    )
    gd = (
        KinematicBase(BaseFreeSpace(changed), changed.robot.pose)
        if world == "kinematic"
        else build_diagram(changed, "physical")
    )
    steps_before, edges_before = sm.map.n_steps, len(sm.map.edges())
    # The map never met the box (it learnt the free space exploring without it): the plan goes
    # through the −x passage, where the box now stands.
    first = sm.navigate(changed.robot.pose[:2], [-1.1, 1.0])
    assert first.reachable and first.waypoints[:, 0].max() < -0.5, "planned through the box"
    r = move(gd, sm, [-1.1, 1.0], rng=np.random.default_rng(0))
    assert r.reached, r.reason
    assert r.contradictions >= 1 and r.beta.min() < 0.2  # β dropped on the blocked move
    assert r.exploration_moves >= 30 and r.plans >= 2
    assert len(sm.learnt_boxes) >= 1 and len(sm.map.edges()) < edges_before
    assert sm.map.n_steps >= steps_before + 30  # the exploration moves were learnt
    # No connection of the map crosses the box any more (pruned, with neurons left isolated).
    e = sm.map.edges()
    t = np.linspace(0.0, 1.0, 51)[None, :, None]
    a, b = sm.map.sensory[e[:, 0]][:, None], sm.map.sensory[e[:, 1]][:, None]
    inside = np.all(np.abs(a + t * (b - a) - np.array([-1.12, 0.0])) <= [0.275, 0.15], axis=2)
    assert not inside.any()
    # Adapted: the way back is planned round the other side at once, with β near 1.
    back = move(gd, sm, [-1.1, -1.0], rng=np.random.default_rng(1))
    assert back.reached and back.contradictions == 0 and back.beta.min() > 0.8
    # The learnt map survives a save and load.
    again = SpatialMap.from_arrays(sm.to_arrays())
    assert len(again.learnt_boxes) == len(sm.learnt_boxes)
    assert not again.navigate([-1.1, -1.0], [-1.1, 1.0]).waypoints[:, 0].max() < -0.5
