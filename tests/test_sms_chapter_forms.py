"""The chapter's forms in the loop (issue 14 item 3): β of 17.12, 17.13's argmax anticipation
(and its smoothing), 17.14's β-weighted blend of planned and random motor parts, value fields
over the learnt connection weights (17.16–17.20). Each is checked against the equation written
out independently here, so a wrong equation fails.

The pushing model is learnt from synthetic pushes of a ball on a line (a push from the side
behind the ball carries it 1.3 times the push; a push from the other side leaves it), which is
what the physical pushes teach, without a physical world."""

import numpy as np
import pytest

from gnosys_drake.skills import push_by_value as pbv
from gnosys_drake.skills.pushing_model import (
    CONDUCTS,
    GAP_SIGMA,
    PUSH_SMS,
    SELF_DRIVE,
    SIDE_SCALE,
    SMOOTH_RADIUS,
    PushingSMS,
    motor_vector,
)
from gnosys_drake.sms.growing_map import GNGParams, GrowingMap
from gnosys_drake.sms.value_field import bellman_residual, extract_path, goal_reward

HALF = 0.4  # the line runs from −0.4 to 0.4 m
ENDS = 0.3  # the ball is "graspable" beyond ±0.3 m


def _world_move(x, side, d):
    """The synthetic world: a push from behind the ball carries it 1.3 d; else it stays."""
    behind = (side < 0 and d > 0) or (side > 0 and d < 0)
    return float(np.clip(x + 1.3 * d, -HALF, HALF)) if behind else x


@pytest.fixture(scope="module")
def model():
    rng = np.random.default_rng(4)
    episodes = []
    for _ in range(120):
        x = rng.uniform(-HALF, HALF)
        rec = {"before": [], "after": [], "side": [], "displacement": []}
        for _ in range(10):
            side, d = int(rng.choice([-1, 1])), float(rng.uniform(-0.05, 0.05))
            x1 = _world_move(x, side, d)
            for k, v in zip(rec, (x, x1, side, d)):
                rec[k].append(v)
            x = x1
        episodes.append({k: np.array(v) for k, v in rec.items()})
    return PushingSMS.learn(episodes, np.random.default_rng(0))


def test_beta_is_17_12_for_a_known_mismatch(model):
    # β = exp(−‖S_anticip − S‖² / 2σ²), peak-normalised (docs: the 1/(√2π σ) factor would put β > 1).
    s = PUSH_SMS.sigma_beta
    assert model.beta(0.10, 0.10) == 1.0
    assert model.beta(0.10, 0.10 + s) == pytest.approx(np.exp(-0.5), rel=1e-12)
    assert model.beta(0.10 - 2 * s, 0.10) == pytest.approx(np.exp(-2.0), rel=1e-12)


def _drive_by_hand(model, x, side, d, sigma):
    """17.13's Σ_j (M_kj W_kj) x_j written out connection by connection (plus the implicit
    "no move" self-connection of weight SELF_DRIVE)."""
    g = model.map
    n = g.capacity
    act = np.where(g.active, np.exp(-((g.sensory[:, 0] - x) ** 2) / (2 * sigma**2)), 0.0)
    drive = SELF_DRIVE * act
    M = np.array([SIDE_SCALE * (1 if side > 0 else -1), d])
    strongest = 0.0
    for j in range(n):
        if not g.active[j]:
            continue
        for slot in range(g.neighbors.shape[1]):
            k = g.neighbors[j, slot]
            m = g.motor[j, slot, :2]
            if k < 0 or not np.any(m != 0):  # only connections a push traversed carry a command
                continue
            c = np.exp(-np.sum((m - M) ** 2) / (2 * PUSH_SMS.sigma_m**2)) * g.weight[j, slot] * act[j]
            drive[k] += c
            strongest = max(strongest, c)
    return np.where(g.active, drive, 0.0), strongest


