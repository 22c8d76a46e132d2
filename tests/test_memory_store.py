"""The memory store loses nothing: round trip, atomic saves, clear errors on bad files."""

import json
import multiprocessing as mp
import os
import signal
import time

import numpy as np
import pytest

from gnosys_drake.robot.memory import FILENAME, Memory, MemoryFileError


def _memory(seed=0, n=50):
    rng = np.random.default_rng(seed)
    m = Memory()
    m.put(
        "spatial_map",
        {"s": rng.normal(size=(n, 3)), "active": rng.random(n) > 0.5, "W": rng.random((n, n))},
        {"sigma": 0.1},
        seed,
    )
    m.put("push_reward", {"R": rng.random(n)})
    return m


def test_round_trip(tmp_path):
    m = _memory()
    m.save(tmp_path)
    back = Memory.load(tmp_path)
    for name, section in m.sections.items():
        for key, a in section.arrays.items():
            assert np.array_equal(back.get(name).arrays[key], a)
            assert back.get(name).arrays[key].dtype == a.dtype
    assert back.get("spatial_map").params == {"sigma": 0.1}
    assert json.loads((tmp_path / "memory.json").read_text())["version"] == 1


def test_missing_section_is_a_clear_error():
    with pytest.raises(KeyError, match="no section 'pushing_map'"):
        _memory().get("pushing_map")


