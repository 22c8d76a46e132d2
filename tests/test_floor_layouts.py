"""Floor skills anywhere (issue 15 item 2; docs/decisions.md, "Floor cylinders anywhere"): three
generated layouts (seed 777) that the imagination judged impossible, or planned from a stand
the physical robot could not use. Imagination only, from the learnt memory."""

import numpy as np

from gnosys_drake.mind.executive import Executive
from gnosys_drake.mind.imagination import Imagination
from gnosys_drake.skills import move as move_skill
from gnosys_drake.world.scenario import parse_scenario

CYLINDER = "type: cylinder, radius: 0.03, height: 0.08, place: floor"


def _plan(memory, objects: str, robot, goal: str):
    s = parse_scenario(f"name: floor_layout\nobjects:\n{objects}\nrobot: {{pose: {list(robot)}}}\ngoal: {goal}\n")
    im = Imagination.from_memory(s, memory)
    return s, im, Executive(s, im).plan()


def test_a_start_by_the_tables_corner_walks_at_its_own_heading_and_turns_further_on(learnt_memory):
    """floor_fetch_002: the robot starts by the table's +x+y corner at 120°, where neither 90° nor
    0° fits. Judged at a fixed 0° no walk left the start ("nowhere the robot can stand"); from the
    cylinder's stand (202°, 180° blocked) no place across the table could be walked to."""
    objects = (
        f"- {{name: yellow_cylinder, color: yellow, {CYLINDER}, pose: [-0.753, 0.7737, 0.0]}}\n"
        f"- {{name: orange_cylinder, color: orange, {CYLINDER}, pose: [0.7862, -0.8403, 0.0]}}"
    )
    _, _, plan = _plan(
        learnt_memory,
        objects,
        (1.043, 0.8207, 2.0886),
        "{type: fetch, object: yellow_cylinder, place: [0.5051, -0.7714]}",
    )
    assert plan.feasible, plan.reason
    assert [s.skill for s in plan.steps] == ["move", "grasp", "move", "place", "release"]
    assert plan.steps[1].args.get("from") == "above", "a cylinder is imagined as it is taken: from above"


def test_the_stands_to_put_a_cylinder_down_do_not_avoid_the_one_carried(learnt_memory):
    """floor_stack_002: the target stands by the −x wall 0.3 m from the cylinder to put on it;
    every stand round it overlapped where that cylinder lay — but by then it is in the hand."""
    objects = (
        f"- {{name: yellow_cylinder, color: yellow, {CYLINDER}, pose: [-1.1141, -1.0135, 0.0]}}\n"
        "- {name: purple_cylinder, color: purple, type: cylinder, radius: 0.035, height: 0.1, place: floor, "
        "pose: [-1.3756, -1.1583, 0.0]}"
    )
    _, im, plan = _plan(
        learnt_memory,
        objects,
        (-0.3201, 1.0455, -1.48),
        "{type: stack, object: yellow_cylinder, target: purple_cylinder}",
    )
    assert plan.feasible, plan.reason
    assert im._carried is None and len(im.spatial.seen_boxes) == 2, "the carry's imagining is undone after it"


def test_no_stand_folds_the_arm_into_the_chassis(learnt_memory):
    """A floor ball ahead of the pan axis: the stand the plan takes reaches it with no link of the
    arm in the robot's own chassis (a posture the PMP "reached" pressed the wrist on it with 90 N)."""
    objects = "- {name: red_ball, type: ball, color: red, radius: 0.025, place: floor, pose: [-1.268, 0.265, 0.0]}"
    s, im, plan = _plan(learnt_memory, objects, (0.0574, -0.9803, -1.1568), "{type: reach, object: red_ball}")
    assert plan.feasible, plan.reason
    stand, point = plan.steps[0].args["to"], plan.steps[1].args["at"]
    q = im.relax_from(stand, np.asarray(point, float)[None]).q
    assert not im.arm_strikes_chassis(q)[0]
    assert im.arm_strikes_chassis(np.array([[0.64, -0.06, -1.74, -0.54, 0.0]]))[0], "the posture that pressed on it"


