"""Generated layouts the skills did not generalise to (issue 15 item 2; docs/decisions.md, "Generated
layouts of seeds 101 and 202"): each written out here as a scenario (from seeds other than the
benchmark's 15), judged in imagination from the learnt memory and, for the slow ones, solved in
the physical world."""

import numpy as np
import pytest
import yaml

from gnosys_drake.mind.executive import Executive, joined_tip
from gnosys_drake.mind.imagination import Imagination, floor_object_boxes
from gnosys_drake.mind.solve import solve
from gnosys_drake.robot.affordance import JoinAffordance
from gnosys_drake.world.scenario import BASE_WIDTH, scenario_from_dict

BALL = {"name": "green_ball", "type": "ball", "color": "green", "place": "groove"}


def _stick(name, length, pose, **kw):
    return {"name": name, "type": "stick", "color": "blue", "length": length, "place": "table", "pose": pose} | kw


def _cylinder(name, radius, height, pose):
    colour = name.split("_")[0]
    return {
        "name": name,
        "type": "cylinder",
        "color": colour,
        "radius": radius,
        "height": height,
        "place": "floor",
        "pose": pose,
    }


# two_sticks_004 of seed 101: the short stick lies by the table's +x end, the long one by the
# groove 0.51 m in from the −y side.
TWO_STICKS_BY_THE_END = {
    "name": "two_sticks_by_the_end",
    "seed": 1436017744,
    "objects": [
        {**BALL, "at": 0.4967},
        _stick("short_stick", 0.3583, [0.6115, -0.4697, 0.368]),
        _stick("long_stick", 0.5292, [-0.0224, -0.0866, -0.0172]),
    ],
    "robot": {"pose": [-0.2859, 1.0543, 0.4423]},
    "goal": {"type": "grasp", "object": "green_ball"},
}

# floor_stack_004 of seed 202: the robot starts by the stack's target, the cylinder to put on it
# lies by the −x end; every way along the +y side passes the target.
STACK_PAST_ITS_TARGET = {
    "name": "stack_past_its_target",
    "seed": 569193808,
    "objects": [
        _cylinder("yellow_cylinder", 0.03, 0.08, [-1.1773, -0.1224, 0.0]),
        _cylinder("purple_cylinder", 0.035, 0.1, [-0.4784, 1.0928, 0.0]),
    ],
    "robot": {"pose": [-0.0004, 1.0463, 1.6303]},
    "goal": {"type": "stack", "object": "yellow_cylinder", "target": "purple_cylinder"},
}

# magnetic_sticks_003 of seed 101 (the sticks green: the seed-0 memory's play found green sticks join).
MAGNETIC_ALONG_THE_ARM = {
    "name": "magnetic_along_the_arm",
    "seed": 1162009614,
    "objects": [
        {**BALL, "at": 0.6697},
        _stick("green_stick_a", 0.3336, [-0.4328, -0.363, 0.0791], color="green", magnetic=True),
        _stick("green_stick_b", 0.2541, [0.1291, -0.3699, 0.1481], color="green", magnetic=True),
    ],
    "robot": {"pose": [0.9642, 1.0283, -1.2984]},
    "goal": {"type": "grasp", "object": "green_ball"},
}


def _plan(memory, data):
    s = scenario_from_dict(data)
    im = Imagination.from_memory(s, memory)
    return s, im, Executive(s, im, JoinAffordance.from_memory(memory)).plan()


def test_the_drawing_stick_is_grasped_from_the_long_sticks_side(learnt_memory):
    """From the short stick's own stand (the +x end) the draw's tip ended 0.34 m short of getting
    behind the long stick: the imagination said impossible. Grasped from the −y side, the robot
    walks along it to the long stick and draws it in."""
    _, _, plan = _plan(learnt_memory, TWO_STICKS_BY_THE_END)
    assert plan.feasible, plan.reason
    skills = [s.skill for s in plan.steps]
    assert skills[:6] == ["move", "grasp", "move", "push", "release", "grasp"], skills
    grasp_stand, draw_stand = plan.steps[0].args["to"], plan.steps[2].args["to"]
    assert abs(grasp_stand[1] + 0.88) < 0.01 and abs(draw_stand[1] + 0.88) < 0.01, "both beside the −y side"
    assert abs(np.sin(grasp_stand[2]) - 1.0) < 1e-6, "facing the table (+y), as the long stick's stand does"
    assert "draw_to" in plan.steps[3].args


def _box_hit(boxes, p):
    """Whether the point p (x, y) lies inside any of ``boxes`` (cx, cy, hx, hy, yaw)."""
    for cx, cy, hx, hy, yaw in boxes:
        d = np.asarray(p, float) - [cx, cy]
        c, s = np.cos(yaw), np.sin(yaw)
        if abs(c * d[0] + s * d[1]) <= hx and abs(-s * d[0] + c * d[1]) <= hy:
            return True
    return False


