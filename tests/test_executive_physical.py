"""Imagine, then act (issue 6), in the physical world: the example scenarios solved in the Drake
simulation from the learnt memory (Betty's hook and the two sticks: test_tool_paradigms.py,
test_two_sticks.py). A file of its own, so that the test workers share these long runs out."""

import numpy as np
import pytest
from recording import animation_tracks
from solve_helpers import example_scenario as _scenario
from solve_helpers import strip_timing as _strip_timing

from gnosys_drake.mind.solve import solve
from gnosys_drake.viz.scene import run_solve

PENETRATION_BOUND_MM = 2.0  # issue 13 item 3: no object deeper into the table, groove or floor


@pytest.fixture(scope="module")
def push_move_reach(repo_root, learnt_memory, tmp_path_factory):
    """One physical solve of Push–Move–Reach, recorded, for every check of it here (~50 s)."""
    s = _scenario(repo_root, "push_move_reach")
    html = tmp_path_factory.mktemp("pmr") / "push_move_reach.html"
    report = run_solve(s, learnt_memory, html=html)
    return s, report, animation_tracks(html.read_text())


def test_push_move_reach_physically(push_move_reach):
    """Fig. 17.14 in the physical world: the ball ends in the closed gripper, above the table."""
    s, report, _ = push_move_reach
    assert report["outcome"] == "success", report["reason"]
    final = report["final"]
    assert final["held"] == "green_ball"
    assert final["objects"]["green_ball"][2] > s.table.height + 0.03, "lifted above the table"
    assert report["physical"]["actions"] == len(report["plan"])
    assert report["physical"]["failed_attempts"] == 0, "the robot has experienced this trap: no failed attempt"
    # The pushing grip is reached by manipulation (docs/decisions.md, "Grips by manipulation"):
    # nothing is written into the world's state during the solve (the guard would raise).
    assert report["physical"]["resets"] == 0, report["physical"]["reset_what"]


def test_push_move_reach_reports_imagined_beside_real(push_move_reach):
    """Each step acted, its imagined outcome beside the physical one (mind/outcomes.py): the
    walks end where the map said, the push leaves the ball near where the pushing SMS
    anticipated, and the hand holds what the plan imagined after every step."""
    report = push_move_reach[1]
    steps = report["steps"]
    assert [s["skill"] for s in steps] == [s["skill"] for s in report["plan"]]
    assert all(s["attempt"] == 0 and "failed" not in s for s in steps)
    assert all(s["difference"]["held_as_imagined"] for s in steps if "held_as_imagined" in s["difference"])
    walks = [s["difference"] for s in steps if s["skill"] == "move"]
    assert walks and all(d["base_m"] < 0.02 and d["heading_deg"] < 3.0 for d in walks), walks
    (push,) = [s for s in steps if s["skill"] == "push"]
    assert push["difference"]["object_x_m"] < 0.05, push  # the anticipation error of one push episode


def test_push_move_reach_reports_its_deepest_penetration(push_move_reach):
    """The penetration measure (world/penetration.py, tests/test_penetration.py) over the solve."""
    physical = push_move_reach[1]["physical"]
    assert physical["max_penetration_mm"] > 0.0 and physical["max_penetration_object"] in ("blue_stick", "green_ball")


def test_push_move_reach_recording_plays_the_imagined_push_beside_the_real_one(push_move_reach):
    """The ghost (mind/ghost.py) slides the ball through the pushing SMS's anticipated places
    (17.13), one per imagined push, while the real ball is pushed over the same recorded time;
    both end within the push's anticipation error of each other."""
    s, report, tracks = push_move_reach
    (push,) = [st for st in report["plan"] if st["skill"] == "push"]
    ghost = tracks["/drake/imagined/green_ball/green_ball"][".position"]
    real = tracks["/drake/real/green_ball/green_ball"][".position"]
    xs = [v[0] for _, v in ghost]
    assert all(any(abs(x - p) < 1e-4 for x in xs) for p in push["path"]), "every anticipated place is drawn"
    assert abs(xs[-1] - push["anticipated_x"]) < 1e-4
    # The last imagined push's key, then the lift that ends the step: the real push ends there too.
    times = [t for t, _ in ghost]
    k = next(i for i, (_, v) in enumerate(ghost) if abs(v[0] - push["anticipated_x"]) < 1e-4)
    t_end = times[k + 1]
    at_end = min(real, key=lambda key: abs(key[0] - t_end))[1]
    assert abs(at_end[0] - push["anticipated_x"]) < 0.05, "the real ball is pushed meanwhile, to about there"
    assert len({round(t, 3) for t, _ in ghost}) > len(push["path"])


