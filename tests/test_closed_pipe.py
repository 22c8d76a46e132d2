"""Output to a reader that went away (``gnosys-drake solve … | head -1``) ends quietly: no
traceback, status 141 (what a shell reports for a Unix tool ended by SIGPIPE), and the work
itself (the batch's results file) done and kept."""

from __future__ import annotations

import subprocess
import sys

from gnosys_drake.batch import read_results

CLI = [sys.executable, "-m", "gnosys_drake.cli"]


def _with_stdout_closed(args, timeout=300):
    """Run ``args`` with its stdout a pipe whose read end is closed before it writes a byte."""
    proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    proc.stdout.close()  # the reader is gone: the first write gets EPIPE
    try:
        _, err = proc.communicate(timeout=timeout)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    return proc.returncode, err.decode()


def test_solve_to_a_closed_pipe_ends_quietly(learnt_memory_folder, repo_root):
    scenario = str(repo_root / "scenarios" / "two_traps.yaml")
    status, err = _with_stdout_closed(
        [*CLI, "solve", scenario, "--memory", str(learnt_memory_folder), "--imagine-only"]
    )
    assert status == 141, err
    assert "Traceback" not in err and "BrokenPipeError" not in err and "Exception ignored" not in err, err


def test_batch_to_a_closed_pipe_ends_quietly_and_keeps_its_results(learnt_memory_folder, repo_root, tmp_path):
    out = tmp_path / "batch.jsonl"
    scenarios = [str(repo_root / "scenarios" / name) for name in ("two_traps.yaml", "stacking.yaml")]
    status, err = _with_stdout_closed(
        [
            *CLI,
            "batch",
            *scenarios,
            "--memory",
            str(learnt_memory_folder),
            "--imagine-only",
            "--workers",
            "1",
            "--json",
            str(out),
            "--no-progress",
        ]
    )
    assert status == 141, err
    assert "Traceback" not in err and "BrokenPipeError" not in err and "Exception ignored" not in err, err
    assert sorted(r["scenario"] for r in read_results(out)) == sorted(scenarios)