def _corrupt_cases(path, tmp_path):
    good = path.read_bytes()
    yield "truncated", good[: len(good) // 2]
    yield "garbage", b"not a zip at all" * 10
    yield "empty", b""
    flipped = bytearray(good)
    flipped[len(good) // 3] ^= 0xFF
    yield "bit flip", bytes(flipped)


def test_corrupt_truncated_and_foreign_files_get_clear_errors(tmp_path):
    _memory().save(tmp_path)
    path = tmp_path / FILENAME
    for name, data in _corrupt_cases(path, tmp_path):
        bad = tmp_path / name.replace(" ", "_")
        bad.mkdir()
        (bad / FILENAME).write_bytes(data)
        with pytest.raises(MemoryFileError) as info:
            Memory.load(bad)
        assert "\n" not in str(info.value) and FILENAME in str(info.value), name
    foreign = tmp_path / "foreign"
    foreign.mkdir()
    np.savez(foreign / FILENAME, x=np.zeros(3))
    with pytest.raises(MemoryFileError, match="no header"):
        Memory.load(foreign)


def test_wrong_version_and_wrong_shape(tmp_path):
    _memory().save(tmp_path)
    path = tmp_path / FILENAME
    with np.load(path) as data:
        entries = {k: data[k] for k in data.files}
    header = json.loads(bytes(entries["__header__"]).decode())
    for mutate, expected in (
        (lambda h: h.update(version=99), "version 99"),
        (lambda h: h["sections"]["push_reward"]["arrays"]["R"].update(shape=[7]), "shape"),
    ):
        h = json.loads(json.dumps(header))
        mutate(h)
        entries["__header__"] = np.frombuffer(json.dumps(h).encode(), dtype=np.uint8)
        other = tmp_path / expected.split()[0]
        other.mkdir(exist_ok=True)
        np.savez(other / FILENAME, **entries)
        with pytest.raises(MemoryFileError, match=expected):
            Memory.load(other)


def _save_forever(folder):
    k = 0
    while True:
        _memory(seed=k, n=400).save(folder)
        k += 1


def test_save_killed_midway_leaves_a_loadable_memory(tmp_path):
    _memory(seed=123, n=400).save(tmp_path)
    ctx = mp.get_context("spawn")
    for delay in (0.35, 0.5, 0.8):
        proc = ctx.Process(target=_save_forever, args=(tmp_path,))
        proc.start()
        time.sleep(delay)
        os.kill(proc.pid, signal.SIGKILL)
        proc.join()
        memory = Memory.load(tmp_path)  # whatever was last renamed in: complete and consistent
        assert memory.get("spatial_map").arrays["s"].shape == (400, 3)


def _rewrite_header(folder, edit):
    """Rewrite memory.npz with ``edit(header)`` applied (arrays untouched)."""
    path = folder / FILENAME
    with np.load(path, allow_pickle=False) as data:
        arrays = {k: data[k] for k in data.files}
    header = json.loads(bytes(arrays["__header__"]).decode())
    edit(header)
    arrays["__header__"] = np.frombuffer(json.dumps(header).encode(), dtype=np.uint8)
    np.savez(path, **arrays)


def test_the_header_records_the_code_that_learnt_it(tmp_path):
    from gnosys_drake.provenance import code_provenance

    m = _memory()
    m.save(tmp_path)
    back = Memory.load(tmp_path)
    assert back.code == code_provenance() and back.stale_reason() is None
    _rewrite_header(tmp_path, lambda h: h["code"].update(learning="0123456789abcdef"))
    older = Memory.load(tmp_path)  # same layout, other learning code: it loads, and says so
    assert "learnt by other code" in older.stale_reason() and "0123456789abcdef" in older.stale_reason()
    _rewrite_header(tmp_path, lambda h: h.pop("code"))
    assert "did not record its code" in Memory.load(tmp_path).stale_reason()
    older.save(tmp_path / "again")  # saving keeps where it came from
    assert Memory.load(tmp_path / "again").code["learning"] == "0123456789abcdef"


def test_the_fingerprint_follows_the_learning_code_only(tmp_path):
    from gnosys_drake.provenance import PACKAGE, learning_sources

    names = {p.relative_to(PACKAGE.parent).as_posix() for p in learning_sources()}
    assert {
        "gnosys_drake/learning/pushing.py",
        "gnosys_drake/sms/growing_map.py",
        "gnosys_drake/robot/memory.py",
        "gnosys_drake/robot/mind.py",
        "models/sdf/katana.sdf",
        "scenarios/push_move_reach.yaml",
    } <= names
    assert not names & {"gnosys_drake/mind/executive.py", "gnosys_drake/cli.py", "gnosys_drake/viz/figures.py"}


def test_a_cached_memory_of_other_code_is_kept_aside_and_relearnt(tmp_path, monkeypatch):
    """``load_or_learn`` with ``relearn_stale`` (the demo's cache): a stale memory is copied to memory-<fingerprint>.npz
    and a new one learnt; a current one is used as it is. Learning itself (minutes) is tested
    elsewhere: here it is the fast spatial-map phase alone."""
    from gnosys_drake.learning import phases
    from gnosys_drake.learning.spatial_map import learn_spatial_map_phase

    def learn_spatial_map_only(budget, seed, progress=None):
        m = Memory()
        arrays, params = learn_spatial_map_phase(phases.learning_scenario(), "small", rng=np.random.default_rng(seed))
        m.put("spatial_map", arrays, params, seed)
        return m

    monkeypatch.setattr(phases, "learn_memory", learn_spatial_map_only)
    _memory().save(tmp_path)
    _rewrite_header(tmp_path, lambda h: h["code"].update(learning="0123456789abcdef"))
    said = []
    used, learnt = phases.load_or_learn(tmp_path, say=said.append)  # a notebook's or a script's: used, noted
    assert not learnt and "push_reward" in used and "learnt by other code" in said.pop()
    memory, learnt = phases.load_or_learn(tmp_path, say=said.append, relearn_stale=True)
    assert learnt and "spatial_map" in memory and memory.stale_reason() is None
    assert "out of date" in said[0] and "memory-0123456789abcdef.npz" in said[0]
    kept = Memory.load(tmp_path / "memory-0123456789abcdef.npz")
    assert kept.get("push_reward").arrays["R"].shape == (50,), "the stale memory is kept, not lost"
    again, learnt_again = phases.load_or_learn(tmp_path, say=said.append, relearn_stale=True)
    assert not learnt_again and len(said) == 1 and again.header()["sha256"] == memory.header()["sha256"]