@pytest.mark.parametrize("x, side, d", [(-0.2, -1, 0.04), (0.1, 1, -0.03), (0.0, -1, 0.025), (0.15, 1, 0.04)])
def test_anticipation_17_13_is_the_argmax_neighbours_s_k(model, x, side, d):
    g = model.map
    drive, strongest = _drive_by_hand(model, x, side, d, PUSH_SMS.sigma_s)
    moves = _world_move(x, side, d) != x
    assert (strongest >= CONDUCTS) == moves  # a learnt connection conducts for a push that moves the ball
    if not moves:  # nothing conducts here: the activity is looked at wider (GAP_SIGMA) first
        drive, _ = _drive_by_hand(model, x, side, d, GAP_SIGMA)
    k = int(np.argmax(np.where(g.active, drive, -np.inf)))
    got_k, s_k = model.anticipate_chapter(x, side, d, smooth=False)
    assert got_k == k and s_k == g.sensory[k, 0]
    assert model.anticipate(x, side, d, mode="argmax") == s_k
    here = model.winner(x)
    if _world_move(x, side, d) == x:  # a push that leaves the ball: the winner itself
        assert k == here
    else:  # one that moves it: a neuron a learnt connection leads to, ahead along the push
        src = np.nonzero(g.active & (np.abs(g.sensory[:, 0] - x) < 3 * PUSH_SMS.sigma_s))[0]
        assert any(k in g.neighbors[j] for j in src)
        assert np.sign(s_k - x) == np.sign(d)
        assert abs(s_k - _world_move(x, side, d)) < 0.02
    # The smoothing: the drive-weighted mean of s over the argmax and its neighbours within
    # SMOOTH_RADIUS, so it stays near that neighbour.
    near = g.active & (np.abs(g.sensory[:, 0] - s_k) <= SMOOTH_RADIUS)
    want = float(drive[near] @ g.sensory[near, 0] / drive[near].sum())
    assert model.anticipate_chapter(x, side, d)[1] == pytest.approx(want, abs=1e-12)
    assert abs(want - s_k) <= SMOOTH_RADIUS


def test_blend_command_is_17_14():
    planned, r = motor_vector(-1, 0.04), motor_vector(1, -0.02)
    for beta in (0.0, 0.2, 0.5, 0.8, 1.0):
        a = beta * planned + (1 - beta) * r
        side, d = pbv.blend_command(beta, planned, r)
        assert side == (-1 if a[0] < 0 else 1) and d == pytest.approx(a[1], abs=1e-15)
    assert pbv.blend_command(1.0, planned, r) == (-1, 0.04)  # β = 1: the plan alone
    assert pbv.blend_command(0.0, planned, r) == (1, -0.02)  # β = 0: the random part alone
    assert pbv.blend_command(0.7, None, r) == (1, pytest.approx(0.3 * -0.02))  # nothing planned


class _LineWorld:
    """The synthetic world for push_to_an_end: the ball moves as :func:`_world_move` says."""

    def __init__(self, x):
        self.x = x
        self.commands = []

    def ball_x(self):
        return self.x

    def ball_fraction(self):
        return (self.x + HALF) / (2 * HALF)

    def push(self, side, d):
        self.commands.append((side, d, self.x))
        self.x = _world_move(self.x, side, d)

        class Outcome:
            lost = False

        return Outcome()


def _graspable(x):
    return -1 if x <= -ENDS else (1 if x >= ENDS else 0)


def _replay(model, values, policy, commands, seed, beta, x):
    """17.14 written out along an episode: each command must be β·plan + (1 − β)·r, with r
    drawn as push_to_an_end draws it and β filtered as it says (17.12 per push)."""
    replica = np.random.default_rng(seed)
    direction = float(replica.choice([-1.0, 1.0]))
    replica.choice([-1, 1])  # the bout's side (drawn, unused by the blend)
    betas = []
    for side, d, seen_x in commands:
        assert seen_x == x
        r = motor_vector(int(replica.choice([-1, 1])), direction * replica.uniform(0.4, 1.0) * 0.05)
        plan = model.plan(x, values, policy)
        a = beta * motor_vector(plan.side, plan.displacement) + (1 - beta) * r
        assert side == (-1 if a[0] < 0 else 1) and d == pytest.approx(float(np.clip(a[1], -0.05, 0.05)), abs=1e-15)
        betas.append(beta)
        ant = model.anticipate(x, side, d)
        x = _world_move(x, side, d)
        b = model.beta(ant, x)
        assert b > 0.5  # no contradiction in this world
        beta = (1 - pbv.BETA_RECOVERY) * beta + pbv.BETA_RECOVERY * b
    return betas


