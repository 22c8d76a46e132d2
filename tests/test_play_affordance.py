"""Play learns from what is perceivable (issue 14, item 2): the features the robot perceives of an
object, the play worlds' seeded distribution, and the rule learnt from trials (robot/affordance.py),
kept in and read back from a saved memory. The physical play and Betty's hook are in
test_tool_paradigms.py."""

from dataclasses import replace

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw

from gnosys_drake.learning.phases import learning_scenario
from gnosys_drake.learning.play import LENGTHS, PALETTE, PlayWorld, draw_play_world, play_room
from gnosys_drake.robot.affordance import ACTING, JoinAffordance
from gnosys_drake.robot.memory import Memory
from gnosys_drake.robot.perceived import features, perceive
from gnosys_drake.world.scenario import ObjectSpec


def _stick(name, color="blue", length=0.30, magnetic=False):
    return ObjectSpec(name, "stick", "table", (0.0, -0.48, 0.0), color=color, length=length, magnetic=magnetic)


def test_perception_does_not_see_magnetism():
    magnetic, plain = _stick("a", magnetic=True), _stick("b", magnetic=False)
    assert features(magnetic) == features(plain)
    assert features(plain) == {"shape=stick", "color=blue", "length=0.30", "thickness=0.020"}
    assert not any("magnetic" in f for f in features(magnetic))
    assert features(_stick("c", length=0.25)) - features(plain) == {"length=0.25"}


def test_perception_says_where_a_stick_ends_are():
    X = RigidTransform(RollPitchYaw(0.0, 0.0, np.pi / 2), [0.1, -0.4, 0.41])
    seen = perceive(_stick("a", length=0.30), X)
    np.testing.assert_allclose(seen.ends, [[0.1, -0.55, 0.41], [0.1, -0.25, 0.41]], atol=1e-12)
    assert perceive(_stick("a")).ends is None, "no pose, no ends"
    ball = ObjectSpec("ball", "ball", "groove", (0.0, 0.0, 0.0), radius=0.025)
    assert features(ball) == {"shape=ball", "color=green", "radius=0.03"} and perceive(ball, X).ends is None


def test_play_worlds_are_seeded_and_vary_what_a_sound_experiment_needs():
    worlds = [draw_play_world(np.random.default_rng((seed, 3))) for seed in range(200)]
    assert draw_play_world(np.random.default_rng((7, 3))) == worlds[7]
    for w in worlds:
        # Two magnetic sticks side by side, of one colour; the plain one at an end of the row.
        assert w.magnetic in ((False, True, True), (True, True, False))
        mags = [c for c, m in zip(w.colors, w.magnetic) if m]
        assert mags[0] == mags[1] and set(w.lengths) <= set(LENGTHS)
    magnetic_colour = {next(c for c, m in zip(w.colors, w.magnetic) if m) for w in worlds}
    assert magnetic_colour == set(PALETTE), "the magnetic sticks' colour varies over worlds"
    same = np.mean([len(set(w.colors)) == 1 for w in worlds])
    assert 0.2 < same < 0.5, f"the plain stick shares their colour in about a third of worlds ({same:.2f})"
    shared_length = np.mean([len({x for x, m in zip(w.lengths, w.magnetic) if m}) == 1 for w in worlds])
    assert 0.2 < shared_length < 0.5, "the magnetic pair's lengths sometimes agree, sometimes not"
    room = play_room(learning_scenario(), worlds[0])
    assert [s.name for s in room.objects] == ["stick_1", "stick_2", "stick_3"] and room.goal is None


def test_the_rule_needs_a_join_and_a_failure_and_is_refuted_by_a_contradiction():
    blue_a, blue_b, red = _stick("a", "blue"), _stick("b", "blue", 0.25), _stick("r", "red")
    aff = JoinAffordance()
    aff.add(blue_a, blue_b, True)
    assert aff.rule() == [], "only a join seen: nothing tells which feature matters"
    aff.add(red, blue_a, False)
    # Colour survives; shape and thickness were shared by the failing pair; length=0.30 was not
    # shared by the joining one.
    assert aff.rule() == ["color=blue"]
    assert aff.expects_join(_stick("c", "blue", 0.35), _stick("d", "blue", 0.30))
    assert not aff.expects_join(_stick("c", "red"), _stick("d", "red"))
    ev = dict(zip(aff.feature_names(), aff.evidence()))
    assert ev["color=blue"].tolist() == [[1, 1], [1, 0], [0, 0]]
    assert ev["shape=stick"].tolist() == [[2, 1], [0, 0], [0, 0]]
    # Two plain blue sticks that do not join contradict it: the rule empties.
    aff.add(_stick("e", "blue"), _stick("f", "blue"), False, ACTING)
    assert aff.rule() == [] and aff.contradicted() == 1
    assert not aff.expects_join(blue_a, blue_b)


def test_features_the_trials_cannot_tell_apart_are_required_together():
    aff = JoinAffordance()
    aff.add(_stick("a", "green", 0.25), _stick("b", "green", 0.25), True)
    aff.add(_stick("c", "yellow", 0.35), _stick("a", "green", 0.25), False)
    assert aff.rule() == ["color=green", "length=0.25"]
    assert aff.expects_join(_stick("x", "green", 0.25), _stick("y", "green", 0.25))
    assert not aff.expects_join(_stick("x", "green", 0.30), _stick("y", "green", 0.30))


def test_the_affordance_is_kept_in_a_saved_memory(tmp_path):
    aff = JoinAffordance()
    aff.add(_stick("a", "blue"), _stick("b", "blue"), True)
    aff.add(_stick("r", "red"), _stick("a", "blue"), False)
    memory = Memory()
    memory.put("affordances", *aff.section(), 0)
    memory.save(tmp_path)
    loaded = JoinAffordance.from_memory(Memory.load(tmp_path))
    assert loaded.trials == aff.trials and loaded.rule() == ["color=blue"]
    section = Memory.load(tmp_path).get("affordances")
    assert section.arrays["held"].dtype == np.int8 and section.arrays["held"].shape == (2, 5)
    assert section.params["evidence"]["color=blue"] == {"both": [1, 1], "one": [1, 0], "neither": [0, 0]}
    assert not JoinAffordance.from_memory(Memory()).has_evidence, "never played: nothing known"


def test_a_play_world_names_what_each_stick_is():
    w = PlayWorld(("red", "blue", "blue"), (0.30, 0.30, 0.25), (False, True, True))
    assert w.describe() == "plain red 0.30 m, magnetic blue 0.30 m, magnetic blue 0.25 m"
    room = play_room(learning_scenario(), w)
    assert [s.magnetic for s in room.objects] == [False, True, True]
    assert [s.pose[0] for s in room.objects] == pytest.approx([-0.5, 0.0, 0.5])
    with pytest.raises(Exception, match="stick_1"):
        play_room(learning_scenario(), replace(w, lengths=(5.0, 0.30, 0.30)))
