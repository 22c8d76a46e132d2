"""Batch runs: serial, parallel and Dask give the same results; a batch killed midway and run
again ends with each scenario done exactly once; a torn last line is cut off, never parsed.

The solves are ``--imagine-only`` (about 0.1–1 s each): the point is the batch machinery, not
the physics. ``GNOSYS_TEST_MEMORY=DIR`` uses a memory already learnt there instead of the
session's cached one (``learnt_memory_folder``), which saves the learning when developing.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from gnosys_drake.batch import make_jobs, read_results, run_batch, without_timing

CLI = [sys.executable, "-m", "gnosys_drake.cli"]


@pytest.fixture(scope="module")
def memory_folder(request):
    folder = os.environ.get("GNOSYS_TEST_MEMORY")
    if folder:
        return Path(folder)
    return request.getfixturevalue("learnt_memory_folder")


@pytest.fixture(scope="module")
def mixed_scenarios(repo_root, tmp_path_factory):
    """The example scenarios (possible and impossible goals), one malformed file, one missing."""
    folder = tmp_path_factory.mktemp("mixed")
    bad = folder / "malformed.yaml"
    bad.write_text("name: broken\nobjects: [{name: b, type: ball, place: groove, at: 2.0}]\n")
    return [*sorted((repo_root / "scenarios").glob("*.yaml")), bad, folder / "missing.yaml"]


def _by_key(records):
    return {r["key"]: without_timing(r) for r in records}


@pytest.fixture(scope="module")
def serial(mixed_scenarios, memory_folder, tmp_path_factory):
    out = tmp_path_factory.mktemp("serial") / "serial.jsonl"
    summary = run_batch(mixed_scenarios, memory_folder, out, imagine_only=True, workers=1, progress=False)
    assert summary.ran == len(mixed_scenarios) and summary.skipped == 0
    return _by_key(read_results(out))


def test_serial_results_are_complete(serial, mixed_scenarios):
    assert len(serial) == len(mixed_scenarios)
    status = {Path(r["scenario"]).name: r for r in serial.values()}
    assert (
        status["malformed.yaml"]["status"] == "error"
        and "objects[0].at: must be at most 1" in status["malformed.yaml"]["error"]
    )
    assert status["missing.yaml"]["kind"] == "input" and "no such scenario file" in status["missing.yaml"]["error"]
    assert status["two_traps.yaml"]["report"]["outcome"] == "impossible"
    ok = [r for r in serial.values() if r["status"] == "ok"]
    assert len(ok) == len(mixed_scenarios) - 2
    assert {r["report"]["outcome"] for r in ok} == {"success", "impossible"}


def test_parallel_gives_the_same_results_as_serial(serial, mixed_scenarios, memory_folder, tmp_path):
    out = tmp_path / "parallel.jsonl"
    summary = run_batch(mixed_scenarios, memory_folder, out, imagine_only=True, workers=2, progress=False)
    records = read_results(out)
    assert summary.ran == len(records) == len(mixed_scenarios)
    assert len({r["pid"] for r in records if r["status"] == "ok"}) == 2  # both workers solved some
    assert _by_key(records) == serial


@pytest.fixture(scope="module")
def dask_cluster():
    """A local Dask cluster of two worker processes (one thread each), closed on every path.

    Dask is in the test set-up (``make setup`` installs the ``dask`` extra); without it the
    Dask tests skip, except in CI, where a missing extra is an error, not a silent skip."""
    if os.environ.get("CI"):
        import distributed  # noqa: F401 - CI must run the Dask tests
    else:
        pytest.importorskip("distributed", reason="Dask is an optional extra: pip install 'gnosys_drake[dask]'")
    from distributed import LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        yield cluster


@pytest.fixture
def dask_client(dask_cluster):
    """A client of ``dask_cluster`` for the tests' own looks at it (the batch makes its own)."""
    from distributed import Client

    with Client(dask_cluster) as client:
        yield client


