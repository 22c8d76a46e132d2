"""Tool need from the PMP (issue 14, item 4): whether a stick is long enough to push with, and
whether one stick can draw another in, are answered by relaxations of arm + stick, and the
reasons of an impossible goal quote the case-(b) shortfall."""

import re
from dataclasses import replace

import numpy as np
import pytest

from gnosys_drake.mind.imagination import Imagination
from gnosys_drake.mind.solve import solve
from gnosys_drake.skills.push import GRIP_FROM_TIP
from gnosys_drake.world.scenario import Perception, load_scenario, scenario_from_dict

NEAR = (0.0, -0.93, np.pi / 2)  # the robot beside the table's −y edge, facing it
FAR = (0.0, 0.93, -np.pi / 2)  # … and beside the +y edge


def _layout(sticks, robot):
    """The ball in the middle of the groove, the sticks (name, length, (x, y, yaw)) on the table."""
    return scenario_from_dict(
        {
            "name": "tool_need",
            "seed": 3,
            "objects": [
                {"name": "green_ball", "type": "ball", "color": "green", "place": "groove", "at": 0.5},
                *(
                    {"name": n, "type": "stick", "color": "blue", "length": L, "place": "table", "pose": list(p)}
                    for n, L, p in sticks
                ),
            ],
            "robot": {"pose": list(robot)},
            "goal": {"type": "grasp", "object": "green_ball"},
        }
    )


def _quoted_shortfall(reason: str) -> float:
    m = re.search(r"leaves its tip (\d+\.\d+) m short of the pushing posture", reason)
    assert m, reason
    return float(m.group(1))


def test_the_pmp_shortfall_is_what_the_pushing_grip_lacks(repo_root, learnt_memory):
    """Held in the pushing grip (the hand GRIP_FROM_TIP behind the tip, where pushing was learnt;
    a short stick held 5 cm from its back end), a stick of length L leaves the tip
    GRIP_FROM_TIP − (L − 0.05) short: the relaxation's residual agrees with that geometry."""
    scenario = load_scenario(repo_root / "scenarios" / "push_move_reach.yaml")
    im = Imagination.from_memory(scenario, learnt_memory)
    lengths = np.array([0.20, 0.25, 0.30, 0.35, 0.38, 0.40, 0.45, 0.70, 0.90])
    short = im.push_shortfall(lengths)
    lacks = np.maximum(GRIP_FROM_TIP - (lengths - 0.05), 0.0)
    assert short == pytest.approx(lacks, abs=0.005)
    assert np.all(short[lengths >= 0.40] == 0.0) and np.all(short[lengths < 0.39] > 0.005)
    assert im.trials == 2  # the pushing posture's hand, then every length in one batch


def test_a_stick_just_too_short_is_refused_with_the_pmp_shortfall(learnt_memory):
    short = solve(_layout([("blue_stick", 0.37, (0.0, -0.45, 0.0))], NEAR), learnt_memory, imagine_only=True)
    assert short["outcome"] == "impossible" and short["plan"] == []
    assert "no stick, alone or joined, is long enough" in short["reason"]
    assert "the blue stick (0.37 m)" in short["reason"], short["reason"]
    assert _quoted_shortfall(short["reason"]) == pytest.approx(0.40 - 0.37, abs=0.01)

    enough = solve(_layout([("blue_stick", 0.41, (0.0, -0.45, 0.0))], NEAR), learnt_memory, imagine_only=True)
    assert enough["outcome"] == "success", enough["reason"]
    assert any(s["skill"] == "push" and s["with"] == "blue_stick" for s in enough["plan"])


def test_the_longest_stick_quoted_is_one_the_robot_can_get(learnt_memory):
    """A 0.70 m stick it cannot get (across the groove from where it holds the short one, whose
    tip cannot get behind it) and a 0.25 m one it can: the reason quotes the short one's
    shortfall and says why the long one does not help, never that the robot can get 0.70 m."""
    layout = _layout([("short_stick", 0.25, (0.3, -0.45, 0.0)), ("long_stick", 0.70, (0.0, 0.12, 0.0))], NEAR)
    report = solve(layout, learnt_memory, imagine_only=True)
    reason = report["reason"]
    assert report["outcome"] == "impossible" and report["plan"] == []
    assert "the short stick (0.25 m)" in reason and _quoted_shortfall(reason) == pytest.approx(0.15, abs=0.01)
    assert "the long stick (0.70 m) is long enough, but it is" in reason, reason
    assert re.search(r"the short stick's tip ends \d+\.\d+ m short of getting behind it", reason), reason


