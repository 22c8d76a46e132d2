"""The scenario generator (issue 15): valid files, the same bytes from the same seed, expected
outcomes that agree with cases checked by hand, and the CLI's errors."""

import json
import subprocess
import sys

import pytest

from gnosys_drake.generate import (
    FAMILIES,
    MANIFEST,
    Redraw,
    Truth,
    family_rng,
    generate,
    read_manifest,
    scenario_yaml,
    write_families,
)
from gnosys_drake.world.scenario import load_scenario, scenario_from_dict

BALL = {"name": "green_ball", "type": "ball", "place": "groove"}
LONG_STICK = {"name": "blue_stick", "type": "stick", "length": 0.7, "place": "table", "pose": [0.0, -0.45, 0.0]}


@pytest.fixture(scope="module")
def truth():
    return Truth()


@pytest.fixture(scope="module")
def generated(tmp_path_factory, truth):
    folder = tmp_path_factory.mktemp("generated")
    manifest = write_families(list(FAMILIES), 1, 5, folder, truth=truth)
    return folder, manifest


def _expect(truth, data):
    return truth.goal(scenario_from_dict({"name": "hand", **data}))


def test_every_family_writes_loadable_files_and_a_separate_manifest(generated):
    folder, manifest = generated
    entries = read_manifest(folder)
    assert sorted(entries) == sorted(p.name for p in folder.glob("*.yaml"))
    assert {e["family"] for e in entries.values()} == set(FAMILIES)
    for name, entry in entries.items():
        text = (folder / name).read_text()
        scenario = load_scenario(folder / name)
        assert scenario.name == name.removesuffix(".yaml") and scenario.goal is not None
        assert entry["expected"] in ("success", "impossible") and entry["why"]
        # The Mind reads the scenario only: nothing of the expected outcome is in it.
        assert "expected" not in text and entry["why"] not in text and "impossible" not in text
    assert json.loads((folder / MANIFEST).read_text())["seed"] == 5


def test_same_seed_same_bytes_and_a_family_drawn_alone_as_in_all(generated, tmp_path, truth):
    folder, _ = generated
    again = tmp_path / "again"
    # Three families drawn again, not all nine: each family's draws come from its own generator
    # (family_rng), so written alone they must give the same bytes as written with the rest.
    some = ["two_traps", "two_sticks", "floor_stack"]
    write_families(some, 1, 5, again, truth=truth)
    for path in again.glob("*.yaml"):
        assert path.read_bytes() == (folder / path.name).read_bytes(), path.name
    assert len(list(again.glob("*.yaml"))) == len(some)
    alone = generate("two_traps", family_rng("two_traps", 5, 0), index=0, truth=truth)
    assert scenario_yaml(alone.data) == (folder / "two_traps_000.yaml").read_text()
    other = generate("two_traps", family_rng("two_traps", 6, 0), index=0, truth=truth)
    assert other.data != alone.data


def test_two_traps_round_the_ball_is_impossible(truth):
    traps = [{"at": 0.40, "length": 0.08}, {"at": 0.60, "length": 0.08}]
    got = _expect(truth, {"traps": traps, "objects": [{**BALL, "at": 0.5}, LONG_STICK], "goal": _grasp()})
    assert got.outcome == "impossible" and "block both ends" in got.why
    # Both traps on one side: the other end is free.
    traps = [{"at": 0.60, "length": 0.08}, {"at": 0.72, "length": 0.08}]
    got = _expect(truth, {"traps": traps, "objects": [{**BALL, "at": 0.5}, LONG_STICK], "goal": _grasp()})
    assert got.outcome == "success" and "−x end" in got.why and "+x" not in got.why


def test_a_goal_beyond_the_walls_is_impossible(truth):
    ball = {"name": "red_ball", "type": "ball", "place": "floor", "pose": [2.2, 0.3, 0.0]}
    for goal in (_grasp("red_ball"), {"type": "fetch", "object": "red_ball", "place": [1.0, 1.0]}):
        got = _expect(truth, {"objects": [ball], "goal": goal})
        assert got.outcome == "impossible" and "beyond the walls" in got.why
    inside = {**ball, "pose": [1.0, 1.0, 0.0]}
    got = _expect(truth, {"objects": [inside], "goal": {"type": "fetch", "object": "red_ball", "place": [0.3, 2.0]}})
    assert got.outcome == "impossible" and "beyond the walls" in got.why
    assert _expect(truth, {"objects": [inside], "goal": _grasp("red_ball")}).outcome == "success"


def test_a_ball_near_an_end_with_no_trap_is_within_reach(truth):
    for at in (0.08, 0.92):
        got = _expect(truth, {"objects": [{**BALL, "at": at}], "goal": _grasp()})
        assert got.outcome == "success" and "within the hand's reach" in got.why
    # Mid-groove with no stick: out of reach and nothing to push with.
    got = _expect(truth, {"objects": [{**BALL, "at": 0.5}], "goal": _grasp()})
    assert got.outcome == "impossible" and "no stick" in got.why


