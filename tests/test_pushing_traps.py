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
    lost = np.mean([e.lost or e.end == 0 for e in mental])
    print(f"mental: ball lost or no end {lost:.3f}")
    assert lost <= 0.05


def test_traps_left_out_of_the_grid_cannot_be_met(su):
    """The grid leaves out holes wholly inside a graspable zone: pushed toward them, the ball
    is graspable before it gets there, so it is never lost (this is why they are left out)."""
    left_out = bench.unmeetable_grid(su)
    assert left_out, "the grid's rule leaves some out on this table (traps at 0.20 and 0.80)"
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
