"""Many solves at once: ``gnosys-drake batch``.

Each scenario file becomes a *job*; jobs run in worker processes (``spawn``: Drake's Python
systems are neither thread-safe nor picklable, so every worker loads the memory itself and
builds its own diagrams from the scenario file) or on a Dask cluster. Both are a
:class:`concurrent.futures.Executor`, and one driver loop serves them (and the in-process
executor used for ``workers=1``).

Results stream to a JSON-lines file, one line per finished scenario, appended, flushed and
fsynced line by line::

    {"key": "…", "scenario": "scenarios/two_traps.yaml", "status": "ok", "report": {…}, …}
    {"key": "…", "scenario": "bad.yaml", "status": "error", "kind": "input", "error": "bad.yaml: …", …}

The ``key`` is a SHA-256 of the scenario file's bytes and the options (imagine-only, seed, the
memory's checksum), so a batch killed and restarted skips what is done and redoes only what was
not written; a torn last line (a kill in the middle of a write) is cut off, never parsed. A bad
scenario file gives an error record (``kind: "input"``, the one-line :class:`ScenarioError`
message), never a crash of the batch; an unexpected failure gives ``kind: "internal"`` and is
retried when the batch is run again.
"""

from __future__ import annotations

import hashlib
import json
import os
import sys
import threading
import time
from concurrent.futures import FIRST_COMPLETED, Executor, Future, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from pathlib import Path

from ._workers import process_pool
from .mind.solve import solve
from .models import ensure_offline_parsing
from .robot.memory import Memory, MemoryFileError
from .world.scenario import ScenarioError, load_scenario

KEY_VERSION = 1


class BatchError(ValueError):
    """A batch that cannot start (bad options, a missing Dask, an unreachable scheduler)."""


# --------------------------------------------------------------------------------------------
# Jobs and their keys


def job_key(content: bytes | None, path: str, imagine_only: bool, seed: int | None, memory_sha: str) -> str:
    """The stable key of a job: the scenario's bytes (or, for an unreadable file, its path) and
    the options that change the report."""
    h = hashlib.sha256()
    what = {"v": KEY_VERSION, "imagine_only": bool(imagine_only), "seed": seed, "memory": memory_sha}
    h.update(json.dumps(what, sort_keys=True).encode())
    h.update(b"\0")
    h.update(content if content is not None else b"unreadable:" + str(Path(path).resolve()).encode())
    return h.hexdigest()


def make_jobs(
    paths, memory_dir: str | Path, memory_sha: str, imagine_only: bool = False, seed: int | None = None
) -> list[dict]:
    """One job (a plain, picklable dict) per distinct scenario file, in the given order."""
    jobs, seen = [], set()
    memory_dir = str(Path(memory_dir).resolve())
    for p in paths:
        try:
            content = Path(p).read_bytes()
        except OSError:
            content = None
        key = job_key(content, p, imagine_only, seed, memory_sha)
        if key in seen:
            continue  # the same file (or the same bytes) twice: solved once
        seen.add(key)
        jobs.append(
            {
                "key": key,
                "scenario": str(p),
                "path": str(Path(p).resolve()),
                "memory": memory_dir,
                "imagine_only": bool(imagine_only),
                "seed": seed,
            }
        )
    return jobs


# --------------------------------------------------------------------------------------------
# The worker side (runs in a worker process, a Dask worker, or in-process)

_MEMORIES: dict = {}
_LOCK = threading.Lock()  # Drake's Python systems are not thread-safe: one solve at a time per process
_READY = False


def _memory(folder: str):
    memory = _MEMORIES.get(folder)
    if memory is None:
        memory = _MEMORIES[folder] = Memory.load(folder)
    return memory


def run_job(job: dict) -> dict:
    """Solve one job; the JSON-lines record. Never raises for a bad scenario or memory."""
    global _READY
    t0 = time.perf_counter()
    record = {"key": job["key"], "scenario": job["scenario"]}
    with _LOCK:
        try:
            if not _READY:
                ensure_offline_parsing()
                _READY = True
            scenario = load_scenario(job["path"])
            if scenario.goal is None:
                raise ScenarioError(f"{job['scenario']}: the scenario has no goal to solve")
            memory = _memory(job["memory"])

            report = solve(scenario, memory, imagine_only=job["imagine_only"], seed=job["seed"])
            record.update(status="ok", report=report)
        except (ScenarioError, MemoryFileError) as exc:
            record.update(status="error", kind="input", error=_one_line(str(exc)))
        except Exception as exc:  # noqa: BLE001 - one scenario's failure must not stop the batch
            record.update(status="error", kind="internal", error=_one_line(f"{exc.__class__.__name__}: {exc}"))
    record["seconds"] = round(time.perf_counter() - t0, 3)
    record["pid"] = os.getpid()
    return record


