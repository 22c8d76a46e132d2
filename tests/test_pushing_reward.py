"""Issue 5 (b): after reward learning (no traps), value-field pushing from random starts brings
the ball to a graspable end, the cheaper (nearer) one — in the mental world on 120 starts, and
physically on 10."""

import numpy as np
import pytest

from gnosys_drake.benchmarks import push as bench


@pytest.fixture(scope="module")
def su(learnt_memory):
    return bench.setup(learnt_memory)


def _rates(su, trials):
    reached = np.array([t["end"] != 0 and not t["lost"] for t in trials])
    clear = bench.clear_ends(su, trials)
    cheaper = np.array([t["end"] == t["cheaper"] for t in trials])
    return reached, cheaper, clear


def test_default_reward_prefers_both_ends(su):
    r, x = su.pushing.default_reward, su.model.sensory
    lo, hi = su.get.reach_limits
    assert r[su.model.active & (x < lo)].max() > 0 and r[su.model.active & (x > hi)].max() > 0


def test_mental_pushes_reach_the_cheaper_end(su):
    starts = bench.random_starts(su, 120, seed=7)
    trials = bench.end_trials(su, starts, lambda: bench.MentalPusher(su.model, su.scenario.with_traps([])))
    reached, cheaper, clear = _rates(su, trials)
    print(f"mental: reached {reached.mean():.3f}, cheaper end {cheaper[clear & reached].mean():.3f}")
    assert reached.mean() >= 0.98
    assert cheaper[clear].mean() >= 0.98


def test_physical_pushes_reach_the_cheaper_end(su):
    pusher = bench.physical_pusher(su.scenario)
    trials = bench.end_trials(su, bench.random_starts(su, 10, seed=8), lambda: pusher, seed=1)
    reached, cheaper, clear = _rates(su, trials)
    print("physical:", [(round(t["x0"], 3), t["end"], t["pushes"], t["explorations"]) for t in trials])
    assert reached.all()
    assert cheaper[clear].all()