def test_dask_cluster_gives_the_same_results(dask_cluster, serial, mixed_scenarios, memory_folder, tmp_path):
    out = tmp_path / "dask.jsonl"
    summary = run_batch(
        mixed_scenarios, memory_folder, out, imagine_only=True, scheduler=dask_cluster.scheduler_address, progress=False
    )
    assert summary.ran == len(mixed_scenarios)
    records = read_results(out)
    assert len({r["pid"] for r in records if r["status"] == "ok"}) == 2  # both Dask workers solved some
    assert _by_key(records) == serial


def test_dask_results_file_is_resumed(dask_cluster, serial, mixed_scenarios, memory_folder, tmp_path):
    out = tmp_path / "resumed.jsonl"
    first = run_batch(
        mixed_scenarios[:4],
        memory_folder,
        out,
        imagine_only=True,
        scheduler=dask_cluster.scheduler_address,
        progress=False,
    )
    assert first.ran == 4 and first.skipped == 0
    again = run_batch(
        mixed_scenarios, memory_folder, out, imagine_only=True, scheduler=dask_cluster.scheduler_address, progress=False
    )
    assert again.skipped == 4 and again.ran == len(mixed_scenarios) - 4
    records = read_results(out)
    assert len(records) == len({r["key"] for r in records}) == len(mixed_scenarios)  # each done exactly once
    assert _by_key(records) == serial


def _story(keys, dask_scheduler=None):
    """The scheduler's transitions of ``keys`` (run on the scheduler: its log is its loop's)."""
    return [tuple(t[:3]) for t in dask_scheduler.story(*keys)]


def test_dask_worker_killed_midway_has_its_scenario_retried(
    dask_cluster, dask_client, serial, mixed_scenarios, memory_folder, tmp_path
):
    import threading

    out = tmp_path / "killed.jsonl"
    pids = dask_client.run(os.getpid)  # {worker address: the worker process's pid}
    result = {}

    def batch():
        try:
            result["summary"] = run_batch(
                mixed_scenarios,
                memory_folder,
                out,
                imagine_only=True,
                scheduler=dask_cluster.scheduler_address,
                progress=False,
            )
        except BaseException as exc:  # noqa: BLE001 - re-raised in the test's thread
            result["error"] = exc

    thread = threading.Thread(target=batch)
    thread.start()
    killed = None
    try:
        deadline = time.monotonic() + 90
        while killed is None and time.monotonic() < deadline and thread.is_alive():
            done = len(read_results(out)) if out.exists() else 0
            busy = {w: keys for w, keys in dask_client.processing().items() if keys and w in pids}
            if done >= 1 and busy:  # mid-batch: some scenarios written, this worker has some in hand
                worker, keys = next(iter(busy.items()))
                os.kill(pids[worker], signal.SIGKILL)
                killed = (worker, list(keys), done)
            time.sleep(0.01)
    finally:
        thread.join(180)
    assert not thread.is_alive(), "the batch did not finish after a worker was killed"
    assert "error" not in result, result.get("error")
    assert killed is not None, "the batch ended before a worker could be killed midway"
    worker, keys, done = killed
    assert done < len(mixed_scenarios)
    story = dask_client.run_on_scheduler(_story, keys)
    retried = [k for k in keys if sum(1 for key, _, finish in story if key == k and finish == "processing") >= 2]
    assert retried, f"no task of the killed worker {worker} was run again: {story}"
    assert all(any(key == k and finish == "memory" for key, _, finish in story) for k in retried), story
    summary = result["summary"]
    assert summary.ran == len(mixed_scenarios) and summary.skipped == 0
    records = read_results(out)
    assert _by_key(records) == serial  # the retried scenario's record is the serial one, not an error


