"""The spatial map (issue 4, issue 14 item 1): exploration by bumping in the physical base world,
map of the playground, the free space learnt with it, navigation vs an oracle (the true free
space, which only the tests read)."""

import pickle
from pathlib import Path

import numpy as np
import pytest
from scipy.sparse.csgraph import dijkstra

from gnosys_drake.learning.spatial_map import CHAPTER_NEURONS, learn_spatial_map
from gnosys_drake.skills.spatial_map import rollout
from gnosys_drake.world.free_space import BaseFreeSpace, grid_graph
from gnosys_drake.world.scenario import load_scenario

SCENARIO = Path(__file__).resolve().parents[1] / "scenarios" / "playground.yaml"


@pytest.fixture(scope="module")
def learnt(chapter_spatial_map_pickle):
    sm, info = pickle.loads(chapter_spatial_map_pickle)  # CHAPTER_STEPS, seed 0
    return load_scenario(SCENARIO), sm, info


def test_free_space_geometry():
    sc = load_scenario(SCENARIO)
    f = BaseFreeSpace(sc)
    hx = 0.5 * sc.table.length + 0.5 * sc.robot.base_size[0]
    # Axis-aligned base just clear of / just touching the table's +x face.
    assert f.is_free([[hx + 1e-6, 0.0, 0.0]])[0] and not f.is_free([[hx - 1e-6, 0.0, 0.0]])[0]
    # Turned by 45° the same place collides (the corner sticks out).
    assert not f.is_free([[hx + 0.05, 0.0, np.pi / 4]])[0]
    assert not f.is_free([[0.0, 0.0, 0.0]])[0]  # on the table
    assert not f.is_free([[1.4, 1.4, 0.0]])[0]  # in the wall
    assert f.segment_free([-1.0, -1.1, 0.0], [1.0, -1.1, 0.0])
    assert not f.segment_free([-1.0, -1.1, 0.0], [1.0, 1.1, 0.0])  # through the table
    # One box alone: no table, no walls.
    box = f.only([[1.0, 1.0, 0.05, 0.05, 0.3]])
    assert box.is_free([[0.0, 0.0, 0.0], [5.0, 5.0, 0.0]]).all() and not box.is_free([[1.0, 1.2, 0.0]])[0]
    assert len(f.boxes) == 1 and not f.is_free([[1.4, 1.4, 0.0]])[0], "the original keeps its table and walls"


def test_map_size_and_no_neuron_or_connection_on_the_table(learnt):
    sc, sm, info = learnt
    g = sm.map
    # λ = 25: one neuron per 25 samples, 2 + 23,350/25 ≈ 936 before pruning; chapter: 933.
    assert abs(info["neurons"] - CHAPTER_NEURONS) <= 0.1 * CHAPTER_NEURONS
    c = np.array(sc.table.center)
    half = np.array([sc.table.length, sc.table.width]) / 2
    assert not np.any(np.all(np.abs(g.sensory[g.active] - c) <= half, axis=1))
    e = g.edges()
    t = np.linspace(0.0, 1.0, 101)[None, :, None]
    a, b = g.sensory[e[:, 0]][:, None], g.sensory[e[:, 1]][:, None]
    on_table = np.all(np.abs(a + t * (b - a) - c) <= half, axis=2)
    assert not on_table.any()


def test_navigation_to_200_random_goals(learnt):
    sc, sm, _ = learnt
    free = BaseFreeSpace(sc)  # the oracle: goals and the rollout in the true free space
    rng = np.random.default_rng(2026)
    pts = rng.uniform(-free.inner_half, free.inner_half, (4000, 2))
    pts = pts[free.is_free(np.c_[pts, np.zeros(len(pts))])]
    starts, goals = pts[:200], pts[200:400]
    A, cell = grid_graph(free)
    shortest = dijkstra(A, directed=False, indices=[cell(g) for g in goals])
    reached, ratios = 0, []
    for k, (s, g) in enumerate(zip(starts, goals)):
        nav = sm.navigate(s, g, heading=0.0)
        if not nav.reachable:
            continue
        end, travelled, bumped = rollout(free, nav.waypoints, heading=0.0)
        if bumped or np.linalg.norm(end - g) > 0.05:
            continue
        reached += 1
        ratios.append(travelled / shortest[k, cell(s)])
    assert reached >= 198  # ≥ 99 %
    assert max(ratios) <= 1.15


def test_goal_inside_the_table_is_unreachable(learnt):
    sc, sm, _ = learnt
    sm.perceive_table(sc.table)  # the table seen: a goal on it is named so
    nav = sm.navigate([-1.0, -1.1], sc.table.center)
    assert not nav.reachable and "inside the table" in nav.reason
    nav = sm.navigate([-1.0, -1.1], [0.0, 0.5 * sc.table.width + 0.1])  # base does not fit
    assert not nav.reachable and "does not fit" in nav.reason


def test_same_seed_same_map():
    sc = load_scenario(SCENARIO)
    a, _ = learn_spatial_map(sc, 3000, rng=np.random.default_rng(5))
    b, _ = learn_spatial_map(sc, 3000, rng=np.random.default_rng(5))
    np.testing.assert_array_equal(a.map.sensory, b.map.sensory)
    np.testing.assert_array_equal(a.map.neighbors, b.map.neighbors)
    with pytest.raises(ValueError, match="seeded"):
        learn_spatial_map(sc, 10)


