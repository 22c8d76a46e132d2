"""The short stick dragged nearer first (skills/drag.py; issue 15 item 2, docs/decisions.md "The short
stick dragged nearer"): a drawing stick lying 0.41–0.55 m from the pan axis has no drawing grasp
(its closing line would be steeper than 60°); grasped across with the approach pitched down, it is
dragged on the table toward its edge, let go, and then grasped for drawing."""

import math
from dataclasses import replace

import numpy as np
import pytest

from gnosys_drake.mind.executive import Executive
from gnosys_drake.mind.imagination import Imagination
from gnosys_drake.robot.affordance import JoinAffordance
from gnosys_drake.skills.drag import DRAG_TO, plan_drag
from gnosys_drake.skills.grip import CLOSING_STEEPEST, plan_drawing_grasp_at
from gnosys_drake.world.plant import HOME_POSTURE
from gnosys_drake.world.scenario import RobotStart, scenario_from_dict

BALL = {"name": "green_ball", "type": "ball", "color": "green", "place": "groove"}


def _stick(name, length, pose):
    return {"name": name, "type": "stick", "color": "blue", "length": length, "place": "table", "pose": pose}


# two_sticks_005 of seed 101: the short stick 0.39 m in from the table's +y edge (0.55 m from the pan
# axis of the stand beside it), the long one by the groove.
SHORT_STICK_TOO_FAR_IN = {
    "name": "short_stick_too_far_in",
    "seed": 1162009615,
    "objects": [
        {**BALL, "at": 0.4921},
        _stick("short_stick", 0.348, [-0.0109, 0.2139, 0.1957]),
        _stick("long_stick", 0.5151, [0.0405, 0.0839, -0.0063]),
    ],
    "robot": {"pose": [-0.8666, -1.0352, -2.8939]},
    "goal": {"type": "grasp", "object": "green_ball"},
}
SIDE_STAND = (-0.0109, 0.88, -math.pi / 2)  # beside the +y side, in front of the short stick


def _axis(scenario, name):
    spec = scenario.object(name)
    x, y, yaw = spec.pose
    z = scenario.table.height + spec.rest_height()
    return spec, np.array([x, y, z]), np.array([math.cos(yaw), math.sin(yaw), 0.0]), z


def test_a_stick_too_far_in_has_no_drawing_grasp_but_a_drag_then_one():
    """The PMP's geometry alone: no drawing grasp where it lies; a drag with the approach pitched
    (closing line at most 60° steep) to DRAG_TO from the pan axis; the drawing grasp from there."""
    s = scenario_from_dict(SHORT_STICK_TOO_FAR_IN)
    spec, c, u, z = _axis(s, "short_stick")
    assert plan_drawing_grasp_at(s, spec, c, u, z, SIDE_STAND, HOME_POSTURE, 0.05) is None
    drag = plan_drag(s, spec, c, u, z, SIDE_STAND, HOME_POSTURE)
    assert drag is not None
    assert math.radians(30.0) <= drag.pitch <= math.radians(45.0)
    assert 0.15 < drag.length < 0.25, drag.length
    laid = np.array([drag.laid[0], drag.laid[1], z])
    assert laid[1] > spec.pose[1] + 0.15, "toward the +y edge, on the table"
    assert abs(drag.laid[2] - spec.pose[2]) < 1e-9, "dragged, not turned"
    moved = replace(spec, pose=drag.laid)
    assert plan_drawing_grasp_at(s, moved, laid, u, z, SIDE_STAND, HOME_POSTURE, 0.05) is not None
    from gnosys_drake.pmp.katana import katana_chain
    from gnosys_drake.skills.reach import arm_base_pose

    stand = np.asarray(SIDE_STAND) + [drag.shift, 0.0, 0.0]
    X_WA = arm_base_pose(stand)
    R = X_WA.rotation().matrix() @ katana_chain().state(drag.grasp.q).R_tcp[0]
    assert abs(R[2, 1]) <= math.sin(CLOSING_STEEPEST) + 1e-9, "the fingers close no steeper than 60°"
    assert abs(abs(R[:, 2] @ u) - 1.0) < 1e-3, "across the stick"
    assert abs(np.linalg.norm((drag.to - X_WA.translation())[:2]) - DRAG_TO[0]) < 1e-6