def test_blend_in_the_loop_shares_plan_and_random_part_by_beta(model):
    reward = np.where(model.active & (model.sensory < -ENDS), 50.0, 0.0)  # the −x end is the goal
    values = model.value_field(reward)
    policy = model.planned_commands(values)
    # β ≈ 1 all along (the world moves as anticipated): the commands are the plan's but for a
    # random part of weight 1 − β.
    world = _LineWorld(0.05)
    ep = pbv.push_to_an_end(world, model, reward, _graspable, np.random.default_rng(1), exploration="blend")
    assert ep.end == -1 and ep.explorations == 0 and ep.contradictions == 0
    betas = _replay(model, values, policy, world.commands, 1, 1.0, 0.05)
    assert min(betas) > 0.95
    # Starting at β = 0 (explore_first): the first command is the random part r alone, the next
    # ones β·plan + (1 − β)·r with β climbing by beta_recovery of the way per agreeing push.
    world = _LineWorld(0.05)
    ep = pbv.push_to_an_end(
        world, model, reward, _graspable, np.random.default_rng(7), exploration="blend", explore_first=True
    )
    betas = _replay(model, values, policy, world.commands, 7, 0.0, 0.05)
    rec = pbv.BETA_RECOVERY
    assert betas[:3] == pytest.approx([0.0, rec, 1 - (1 - rec) ** 2], abs=0.01)
    assert ep.explorations == sum(1 - b > pbv.RANDOM_SHARE for b in betas) >= 2 and ep.end != 0


def test_bout_and_blend_are_named_options(model):
    with pytest.raises(ValueError, match="exploration"):
        pbv.push_to_an_end(_LineWorld(0.0), model, np.zeros(model.map.capacity), _graspable, None, exploration="x")
    with pytest.raises(ValueError, match="anticipation"):
        PushingSMS(model.map, anticipation="softmax")


@pytest.fixture(scope="module")
def walk_map():
    """A traversal map of a random walk (moves ≤ 5 cm) in the unit square."""
    rng = np.random.default_rng(11)
    T = 30_000
    M = rng.uniform(-0.05, 0.05, (T, 2))
    S = np.empty((T, 2))
    p = np.array([0.5, 0.5])
    for t in range(T):
        S[t] = p
        p = np.clip(p + M[t], 0.0, 1.0)
        M[t] = p - S[t]
    g = GrowingMap(2, 2, 512, GNGParams(max_nodes=250, lam=50, max_age=50, edge_rule="traversal"))
    return g.fit(S, M)


def test_spatial_value_field_over_the_learnt_weights(walk_map):
    from gnosys_drake.skills.spatial_map import SpatialMap

    g = walk_map
    learnt = SpatialMap(g, None, weights="learnt")
    length = SpatialMap(g, None, weights="length")
    valid = g.neighbors >= 0
    np.testing.assert_array_equal(learnt.graph().weights[valid], g.weight[valid])
    assert np.all(g.weight[valid] == 1.0)  # a learnt connection's W
    goal = [0.9, 0.1]
    R = goal_reward(g.sensory, g.active, goal, learnt.sigma_r)
    v = learnt.value_field(goal)
    assert bellman_residual(v, R, g.neighbors, g.weight, learnt.gamma) < 1e-12  # 17.20 with the learnt W
    assert bellman_residual(length.value_field(goal), R, g.neighbors, g.weight, learnt.gamma) > 1e-3
    # Over the learnt W the value counts connections: the greedy climb takes no more of them.
    motor = g.motor[:, :, :2]
    for start in ([0.1, 0.9], [0.2, 0.5], [0.7, 0.8]):
        i = g.winner(start)
        hops_learnt = len(extract_path(v, g.neighbors, learnt.graph().weights, motor, i)[0])
        hops_length = len(extract_path(length.value_field(goal), g.neighbors, length.graph().weights, motor, i)[0])
        assert hops_learnt <= hops_length
    with pytest.raises(ValueError, match="weights"):
        SpatialMap(g, None, weights="hops")
