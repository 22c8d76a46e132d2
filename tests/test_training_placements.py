"""Issue 14 item 5: the traps the pushing phase trains on are drawn from the memory's seed and
kept apart from every evaluation placement (an exclusion band of 2 cm about each trap of the
example scenarios and of the held-out grid; the generator's traps stay out of the training
intervals), and the memory records where it trained.

The evaluation's trap places are read here from the scenario files and the grid directly, not
from the learning's own list of them, so a learning that forgot one would fail."""

import os
from pathlib import Path

import numpy as np
import pytest
import yaml

from gnosys_drake.benchmarks import push as bench
from gnosys_drake.learning.phases import TRAP_STREAM, learning_scenario
from gnosys_drake.learning.pushing import (
    BUDGETS,
    draw_trap_placements,
    end_stands,
    hand_reach_limits,
    meetable,
    training_trap_intervals,
)
from gnosys_drake.world.examples import examples_dir

BAND = 0.02  # m
GRID_TRAPS = np.arange(0.20, 0.801, 0.05)  # benchmarks/push.py: the held-out grid's traps


@pytest.fixture(scope="module")
def table_and_limits():
    sc = learning_scenario()
    return sc.table, hand_reach_limits(sc, end_stands(sc))


def _example_traps() -> list[float]:
    places = []
    for path in sorted(Path(examples_dir()).glob("*.yaml")):
        places += [float(t["at"]) for t in (yaml.safe_load(path.read_text()).get("traps") or [])]
    return places


def _evaluation_places() -> np.ndarray:
    return np.concatenate([GRID_TRAPS, _example_traps()])


def _distances_m(table, placements) -> np.ndarray:
    length = table.groove_x_range[1] - table.groove_x_range[0]
    traps = np.array([t for t, _ in placements])
    return length * np.abs(np.subtract.outer(traps, _evaluation_places()))


def _assert_apart_and_by_the_rule(table, limits, placements):
    assert len(placements) == BUDGETS["small"].trap_configs
    d = _distances_m(table, placements)
    assert d.min() >= BAND, f"a training trap {100 * d.min():.2f} cm from an evaluation trap"
    lo, hi = (float(table.groove_fraction(x)) for x in limits)
    middle = float(table.groove_fraction(table.center[0]))
    for trap, ball in placements:
        side = int(np.sign(trap - ball))
        # between the ball and the end the default plan pushes toward (the ball's side of the middle)
        assert side * (ball - middle) > 0, (trap, ball)
        assert lo < ball < hi  # out of the hand's reach from both ends
        assert meetable(table, limits, trap, ball)  # the hole at least partly before the graspable zone
    sides = [np.sign(t - b) for t, b in placements]
    assert sides.count(1) >= 3 and sides.count(-1) >= 3


def test_example_traps_are_read():
    # trap_case_1 and the playground's trap used to be training traps; they must be among those kept away from
    assert {0.733, 0.72, 0.55, 0.207} <= set(_example_traps())


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_placements_of_seeds_0_1_2_are_apart_from_every_evaluation_trap(table_and_limits, seed):
    """What ``learn_memory(seed=...)`` draws (its TRAP_STREAM; the memory of seed 0 is checked to
    record exactly this below)."""
    table, limits = table_and_limits
    placements = draw_trap_placements(
        np.random.default_rng((seed, TRAP_STREAM)), table, limits, BUDGETS["small"].trap_configs
    )
    _assert_apart_and_by_the_rule(table, limits, placements)


def test_seeds_draw_different_placements(table_and_limits):
    table, limits = table_and_limits
    draws = [tuple(draw_trap_placements(np.random.default_rng((s, TRAP_STREAM)), table, limits, 8)) for s in range(3)]
    assert len(set(draws)) == 3


def test_many_seeds_keep_the_band(table_and_limits):
    table, limits = table_and_limits
    for seed in range(50):
        placements = draw_trap_placements(np.random.default_rng((seed, TRAP_STREAM)), table, limits, 8)
        assert _distances_m(table, placements).min() >= BAND


def test_a_band_about_a_place_is_cut_out_of_the_intervals(table_and_limits):
    table, limits = table_and_limits
    length = table.groove_x_range[1] - table.groove_x_range[0]
    whole = training_trap_intervals(table, limits, 1, avoid=[])
    assert len(whole) == 1
    a, b = whole[0]
    cut = training_trap_intervals(table, limits, 1, avoid=[(a + b) / 2])
    assert len(cut) == 2
    assert cut[1][0] - cut[0][1] == pytest.approx(2 * BAND / length)


def test_the_memory_records_the_placements_it_learnt_on(learnt_memory, table_and_limits):
    table, limits = table_and_limits
    recorded = bench.training_placements(learnt_memory)
    seed = learnt_memory.get("run").seed
    drawn = draw_trap_placements(np.random.default_rng((seed, TRAP_STREAM)), table, limits, len(recorded))
    assert np.allclose(recorded, drawn)
    _assert_apart_and_by_the_rule(table, limits, recorded)
    learnt = np.asarray(learnt_memory.get("run").arrays["trap_learnt"])
    assert learnt.sum() == learnt_memory.get("trap_experiences").arrays["count"][0]


def _seed_memories():
    """``GNOSYS_TEST_SEED_MEMORIES=DIR0,DIR1,DIR2``: memories learnt with other seeds, checked too
    (while developing; the test memory of seed 0 is always checked above)."""
    spec = os.environ.get("GNOSYS_TEST_SEED_MEMORIES")
    return [Path(p) for p in spec.split(",")] if spec else []


@pytest.mark.parametrize("folder", _seed_memories(), ids=str)
def test_learnt_memories_of_other_seeds_trained_apart(folder, table_and_limits):
    from gnosys_drake.robot.memory import Memory

    table, limits = table_and_limits
    _assert_apart_and_by_the_rule(table, limits, bench.training_placements(Memory.load(folder)))


def test_generated_traps_stay_out_of_the_training_intervals():
    from gnosys_drake.generate import FAMILIES, training_trap_intervals

    intervals = training_trap_intervals()
    assert len(intervals) >= 4
    seen = 0
    for name in ("groove_ball", "two_traps", "no_long_stick"):
        rng = np.random.default_rng(0)
        for _ in range(200):
            for trap in FAMILIES[name].draw(rng).get("traps", []):
                seen += 1
                assert not any(a <= trap["at"] <= b for a, b in intervals), (name, trap)
    assert seen > 300
