"""Issue 5 (a): the pushing SMS anticipates held-out physical pushes; learning is deterministic."""

import numpy as np
import pytest

from gnosys_drake.benchmarks import push as bench


@pytest.fixture(scope="module")
def su(learnt_memory):
    return bench.setup(learnt_memory)


def test_anticipates_held_out_physical_pushes(su):
    # A fresh physical exploration with a seed the learning never used: 8 episodes × 10 pushes.
    # Measured with the small-budget memory (seed 0): median 0.00 cm over all (the pushes from
    # the wrong side or away from the ball anticipate "no move" exactly), 0.46 cm over the pushes
    # that moved the ball, 90th percentile 0.79 cm.
    episodes = bench.held_out_pushes(su.scenario, episodes=8, pushes=10)
    stats = bench.anticipation_stats(su.model, episodes)
    print("anticipation", stats)
    assert stats["pushes"] >= 60 and stats["moved_pushes"] >= 15
    assert stats["median_cm"] < 1.0
    # Over the pushes that moved the ball (the harder part: all-pushes' median is carried by the
    # exact "no move" half, this is not).
    assert stats["moved_median_cm"] < 1.0
    assert stats["p90_cm"] < 1.5


def test_same_seed_same_pushing_map(su):
    """Two short explorations with one seed give the same pushes, and the same map."""
    from gnosys_drake.learning.pushing import explore_pushing
    from gnosys_drake.skills.pushing_model import PushingSMS

    runs = []
    for _ in range(2):
        pusher = bench.physical_pusher(su.scenario)
        episodes = explore_pushing(pusher, np.random.default_rng(5), episodes=3, pushes=4)
        runs.append((episodes, PushingSMS.learn(episodes, np.random.default_rng(5)).to_arrays()))
    (e1, m1), (e2, m2) = runs
    for a, b in zip(e1, e2):
        for k in a:
            np.testing.assert_array_equal(a[k], b[k])
    assert m1.keys() == m2.keys()
    for k in m1:
        np.testing.assert_array_equal(m1[k], m2[k])


def test_exploration_does_not_depend_on_the_number_of_workers(su):
    """Each episode is seeded from its own SeedSequence child and starts from the world's initial
    state, so two worker processes give exactly the serial pushes."""
    from gnosys_drake.learning.pushing import explore_pushing

    pusher = bench.physical_pusher(su.scenario)
    serial = explore_pushing(pusher, np.random.default_rng(9), episodes=4, pushes=2)
    parallel = explore_pushing(pusher, np.random.default_rng(9), episodes=4, pushes=2, workers=2)
    assert len(serial) == len(parallel) == 4
    for a, b in zip(serial, parallel):
        for k in a:
            np.testing.assert_array_equal(a[k], b[k])


def test_memory_round_trip(learnt_memory, tmp_path):
    from gnosys_drake.learning.pushing import PushingMemory
    from gnosys_drake.robot.memory import Memory

    learnt_memory.save(tmp_path)
    a, b = PushingMemory.from_memory(learnt_memory), PushingMemory.from_memory(Memory.load(tmp_path))
    np.testing.assert_array_equal(a.default_reward, b.default_reward)
    np.testing.assert_array_equal(a.model.map.sensory, b.model.map.sensory)
    assert a.experiences.count == b.experiences.count >= 1