def test_draws_at_a_reach_limit_are_kept_out(truth):
    b_minus, _, _ = truth.groove_zones(scenario_from_dict({"name": "z", "objects": [{**BALL, "at": 0.1}]}), _ball())
    at = (b_minus + 0.78) / 1.56  # the ball exactly at the −x end's reach limit
    with pytest.raises(Redraw):
        _expect(truth, {"objects": [{**BALL, "at": at}, LONG_STICK], "goal": _grasp()})
    with pytest.raises(Redraw):  # a stick about as long as pushing needs
        stick = {**LONG_STICK, "length": 0.40}
        _expect(truth, {"objects": [{**BALL, "at": 0.5}, stick], "goal": _grasp()})


def test_a_floor_target_by_a_wall_is_kept_out_as_one_by_the_table(truth):
    """The generator models the chassis, not the arm's links: a floor ball 7 cm from a wall (whose
    stands all have the unfolding arm strike it) is ambiguous, as one that near the table is."""
    ball = {"name": "red_ball", "type": "ball", "place": "floor"}
    with pytest.raises(Redraw, match="from a wall"):
        _expect(truth, {"objects": [{**ball, "pose": [0.4255, -1.3802, 0.0]}], "goal": _grasp("red_ball")})
    got = _expect(truth, {"objects": [{**ball, "pose": [0.4255, -1.25, 0.0]}], "goal": _grasp("red_ball")})
    assert got.outcome == "success", got.why


@pytest.mark.parametrize(
    "name, outcome",
    [
        ("push_move_reach", "success"),
        ("trap_case_1", "success"),
        ("trap_case_3", "success"),
        ("magnetic_sticks", "success"),
        ("stacking", "success"),
        ("two_traps", "impossible"),
        ("no_long_tool", "impossible"),
        ("outside_playground", "impossible"),
    ],
)
def test_the_shipped_examples_get_their_known_outcomes(truth, repo_root, name, outcome):
    assert truth.goal(load_scenario(repo_root / "scenarios" / f"{name}.yaml")).outcome == outcome


def test_the_two_sticks_example_is_ambiguous_its_long_stick_ends_lie_within_reach(truth, repo_root):
    """two_sticks.yaml's 0.70 m stick is out of reach at its middle, but its ends are within the
    hand's reach from the table's ends, so a robot could pick it up by an end: kept out."""
    scenario = load_scenario(repo_root / "scenarios" / "two_sticks.yaml")
    with pytest.raises(Redraw, match="partly within reach"):
        truth.goal(scenario)


def _run_cli(*args):
    return subprocess.run(
        [sys.executable, "-m", "gnosys_drake.cli", *args], capture_output=True, text=True, timeout=300
    )


def test_cli_writes_what_the_library_writes_and_reports_bad_input_in_one_line(tmp_path, truth):
    out = tmp_path / "cli"
    result = _run_cli("generate", "outside_walls", "--count", "3", "--seed", "2", "--out", str(out))
    assert result.returncode == 0, result.stderr
    assert "wrote 3 scenarios" in result.stdout
    lib = tmp_path / "lib"
    write_families(["outside_walls"], 3, 2, lib, truth=truth)
    assert sorted(p.name for p in out.iterdir()) == sorted(p.name for p in lib.iterdir())
    for path in lib.iterdir():
        assert (out / path.name).read_bytes() == path.read_bytes()
    (tmp_path / "file.txt").write_text("not a folder")
    for args, words in (
        (["generate", "nope", "--out", str(tmp_path / "x")], "families: groove_ball"),
        (["generate", "all", "--count", "0", "--out", str(tmp_path / "x")], "--count"),
        (["generate", "all", "--seed", "-1", "--out", str(tmp_path / "x")], "--seed"),
        (["generate", "all", "--out", str(tmp_path / "file.txt")], "is a file"),
    ):
        result = _run_cli(*args)
        assert result.returncode == 2, (args, result.stderr)
        assert "Traceback" not in result.stderr and words in result.stderr
        assert len(result.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "x").exists()


def _grasp(name="green_ball"):
    return {"type": "grasp", "object": name}


def _ball():
    from gnosys_drake.world.scenario import ObjectSpec

    return ObjectSpec(name="green_ball", type="ball", place="groove", pose=(0.0, 0.0, 0.0))


def test_the_generators_restated_skill_constants_are_the_skills_own():
    """The generator decides outcomes from geometry alone (not from the skills or the mind), so it
    restates the few skill constants that geometry depends on; a skill that changes one must change
    the generator's too, or its expected outcomes go wrong silently."""
    from gnosys_drake import generate
    from gnosys_drake.mind import imagination
    from gnosys_drake.skills import draw, push

    assert generate.PUSH_GRIP == push.GRIP_FROM_TIP
    assert generate.PUSH_MIN_LENGTH == pytest.approx(push.GRIP_FROM_TIP + imagination.HAND_ROOM)
    assert generate.DRAW_BEYOND == draw.APPROACH_BEYOND
    assert generate.DRAW_TIP_HEIGHT == draw.TIP_HEIGHT
    assert generate.DRAW_GRIP_FROM_END == draw.DRAW_GRIP_FROM_END
    assert generate.STAND_CLEARANCE == imagination.STAND_GAP
