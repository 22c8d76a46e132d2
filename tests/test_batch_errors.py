"""Bad input, at scale: 200 mutated scenario files and damaged memory files each get one clean
error (the CLI exits 2 with one line on stderr, no traceback); in a batch, error records.

The mutants come from the example scenarios by a seeded mutator (a required field deleted, wrong
types, numbers out of range, unknown fields, broken YAML, duplicate names, goals naming what is
not there, …). All 200 go through the parser in-process and through ONE `gnosys-drake batch`
process; a sample of 20 goes through `gnosys-drake solve` one process each, for the exit code.
"""

from __future__ import annotations

import copy
import json
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest
import yaml

from gnosys_drake.batch import read_results
from gnosys_drake.robot.memory import FILENAME, Memory
from gnosys_drake.world.scenario import ScenarioError, load_scenario

N_MUTANTS = 200
SAMPLE = 20
CLI = [sys.executable, "-m", "gnosys_drake.cli"]


# -- the mutator ------------------------------------------------------------------------------


def _obj(d, rng):
    return d["objects"][int(rng.integers(len(d["objects"])))]


def _del_top_name(d, rng):
    del d["name"]


def _del_object_field(d, rng):
    del _obj(d, rng)[str(rng.choice(["name", "type"]))]


def _del_placement(d, rng):
    o = _obj(d, rng)
    o.pop("at" if o.get("place") == "groove" else "pose")


def _del_goal_field(d, rng):
    del d["goal"][str(rng.choice(["type", "object"]))]


def _del_trap_at(d, rng):
    d["traps"] = [{"length": 0.1}]


def _wrong_seed_type(d, rng):
    d["seed"] = str(rng.choice(["forty", "1.5", "yes please"]))


def _wrong_number_type(d, rng):
    o = _obj(d, rng)
    o["mass"] = str(rng.choice(["heavy", "0.1 kg", "[]"]))


def _wrong_pose_type(d, rng):
    o = _obj(d, rng)
    o.pop("at", None)
    o["place"] = "floor"
    o["pose"] = [0.5, "left", 0.0] if rng.random() < 0.5 else "here"


def _wrong_list_type(d, rng):
    d[str(rng.choice(["objects", "traps"]))] = "one ball"


def _wrong_section_type(d, rng):
    d[str(rng.choice(["table", "robot", "goal", "playground"]))] = [1, 2, 3]


def _wrong_bool_type(d, rng):
    d["objects"].append(
        {"name": "extra_stick", "type": "stick", "place": "floor", "pose": [1.2, 1.2, 0.0], "magnetic": "very"}
    )


def _trap_out_of_range(d, rng):
    d["traps"] = [{"at": float(rng.choice([1.5, -0.25, 7.0, 1.01]))}]


def _seed_negative(d, rng):
    d["seed"] = -int(rng.integers(1, 1000))


def _table_out_of_range(d, rng):
    key, value = [("height", 5.0), ("length", 0.1), ("width", -1.0), ("groove_depth", 0.5)][int(rng.integers(4))]
    d["table"] = {**d.get("table", {}), key: value}


def _playground_out_of_range(d, rng):
    d["playground"] = {"size": float(rng.choice([0.5, 100.0, -3.0]))}


def _mass_out_of_range(d, rng):
    _obj(d, rng)["mass"] = float(rng.choice([-0.1, 0.0, 12.0]))


def _unknown_top(d, rng):
    d[str(rng.choice(["colour", "gravity", "difficulty", "Goal"]))] = 1


def _unknown_object_field(d, rng):
    _obj(d, rng)[str(rng.choice(["flavour", "weight", "position"]))] = "x"


def _unknown_goal_field(d, rng):
    d["goal"]["deadline"] = 10


def _bad_choice(d, rng):
    o = _obj(d, rng)
    key, value = [("type", "banana"), ("place", "ceiling"), ("color", "ultraviolet")][int(rng.integers(3))]
    o[key] = value


def _duplicate_names(d, rng):
    objs = d["objects"]
    if len(objs) >= 2:
        objs[1]["name"] = objs[0]["name"]
    else:
        objs.append(copy.deepcopy(objs[0]))


def _goal_missing_object(d, rng):
    d["goal"]["object"] = "no_such_" + str(rng.choice(["ball", "stick", "thing"]))


def _goal_bad_type(d, rng):
    d["goal"]["type"] = str(rng.choice(["juggle", "throw", "GRASP"]))