def test_a_start_closer_to_a_cylinder_than_the_walks_clearance_still_walks_away(learnt_memory):
    """A generated fetch (floor_fetch_012 of seed 15): the robot starts 1 cm from a cylinder, inside
    the 2 cm a walk keeps from what it sees; its start was not free, it could neither turn nor
    leave, and every stand was "no path". Now the cylinder's box is shrunk, for the walks from
    there, to what the base clears (skills/spatial_map.py ``leaving``), and the rest kept."""
    objects = (
        "- {name: red_ball, type: ball, color: red, place: floor, pose: [0.3329, -0.738, 0.0]}\n"
        f"- {{name: orange_cylinder, color: orange, {CYLINDER}, pose: [0.9083, 0.7428, 0.0]}}"
    )
    s, im, plan = _plan(
        learnt_memory, objects, (0.919, 1.0481, 1.254), "{type: fetch, object: red_ball, place: [-0.1643, -1.0587]}"
    )
    assert plan.feasible, plan.reason
    assert [st.skill for st in plan.steps] == ["move", "grasp", "move", "place", "release"]
    start = np.array(s.robot.pose)
    assert not im.spatial.known.is_free(start[None])[0], "the start lies within the cylinder's clearance"
    seen = im.spatial.seen_boxes.copy()
    with im.spatial.leaving(start):
        assert im.spatial.known.is_free(start[None])[0]
        shrunk = im.spatial.seen_boxes
        assert 0.0 < shrunk[1, 2] < seen[1, 2], "only as much shrunk as the base needs, not dropped"
        assert np.array_equal(shrunk[0], seen[0]), "the ball, clear of the start, is kept as seen"
    assert np.array_equal(im.spatial.seen_boxes, seen), "what was seen is restored after"


def test_a_start_by_the_tables_corner_closer_than_the_clearance_drives_out_to_turn(learnt_memory):
    """A generated magnetic-stick layout (031 of seed 15): the robot starts 1 cm from the table's
    −x+y corner at −8°, where it can turn to no axis and no stand beside the table fits at −8°. The
    drive out to a place where it can turn kept 2 cm from the table from the very start, which it
    does not have, so no drive out was found ("nowhere the robot can stand near the green ball")."""
    s, im, plan = _plan(
        learnt_memory,
        "- {name: green_ball, type: ball, color: green, place: groove, at: 0.3951}",
        (-1.0454, 0.7781, -0.1407),
        "{type: reach, object: green_ball}",
    )
    assert "nowhere the robot can stand" not in plan.reason, plan.reason
    start = np.array(s.robot.pose)
    assert move_skill.travel_heading(im.spatial.known, start) == start[2], "it cannot turn where it starts"
    legs, _, why = move_skill.plan_legs(im.spatial, start, np.array([-0.164, 0.88]), -np.pi / 2)
    assert legs is not None, why
    assert legs[0][0] == "path" and legs[0][2] == start[2], "first it drives out at its own heading"
    assert any(leg[0] == "turn" for leg in legs[1:]), "then turns where it can"


def test_a_stand_may_keep_the_walks_clearance_from_a_floor_object_and_no_more(learnt_memory):
    """A generated fetch of a groove ball (floor_fetch_032 of seed 15): the stand at the table's −x
    end has a cylinder 2.5 cm behind the chassis. Stands kept 4 cm from floor objects, so the ball
    was "0.14 m beyond the hand's reach"; now the walk's own clearance (2 cm) is the one bar."""
    objects = (
        "- {name: green_ball, type: ball, color: green, place: groove, at: 0.1076}\n"
        f"- {{name: orange_cylinder, color: orange, {CYLINDER}, pose: [-1.3937, 0.0139, 0.0]}}"
    )
    _, _, plan = _plan(
        learnt_memory,
        objects,
        (0.8191, -1.0062, -0.3893),
        "{type: fetch, object: green_ball, place: [-0.9769, 0.1724]}",
    )
    assert plan.feasible, plan.reason
    assert [st.skill for st in plan.steps][:2] == ["move", "grasp"], "grasped from the end, no tool"
