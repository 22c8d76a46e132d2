"""Imagine, then act (issue 6): every example scenario's outcome, decided by the executive from
the learnt memory (the solvable ones verified physically: test_executive_physical.py)."""

import json

import numpy as np
import pytest
from solve_helpers import example_scenario as _scenario
from solve_helpers import strip_timing as _strip_timing

from gnosys_drake.mind.solve import solve
from gnosys_drake.world.scenario import Trap

SOLVABLE = [
    "push_move_reach",
    "trap_case_1",
    "trap_case_2",
    "trap_case_3",
    "stacking",
    "playground",
    "two_sticks",
]
# magnetic_sticks.yaml is solvable by a memory whose play found that sticks looking like its red
# ones join, and only by such a memory (play's worlds vary the magnetic sticks' colour):
# test_tool_paradigms.py checks that its outcome follows the memory's rule.
IMPOSSIBLE = {
    "two_traps": "traps at 0.35, 0.70 of the groove block both ends",
    "no_long_tool": "no stick, alone or joined, is long enough",
    "outside_playground": "lies outside the playground",
}


@pytest.mark.parametrize("name", SOLVABLE)
def test_solvable_scenarios_get_a_plan_in_imagination(repo_root, learnt_memory, name):
    report = solve(_scenario(repo_root, name), learnt_memory, imagine_only=True)
    assert report["outcome"] == "success", report["reason"]
    assert report["physical"]["actions"] == 0
    skills = [s["skill"] for s in report["plan"]]
    if name.startswith(("push_move_reach", "trap_case")):
        assert skills == ["move", "grasp", "push", "release", "move", "grasp"], skills
        assert report["plan"][1]["object"] == "blue_stick" and report["plan"][2]["object"] == "green_ball"
    if name == "two_sticks":
        # The short stick brings the long one within reach; the long one pushes the ball.
        assert [s["object"] for s in report["plan"] if s["skill"] == "grasp"][:2] == ["short_stick", "long_stick"]
        assert any(
            s["skill"] == "push" and s["object"] == "green_ball" and s["with"] == "long_stick" for s in report["plan"]
        )


def test_the_push_goes_away_from_the_trap(repo_root, learnt_memory):
    ends = {}
    for name in ("push_move_reach", "trap_case_1", "trap_case_2", "trap_case_3"):
        report = solve(_scenario(repo_root, name), learnt_memory, imagine_only=True)
        ends[name] = next(s["to_end"] for s in report["plan"] if s["skill"] == "push")
    # Traps at 0.75, 0.73, 0.55 lie right of the ball: push left; at 0.21, left of it: push right.
    assert ends == {"push_move_reach": -1, "trap_case_1": -1, "trap_case_2": -1, "trap_case_3": 1}


@pytest.mark.parametrize("name", sorted(IMPOSSIBLE))
def test_impossible_goals_are_known_before_acting(repo_root, learnt_memory, name):
    report = solve(_scenario(repo_root, name), learnt_memory)  # not imagine-only: it may act
    assert report["outcome"] == "impossible"
    assert IMPOSSIBLE[name] in report["reason"], report["reason"]
    assert report["physical"]["actions"] == 0 and report["plan"] == []


def test_a_moved_trap_gets_a_different_correct_plan_without_relearning(repo_root, learnt_memory):
    before = learnt_memory.header()["sha256"]
    pmr = _scenario(repo_root, "push_move_reach")
    moved = pmr.with_traps([Trap(at=0.25)])
    plan_a = solve(pmr, learnt_memory, imagine_only=True)["plan"]
    plan_b = solve(moved, learnt_memory, imagine_only=True)["plan"]

    def end(plan):
        return next(s["to_end"] for s in plan if s["skill"] == "push")

    assert end(plan_a) == -1 and end(plan_b) == 1
    assert learnt_memory.header()["sha256"] == before, "imagination learns nothing"


def test_same_seed_same_report(repo_root, learnt_memory):
    s = _scenario(repo_root, "trap_case_1")
    a = _strip_timing(solve(s, learnt_memory, imagine_only=True))
    b = _strip_timing(solve(s, learnt_memory, imagine_only=True))
    assert json.dumps(a, sort_keys=True) == json.dumps(b, sort_keys=True)


def test_walks_see_the_objects_lying_on_the_floor(repo_root):
    """What a walk goes round: the objects on the floor (from the scenario, or as perceived:
    a stick that fell to the floor, at its yaw), not those on the table, not the held one."""
    from pydrake.math import RigidTransform, RollPitchYaw

    from gnosys_drake.mind.imagination import FLOOR_OBJECT_CLEARANCE as c
    from gnosys_drake.mind.imagination import floor_object_boxes
    from gnosys_drake.world.ports import pose_to_vector

    s = _scenario(repo_root, "playground")
    boxes = floor_object_boxes(s)
    np.testing.assert_allclose(
        boxes,
        [
            [1.0, 1.0, 0.025 + c, 0.025 + c, 0.0],
            [-1.1, 0.9, 0.03 + c, 0.03 + c, 0.0],
            [1.1, -1.0, 0.035 + c, 0.035 + c, 0.0],
        ],
        atol=1e-9,
    )
    poses = []
    for spec in s.objects:
        xyz = [spec.pose[0], spec.pose[1], 0.5 if spec.place != "floor" else 0.02]
        if spec.name == "blue_stick":  # fallen off the table, turned 30°
            xyz, yaw = [0.2, -0.8, 0.01], np.deg2rad(30.0)
        else:
            yaw = spec.pose[2]
        poses.append(pose_to_vector(RigidTransform(RollPitchYaw(0.0, 0.0, yaw), xyz)))
    seen = floor_object_boxes(s, np.concatenate(poses), held="red_ball")
    assert len(seen) == 3  # the stick, the two cylinders; not the held ball, not the table's
    stick = s.object("blue_stick")  # the first of them in the scenario's order
    np.testing.assert_allclose(
        seen[0], [0.2, -0.8, stick.length / 2 + c, stick.thickness / 2 + c, np.deg2rad(30.0)], atol=1e-9
    )


def test_a_memory_of_another_layout_is_one_clear_error(tmp_path, repo_root, learnt_memory):
    import subprocess
    import sys

    from gnosys_drake.robot.memory import Memory

    old = Memory()
    for name, section in learnt_memory.sections.items():
        arrays = {k: v for k, v in section.arrays.items() if not (name == "trap_experiences" and k == "losses")}
        old.put(name, arrays, section.params, section.seed)
    old.save(tmp_path)
    result = subprocess.run(
        [
            sys.executable,
            "-m",
            "gnosys_drake.cli",
            "solve",
            str(repo_root / "scenarios" / "two_traps.yaml"),
            "--memory",
            str(tmp_path),
            "--imagine-only",
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert "run `gnosys-drake learn` again" in result.stderr.strip().splitlines()[-1]