def _passes(boxes, waypoints, step=0.01):
    """Whether the base, along the straight legs between ``waypoints``, surely overlaps a box: its
    centre within BASE_WIDTH / 2 (the chassis' least half-extent) of it."""
    boxes = np.asarray(boxes, float) + [0.0, 0.0, BASE_WIDTH / 2, BASE_WIDTH / 2, 0.0]
    for p, q in zip(waypoints[:-1], waypoints[1:]):
        n = max(2, int(np.linalg.norm(q - p) / step))
        if any(_box_hit(boxes, p + t * (q - p)) for t in np.linspace(0.0, 1.0, n)):
            return True
    return False


def test_a_walk_goes_through_the_object_the_goal_names_last(learnt_memory):
    """Where the objects seen close every way, the map gives some up (the base pushes them
    aside), the farthest from the walk's goal first: here the stack's own target, pushed 0.87 m
    away physically. It is given up last, and a stand whose walk goes through it is taken only
    if no other is as good: the walk to the cylinder goes round the table's other side."""
    s, im, plan = _plan(learnt_memory, STACK_PAST_ITS_TARGET)
    assert plan.feasible, plan.reason
    target = floor_object_boxes(s)[1:2]
    nav = im.walk(s.robot.pose, plan.steps[0].args["to"])
    assert nav.reachable and nav.through_kept == 0 and not _passes(target, nav.waypoints)
    # The stand the plan took before, by the cylinder's +y side: the only way there passes the
    # target, and the walk says so.
    before = im.walk(s.robot.pose, (-1.1294, 0.2464, 4.4506))
    assert before.reachable and before.through_kept == 1 and _passes(target, before.waypoints)


def test_a_plain_stick_among_magnetic_ones_looks_plain():
    """The magnetic_sticks family's plain stick is white (no play world has white sticks): a plain
    stick that looked like a magnetic one could not be told from it before trying."""
    from gnosys_drake.generate import draw_magnetic_sticks

    seen = set()
    for k in range(30):
        objects = draw_magnetic_sticks(np.random.default_rng(k))["objects"]
        for o in objects:
            if o["type"] == "stick":
                seen.add((o.get("magnetic", False), o["color"]))
    assert seen == {(True, "red"), (False, "white")}


def test_the_benchmark_recolours_only_the_magnetic_sticks(tmp_path):
    from benchmarks.generalize import _dressed

    data = {
        "name": "m",
        "objects": [
            {**BALL, "at": 0.6},
            _stick("red_stick_a", 0.3, [-0.3, -0.4, 0.0], color="red", magnetic=True),
            _stick("white_stick_b", 0.3, [0.2, -0.4, 0.0], color="white"),
        ],
        "goal": {"type": "grasp", "object": "green_ball"},
    }
    f = tmp_path / "magnetic_sticks_000.yaml"
    f.write_text(yaml.safe_dump(data))
    (out,) = _dressed([f], {f.name: {"family": "magnetic_sticks"}}, "green", tmp_path / "dressed")
    colours = {o["name"]: o["color"] for o in yaml.safe_load(out.read_text())["objects"]}
    assert colours == {"green_ball": "green", "red_stick_a": "green", "white_stick_b": "white"}


def test_a_stick_along_the_arms_reach_is_not_grasped_to_couple_where_it_points_at_the_arm(learnt_memory):
    """From the table's end stick a points at the arm: no grasp across it (the Actor found none,
    three attempts). The coupling grasp is imagined as the Actor makes it (with the joined tool's
    tip and the pushing postures after it: executive.py ``joined_tip``): from the plan's stand it
    exists, and a is grasped, if at all, from beside the table, where it lies across the arm."""
    s, im, plan = _plan(learnt_memory, MAGNETIC_ALONG_THE_ARM)
    assert plan.feasible, plan.reason
    grasp, couple = plan.steps[1], plan.steps[2]
    assert couple.skill == "couple" and grasp.object == couple.object
    held, other = s.object(grasp.object), s.object(couple.args["with"])
    stand = plan.steps[0].args["to"]
    if held.name == "green_stick_a":
        assert abs(np.sin(stand[2])) > 0.99, f"a grasped from the table's end ({stand})"
    axis = np.array([np.cos(held.pose[2]), np.sin(held.pose[2]), 0.0])
    toward = joined_tip([*held.pose[:2], 0.41], axis, held.length, [*other.pose[:2], 0.41], other.length)
    assert im.coupling_grip(stand, held, toward) is not None


# The two-stick layout by the table's end is solved physically by `gnosys-drake bench generalize`'s
# two_sticks family and was, at the first attempt, in session 9's batch (docs/decisions.md); its
# 72 s solve is left out of the suite (CI's budget), the plan from the long stick's side is
# checked above.


