"""Betty's hook (issues 6 and 14): the coupling affordance found in play from what the robot
perceives, and two sticks joined into one long tool physically.

Play runs in the physical world (the Drake simulation): the robot grips a stick, brings its end
to another's and watches whether the other comes along; it learns which perceived feature
predicts joining (never the ``magnetic`` flag, which it cannot see). A memory whose play saw blue
magnetic sticks beside a plain red one plans to join two blue sticks and not two red ones; two
plain blue sticks, which it expects to join, refuse in the physical world, and the robot learns
from that and replans without the join. The memory learnt by ``learn_memory`` (seed 0) solves
Betty's hook physically with sticks that look like those its play found join. A memory without
the play section knows nothing of joining: the goal is impossible.
"""

from dataclasses import replace

import numpy as np
import pytest

from gnosys_drake.learning.phases import learning_scenario
from gnosys_drake.learning.play import PlayWorld, informative, play, play_room
from gnosys_drake.mind.solve import solve
from gnosys_drake.robot.affordance import JoinAffordance
from gnosys_drake.robot.memory import Memory
from gnosys_drake.world.examples import sticks_dressed_as
from gnosys_drake.world.scenario import load_scenario

PENETRATION_BOUND_MM = 2.0  # issue 13 item 3: no object deeper into the table, groove or floor

# Play saw two blue magnetic sticks and a plain red one, all 0.30 m: only colour can tell.
BLUE_WORLD = PlayWorld(("red", "blue", "blue"), (0.30, 0.30, 0.30), (False, True, True))


@pytest.fixture(scope="module")
def played():
    return play(learning_scenario(), np.random.default_rng(0), world=BLUE_WORLD)


def _with_affordances(memory, arrays=None, params=None):
    """``memory``'s sections with its ``affordances`` replaced (none: removed)."""
    copy = Memory()
    copy.sections = {k: v for k, v in memory.sections.items() if k != "affordances"}
    if arrays is not None:
        copy.put("affordances", arrays, params)
    return copy


@pytest.fixture(scope="module")
def blue_memory(learnt_memory, played):
    return _with_affordances(learnt_memory, *played.section())


def _betty(repo_root, color=None, magnetic=True, look=None):
    """``magnetic_sticks.yaml`` with its sticks recoloured (``color``), made plain (``magnetic``
    False), or looking like ``look`` (features such as ``color=green``, ``length=0.30``)."""
    s = load_scenario(repo_root / "scenarios" / "magnetic_sticks.yaml")
    changes = {"magnetic": magnetic}
    if color is not None:
        changes["color"] = color
    return sticks_dressed_as(
        s.with_objects([replace(o, **changes) if o.type == "stick" else o for o in s.objects]), look or ()
    )


def test_play_finds_which_perceived_feature_predicts_joining(played):
    room = play_room(learning_scenario(), BLUE_WORLD)
    for t in played.trials:
        print(
            f"{t.held} to {t.other}: ends {1000 * t.miss:.1f} mm apart, other rose {100 * t.other_rise:.1f} cm, "
            f"relative pose changed {1000 * t.relative_change:.1f} mm: {'joined' if t.joined else 'not joined'}"
        )
        if informative(t):
            # The world's truth: only magnetic ends hold together; play saw exactly that.
            assert t.joined == (room.object(t.held).magnetic and room.object(t.other).magnetic)
    print(f"play: {len(played.trials)} trials in {played.seconds:.1f} s wall")
    assert played.joins == ["color=blue"], "blue, not length, shape or thickness, predicts joining"
    arrays, params = played.section()
    ev = params["evidence"]
    assert ev["color=blue"]["both"][0] >= 1 and ev["color=blue"]["both"][1] == ev["color=blue"]["both"][0]
    assert ev["color=blue"]["one"][0] >= 1 and ev["color=blue"]["one"][1] == 0, "no blue–red pair joined"
    assert ev["length=0.30"]["both"][1] < ev["length=0.30"]["both"][0], "a pair of 0.30 m sticks did not join"
    assert not any("magnetic" in f for f in params["features"]), "magnetism is not perceived"
    assert params["trials"] == len(played.trials) == arrays["play_joined"].size
    assert params["informative_trials"] == arrays["joined"].size == sum(informative(t) for t in played.trials)
    assert params["world"] == BLUE_WORLD.describe()


def test_a_memory_that_saw_blue_sticks_join_plans_to_join_blue_ones_and_not_red_ones(repo_root, blue_memory):
    blue = solve(_betty(repo_root, color="blue"), blue_memory, imagine_only=True)
    assert blue["outcome"] == "success", blue["reason"]
    couple = [s for s in blue["plan"] if s["skill"] == "couple"]
    assert len(couple) == 1 and couple[0]["object"] == "red_stick_a" and couple[0]["with"] == "red_stick_b"
    assert couple[0]["length"] == pytest.approx(0.60)
    red = solve(_betty(repo_root, color="red"), blue_memory, imagine_only=True)
    assert red["outcome"] == "impossible" and red["plan"] == []
    assert "it found that objects join when both have color=blue" in red["reason"], red["reason"]