def test_the_short_stick_too_far_in_is_dragged_nearer_in_the_plan(learnt_memory):
    """Imagined: move beside the +y side, drag the short stick nearer, grasp it there for drawing,
    draw the long one in, then push the ball with it (the generator's truth: solvable)."""
    s = scenario_from_dict(SHORT_STICK_TOO_FAR_IN)
    im = Imagination.from_memory(s, learnt_memory)
    plan = Executive(s, im, JoinAffordance.from_memory(learnt_memory)).plan()
    assert plan.feasible, plan.reason
    skills = [st.skill for st in plan.steps]
    assert skills[:3] == ["move", "drag", "grasp"], skills
    drag, grasp = plan.steps[1], plan.steps[2]
    assert drag.object == grasp.object == "short_stick"
    assert np.allclose(grasp.args["at"], drag.args["at"]), "grasped where the drag is imagined to leave it"
    assert drag.args["at"][1] > 0.38, "dragged toward the +y edge"
    push = next(st for st in plan.steps if st.skill == "push" and "draw_to" in st.args)
    assert push.object == "long_stick" and push.args["with"] == "short_stick"
    assert any(st.skill == "push" and st.object == "green_ball" for st in plan.steps)
    assert "dragged nearer" in plan.reason


@pytest.mark.slow
def test_a_stick_dragged_physically_is_then_grasped_for_drawing():
    """Physical (contact only, no pose writes): from the stand beside the +y side the hand grasps the
    short stick across with the approach pitched, drags it toward the edge, lets go; the drawing
    grasp then holds it. About 20 s simulated (35 s wall on the quiet machine, 122 s at load 7)."""
    from gnosys_drake.diagram import build_diagram
    from gnosys_drake.robot.mind import Mind
    from gnosys_drake.skills.drag import drag
    from gnosys_drake.skills.draw import DRAW_GRIP_FROM_END
    from gnosys_drake.skills.grip import grasp_for_drawing, stick_axis

    s = replace(scenario_from_dict(SHORT_STICK_TOO_FAR_IN), robot=RobotStart(pose=SIDE_STAND))
    gd = build_diagram(s, "physical", mind=Mind())
    gd.advance(0.7)
    gd.begin_task("the drag test")
    k = s.object_names().index("short_stick")
    before = stick_axis(gd, k)[0]
    plan = drag(gd, k)
    after, u = stick_axis(gd, k)
    assert np.linalg.norm((after - before)[:2]) > 0.8 * plan.length
    assert np.linalg.norm(after[:2] - plan.laid[:2]) < 0.03, "where it was imagined to lie, within 3 cm"
    assert abs(math.atan2(u[1], u[0]) - plan.laid[2]) < math.radians(3.0), "not turned"
    r, grasp = grasp_for_drawing(gd, k, DRAW_GRIP_FROM_END)
    assert grasp is not None and r.held == k, "the drawing grasp holds it"
    gd.end_task()
    assert gd.world.resets == []


@pytest.mark.parametrize("inward", [0.30])
def test_no_drag_for_a_stick_already_near(inward):
    """A stick 0.30 m from the pan axis is not dragged (the drawing grasp works there)."""
    s = scenario_from_dict(SHORT_STICK_TOO_FAR_IN)
    spec, c, u, z = _axis(s, "short_stick")
    c = np.array([c[0], 0.88 - 0.12 - inward, z])
    assert plan_drag(s, replace(spec, pose=(c[0], c[1], spec.pose[2])), c, u, z, SIDE_STAND, HOME_POSTURE) is None