def test_the_far_side_two_stick_layout_gets_a_plan(learnt_memory):
    """Issue 15's self-contradicting case: the robot and the sticks on the +y side. The short
    stick draws the long one toward the robot, on the +y side (not to the −y edge)."""
    layout = _layout([("short_stick", 0.30, (0.0, 0.48, 0.0)), ("long_stick", 0.70, (0.0, 0.12, 0.0))], FAR)
    report = solve(layout, learnt_memory, imagine_only=True)
    assert report["outcome"] == "success", report["reason"]
    draw = next(s for s in report["plan"] if s["skill"] == "push" and s["object"] == "long_stick")
    assert draw["with"] == "short_stick"
    assert 0.2 < draw["draw_to"][1] < 0.6, draw  # drawn toward the robot, still on the table
    assert any(
        s["skill"] == "push" and s["object"] == "green_ball" and s["with"] == "long_stick" for s in report["plan"]
    )


def test_a_long_stick_out_of_reach_is_not_called_too_short(learnt_memory):
    """The far-side layout with the 0.70 m stick alone, beyond the hand's reach from every stand:
    impossible, and the reason says so, not that no stick is long enough."""
    report = solve(_layout([("long_stick", 0.70, (0.0, 0.12, 0.0))], FAR), learnt_memory, imagine_only=True)
    assert report["outcome"] == "impossible"
    reason = report["reason"]
    assert "long enough to push" not in reason and "can get is 0.70" not in reason, reason
    m = re.search(r"the long stick \(0\.70 m\) is long enough, but it is (\d+\.\d+) m beyond the hand's reach", reason)
    assert m and float(m.group(1)) > 0.0, reason
    assert "no stick the robot can get could draw it in" in reason


def test_a_stick_is_not_drawn_over_the_groove(learnt_memory):
    """The long stick just beyond the groove from where the robot holds the short one: drawn
    toward the robot it would fall into the groove, so no plan draws it, and the reason says so.
    Held in the drawing grip made by manipulation (across the fingers, its tip below the hand:
    docs/decisions.md, "Grips by manipulation") the short stick's tip does not even get behind
    it there, and the reason says that first."""
    layout = _layout([("short_stick", 0.30, (0.0, -0.45, 0.0)), ("long_stick", 0.70, (0.0, 0.05, 0.0))], NEAR)
    report = solve(layout, learnt_memory, imagine_only=True)
    assert report["outcome"] == "impossible", report["plan"]
    reason = report["reason"]
    assert "the groove lies between it and where the robot holds the short stick" in reason or re.search(
        r"the short stick's tip ends \d+\.\d+ m short of getting behind it", reason
    ), reason


def test_drawing_ends_where_the_pmp_says_the_hand_reaches_the_stick(repo_root, learnt_memory):
    scenario = load_scenario(repo_root / "scenarios" / "two_sticks.yaml")
    report = solve(scenario, learnt_memory, imagine_only=True)
    draw = next(s for s in report["plan"] if s["skill"] == "push" and s["object"] == "long_stick")
    im = Imagination.from_memory(scenario, learnt_memory)
    stand = report["plan"][0]["to"]
    to = np.array(draw["draw_to"])
    assert im.hand_reach(stand, [to], orientation=((0.0, 0.0, 1.0), (1.0, 0.0, 0.0)))[0] <= 0.005
    # Not drawn farther than the short stick's tip can press on it, nor less than needed.
    long_y = scenario.object("long_stick").pose[1]
    assert -0.6 < to[1] < long_y - 0.1


def test_no_stick_at_all_is_said(learnt_memory):
    """The shortfall quoted is the perceived ball's. The true one is 0.1356 m, just above a
    rounding edge; the ball is perceived to σ/√16 = 0.75 mm after the 0.7 s look (seeds 0–7
    quoted 0.1342–0.1356), so the quote is the exact scene's (noise off) or one cent below."""
    pattern = r"the green ball is (\d+\.\d+) m beyond the hand's reach and there is no stick to push it with"
    layout = _layout([], NEAR)
    exact = solve(replace(layout, perception=Perception(0.0, 0.0)), learnt_memory, imagine_only=True)
    m = re.fullmatch(pattern, exact["reason"])
    assert exact["outcome"] == "impossible" and m and m.group(1) == "0.14", exact["reason"]
    report = solve(layout, learnt_memory, imagine_only=True)
    assert report["outcome"] == "impossible"
    m = re.fullmatch(pattern, report["reason"])
    assert m and float(m.group(1)) in (0.13, 0.14), report["reason"]
