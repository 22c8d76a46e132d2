"""Bad scenario files get one line naming the field and the problem; the CLI exits 2, no traceback."""

import subprocess
import sys

import pytest

from gnosys_drake.world.scenario import ScenarioError, load_scenario, parse_scenario

GOOD = """
name: t
traps:
  - {at: 0.7}
objects:
  - {name: green_ball, type: ball, place: groove, at: 0.5}
  - {name: blue_stick, type: stick, length: 0.7, place: table, pose: [0.0, -0.45, 0.0]}
robot: {pose: [0.0, -0.93, 1.5707963]}
goal: {type: grasp, object: green_ball}
"""

BAD = {
    "unknown field": (GOOD + "colour: red\n", "colour: unknown field"),
    "wrong type": (GOOD.replace("length: 0.7", "length: long"), "objects[1].length: must be a number"),
    "trap outside 0..1": (GOOD.replace("{at: 0.7}", "{at: 1.3}"), "traps[0].at: must be at most 1"),
    "trap half outside": (GOOD.replace("{at: 0.7}", "{at: 0.99}"), "traps[0].at: the trap"),
    "object inside the table": (
        GOOD.replace("place: table, pose: [0.0, -0.45, 0.0]", "place: floor, pose: [0.0, -0.45, 0.0]"),
        "inside the table",
    ),
    "goal names a missing object": (
        GOOD.replace("object: green_ball}", "object: red_ball}"),
        "goal.object: no object named 'red_ball'",
    ),
    "yaml syntax error": (GOOD.replace("traps:", "traps: [unclosed"), "YAML syntax error at line"),
    "ball over a trap": (GOOD.replace("{at: 0.7}", "{at: 0.5}"), "starts over traps[0]"),
    "robot in the table": (
        GOOD.replace("[0.0, -0.93, 1.5707963]", "[0.0, -0.5, 0.0]"),
        "robot.pose: the base overlaps the table",
    ),
    "duplicate names": (GOOD.replace("name: blue_stick", "name: green_ball"), "duplicate object name"),
    "not a mapping": ("- just\n- a list\n", "must be a mapping"),
    "unknown physics part": (GOOD + "physics: {engine: {}}\n", "physics.engine: unknown field"),
    "unknown plant field": (GOOD + "physics: {plant: {timestep: 0.001}}\n", "physics.plant.timestep: unknown field"),
    "continuous plant": (GOOD + "physics: {plant: {time_step: 0}}\n", "physics.plant.time_step: must be positive"),
    "contact approximation without constraints": (
        GOOD + "physics: {plant: {discrete_contact_approximation: tamsi}}\n",
        "physics.plant.discrete_contact_approximation: must be one of sap",
    ),
    "unknown integrator": (
        GOOD + "physics: {simulator: {integration_scheme: leapfrog}}\n",
        "physics.simulator.integration_scheme: must be one of",
    ),
    "simulator flag not a boolean": (
        GOOD + "physics: {simulator: {use_error_control: 1}}\n",
        "physics.simulator.use_error_control: must be true or false",
    ),
}


def test_good_scenario_loads():
    s = parse_scenario(GOOD, "good.yaml")
    assert s.object("green_ball").pose[0] == pytest.approx(s.table.groove_x(0.5))


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_scenario_one_clear_error(case):
    text, expected = BAD[case]
    with pytest.raises(ScenarioError) as info:
        parse_scenario(text, "s.yaml")
    message = str(info.value)
    assert "\n" not in message
    assert expected in message, message


def test_every_example_scenario_is_valid(repo_root):
    files = sorted((repo_root / "scenarios").glob("*.yaml"))
    assert len(files) >= 10
    for f in files:
        load_scenario(f)


@pytest.mark.parametrize("case", ["unknown field", "yaml syntax error", "goal names a missing object"])
def test_cli_exits_2_with_one_line(tmp_path, case):
    path = tmp_path / "bad.yaml"
    path.write_text(BAD[case][0])
    result = subprocess.run(
        [sys.executable, "-m", "gnosys_drake.cli", "show", str(path), "--html", str(tmp_path / "o.html")],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 2
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and "Traceback" not in result.stderr, result.stderr
    assert BAD[case][1] in lines[0]


def test_cli_usage_errors_exit_2(tmp_path):
    for args in (["frobnicate"], ["show"], ["bench", "nonsense"], ["show", str(tmp_path / "missing.yaml")]):
        result = subprocess.run(
            [sys.executable, "-m", "gnosys_drake.cli", *args], capture_output=True, text=True, timeout=120
        )
        assert result.returncode == 2, args
        assert "Traceback" not in result.stderr
