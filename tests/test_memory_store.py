"""The memory store loses nothing: round trip, atomic saves, clear errors on bad files."""

import json
import multiprocessing as mp
import os
import signal
import time
import zipfile

import numpy as np
import pytest

from gnosys_drake.mind.memory import FILENAME, Memory, MemoryFileError


def _memory(seed=0, n=50):
    rng = np.random.default_rng(seed)
    m = Memory()
    m.put("spatial_map", {"s": rng.normal(size=(n, 3)), "active": rng.random(n) > 0.5, "W": rng.random((n, n))}, {"sigma": 0.1}, seed)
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
