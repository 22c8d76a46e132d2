"""`gnosys-drake learn` and `solve`: usage errors, and a memory learnt by other code. (A learn killed
midway is tests/test_worker_processes.py's: no worker left, the previous memory intact.)"""

import subprocess
import sys

from gnosys_drake.robot.memory import Memory


def test_learn_usage_errors_exit_2(tmp_path):
    for args in (["learn", "--budget", "huge"], ["learn", "--seed", "-1"], ["learn", "--out", str(tmp_path / "f.txt")]):
        if args[-1].endswith("f.txt"):
            (tmp_path / "f.txt").write_text("not a folder")
        result = subprocess.run(
            [sys.executable, "-m", "gnosys_drake.cli", *args], capture_output=True, text=True, timeout=120
        )
        assert result.returncode == 2, (args, result.stderr)
        assert "Traceback" not in result.stderr


def test_solve_says_when_the_memory_was_learnt_by_other_code(tmp_path, repo_root, learnt_memory):
    """A memory of the same layout from other learning code still plans, with a one-line note."""
    learnt_memory.save(tmp_path)
    old = Memory.load(tmp_path)
    old.code = {"gnosys_drake": "0.0.9", "learning": "0123456789abcdef"}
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
    assert result.returncode == 0, result.stderr
    notes = [line for line in result.stderr.splitlines() if line.startswith("note:")]
    assert len(notes) == 1 and "0.0.9" in notes[0] and "gnosys-drake learn" in notes[0]
    assert "Traceback" not in result.stderr