def _one_line(text: str) -> str:
    return " ".join(text.split()) or "unknown error"


# --------------------------------------------------------------------------------------------
# The results file


class ResultsLog:
    """The append-only JSON-lines file of a batch: what is done, and one more line at a time."""

    def __init__(self, path: str | Path):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.fd = os.open(self.path, os.O_RDWR | os.O_CREAT | os.O_APPEND, 0o644)
        try:
            _lock(self.fd, self.path)
            self.records = self._read_and_repair()
        except BaseException:
            os.close(self.fd)
            raise

    def _read_and_repair(self) -> dict:
        with open(self.path, "rb") as handle:
            data = handle.read()
        end = data.rfind(b"\n") + 1
        if end < len(data):  # a torn last line from a kill mid-write: cut it off
            os.ftruncate(self.fd, end)
            os.fsync(self.fd)
            data = data[:end]
        records = {}
        for line in data.splitlines():
            try:
                record = json.loads(line)
            except ValueError:
                continue  # a damaged line: that job is not done
            if isinstance(record, dict) and isinstance(record.get("key"), str):
                records[record["key"]] = record  # the last record of a key wins (a retried one)
        return records

    def is_done(self, key: str) -> bool:
        record = self.records.get(key)
        return record is not None and not (record.get("status") == "error" and record.get("kind") == "internal")

    def append(self, record: dict) -> None:
        data = (json.dumps(record, separators=(",", ":")) + "\n").encode()
        view = memoryview(data)
        while view:
            n = os.write(self.fd, view)
            view = view[n:]
        os.fsync(self.fd)
        self.records[record["key"]] = record

    def close(self) -> None:
        if self.fd >= 0:
            os.close(self.fd)
            self.fd = -1

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def _lock(fd: int, path: Path) -> None:
    try:
        import fcntl
    except ImportError:  # pragma: no cover - no advisory locks on this platform
        return
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        raise BatchError(f"{path}: another batch is writing this file") from None


def read_results(path: str | Path) -> list[dict]:
    """Every complete record of a results file, in file order (torn or damaged lines skipped)."""
    out = []
    for line in Path(path).read_bytes().splitlines(keepends=True):
        if not line.endswith(b"\n"):
            break
        try:
            record = json.loads(line)
        except ValueError:
            continue
        if isinstance(record, dict) and "key" in record:
            out.append(record)
    return out


def without_timing(record: dict) -> dict:
    """A record (or a report) without its wall-clock fields and the worker's pid."""
    out = {k: v for k, v in record.items() if k not in ("seconds", "pid")}
    if isinstance(out.get("report"), dict):
        out["report"] = without_timing(out["report"])
    for section, keys in (("mental", ("seconds",)), ("physical", ("wall_seconds",))):
        if isinstance(out.get(section), dict):
            out[section] = {k: v for k, v in out[section].items() if k not in keys}
    return out


# --------------------------------------------------------------------------------------------
# Executors


class InlineExecutor(Executor):
    """Runs each job in this process when it is submitted (``workers=1``, and the reference for
    the serial-vs-parallel check)."""

    def submit(self, fn, /, *args, **kwargs):
        future = Future()
        try:
            future.set_result(fn(*args, **kwargs))
        except BaseException as exc:  # noqa: BLE001
            future.set_exception(exc)
        return future


def process_executor(workers: int) -> Executor:
    """``workers`` spawned processes that end with this one (:mod:`gnosys_drake._workers`)."""
    return process_pool(workers)


def dask_executor(address: str, timeout: float = 10.0):
    """(executor, client, slots) for a Dask scheduler; ``pip install 'gnosys_drake[dask]'``."""
    try:
        from distributed import Client
    except ImportError:
        raise BatchError("--scheduler needs Dask: pip install 'gnosys_drake[dask]'") from None
    try:
        client = Client(address, timeout=timeout)
    except (OSError, TimeoutError, ValueError) as exc:
        raise BatchError(f"cannot connect to the Dask scheduler at {address}: {_one_line(str(exc))}") from None
    slots = max(1, sum(client.nthreads().values()))
    return client.get_executor(pure=False), client, slots


# --------------------------------------------------------------------------------------------
# The driver


@dataclass
class BatchSummary:
    out: Path
    total: int = 0
    skipped: int = 0
    ran: int = 0
    ok: int = 0
    errors: int = 0
    seconds: float = 0.0
    records: list = field(default_factory=list)  # this run's records, in completion order
    failed: list = field(default_factory=list)  # the batch's error records (this run's and earlier ones)

    def line(self) -> str:
        return (
            f"{self.total} scenarios: {self.ran} run now ({self.ok} ok, {self.errors} errors), "
            f"{self.skipped} already in {self.out}; {len(self.failed)} with errors; {self.seconds:.1f} s"
        )


