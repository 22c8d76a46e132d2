"""Worker processes end with their parent: a ``learn`` or a ``batch`` killed with SIGKILL while
its spawned workers run leaves none of them (nor multiprocessing's resource tracker) behind.

Processes are found by scanning /proc (this kernel has no ``/proc/<pid>/task/*/children``);
each is known by its pid *and* its start time, so a reused pid is never taken for a survivor.
Whatever a failing test leaves is killed in its clean-up, by those (pid, start time) pairs.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from gnosys_drake.robot.memory import Memory

CLI = [sys.executable, "-m", "gnosys_drake.cli"]

pytestmark = pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs Linux's /proc")


def _stat(pid: int):
    """(parent pid, state, start time) of ``pid``, or None once it is gone."""
    try:
        text = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    fields = text[text.rfind(")") + 2 :].split()  # the command name may hold spaces and ')'
    return int(fields[1]), fields[0], int(fields[19])


def _descendants(root: int) -> dict:
    """{(pid, start time): command line} of every living process below ``root``."""
    parents = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            st = _stat(int(entry.name))
            if st is not None and st[1] != "Z":
                parents[int(entry.name)] = st
    found, frontier = {}, [root]
    while frontier:
        parent = frontier.pop()
        for pid, (ppid, _, start) in parents.items():
            if ppid == parent and (pid, start) not in found:
                try:
                    cmd = Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
                except OSError:
                    continue
                found[(pid, start)] = cmd
                frontier.append(pid)
    return found


def _alive(pid: int, start: int) -> bool:
    st = _stat(pid)
    return st is not None and st[2] == start and st[1] != "Z"  # a zombie has ended; only its entry is left


def _workers(procs: dict) -> dict:
    return {k: cmd for k, cmd in procs.items() if "multiprocessing.spawn" in cmd}


def _kill_and_watch(proc: subprocess.Popen, want: int, timeout: float = 120.0, grace: float = 10.0):
    """Wait until ``proc`` has ``want`` spawned workers, SIGKILL ``proc`` alone, and return
    (its descendants at the kill, the ones still alive ``grace`` seconds later, the seconds
    the last one took to end)."""
    deadline = time.monotonic() + timeout
    procs = {}
    try:
        while time.monotonic() < deadline:
            assert proc.poll() is None, "it ended before its workers were seen: " + proc.stderr.read().decode()
            procs = _descendants(proc.pid)
            if len(_workers(procs)) >= want:
                break
            time.sleep(0.05)
        assert len(_workers(procs)) >= want, f"no {want} workers within {timeout:.0f} s: {procs}"
        os.kill(proc.pid, signal.SIGSTOP)  # it spawns nothing more between the last look and the kill
        procs.update(_descendants(proc.pid))
        os.kill(proc.pid, signal.SIGKILL)
        t_kill = time.monotonic()
        proc.wait()
        left = dict(procs)
        while left and time.monotonic() < t_kill + grace:
            left = {k: cmd for k, cmd in left.items() if _alive(*k)}
            time.sleep(0.02)
        return procs, left, time.monotonic() - t_kill
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        proc.stderr.close()
        for pid, start in procs:
            if _alive(pid, start):  # a failed test must not leave them either
                os.kill(pid, signal.SIGKILL)


def test_killed_learn_leaves_no_worker_and_the_previous_memory(tmp_path, learnt_memory):
    """`gnosys-drake learn` killed midway, over a folder that holds a memory: no worker outlives
    it, and the previous memory is left intact and loadable (one learn serves both checks: each
    start costs the spatial map's phase, ~50 s)."""
    folder = tmp_path / "memory"
    learnt_memory.save(folder)
    before = Memory.load(folder).header()["sha256"]
    proc = subprocess.Popen(
        [*CLI, "learn", "--budget", "small", "--seed", "3", "--out", str(folder)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )
    # Killed while play's worker (from the start, learning/phases.py) and the pushing
    # exploration's two workers all run: well into the second phase. The spatial map's phase
    # before it takes ~50 s here and over 2 min on a loaded machine.
    procs, left, seconds = _kill_and_watch(proc, want=3, timeout=400.0)
    assert len(_workers(procs)) == 3 and any("resource_tracker" in cmd for cmd in procs.values()), procs
    assert not left, f"still alive {seconds:.1f} s after the learn was killed: {left}"
    assert Memory.load(folder).header()["sha256"] == before, "the previous memory is intact"


def test_killed_batch_leaves_no_worker(learnt_memory_folder, repo_root, tmp_path):
    proc = subprocess.Popen(
        [
            *CLI,
            "batch",
            *map(str, sorted((repo_root / "scenarios").glob("*.yaml"))),
            "--memory",
            str(learnt_memory_folder),
            "--imagine-only",
            "--workers",
            "2",
            "--json",
            str(tmp_path / "batch.jsonl"),
            "--no-progress",
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )
    procs, left, seconds = _kill_and_watch(proc, want=2)
    assert len(_workers(procs)) == 2, procs
    assert not left, f"still alive {seconds:.1f} s after the batch was killed: {left}"
