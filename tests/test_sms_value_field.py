"""Value field 17.16–17.20 (gnosys_drake.sms.value_field)."""

import numpy as np
import pytest

from gnosys_drake.sms.growing_map import GNGParams, GrowingMap
from gnosys_drake.sms.value_field import (
    ValueGraph,
    bellman_residual,
    best_neighbors,
    compose_reward,
    extract_path,
    goal_reward,
    solve_value_field,
    value_step,
)


def _value_iteration(R, nbr, W, gamma, sweeps=2000):
    """Independent reference: plain Jacobi iteration of 17.20 (converges at rate γ)."""
    v = R.copy()
    for _ in range(sweeps):
        s = np.where(nbr >= 0, W * v[np.maximum(nbr, 0)], -np.inf).max(axis=1)
        v = R + gamma * np.where(np.isfinite(s), s, 0.0)
    return v


def _random_graph(rng, n, k):
    nbr = np.full((n, k), -1)
    W = np.zeros((n, k))
    for i in range(n):
        for j in rng.choice(n, size=rng.integers(0, k), replace=False):
            if j != i and j not in nbr[i] and (nbr[i] < 0).any() and (nbr[j] < 0).any():
                w = rng.uniform(0.2, 1.0)
                a, b = np.argmax(nbr[i] < 0), np.argmax(nbr[j] < 0)
                nbr[i, a], nbr[j, b] = j, i
                W[i, a], W[j, b] = w, rng.uniform(0.2, 1.0)  # asymmetric weights
    return nbr, W


@pytest.mark.parametrize("seed", range(5))
def test_fixed_point_exact_on_random_graphs(seed):
    rng = np.random.default_rng(seed)
    nbr, W = _random_graph(rng, 300, 6)
    for R in (
        rng.random(300) * (rng.random(300) < 0.1),  # sparse non-negative
        rng.random(300),  # dense
        rng.normal(size=300),
    ):  # with penalties (fallback)
        for gamma in (0.5, 0.9, 0.99):
            v = solve_value_field(R, nbr, W, gamma)
            scale = np.abs(v).max()
            assert bellman_residual(v, R, nbr, W, gamma) <= 1e-9 * max(scale, 1)
            np.testing.assert_allclose(v, _value_iteration(R, nbr, W, gamma, 4000), rtol=0, atol=1e-9 * max(scale, 1))


def test_fixed_point_on_a_learnt_map_with_goal_reward():
    rng = np.random.default_rng(0)
    g = GrowingMap(2, 0, 512, GNGParams(max_nodes=400, lam=25)).fit(rng.random((20_000, 2)))
    R = goal_reward(g.sensory, g.active, [0.8, 0.3], 0.05)
    assert R.sum() == pytest.approx(1.0) and R[~g.active].sum() == 0
    assert np.argmax(R) == g.winner([0.8, 0.3])
    G = ValueGraph(g.neighbors, g.weight)
    v = G.solve(R, 0.9)
    assert bellman_residual(v, R, g.neighbors, g.weight, 0.9) <= 1e-12 * v.max()
    # The Euler-stepped dynamics 17.16 (τ_v = 2) converge to the same fixed point.
    u = np.zeros_like(R)
    for _ in range(600):
        u = value_step(u, R, g.neighbors, g.weight, 0.9, tau_v=2.0)
    np.testing.assert_allclose(u, v, atol=1e-9)


def _grid(n):
    """n×n 4-connected grid, W = 1; neuron i at (i % n, i // n)."""
    nbr = np.full((n * n, 4), -1)
    for i in range(n * n):
        x, y = i % n, i // n
        for k, (dx, dy) in enumerate(((1, 0), (-1, 0), (0, 1), (0, -1))):
            if 0 <= x + dx < n and 0 <= y + dy < n:
                nbr[i, k] = (x + dx) + n * (y + dy)
    motor = np.zeros((n * n, 4, 2))
    motor[:, :, :] = np.array([[1, 0], [-1, 0], [0, 1], [0, -1]], float)
    return nbr, np.where(nbr >= 0, 1.0, 0.0), motor


def test_path_extraction_on_a_known_graph():
    n = 6
    nbr, W, motor = _grid(n)
    goal = 4 + n * 5  # (4, 5)
    R = np.zeros(n * n)
    R[goal] = 1.0
    v = solve_value_field(R, nbr, W, 0.9)
    # One rewarded neuron: v_goal = 1/(1 − γ²) (bouncing to a neighbour and back), and
    # every other neuron γ^hops of it (hops = Manhattan distance on the grid).
    assert v[goal] == pytest.approx(1 / (1 - 0.81), rel=1e-12)
    hops = np.abs(np.arange(n * n) % n - 4) + np.abs(np.arange(n * n) // n - 5)
    np.testing.assert_allclose(v, v[goal] * 0.9**hops, rtol=1e-12)
    path, cmds = extract_path(v, nbr, W, motor, start=0)
    assert path[0] == 0 and path[-1] == goal and len(path) == 1 + 9  # a shortest path
    np.testing.assert_allclose(cmds.sum(axis=0), [4, 5])  # the motor commands add up
    assert np.all(np.abs(np.diff(path)) > 0)
    assert best_neighbors(v, nbr, W)[goal] >= 0
    # A neuron cut off from the reward has nowhere to climb: its path is itself.
    nbr2 = nbr.copy()
    nbr2[nbr2 == 0] = -1
    nbr2[0] = -1
    v2 = solve_value_field(R, nbr2, np.where(nbr2 >= 0, 1.0, 0.0), 0.9)
    assert v2[0] == 0.0
    assert list(extract_path(v2, nbr2, W, motor, start=0)[0]) == [0]


def test_compose_reward_and_checks():
    np.testing.assert_allclose(compose_reward([1, 0], [0, 2], [1, 1]), [2, 3])
    nbr, W, _ = _grid(3)
    with pytest.raises(ValueError, match="lie in"):
        ValueGraph(nbr, W * 2)
    with pytest.raises(ValueError, match="gamma"):
        solve_value_field(np.zeros(9), nbr, W, 1.0)
    with pytest.raises(ValueError, match="shape"):
        ValueGraph(nbr, W).solve(np.zeros(8))