def test_a_world_that_breaks_the_rule_contradicts_it_and_is_learnt_from(repo_root, blue_memory):
    """Two plain blue sticks: imagined to join (they look like the ones that did), refused by the
    physical world; the robot keeps the failure as evidence and replans without the join."""
    report = solve(_betty(repo_root, color="blue", magnetic=False), blue_memory)
    print(report["reason"], report["physical"])
    assert [s["skill"] for s in report["plan"]][:3] == ["move", "grasp", "couple"], "the join was planned"
    assert report["outcome"] == "failed"
    assert report["physical"]["failed_attempts"] == 1 and report["physical"]["contradictions"] >= 1
    said = report["physical"]["failures"][0]
    assert "did not join" in said and "learns that such sticks need not join" in said, said
    assert "since the world refused a join it had planned" in report["reason"], report["reason"]
    # Imagined beside real: the couple step imagined a joined tool in the hand; the world left
    # the other stick behind, and the step carries the failure.
    couple = next(s for s in report["steps"] if s["skill"] == "couple")
    assert couple["failed"] == said and couple["attempt"] == 0
    assert couple["imagined"]["held"].startswith(couple["object"] + "+")
    assert not couple["difference"]["held_as_imagined"]
    # The caller's memory is not changed: what the robot learnt lived in this solve.
    assert JoinAffordance.from_memory(blue_memory).rule() == ["color=blue"]


def _without_affordances(memory, joins=None):
    return _with_affordances(memory, None if joins is None else {"joined": np.zeros(0, np.int8)}, {"joins": joins})


def test_without_play_the_magnetic_sticks_do_not_join_in_imagination(repo_root, learnt_memory):
    scenario = load_scenario(repo_root / "scenarios" / "magnetic_sticks.yaml")
    for memory, says in (
        (_without_affordances(learnt_memory), "has not found that they join"),
        (_without_affordances(learnt_memory, joins=[]), "nothing it found in play says they join"),
    ):
        report = solve(scenario, memory)  # not imagine-only: it may act
        assert report["outcome"] == "impossible"
        assert says in report["reason"] and "end to end would be long enough (0.60 m)" in report["reason"], report[
            "reason"
        ]
        assert report["physical"]["actions"] == 0 and report["plan"] == []


def test_the_learnt_memory_joins_sticks_as_its_play_found(repo_root, learnt_memory):
    """The shipped example (red 0.30 m sticks) is planned with a couple exactly when the memory's
    rule covers them; sticks looking as the rule says always are."""
    rule = JoinAffordance.from_memory(learnt_memory).rule()
    params = learnt_memory.get("affordances").params
    print(f"play world: {params.get('world')}; rule: {rule}")
    assert rule, "seed 0's play world lets a perceived feature tell which sticks join"
    example = solve(load_scenario(repo_root / "scenarios" / "magnetic_sticks.yaml"), learnt_memory, imagine_only=True)
    red_sticks = load_scenario(repo_root / "scenarios" / "magnetic_sticks.yaml").object("red_stick_a")
    expected = JoinAffordance.from_memory(learnt_memory).expects_join(red_sticks, red_sticks)
    assert (example["outcome"] == "success") == expected, example["reason"]
    report = solve(_betty(repo_root, look=rule), learnt_memory, imagine_only=True)
    assert report["outcome"] == "success", report["reason"]
    # Gripped for the couple 0.10 m along the stick's line toward the other (docs/decisions.md, Play),
    # as the robot perceives the stick (to a few mm: docs/decisions.md, "Perception with noise").
    move = report["plan"][0]
    assert move["skill"] == "move" and move["to"][0] == pytest.approx(-0.25 + 0.10, abs=0.004)


def test_magnetic_sticks_physically(repo_root, learnt_memory):
    """Betty's hook in the physical world, with sticks that look like those the learnt memory's
    play found join: couple a and b, push with the 0.60 m tool, grasp."""
    s = _betty(repo_root, look=JoinAffordance.from_memory(learnt_memory).rule())
    report = solve(s, learnt_memory)
    skills = [step["skill"] for step in report["plan"]]
    print(report["reason"], skills, report["physical"])
    assert skills[:3] == ["move", "grasp", "couple"] and "push" in skills
    push = next(step for step in report["plan"] if step["skill"] == "push")
    assert push["with"] == "red_stick_a+red_stick_b"
    assert report["outcome"] == "success", report["reason"]
    final = report["final"]
    assert final["held"] == "green_ball"
    assert final["objects"]["green_ball"][2] > s.table.height + 0.03, "lifted above the table"
    a, b = (np.array(final["objects"][n]) for n in ("red_stick_a", "red_stick_b"))
    assert abs(np.linalg.norm(a - b) - s.object("red_stick_a").length) < 0.005, "the two sticks are still one"
    # With a memory learnt by this code the joined tool pushes as the pushing model anticipates:
    # no contradiction, no failed attempt (measured: 0 and 0; docs/decisions.md, Play).
    assert report["physical"]["actions"] == len(report["plan"])
    assert report["physical"]["failed_attempts"] == 0
    assert report["physical"]["resets"] == 0, report["physical"]["reset_what"]
    assert report["physical"]["max_penetration_mm"] <= PENETRATION_BOUND_MM, report["physical"]
