"""Issue 5 (c, d): the chapter's three trap cases (EQUATIONS.md §6), and a held-out grid of
single-trap configurations after the (at most eight) trap experiences."""

import numpy as np
import pytest

from gnosys_drake.benchmarks import push as bench
from gnosys_drake.learning.pushing import BUDGETS
from gnosys_drake.world.examples import scenario_path
from gnosys_drake.world.scenario import load_scenario


@pytest.fixture(scope="module")
def su(learnt_memory):
    return bench.setup(learnt_memory)


def _case(name):
    sc = load_scenario(scenario_path(f"{name}.yaml"))
    return (
        sc,
        sc.traps[0].at,
        float(sc.table.groove_fraction(next(o for o in sc.objects if o.name == bench.BALL).pose[0])),
    )


def _episode(su, name, with_experiences, seed=0):
    from gnosys_drake.diagram import build_diagram
    from gnosys_drake.skills.push import GroovePusher

    sc, trap, ball = _case(name)
    pusher = GroovePusher(build_diagram(sc, "physical"), bench.STICK, bench.BALL)
    pusher.take_stick()
    return bench.trap_episode(su, pusher, trap, ball, seed=seed, with_experiences=with_experiences), trap, ball


def test_at_most_eight_experiences(learnt_memory, su):
    assert BUDGETS["small"].trap_configs == 8 and len(su.training) == 8
    assert 1 <= su.pushing.experiences.count <= 8


def test_case_1_default_meets_the_trap_then_pushes_left(su):
    # The default field alone pushes right, into the trap: a contradiction, then exploration.
    ep, trap, ball = _episode(su, "trap_case_1", with_experiences=False)
    print("case 1 default:", ep.first_direction, ep.contradictions, ep.explorations, ep.lost, ep.end)
    assert ep.first_direction == 1 and ep.contradictions >= 1
    assert ep.lost or ep.explorations > 0
    # What is learnt: push left.
    assert bench.first_push(su, trap, ball) == -1
    ep, _, _ = _episode(su, "trap_case_1", with_experiences=True)
    print("case 1 learnt:", ep.first_direction, ep.contradictions, ep.explorations, ep.lost, ep.end)
    assert ep.first_direction == -1 and not ep.lost and ep.end == -1 and ep.contradictions == 0


def test_case_2_pushed_left_without_exploration(su):
    ep, trap, ball = _episode(su, "trap_case_2", with_experiences=True)
    print("case 2:", ep.first_direction, ep.contradictions, ep.explorations, ep.lost, ep.end)
    assert ep.first_direction == -1 and ep.end == -1 and not ep.lost
    assert ep.explorations == 0 and ep.contradictions == 0


def test_case_3_pushed_right(su):
    ep, trap, ball = _episode(su, "trap_case_3", with_experiences=True)
    print("case 3:", ep.first_direction, ep.contradictions, ep.explorations, ep.lost, ep.end)
    assert ep.first_direction == 1 and ep.end == 1 and not ep.lost


@pytest.fixture(scope="module")
def grid(su):
    g = bench.trap_grid(su)  # held out from the placements the memory trained on (its run record)
    train = np.array([t for t, _ in su.training])
    assert len(g) >= 24
    lo, hi = su.scenario.table.groove_x_range
    assert np.min(np.abs(np.subtract.outer(train, [t for t, _ in g]))) * (hi - lo) >= 0.02
    return g


def test_held_out_grid_first_push_away_from_the_trap(su, grid):
    correct = np.array([bench.first_push(su, t, b) == np.sign(b - t) for t, b in grid])
    wrong = [c for c, ok in zip(grid, correct) if not ok]
    print(f"first push away from the trap: {correct.mean():.3f} of {len(grid)}; wrong: {wrong}")
    assert correct.mean() >= 0.95
    mental = [bench.trap_episode(su, bench.mental_trap_pusher(su, t), t, b) for t, b in grid]
    lost = [c for c, e in zip(grid, mental) if e.lost or e.end == 0]
    print(f"mental: ball lost or no end in {lost}")
    # Every configuration of the grid has a way (the end away from the trap): no ball is lost.
    assert not lost