def run_batch(
    paths,
    memory_dir: str | Path,
    out: str | Path,
    *,
    imagine_only: bool = False,
    seed: int | None = None,
    workers: int | None = None,
    scheduler: str | None = None,
    executor: Executor | None = None,
    progress: bool = True,
) -> BatchSummary:
    """Solve every scenario not yet in ``out`` and append its record there.

    ``executor`` (any :class:`concurrent.futures.Executor`) overrides ``workers``/``scheduler``;
    otherwise ``scheduler`` (a Dask address) or ``workers`` spawned processes (default: one
    per core; ``1`` runs in this process)."""
    t0 = time.perf_counter()
    if workers is not None and workers < 1:
        raise BatchError(f"--workers must be at least 1, got {workers}")
    memory = Memory.load(memory_dir)  # a bad memory stops the batch before it starts, in one line
    memory_sha = memory.header()["sha256"]
    jobs = make_jobs(paths, memory_dir, memory_sha, imagine_only, seed)
    summary = BatchSummary(out=Path(out), total=len(jobs))
    with ResultsLog(out) as log:
        pending = [j for j in jobs if not log.is_done(j["key"])]
        summary.skipped = len(jobs) - len(pending)
        if pending:
            _drive(pending, log, summary, memory, memory_dir, workers, scheduler, executor, progress)
        summary.failed = [log.records[j["key"]] for j in jobs if log.records.get(j["key"], {}).get("status") != "ok"]
    summary.seconds = time.perf_counter() - t0
    return summary


def _drive(pending, log, summary, memory, memory_dir, workers, scheduler, executor, progress):
    from tqdm import tqdm

    client = None
    owned = executor is None

    def make():
        nonlocal client
        if scheduler:
            ex, client, slots = dask_executor(scheduler)
            return ex, slots
        n = workers or min(os.cpu_count() or 1, len(pending))
        n = min(n, len(pending))
        if n == 1:
            _MEMORIES[str(Path(memory_dir).resolve())] = memory  # in-process: reuse the loaded memory
            return InlineExecutor(), 1
        return process_executor(n), n

    if owned:
        executor, slots = make()
    else:
        slots = max(1, workers or 2)
    window = 2 * slots  # jobs in flight: enough to keep every worker busy, few to redo after a kill
    bar = tqdm(
        total=summary.total,
        initial=summary.skipped,
        desc="batch",
        unit="scenario",
        file=sys.stderr,
        disable=not progress,
        dynamic_ncols=True,
    )
    todo = iter(pending)
    inflight: dict = {}
    restarts = 0
    try:
        while True:
            while len(inflight) < window:
                job = next(todo, None)
                if job is None:
                    break
                inflight[executor.submit(run_job, job)] = job
            if not inflight:
                break
            done, _ = wait(list(inflight), return_when=FIRST_COMPLETED)
            broken = False
            for future in done:
                job = inflight.pop(future)
                try:
                    record = future.result()
                except BrokenProcessPool:
                    broken = True
                    record = _internal(job, "a worker process died")
                except Exception as exc:  # noqa: BLE001 - e.g. a Dask worker lost
                    record = _internal(job, f"{exc.__class__.__name__}: {exc}")
                log.append(record)
                summary.records.append(record)
                summary.ran += 1
                summary.ok += record["status"] == "ok"
                summary.errors += record["status"] != "ok"
                bar.update(1)
            if broken:
                if not owned or restarts >= 3:
                    raise BatchError(
                        "worker processes keep dying; the finished scenarios are saved, run the batch again to retry "
                        "the rest"
                    )
                restarts += 1
                for future, job in list(inflight.items()):  # they died with the pool
                    future.cancel()
                    record = _internal(job, "a worker process died")
                    log.append(record)
                    summary.records.append(record)
                    summary.ran += 1
                    summary.errors += 1
                    bar.update(1)
                inflight.clear()
                executor.shutdown(wait=False, cancel_futures=True)
                executor, slots = make()
    finally:
        bar.close()
        if owned:
            if client is not None:  # a Dask ClientExecutor's shutdown takes no cancel_futures
                executor.shutdown(wait=True)
                client.close()
            else:
                executor.shutdown(wait=True, cancel_futures=True)


def _internal(job: dict, message: str) -> dict:
    return {
        "key": job["key"],
        "scenario": job["scenario"],
        "status": "error",
        "kind": "internal",
        "error": _one_line(message),
        "seconds": 0.0,
        "pid": os.getpid(),
    }