def _goal_stack_without_target(d, rng):
    d["goal"] = {"type": "stack", "object": d["objects"][0]["name"]}


def _goal_fetch_without_place(d, rng):
    d["goal"] = {"type": "fetch", "object": d["objects"][0]["name"]}


DATA_MUTATIONS = [
    _del_top_name,
    _del_object_field,
    _del_placement,
    _del_goal_field,
    _del_trap_at,
    _wrong_seed_type,
    _wrong_number_type,
    _wrong_pose_type,
    _wrong_list_type,
    _wrong_section_type,
    _wrong_bool_type,
    _trap_out_of_range,
    _seed_negative,
    _table_out_of_range,
    _playground_out_of_range,
    _mass_out_of_range,
    _unknown_top,
    _unknown_object_field,
    _unknown_goal_field,
    _bad_choice,
    _duplicate_names,
    _goal_missing_object,
    _goal_bad_type,
    _goal_stack_without_target,
    _goal_fetch_without_place,
]

BROKEN_YAML = [
    "key: [1, 2\n",
    "\tbad: tab\n",
    "name: 'unterminated\n",
    "objects:\n  - {name: x, type: ball\n",
    "goal: {type: grasp, object: green_ball}}\n",
    "%%%\n",
]
NOT_A_MAPPING = ["- just\n- a list\n", "42\n", "", "just some words\n"]


def mutants(examples: list[Path], n: int = N_MUTANTS, seed: int = 7) -> list[tuple[str, str]]:
    """``n`` (kind, text) pairs, each a certainly-invalid scenario; every text distinct."""
    rng = np.random.default_rng(seed)
    kinds = [f.__name__[1:] for f in DATA_MUTATIONS] + ["broken_yaml", "not_a_mapping"]
    out = []
    for i in range(n):
        kind = kinds[i % len(kinds)]
        base = examples[int(rng.integers(len(examples)))]
        header = f"# mutant {i}: {kind} of {base.name}\n"
        if kind == "broken_yaml":
            text = base.read_text() + BROKEN_YAML[int(rng.integers(len(BROKEN_YAML)))]
        elif kind == "not_a_mapping":
            text = NOT_A_MAPPING[int(rng.integers(len(NOT_A_MAPPING)))]
        else:
            data = yaml.safe_load(base.read_text())
            DATA_MUTATIONS[kinds.index(kind)](data, rng)
            text = yaml.safe_dump(data, sort_keys=False)
        out.append((kind, header + text))
    return out


# -- fixtures -----------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def mutant_files(repo_root, tmp_path_factory):
    folder = tmp_path_factory.mktemp("mutants")
    examples = sorted((repo_root / "scenarios").glob("*.yaml"))
    files = []
    for i, (kind, text) in enumerate(mutants(examples)):
        path = folder / f"m{i:03d}_{kind}.yaml"
        path.write_text(text)
        files.append(path)
    return files


@pytest.fixture(scope="module")
def tiny_memory(tmp_path_factory):
    """A valid but tiny memory: enough for the CLI to get past loading (nothing is solved)."""
    folder = tmp_path_factory.mktemp("tiny_memory")
    m = Memory()
    m.put("spatial_map", {"s": np.arange(12.0).reshape(4, 3), "active": np.ones(4, bool)}, {"sigma": 0.1}, 0)
    m.save(folder)
    return folder


def _messages(files) -> dict:
    out = {}
    for f in files:
        with pytest.raises(ScenarioError) as info:
            load_scenario(f)
        out[str(f)] = str(info.value)
    return out


def _one_error_line(result) -> str:
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert "Traceback" not in result.stderr, result.stderr
    assert len(lines) == 1, result.stderr
    return lines[0]


# -- tests ------------------------------------------------------------------------------------------


def test_mutator_covers_every_kind_and_is_seeded(repo_root):
    examples = sorted((repo_root / "scenarios").glob("*.yaml"))
    a, b = mutants(examples), mutants(examples)
    assert a == b
    assert len({text for _, text in a}) == N_MUTANTS
    assert len({kind for kind, _ in a}) == len(DATA_MUTATIONS) + 2 >= 25


def test_every_mutant_is_one_clear_scenario_error(mutant_files):
    for path, message in _messages(mutant_files).items():
        assert "\n" not in message and message.startswith(path), message