def test_the_grid_holds_the_traps_whose_hole_reaches_out_of_the_graspable_zone(su):
    """The rule counts the trap's whole hole (10 cm) and the graspable edge the robot uses: traps
    at 0.25 and 0.75 are met (the ball vanishes before it is graspable), 0.20 and 0.80 are not."""
    from gnosys_drake.learning.pushing import TRAP_LENGTH, meetable

    assert TRAP_LENGTH == pytest.approx(0.10)
    table, limits = su.scenario.table, su.get.reach_limits
    assert meetable(table, limits, 0.75, 0.65) and meetable(table, limits, 0.25, 0.35)
    assert not meetable(table, limits, 0.80, 0.70) and not meetable(table, limits, 0.20, 0.30)
    # The rule agrees with the mental world: pushed straight toward a meetable hole, the ball
    # vanishes before it is graspable; toward a hole left out, it is graspable first.
    for trap, ball, met in ((0.75, 0.65, True), (0.25, 0.35, True), (0.80, 0.70, False), (0.20, 0.30, False)):
        pusher = bench.mental_trap_pusher(su, trap)
        pusher.place_ball(ball)
        side = int(np.sign(trap - ball))
        for _ in range(40):
            if pusher.lost or su.get.graspable(pusher.ball_x()):
                break
            pusher.push(-side, side * 0.02)
        assert pusher.lost == met, (trap, ball)


def test_the_loss_a_trap_causes_is_recalled_at_a_trap_far_from_every_experience(su):
    """17.22 weighs an experience by the nearness of its trap; where a trap makes the ball vanish
    is recalled at any trap (``TrapExperiences.capture_penalty``): the value field is absorbing
    there, and the plan never pushes the ball across it."""
    from gnosys_drake.learning.pushing import TrapExperiences
    from gnosys_drake.skills.pushing_model import LOST_BELOW

    ex = su.pushing.experiences
    assert ex.count >= 1 and ex.places is not None
    assert not TrapExperiences.for_model(su.model, su.scenario.table).capture_penalty(0.5).any()  # nothing met yet
    # The trap farthest from every experience, with balls 0.08 either side out of the hand's reach.
    far = max(np.arange(0.38, 0.621, 0.01), key=lambda t: np.min(np.abs(ex.traps[: ex.count] - t)))
    assert ex.relevance(far).max() < 0.05 * ex.relevance(ex.traps[0]).max()  # no experience speaks for it
    hw = ex.capture_halfwidth()
    x = su.scenario.table.groove_x(far)
    near = su.model.active & (np.abs(su.model.sensory - x) <= hw)
    assert near.any()
    reward = su.pushing.reward([far])
    assert np.all(reward[near] < -LOST_BELOW)
    assert np.all(su.pushing.experiences.reward(su.pushing.default_reward, [far], recall=False)[near] > -LOST_BELOW)
    values = su.model.value_field(reward)
    assert np.allclose(values[near], reward[near])  # absorbing: a lost ball goes nowhere
    for ball in (far - 0.08, far + 0.08):
        ep = bench.trap_episode(su, bench.mental_trap_pusher(su, far), far, ball)
        assert not ep.lost and ep.end != 0 and ep.first_direction == np.sign(ball - far), (far, ball)
    # What is recalled is kept with the memory.
    again = TrapExperiences.from_arrays(ex.to_arrays())
    assert np.array_equal(again.capture_penalty(far), ex.capture_penalty(far))


def test_traps_left_out_of_the_grid_cannot_be_met(su):
    """The grid leaves out holes wholly inside a graspable zone: pushed toward them, the ball
    is graspable before it gets there, so it is never lost (this is why they are left out)."""
    left_out = bench.unmeetable_grid(su)
    assert left_out, "the grid's rule leaves some out on this table (traps at 0.20 and 0.80)"
    assert {t for t, _ in left_out} <= {0.2, 0.8}
    eps = [bench.trap_episode(su, bench.mental_trap_pusher(su, t), t, b) for t, b in left_out]
    print("left out:", [(c, e.first_direction, e.end, e.lost) for c, e in zip(left_out, eps)])
    assert all(not e.lost and e.end != 0 for e in eps)


def test_held_out_grid_physical_no_loss_no_exploration(su, grid):
    subset = grid[:: max(1, len(grid) // 6)][:6]
    eps = [
        bench.trap_episode(su, bench.physical_pusher(su.scenario, [t]), t, b, seed=k) for k, (t, b) in enumerate(subset)
    ]
    print("physical grid:", [(c, e.first_direction, e.end, e.lost, e.explorations) for c, e in zip(subset, eps)])
    ok = np.array([not e.lost and e.end != 0 and e.explorations == 0 and e.contradictions == 0 for e in eps])
    assert ok.mean() >= 0.95
