"""Growing sensorimotor map (gnosys_drake.sms.growing_map)."""

import numpy as np
import pytest

from gnosys_drake.sms.growing_map import GNGParams, GrowingMap


def hexagon_mean_distance_constant() -> float:
    """Mean distance from a uniform point of a regular hexagon of area A to its centre, / √A.

    The hexagon is 12 right triangles with the centre at a vertex, apothem a, angle π/6:
    mean = ∫∫ r·r dr dφ / area = (a/√3)(2/3 + ln √3), with A = 2√3 a².
    """
    a = np.sqrt(1.0 / (2.0 * np.sqrt(3.0)))
    return a / np.sqrt(3.0) * (2.0 / 3.0 + np.log(np.sqrt(3.0)))


def test_hexagon_constant_matches_monte_carlo():
    c = hexagon_mean_distance_constant()
    assert c == pytest.approx(0.3772, abs=1e-4)
    rng = np.random.default_rng(1)
    side = np.sqrt(2.0 / (3.0 * np.sqrt(3.0)))  # unit area
    p = rng.uniform(-side, side, size=(400_000, 2))
    # Inside a regular hexagon (vertices on the x axis): |y| ≤ √3/2·s and the two slanted sides.
    x, y = np.abs(p[:, 0]), np.abs(p[:, 1])
    inside = (y <= np.sqrt(3) / 2 * side) & (np.sqrt(3) * x + y <= np.sqrt(3) * side)
    assert inside.mean() * (2 * side) ** 2 == pytest.approx(1.0, rel=5e-3)
    assert np.linalg.norm(p[inside], axis=1).mean() == pytest.approx(c, rel=2e-3)


def _uniform_map(seed=0, nodes=100):
    rng = np.random.default_rng(seed)
    g = GrowingMap(2, 0, capacity=128, params=GNGParams(max_nodes=nodes, lam=100, max_age=50))
    g.fit(rng.random((nodes * 1000, 2)))  # growth to max_nodes
    g.fit(rng.random((100_000, 2)), anneal_to=0.01)  # fine tuning, growth stopped
    return g, rng


def test_quantization_and_topographic_error_on_uniform_square():
    g, rng = _uniform_map()
    assert g.n_nodes == 100
    held_out = rng.random((50_000, 2))
    optimum = hexagon_mean_distance_constant() * np.sqrt(1.0 / g.n_nodes)
    qe = g.quantization_error(held_out)
    assert qe / optimum <= 1.05
    assert qe / optimum >= 0.99  # the hexagonal lattice is a lower bound (Fejes Tóth)
    assert g.topographic_error(held_out) <= 0.02


def test_same_data_same_map_and_per_sample_equals_batch():
    a, _ = _uniform_map(seed=3, nodes=30)
    b, _ = _uniform_map(seed=3, nodes=30)
    for k, v in a.to_arrays().items():
        np.testing.assert_array_equal(v, b.to_arrays()[k])
    rng = np.random.default_rng(5)
    S = rng.random((2000, 2))
    M = rng.normal(size=(2000, 2))
    p = GNGParams(max_nodes=40, lam=20, edge_rule="traversal")
    batch = GrowingMap(2, 2, 64, p).fit(S, M)
    single = GrowingMap(2, 2, 64, p)
    for s, m in zip(S, M):
        single.learn(s, m)
    for k, v in batch.to_arrays().items():
        np.testing.assert_array_equal(v, single.to_arrays()[k], err_msg=k)


def test_kernel_tables_stay_consistent_with_the_neighbour_table():
    # The kernel keeps two tables derived from `neighbors` (the mirror slot of each connection
    # and one past the last used slot of each row) in step with every change: creation,
    # refresh, eviction from a full row, ageing out, pruning of isolated neurons, removal
    # from outside the kernel. They must equal what a rebuild from `neighbors` gives.
    from gnosys_drake.sms._kernel import _rebuild_reverse

    rng = np.random.default_rng(4)
    for rule, dim in (("gng", 2), ("traversal", 2), ("gng", 1), ("gng", 3)):
        g = GrowingMap(dim, 2, 96, GNGParams(max_nodes=80, lam=15, max_age=6, max_degree=4, edge_rule=rule))
        S = rng.random((6000, dim))
        g.fit(S[:3000], rng.normal(size=(3000, 2)))
        g.remove_edges(g.edges()[::3])
        g.remove_edges_longer_than(0.3)
        g.fit(S[3000:], rng.normal(size=(3000, 2)))
        rev, end = np.full_like(g._reverse, -1), np.zeros_like(g._row_end)
        _rebuild_reverse(g.neighbors, rev, end)
        np.testing.assert_array_equal(g._reverse, rev)
        np.testing.assert_array_equal(g._row_end, end)
        i, k = np.nonzero(g.neighbors >= 0)
        assert np.all(g.neighbors[g.neighbors[i, k], g._reverse[i, k]] == i)
        assert g.active[i].all() and not np.any(g.active & (g._row_end == 0))


