"""Betty's hook (issue 6): the coupling affordance found in play, and the magnetic sticks joined
into one long tool physically.

Play runs in the physical world (the Drake simulation): the robot grips a stick, brings its end
to another's and watches whether the other comes along; the learnt section says which property
predicts joining. Then ``magnetic_sticks.yaml`` is solved end to end: the plan couples the two
short sticks, pushes the ball with the joined tool, and the ball ends in the closed gripper.
A memory without the play section still knows nothing of joining: the goal is impossible.
"""

from dataclasses import replace

import numpy as np
import pytest

from gnosys_drake.learning.phases import learning_scenario
from gnosys_drake.learning.play import learn_affordances, play, play_room
from gnosys_drake.mind.memory import Memory
from gnosys_drake.mind.solve import solve
from gnosys_drake.world.scenario import load_scenario


@pytest.fixture(scope="module")
def played():
    return play(learning_scenario(), np.random.default_rng(0))


def test_play_finds_that_magnetic_sticks_join_and_plain_ones_do_not(played):
    room = play_room(learning_scenario())
    for t in played.trials:
        both_magnetic = room.object(t.held).magnetic and room.object(t.other).magnetic
        print(
            f"{t.held} to {t.other}: ends {1000 * t.miss:.1f} mm apart, other rose {100 * t.other_rise:.1f} cm, "
            f"relative pose changed {1000 * t.relative_change:.1f} mm: {'joined' if t.joined else 'not joined'}"
        )
        # The world's truth: only magnetic ends hold together; play saw exactly that.
        assert t.joined == both_magnetic
    print(f"play: {len(played.trials)} trials in {played.seconds:.1f} s wall")
    assert played.joins == ["magnetic"], "magnetism, not colour or type, predicts joining"
    arrays, params = played.section()
    ev = params["evidence"]["magnetic"]
    assert ev["both"][0] >= 1 and ev["both"][1] == ev["both"][0], "every magnetic pair joined"
    assert ev["one"][0] >= 1 and ev["one"][1] == 0, "no magnetic-plain pair joined"
    assert "color=red" not in played.joins, "all play sticks are red: colour is refuted"
    assert params["trials"] == len(played.trials) == arrays["joined"].size


def test_affordances_need_both_a_join_and_a_failure():
    room = play_room(learning_scenario())
    plain, mag_a, mag_b = (room.object(n) for n in ("plain_red_stick", "magnetic_red_stick_a", "magnetic_red_stick_b"))
    _, joins, _ = learn_affordances(room, [(mag_a, mag_b, True), (mag_b, mag_a, True)])
    assert joins == [], "only joins seen: nothing tells which property matters"
    _, joins, _ = learn_affordances(room, [(mag_a, mag_b, True), (plain, mag_a, False)])
    assert joins == ["magnetic"]
    _, joins, _ = learn_affordances(room, [(mag_a, mag_b, False), (plain, mag_a, False)])
    assert joins == [], "nothing ever joined"


def _without_affordances(memory, joins=None):
    copy = Memory()
    copy.sections = {k: v for k, v in memory.sections.items() if k != "affordances"}
    if joins is not None:
        copy.put("affordances", {"joined": np.zeros(0, np.int8)}, {"joins": joins})
    return copy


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


def test_a_non_magnetic_pair_is_not_joined_even_after_play(repo_root, learnt_memory):
    scenario = load_scenario(repo_root / "scenarios" / "magnetic_sticks.yaml")
    plain = scenario.with_objects([replace(s, magnetic=False) if s.type == "stick" else s for s in scenario.objects])
    report = solve(plain, learnt_memory, imagine_only=True)
    assert report["outcome"] == "impossible", report["reason"]
    assert "nothing it found in play says they join" in report["reason"]


def test_the_imagined_plan_couples_the_sticks(repo_root, learnt_memory):
    report = solve(load_scenario(repo_root / "scenarios" / "magnetic_sticks.yaml"), learnt_memory, imagine_only=True)
    assert report["outcome"] == "success", report["reason"]
    couple = [s for s in report["plan"] if s["skill"] == "couple"]
    assert len(couple) == 1 and couple[0]["object"] == "red_stick_a" and couple[0]["with"] == "red_stick_b"
    assert couple[0]["length"] == pytest.approx(0.60)
    # Gripped for the couple 0.10 m along the stick's line toward the other (docs/decisions.md, Play).
    move = report["plan"][0]
    assert move["skill"] == "move" and move["to"][0] == pytest.approx(-0.25 + 0.10)


def test_magnetic_sticks_physically(repo_root, learnt_memory):
    """Betty's hook in the physical world: couple a and b, push with the 0.60 m tool, grasp."""
    s = load_scenario(repo_root / "scenarios" / "magnetic_sticks.yaml")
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
    assert abs(np.linalg.norm(a - b) - 0.30) < 0.005, "the two sticks are still one, end to end"
    # With a memory learnt by this code the joined tool pushes as the pushing model anticipates:
    # no contradiction, no failed attempt (measured: 0 and 0; docs/decisions.md, Play).
    assert report["physical"]["actions"] == len(report["plan"])
    assert report["physical"]["failed_attempts"] == 0