def test_killed_batch_resumes_and_does_each_scenario_once(mixed_scenarios, memory_folder, tmp_path):
    # More jobs than the examples: renamed copies (their bytes differ, so their keys do).
    many = list(mixed_scenarios)
    for i, src in enumerate(mixed_scenarios[:-2]):
        copy = tmp_path / f"copy_{i}_{src.name}"
        copy.write_text(src.read_text().replace("\nname: ", f"\nname: copy{i}_", 1))
        many.append(copy)
    out = tmp_path / "killed.jsonl"
    args = [
        *CLI,
        "batch",
        *map(str, many),
        "--memory",
        str(memory_folder),
        "--imagine-only",
        "--workers",
        "2",
        "--json",
        str(out),
        "--no-progress",
    ]
    proc = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, start_new_session=True)
    try:
        deadline = time.monotonic() + 90
        while time.monotonic() < deadline and not (out.exists() and out.read_bytes().count(b"\n") >= 2):
            assert proc.poll() is None, proc.stderr.read().decode()
            time.sleep(0.01)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)  # the batch and its workers, as a crash or `kill -9` would
        proc.wait()
        proc.stderr.close()
    before = read_results(out)
    assert 2 <= len(before) < len(many), "the kill should land midway"
    result = subprocess.run(args, capture_output=True, text=True, timeout=120)
    assert result.returncode == 1, result.stderr  # the two bad files have error records
    assert f"{len(many)} scenarios: {len(many) - len(before)} run now" in result.stdout
    after = read_results(out)
    keys = [r["key"] for r in after]
    assert len(keys) == len(set(keys)) == len(many)  # each done exactly once
    expected = {j["key"] for j in make_jobs(many, memory_folder, _memory_sha(memory_folder), imagine_only=True)}
    assert set(keys) == expected
    assert after[: len(before)] == before  # nothing written before the kill was lost or rewritten


def _memory_sha(folder):
    from gnosys_drake.robot.memory import Memory

    return Memory.load(folder).header()["sha256"]


def test_torn_last_line_is_cut_off_and_redone(mixed_scenarios, memory_folder, tmp_path):
    good = [p for p in mixed_scenarios if p.name in ("two_traps.yaml", "stacking.yaml", "malformed.yaml")]
    out = tmp_path / "torn.jsonl"
    run_batch(good[:2], memory_folder, out, imagine_only=True, workers=1, progress=False)
    data = out.read_bytes()
    lines = data.splitlines(keepends=True)
    out.write_bytes(lines[0] + lines[1][: len(lines[1]) // 2])  # a kill in the middle of the second write
    summary = run_batch(good, memory_folder, out, imagine_only=True, workers=1, progress=False)
    assert summary.skipped == 1 and summary.ran == 2
    records = read_results(out)
    assert len(records) == 3 and len({r["key"] for r in records}) == 3
    assert out.read_bytes().startswith(lines[0]) and out.read_bytes().endswith(b"\n")


def test_usage_errors_exit_2(memory_folder, tmp_path, repo_root):
    scenario = str(repo_root / "scenarios" / "two_traps.yaml")
    for extra in (
        ["--workers", "0"],
        ["--workers", "2", "--scheduler", "tcp://127.0.0.1:1"],
        ["--json", str(tmp_path)],
    ):
        result = subprocess.run(
            [*CLI, "batch", scenario, "--memory", str(memory_folder), *extra],
            capture_output=True,
            text=True,
            timeout=60,
        )
        assert result.returncode == 2, (extra, result.stderr)
        assert "Traceback" not in result.stderr and len(result.stderr.strip().splitlines()) == 1, result.stderr


def test_missing_dask_is_one_clear_error(monkeypatch):
    from gnosys_drake.batch import BatchError, dask_executor

    monkeypatch.setitem(sys.modules, "distributed", None)  # as if the extra were not installed
    with pytest.raises(BatchError, match=r"--scheduler needs Dask: pip install 'gnosys_drake\[dask\]'"):
        dask_executor("tcp://127.0.0.1:8786")