@pytest.mark.slow
def test_the_stack_past_its_target_solved_physically(learnt_memory):
    report = solve(scenario_from_dict(STACK_PAST_ITS_TARGET), learnt_memory)
    print(report["outcome"], report["reason"], report["physical"]["failures"])
    assert report["outcome"] == "success", report["reason"]


# floor_reach_001 of seed 778: a ball 15 cm off the table's +x end, by its −y corner. Imagined from
# HOME with the wrist kept 5 cm from the chassis, every stand was "0.01 m beyond the hand's reach"
# or folded into the chassis; with 3 cm, the reach from the folded arm pressed the wrist on it.
BALL_BY_THE_TABLES_END = {
    "name": "ball_by_the_tables_end",
    "seed": 551249922,
    "objects": [{"name": "red_ball", "type": "ball", "color": "red", "place": "floor", "pose": [0.9465, -0.1816, 0.0]}],
    "robot": {"pose": [-0.2146, -0.9882, -1.6931]},
    "goal": {"type": "reach", "object": "red_ball"},
}
# A stand beside it: from the folded arm (HOME_POSTURE) the PMP reaches REACH_ABOVE over the ball
# with the wrist 7 mm from the chassis box, and physically the wrist presses on the chassis.
PRESSING_STAND = (1.0965, -0.5025, np.pi / 2)


def test_a_floor_reach_is_imagined_from_where_the_actor_starts_it(learnt_memory):
    from gnosys_drake.mind.executive import REACH_ABOVE
    from gnosys_drake.mind.imagination import FLOOR_REACH_START

    s, im, plan = _plan(learnt_memory, BALL_BY_THE_TABLES_END)
    assert plan.feasible, plan.reason
    move, reach = plan.steps
    assert move.skill == "move" and reach.skill == "reach"
    ball = s.object("red_ball")
    point = np.array([*ball.pose[:2], ball.radius + REACH_ABOVE])
    r = im.relax_from(move.args["to"], point[None], start=FLOOR_REACH_START, record=True)
    assert r.reached[0] and not im.arm_strikes_chassis(r.q)[0]
    assert not im.arm_strikes_walls(np.array([move.args["to"]]), r.trajectory.q)[0]


def test_a_stand_the_world_refused_is_not_taken_again(learnt_memory):
    from gnosys_drake.mind.executive import REACH_ABOVE

    s, im, plan = _plan(learnt_memory, BALL_BY_THE_TABLES_END)
    first = plan.steps[0].args["to"]
    im.refuse_stand(first, np.asarray(plan.steps[1].args["at"]) + [0.0, 0.0, REACH_ABOVE])
    again = Executive(s, im, JoinAffordance.from_memory(learnt_memory)).plan()
    assert again.feasible, again.reason
    pose = np.asarray(again.steps[0].args["to"])
    assert np.hypot(*(pose[:2] - np.asarray(first[:2]))) > 0.02 or abs(pose[2] - first[2]) > 0.1


def test_a_reach_stopped_by_the_chassis_is_blocked_not_reached(learnt_memory):
    """Physically, at the pressing stand: from the folded arm the PMP reaches, the wrist presses on
    the chassis and the hand stops 5 cm from its point; the reach says "blocked". With the arm first
    unfolded to the PMP's start (as the Actor does on the floor), it is reached."""
    from gnosys_drake.diagram import build_diagram
    from gnosys_drake.mind.executive import REACH_ABOVE
    from gnosys_drake.mind.imagination import FLOOR_REACH_START
    from gnosys_drake.robot.mind import Mind
    from gnosys_drake.skills.reach import BLOCKED, REACHED_WITHIN, reach

    data = {**BALL_BY_THE_TABLES_END, "robot": {"pose": list(PRESSING_STAND)}}
    gd = build_diagram(scenario_from_dict(data), "physical", mind=Mind())
    gd.advance(0.3)
    point = np.asarray(gd.output("object_poses")[:3]) + [0.0, 0.0, REACH_ABOVE]
    r = reach(gd, point, close_gripper=False, grasp=False)
    assert r.status == BLOCKED and not r.reached, (r.status, r.error)
    assert r.error > REACHED_WITHIN
    gd = build_diagram(scenario_from_dict(data), "physical", mind=Mind())
    gd.command(arm_position=np.asarray(FLOOR_REACH_START, float))
    gd.advance(1.0)
    r = reach(gd, point, close_gripper=False, grasp=False)
    assert r.reached and r.error < REACHED_WITHIN, (r.status, r.error)


def test_the_ball_by_the_tables_end_solved_physically(learnt_memory):
    """Main imagined it impossible; 10–21 s a solve here (under 60 s: not slow)."""
    report = solve(scenario_from_dict(BALL_BY_THE_TABLES_END), learnt_memory)
    print(report["outcome"], report["reason"], report["physical"]["failures"])
    assert report["outcome"] == "success", report["reason"]
    assert report["physical"]["failed_attempts"] == 0