def test_save_load_round_trip(tmp_path):
    rng = np.random.default_rng(2)
    S = rng.random((3000, 2))
    M = np.diff(np.vstack([S, S[-1:]]), axis=0)
    g = GrowingMap(2, 2, 64, GNGParams(max_nodes=50, lam=30, edge_rule="traversal")).fit(S, M)
    np.savez(tmp_path / "map.npz", **g.to_arrays())
    with np.load(tmp_path / "map.npz", allow_pickle=False) as f:
        h = GrowingMap.from_arrays(dict(f))
    assert h.params == g.params and h.n_nodes == g.n_nodes
    np.testing.assert_array_equal(h.edges(), g.edges())
    # Learning continues identically after a round trip.
    more = rng.random((500, 2))
    g.fit(more, np.zeros((500, 2)))
    h.fit(more, np.zeros((500, 2)))
    np.testing.assert_array_equal(h.sensory, g.sensory)
    bad = g.to_arrays()
    bad["format_version"] = np.array(99)
    with pytest.raises(ValueError, match="format version"):
        GrowingMap.from_arrays(bad)
    bad = g.to_arrays()
    bad["sensory"] = bad["sensory"][:10]
    with pytest.raises(ValueError, match="'sensory' has shape"):
        GrowingMap.from_arrays(bad)
    bad = g.to_arrays()
    i, k = map(int, np.argwhere(bad["neighbors"] >= 0)[0])
    j = int(bad["neighbors"][i, k])
    bad["neighbors"] = bad["neighbors"].copy()
    bad["neighbors"][j][bad["neighbors"][j] == i] = -1  # j forgets i: a one-way connection
    with pytest.raises(ValueError, match="one-way connections"):
        GrowingMap.from_arrays(bad)


def _walk_with_wall(rng, steps, half=0.05):
    """Random walk (≤ 0.05 a step) in the unit square round a wall |x − 0.5| < half, y < 0.7."""
    p = np.array([0.2, 0.2])
    S, M = np.empty((steps, 2)), np.empty((steps, 2))
    ts = np.linspace(0.0, 1.0, 11)[:, None]
    for t in range(steps):
        S[t] = p
        m = rng.uniform(-0.05, 0.05, 2)
        q = np.clip(p + m, 0.0, 1.0)
        M[t] = m
        pts = p + ts * (q - p)
        if not np.any((np.abs(pts[:, 0] - 0.5) < half) & (pts[:, 1] < 0.7)):
            p = q  # a blocked move bumps: the robot stays
    return S, M


def _crosses_wall(g):
    e = g.edges()
    a, b = g.sensory[e[:, 0]], g.sensory[e[:, 1]]
    opposite = (a[:, 0] - 0.5) * (b[:, 0] - 0.5) < 0
    t = (0.5 - a[:, 0]) / np.where(opposite, b[:, 0] - a[:, 0], 1.0)
    y = a[:, 1] + t * (b[:, 1] - a[:, 1])
    return int(np.sum(opposite & (y < 0.7)))


def test_traversal_rule_never_connects_across_an_uncrossed_wall():
    # The wall is 0.1 thick, ~1.7 neuron spacings of a 300-neuron map: thinner obstacles
    # cannot be seen by any nearest-neighbour map (one neuron's region would span them).
    rng = np.random.default_rng(7)
    S, M = _walk_with_wall(rng, 60_000)
    trav = GrowingMap(2, 2, 512, GNGParams(edge_rule="traversal", max_nodes=300, lam=50, max_age=50)).fit(S, M)
    assert trav.n_nodes == 300
    assert _crosses_wall(trav) == 0
    assert trav.topographic_error(S[-5000:]) < 0.02
    # Motor weights: the command that led from i's region to j's points from s_i to s_j.
    src, dst, _, m = trav.directed()
    d = trav.sensory[dst] - trav.sensory[src]
    cos = np.sum(d * m, axis=1) / (np.linalg.norm(d, axis=1) * np.linalg.norm(m, axis=1))
    assert np.median(cos) > 0.8


def test_parameter_and_input_checks():
    with pytest.raises(ValueError, match="edge_rule"):
        GNGParams(edge_rule="delaunay")
    with pytest.raises(ValueError, match="capacity"):
        GrowingMap(2, 0, capacity=10, params=GNGParams(max_nodes=20))
    g = GrowingMap(2, 1, 32, GNGParams(max_nodes=20))
    with pytest.raises(ValueError, match="sensations must be"):
        g.fit(np.zeros((5, 3)), np.zeros((5, 1)))
    with pytest.raises(ValueError, match="NaN"):
        g.fit(np.full((5, 2), np.nan), np.zeros((5, 1)))