def test_all_mutants_through_one_batch_process(mutant_files, tiny_memory, tmp_path):
    out = tmp_path / "mutants.jsonl"
    result = subprocess.run(
        [
            *CLI,
            "batch",
            *map(str, mutant_files),
            "--memory",
            str(tiny_memory),
            "--workers",
            "1",
            "--imagine-only",
            "--json",
            str(out),
            "--no-progress",
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 1, result.stderr  # finished, with error records
    assert "Traceback" not in result.stderr and not result.stderr.strip(), result.stderr
    records = read_results(out)
    assert len(records) == N_MUTANTS
    expected = _messages(mutant_files)
    by_path = {r["scenario"]: r for r in records}
    assert set(by_path) == set(expected)
    for path, record in by_path.items():
        assert record["status"] == "error" and record["kind"] == "input", record
        assert record["error"] == expected[path]
    assert f"{N_MUTANTS} scenarios: {N_MUTANTS} run now (0 ok, {N_MUTANTS} errors)" in result.stdout


def test_a_sample_through_solve_exits_2_with_one_line(mutant_files, tiny_memory):
    rng = np.random.default_rng(11)
    sample = [mutant_files[i] for i in sorted(rng.choice(len(mutant_files), SAMPLE, replace=False))]
    expected = _messages(sample)

    def run(path):
        return path, subprocess.run(
            [*CLI, "solve", str(path), "--imagine-only", "--memory", str(tiny_memory)],
            capture_output=True,
            text=True,
            timeout=120,
        )

    with ThreadPoolExecutor(2) as pool:
        for path, result in pool.map(run, sample):
            assert result.returncode == 2, (path, result.stderr)
            assert _one_error_line(result) == f"gnosys-drake: error: {expected[str(path)]}"
            assert not result.stdout.strip()


def _damaged_memories(good: Path, root: Path) -> dict:
    data = (good / FILENAME).read_bytes()
    with np.load(good / FILENAME) as npz:
        entries = {k: npz[k] for k in npz.files}
    header = json.loads(bytes(entries["__header__"]).decode())
    flipped = bytearray(data)
    flipped[len(data) // 2] ^= 0xFF
    cases = {
        "truncated": data[: len(data) // 2],
        "empty": b"",
        "garbage": b"PK\x03\x04 not really" * 20,
        "bit_flip": bytes(flipped),
    }
    folders = {}
    for name, content in cases.items():
        (root / name).mkdir()
        (root / name / FILENAME).write_bytes(content)
        folders[name] = root / name
    for name, mutate in (
        ("wrong_version", lambda h: h.update(version=99)),
        ("foreign_format", lambda h: h.update(format="someone.else")),
    ):
        h = json.loads(json.dumps(header))
        mutate(h)
        (root / name).mkdir()
        np.savez(
            root / name / FILENAME, **{**entries, "__header__": np.frombuffer(json.dumps(h).encode(), dtype=np.uint8)}
        )
        folders[name] = root / name
    (root / "no_header").mkdir()
    np.savez(root / "no_header" / FILENAME, x=np.zeros(3))
    folders["no_header"] = root / "no_header"
    folders["missing"] = root / "missing"
    return folders


EXPECTED_MEMORY_ERRORS = {
    "truncated": "corrupt or truncated",
    "empty": "corrupt or truncated",
    "garbage": "corrupt or truncated",
    "bit_flip": "",
    "wrong_version": "version 99",
    "foreign_format": "not a gnosys_drake memory",
    "no_header": "no header",
    "missing": "no memory here",
}


def test_damaged_memory_files_through_solve_and_batch(tiny_memory, repo_root, tmp_path):
    folders = _damaged_memories(tiny_memory, tmp_path)
    scenario = str(repo_root / "scenarios" / "two_traps.yaml")
    runs = [(name, ["solve", scenario, "--imagine-only", "--memory", str(f)]) for name, f in folders.items()]
    runs += [
        (
            name,
            [
                "batch",
                scenario,
                "--imagine-only",
                "--memory",
                str(folders[name]),
                "--json",
                str(tmp_path / f"{name}.jsonl"),
            ],
        )
        for name in ("truncated", "wrong_version")
    ]

    def run(item):
        name, args = item
        return name, args[0], subprocess.run([*CLI, *args], capture_output=True, text=True, timeout=120)

    with ThreadPoolExecutor(2) as pool:
        for name, command, result in pool.map(run, runs):
            assert result.returncode == 2, (name, command, result.stderr)
            line = _one_error_line(result)
            assert line.startswith("gnosys-drake: error: ") and EXPECTED_MEMORY_ERRORS[name] in line, (name, line)
