"""A stand judged by the grasp the Actor will make from it (issue 15 items 2 and 4; docs/decisions.md,
"A stand the grasp across is found from"): two layouts of `bench generalize`'s seed 15 whose plans
walked to a stand from which the Actor's grasp planner (skills/grip.py, the one the imagination now
asks) finds no grasp across the stick, three attempts each. Imagination only, from the learnt
memory; the grasp is checked with the planner the Actor uses, at the plan's stand."""

import math

import numpy as np
import pytest
from pydrake.math import RigidTransform, RotationMatrix

from gnosys_drake.mind.executive import Executive, joined_tip
from gnosys_drake.mind.imagination import LEARNT_GRIP_FARTHEST, Imagination
from gnosys_drake.robot.affordance import JoinAffordance
from gnosys_drake.skills.couple import end_to_end_pose, facing_ends
from gnosys_drake.skills.grip import learnt_grip, plan_stick_grasp_at
from gnosys_drake.world.examples import sticks_dressed_as
from gnosys_drake.world.plant import HOME_POSTURE
from gnosys_drake.world.scenario import parse_scenario


def _plan(memory, text: str):
    s = parse_scenario(text)
    im = Imagination.from_memory(s, memory)
    return s, im, Executive(s, im, JoinAffordance.from_memory(memory)).plan()


def _axis(scenario, spec):
    z = scenario.table.height + spec.rest_height()
    x, y, yaw = spec.pose
    return np.array([x, y, z]), np.array([math.cos(yaw), math.sin(yaw), 0.0]), z


def _pushing_grasp_from_plans_stand(s, plan):
    """The blue stick and the grasp the Actor's planner finds for the pushing grip from the stand
    of a feasible move–grasp–push plan (asserted)."""
    assert plan.feasible, plan.reason
    assert [st.skill for st in plan.steps[:3]] == ["move", "grasp", "push"]
    spec = s.object("blue_stick")
    c, u, z = _axis(s, spec)
    grasp = plan_stick_grasp_at(s, spec, c, u, z, plan.steps[0].args["to"], HOME_POSTURE, for_push=True)
    assert grasp is not None, "no grasp from the plan's stand"
    return spec, grasp


def test_a_stick_no_stand_gives_a_grasp_across_for_the_pushing_grip_is_impossible_with_that_reason(learnt_memory):
    """two_traps_018: a 0.83 m stick along the groove 0.43 m in from the +y side (0.59 m from the
    pan axis there). The PMP's reach of its middle accepted the +y stand; the Actor's grasp across
    found nothing there three times. The Actor's planner finds no pushing grasp from any stand round
    it, so the plan is impossible and says that, not a failure after walking there."""
    s, im, plan = _plan(
        learnt_memory,
        "name: two_traps_018\n"
        "traps: [{at: 0.5328, length: 0.0887}, {at: 0.648, length: 0.0739}]\n"
        "objects:\n"
        "- {name: green_ball, type: ball, color: green, place: groove, at: 0.4568}\n"
        "- {name: blue_stick, type: stick, color: blue, length: 0.8314, place: table, pose: [0.0772, 0.1694, 0.0734]}\n"
        "robot: {pose: [0.1578, -1.023, 1.1234]}\n"
        "goal: {type: grasp, object: green_ball}\n",
    )
    assert not plan.feasible, [st.skill for st in plan.steps]
    assert "no place the robot can stand is there a grasp across it" in plan.reason, plan.reason
    assert "blue stick" in plan.reason and "0.47 m from the arm's pan axis" in plan.reason, plan.reason
    # What the reason says is what the Actor's planner finds, from every stand beside the table.
    spec = s.object("blue_stick")
    c, u, z = _axis(s, spec)
    stands = im.candidate_stands(c)
    assert len(stands) >= 6
    assert all(plan_stick_grasp_at(s, spec, c, u, z, p, HOME_POSTURE, for_push=True) is None for p in stands)


def test_the_coupling_grasp_is_judged_with_the_pushing_postures_the_actor_asks_for(learnt_memory):
    """magnetic_sticks_002: two short magnetic sticks 0.44 m in from the +y side. The coupling grasp
    was imagined without the joined tool's pushing postures, and found from the first stick's own
    stand; the Actor asks with them (the joined stick pushes next) and found none there, three times.
    Now the stand the plan grasps from is one from which the Actor's planner finds that grasp."""
    rule = [f for f in JoinAffordance.from_memory(learnt_memory).rule() if f.startswith("color=")]
    if not rule:
        pytest.skip("this memory's play found no colour that predicts joining")
    text = (
        "name: magnetic_sticks_002\n"
        "objects:\n"
        "- {name: green_ball, type: ball, color: green, place: groove, at: 0.4688}\n"
        "- {name: red_stick_a, type: stick, color: red, length: 0.2995, place: table, magnetic: true, "
        "pose: [-0.3177, 0.3217, -0.1199]}\n"
        "- {name: red_stick_b, type: stick, color: red, length: 0.3538, place: table, magnetic: true, "
        "pose: [0.3063, 0.3338, -0.1269]}\n"
        "robot: {pose: [-0.7677, -0.9937, -0.6617]}\n"
        "goal: {type: grasp, object: green_ball}\n"
    )
    s = sticks_dressed_as(parse_scenario(text), rule)
    im = Imagination.from_memory(s, learnt_memory)
    plan = Executive(s, im, JoinAffordance.from_memory(learnt_memory)).plan()
    assert plan.feasible, plan.reason
    skills = [st.skill for st in plan.steps]
    assert skills[:3] == ["move", "grasp", "couple"], skills
    stand, held = plan.steps[0].args["to"], s.object(plan.steps[1].object)
    other = s.object(plan.steps[2].args["with"])
    c, u, z = _axis(s, held)
    co, _, _ = _axis(s, other)
    # The Actor's toward (solve.py ``_stick_use``): the joined tool's far end.
    toward = joined_tip(c, u, held.length, co, other.length)
    grasp = plan_stick_grasp_at(s, held, c, u, z, stand, HOME_POSTURE, for_push=True, toward=toward)
    assert grasp is not None, f"no coupling grasp of the {held.name} from the plan's stand {stand}"