def test_walks_go_round_seen_objects_and_through_only_where_nothing_else_goes(learnt):
    """Objects seen on the floor (``SpatialMap.see``) are walked round; where they close every
    way, the walk goes through the one farthest from the goal and keeps clear of the nearer."""
    sc, sm, _ = learnt
    free = BaseFreeSpace(sc)
    start, goal = np.array([-0.2, -0.93]), np.array([0.63, 1.0])
    ball = [1.0, 1.0, 0.045, 0.045, 0.0]  # beside the goal, in the way of the east route
    east = [1.1, -1.0, 0.055, 0.055, 0.0]  # in the passage at the table's +x end
    west = [-1.1, 0.9, 0.05, 0.05, 0.0]  # in the passage at the table's −x end

    def touches(nav, box):
        _, _, bumped = rollout(free.only([box]), nav.waypoints)
        return bumped

    try:
        sm.see([ball])
        nav = sm.navigate(start, goal)
        assert nav.reachable and not touches(nav, ball), "round the ball, by the west"
        assert nav.waypoints[:, 0].min() < -0.9
        sm.see([ball, east, west])
        nav = sm.navigate(start, goal)
        assert nav.reachable, nav.reason
        # Every way is closed. Going through the cylinder farthest from the goal (east, 2.1 m
        # from it) does not open one (the ball closes the east route at the table's corner);
        # going through the west one (1.7 m) too does: never through the ball beside the goal.
        assert not touches(nav, ball) and touches(nav, west) and not touches(nav, east)
        np.testing.assert_array_equal(sm.seen_boxes, [ball, east, west])  # restored after
        sm.see([east, west])
        nav = sm.navigate(start, goal)
        assert nav.reachable and touches(nav, east) != touches(nav, west), "through one passage only"
        assert "seen_boxes" not in sm.to_arrays() and sm.to_arrays()["learnt_boxes"].shape == (0, 5)
        sm.see([[*goal, 0.05, 0.05, 0.0]])
        nav = sm.navigate(start, goal)
        assert not nav.reachable and "an object is seen lying at the goal" in nav.reason
    finally:
        sm.see([])
    assert sm.navigate(start, goal).reachable


def test_the_base_world_feels_a_bump_at_the_table_and_stops():
    """Driven at the table's long side, the base is stopped by contact: the bumper's force rises
    above BUMP_FORCE, the contact points lie on the table's face, and the base ends at it."""
    from gnosys_drake.learning.spatial_map import drive
    from gnosys_drake.world.base_world import BUMP_FORCE, BaseWorld

    sc = load_scenario(SCENARIO)
    world = BaseWorld(sc)
    hy = 0.5 * sc.table.width
    world.reset([0.0, -(hy + 0.25 + 0.10), 0.0])  # 10 cm from the table's −y face
    poses, forces, bumped = world.drive([0.0, 0.4, 0.0], 20)
    assert bumped and forces[-1] > BUMP_FORCE and len(poses) < 20
    points = world.contact_points()
    assert len(points) and np.allclose(points[:, 1], -hy, atol=0.01)
    assert np.all(forces[:-1] <= BUMP_FORCE)
    truth = BaseFreeSpace(sc)
    # Felt a step late (the reading is a step old): at 0.4 m/s at most ~3 cm into the compliant contact.
    assert truth.grown(-0.035).is_free(poses[-1][None])[0]
    # The exploration's move: it stops on the bump (and says so); the base is left at the table.
    world.reset([0.0, -(hy + 0.25 + 0.10), 0.0])
    assert drive(world, [0.0, 0.2, 0.0]) is True
    assert world.plant.GetVelocities(world.plant_context, world.base)[1] < 0.01, "stopped: not pressing on"
    y = world.pose()[1]
    assert -(hy + 0.25 + 0.01) < y < -(hy + 0.25) + 0.035
    world.reset([0.0, -(hy + 0.25 + 0.10), 0.0])
    assert drive(world, [0.1, -0.05, 0.2]) is False  # away from it: no bump
    world.drive([0.0, 0.0, 0.0], 5)  # the servo's lag: the base is still moving when the move ends
    assert np.allclose(world.pose(), [0.1, -(hy + 0.25 + 0.15), 0.2], atol=0.01)


def test_exploration_bumps_at_the_table_never_enters_it_and_covers_the_playground(learnt):
    sc, sm, info = learnt
    grid = sm.free.grid
    assert info["bumps"] > 2000 and info["felt_cells"] > 500 and info["plant_steps"] > info["steps"]
    c = grid.origin + (np.argwhere(grid.swept > 0) + 0.5) * grid.cell
    table = np.array(sc.table.center)
    half = np.array([sc.table.length, sc.table.width]) / 2
    # No swept cell centre lies inside the table (the footprint was never there).
    assert not np.any(np.all(np.abs(c - table) < half, axis=1))
    # Felt cells lie on the table's or the walls' faces (the bumps were felt there).
    f = grid.origin + (np.argwhere(grid.felt > 0) + 0.5) * grid.cell
    inner = 0.5 * sc.playground.size - sc.playground.wall_thickness
    to_table = np.max(np.abs(f - table) - half, axis=1)
    to_wall = inner - np.max(np.abs(f), axis=1)
    assert np.all((np.abs(to_table) < 0.02) | (np.abs(to_wall) < 0.02))
    near_table = np.abs(to_table) < 0.02
    assert near_table.sum() > 100, "it bumped at the table"
    # Coverage: the learnt free space holds almost every truly free pose (θ = 0 and 90°), and
    # nowhere overlaps the truth by more than a millimetre.
    truth = BaseFreeSpace(sc)
    rng = np.random.default_rng(7)
    pts = rng.uniform(-truth.inner_half, truth.inner_half, (20000, 2))
    for th in (0.0, np.pi / 2):
        P = np.c_[pts, np.full(len(pts), th)]
        true_free = truth.is_free(P)
        learnt_free = sm.free.is_free(P)
        assert learnt_free[true_free].mean() > 0.99
        assert truth.grown(-0.001).is_free(P[learnt_free & ~true_free]).all()
