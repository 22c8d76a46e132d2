"""Floor skills anywhere (issue 15 item 2; docs/decisions.md, "Floor cylinders anywhere"): three
generated layouts (seed 777) that the imagination judged impossible, or planned from a stand
the physical robot could not use. Imagination only, from the learnt memory."""

import numpy as np

from gnosys_drake.mind.executive import Executive
from gnosys_drake.mind.imagination import Imagination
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