def test_push_move_reach_keeps_objects_within_2mm(push_move_reach):
    """Full contact geometry (docs/decisions.md, "Full contact geometry of tools"): the sloping
    pushing stick rests on no lip, the stick put down level is not dropped, and the ball grasp's
    squeeze does not press the ball into the groove's floor (SAP's near-rigid threshold 0.3)."""
    physical = push_move_reach[1]["physical"]
    print(f"push_move_reach: deepest {physical['max_penetration_mm']:.3f} mm ({physical['max_penetration_object']})")
    assert physical["max_penetration_mm"] <= PENETRATION_BOUND_MM, physical


def test_playground_reach_physically(repo_root, learnt_memory, tmp_path):
    """The walk to the red ball goes round it (and round the cylinders where it can): the hand
    gets to the ball where it lay, first time. Recorded, the imagined run plays beside it as a
    ghost (mind/ghost.py): the imagined walk keeps pace with the real one and ends at the stand
    the plan chose, where the real base ends too."""
    s = _scenario(repo_root, "playground")
    html = tmp_path / "playground.html"
    report = run_solve(s, learnt_memory, html=html)
    assert report["outcome"] == "success", report["reason"]
    assert report["physical"]["failed_attempts"] == 0, report["physical"]["failures"]
    assert report["physical"]["resets"] == 0, "a reach without a tool writes nothing into the world"
    ph = report["physical"]
    print(f"playground: deepest {ph['max_penetration_mm']:.3f} mm ({ph['max_penetration_object']})")
    assert report["physical"]["max_penetration_mm"] <= PENETRATION_BOUND_MM, report["physical"]
    ball = np.array(report["final"]["objects"]["red_ball"])
    assert np.hypot(*(ball[:2] - s.object("red_ball").pose[:2])) < 0.01, "the walk did not knock the ball"
    tracks = animation_tracks(html.read_text())
    ghost, real = (tracks[f"/drake/{p}/gnosys_base/base_link"][".position"] for p in ("imagined", "real"))
    (walk,) = [st for st in report["plan"] if st["skill"] == "move"]
    stand = np.asarray(walk["to"])
    assert len(ghost) >= 3, "the imagined walk is drawn along its path, not as a jump"
    assert np.hypot(*(ghost[-1][1][:2] - stand[:2])) < 1e-3, "the ghost ends at the imagined stand"
    assert np.hypot(*(real[-1][1][:2] - stand[:2])) < 0.02, "and the real base ends beside it"
    assert abs(ghost[-1][0] - real[-1][0]) < report["physical"]["sim_seconds"], "one recording, one clock"
    (step,) = [st for st in report["steps"] if st["skill"] == "move"]
    ghost_ball = tracks["/drake/imagined/red_ball/red_ball"][".position"]
    assert ghost_ball[-1][1][2] > ghost_ball[0][1][2] - 1e-6 and step["attempt"] == 0


@pytest.mark.parametrize("name", ["trap_case_1", "trap_case_2", "trap_case_3"])
def test_the_trap_cases_physically(repo_root, learnt_memory, name):
    """The chapter's three trap cases in the physical world: pushed away from the trap, the
    ball ends in the closed gripper, lifted, with no failed attempt (the robot has met traps)."""
    s = _scenario(repo_root, name)
    report = solve(s, learnt_memory)
    assert report["outcome"] == "success", report["reason"]
    assert report["final"]["held"] == "green_ball"
    assert report["final"]["objects"]["green_ball"][2] > s.table.height + 0.03
    assert report["physical"]["failed_attempts"] == 0, report["physical"]["failures"]
    assert report["physical"]["contradictions"] == 0
    assert report["physical"]["resets"] == 0, report["physical"]["reset_what"]  # the grip by manipulation
    ph = report["physical"]
    print(f"{name}: deepest {ph['max_penetration_mm']:.3f} mm ({ph['max_penetration_object']})")
    assert report["physical"]["max_penetration_mm"] <= PENETRATION_BOUND_MM, report["physical"]


def test_stacking_physically(repo_root, learnt_memory):
    s = _scenario(repo_root, "stacking")
    a = solve(s, learnt_memory)
    assert a["outcome"] == "success", a["reason"]
    y, p = (np.array(a["final"]["objects"][n]) for n in ("yellow_cylinder", "purple_cylinder"))
    assert np.hypot(*(y[:2] - p[:2])) < 0.02 and abs(y[2] - p[2] - 0.09) < 0.01, "resting on the purple one"
    assert a["physical"]["resets"] == 0 and a["physical"]["reset_what"] == []
    assert a["physical"]["failed_attempts"] == 0, a["physical"]["failures"]
    print(f"stacking: deepest {a['physical']['max_penetration_mm']:.3f} mm ({a['physical']['max_penetration_object']})")
    assert a["physical"]["max_penetration_mm"] <= PENETRATION_BOUND_MM, a["physical"]
    b = solve(s, learnt_memory)
    assert _strip_timing(a) == _strip_timing(b), "same seed, same physical run"
