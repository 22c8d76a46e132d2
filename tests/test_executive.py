"""Imagine, then act (issue 6): every example scenario's outcome, decided by the executive from
the learnt memory; the solvable ones verified physically in the Drake simulation."""

import json
from dataclasses import replace

import numpy as np
import pytest

from gnosys_drake.mind.solve import solve
from gnosys_drake.world.scenario import Trap, load_scenario

SOLVABLE = ["push_move_reach", "trap_case_1", "trap_case_2", "trap_case_3", "stacking", "playground", "two_sticks", "magnetic_sticks"]
IMPOSSIBLE = {
    "two_traps": "traps at 0.35, 0.70 of the groove block both ends",
    "no_long_tool": "no stick, alone or joined, is long enough",
    "outside_playground": "lies outside the playground",
}
TIMING = {"seconds", "wall_seconds", "sim_seconds"}


def _scenario(repo_root, name):
    return load_scenario(repo_root / "scenarios" / f"{name}.yaml")


def _strip_timing(report):
    if isinstance(report, dict):
        return {k: _strip_timing(v) for k, v in report.items() if k not in TIMING}
    if isinstance(report, list):
        return [_strip_timing(v) for v in report]
    return report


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
        assert any(s["skill"] == "push" and s["object"] == "green_ball" and s["with"] == "long_stick" for s in report["plan"])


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
    end = lambda plan: next(s["to_end"] for s in plan if s["skill"] == "push")
    assert end(plan_a) == -1 and end(plan_b) == 1
    assert learnt_memory.header()["sha256"] == before, "imagination learns nothing"


def test_same_seed_same_report(repo_root, learnt_memory):
    s = _scenario(repo_root, "trap_case_1")
    a = _strip_timing(solve(s, learnt_memory, imagine_only=True))
    b = _strip_timing(solve(s, learnt_memory, imagine_only=True))
    assert json.dumps(a, sort_keys=True) == json.dumps(b, sort_keys=True)


def test_push_move_reach_physically(repo_root, learnt_memory):
    """Fig. 17.14 in the physical world: the ball ends in the closed gripper, above the table."""
    s = _scenario(repo_root, "push_move_reach")
    report = solve(s, learnt_memory)
    assert report["outcome"] == "success", report["reason"]
    final = report["final"]
    assert final["held"] == "green_ball"
    assert final["objects"]["green_ball"][2] > s.table.height + 0.03, "lifted above the table"
    assert report["physical"]["actions"] == len(report["plan"])
    assert report["physical"]["failed_attempts"] == 0, "the robot has experienced this trap: no failed attempt"


def test_stacking_physically(repo_root, learnt_memory):
    s = _scenario(repo_root, "stacking")
    a = solve(s, learnt_memory)
    assert a["outcome"] == "success", a["reason"]
    y, p = (np.array(a["final"]["objects"][n]) for n in ("yellow_cylinder", "purple_cylinder"))
    assert np.hypot(*(y[:2] - p[:2])) < 0.02 and abs(y[2] - p[2] - 0.09) < 0.01, "resting on the purple one"
    b = solve(s, learnt_memory)
    assert _strip_timing(a) == _strip_timing(b), "same seed, same physical run"


def test_a_memory_of_another_layout_is_one_clear_error(tmp_path, repo_root, learnt_memory):
    import subprocess
    import sys

    from gnosys_drake.mind.memory import Memory

    old = Memory()
    for name, section in learnt_memory.sections.items():
        arrays = {k: v for k, v in section.arrays.items() if not (name == "trap_experiences" and k == "losses")}
        old.put(name, arrays, section.params, section.seed)
    old.save(tmp_path)
    result = subprocess.run([sys.executable, "-m", "gnosys_drake.cli", "solve", str(repo_root / "scenarios" / "two_traps.yaml"),
                             "--memory", str(tmp_path), "--imagine-only"], capture_output=True, text=True, timeout=300)
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert "run `gnosys-drake learn` again" in result.stderr.strip().splitlines()[-1]