def test_the_joined_tools_tip_is_where_the_couple_puts_the_other_sticks_far_end():
    """``joined_tip`` (the tip a coupling grasp is judged with) is, in the held stick's frame as it
    lies, where the other's far end is once the couple has put the two end to end (skills/couple.py
    ``end_to_end_pose``), not where that end lies now: for magnetic_sticks_002's two sticks, 0.30 m
    apart, the far end now is 0.30 m farther."""
    len_h, len_o = 0.2995, 0.3538
    X_WH = RigidTransform(RotationMatrix.MakeZRotation(-0.1199), [-0.3177, 0.3217, 0.42])
    X_WO = RigidTransform(RotationMatrix.MakeZRotation(-0.1269), [0.3063, 0.3338, 0.42])
    held_end, other_end = facing_ends(X_WH, X_WO)
    after = end_to_end_pose(X_WO, len_o, other_end, len_h, held_end, gap=0.0)
    far = X_WO @ np.array([-other_end * len_o / 2, 0.0, 0.0])
    expected = X_WH @ (after.inverse() @ far)  # that far end, carried back with the held stick
    u = X_WH.rotation().matrix()[:, 0]
    tip = joined_tip(X_WH.translation(), u, len_h, X_WO.translation(), len_o)
    assert np.linalg.norm(tip - expected) < 1e-9
    assert np.linalg.norm(far - X_WH.translation()) - np.linalg.norm(tip - X_WH.translation()) > 0.29


def test_a_pushing_grasp_off_the_learnt_grip_gives_way_to_one_at_it_along_the_table(learnt_memory):
    """two_traps_019: from the stand 0.1 m along the table from the stick's own, the first grasp
    found held the 0.73 m stick 0.06 m from its end, 0.30 m from where the pushing grip was learnt;
    it fell from the hand while turning into the pushing grip (the first attempt, every time). From
    the stand where it is tangential to the arm at the learnt grip the hand grasps it there, and
    the Actor's planner, asked from the plan's stand, makes that grasp."""
    s, _, plan = _plan(
        learnt_memory,
        "name: two_traps_019\n"
        "traps: [{at: 0.5032, length: 0.0859}, {at: 0.3912, length: 0.09}]\n"
        "objects:\n"
        "- {name: green_ball, type: ball, color: green, place: groove, at: 0.5839}\n"
        "- {name: blue_stick, type: stick, color: blue, length: 0.7287, place: table, "
        "pose: [-0.131, 0.3177, -0.2568]}\n"
        "robot: {pose: [-0.6396, 1.0784, 1.4684]}\n"
        "goal: {type: grasp, object: green_ball}\n",
    )
    spec, grasp = _pushing_grasp_from_plans_stand(s, plan)
    assert abs(abs(grasp.along) - learnt_grip(spec)) < 0.05, f"held {grasp.along:+.3f} m from its middle"
    assert np.linalg.norm(grasp.at[:2] - np.asarray(plan.steps[1].args["at"])[:2]) < 1e-6


def test_a_pushing_grasp_far_off_the_learnt_grip_is_not_taken(learnt_memory):
    """groove_ball_020: a 0.62 m stick at −56°, 0.30 m in from the +y side. On main no grasp was found
    from its stand and the plan grasped there anyway (three attempts "no grasp across"); the grasp
    found from the table's end held it 0.21 m off the learnt grip, and it fell from the hand while
    turning into the pushing grip. The plan's grasp is one the Actor's planner finds from the plan's
    stand, within LEARNT_GRIP_FARTHEST of the learnt grip."""
    s, _, plan = _plan(
        learnt_memory,
        "name: groove_ball_020\n"
        "traps: [{at: 0.938, length: 0.117}]\n"
        "objects:\n"
        "- {name: green_ball, type: ball, color: green, place: groove, at: 0.3891}\n"
        "- {name: blue_stick, type: stick, color: blue, length: 0.6238, place: table, "
        "pose: [-0.4555, 0.3003, -0.9821]}\n"
        "robot: {pose: [-0.9796, -1.0452, 1.2709]}\n"
        "goal: {type: grasp, object: green_ball}\n",
    )
    spec, grasp = _pushing_grasp_from_plans_stand(s, plan)
    assert abs(abs(grasp.along) - learnt_grip(spec)) <= LEARNT_GRIP_FARTHEST, (
        f"held {grasp.along:+.3f} m off its middle"
    )
