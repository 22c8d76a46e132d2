"""``gnosys-drake batch`` on 2 workers against the same batch solved serially.

The jobs are renamed copies of one scenario (equal work, so the two workers are balanced): 12
physical solves of ``stacking.yaml`` (about 10 s each: the arm's reaches, a grasp, a place, in
the contact simulation); quick mode: imagine-only solves of ``magnetic_sticks.yaml`` (about 1 s
each), where spawning the workers (import Drake, load the memory: about 2-3 s) is not small, so
quick mode's speed-up says little.

The solves' own times are reported beside the totals, so that what the speed-up loses to the
workers' start-up and what it loses to the two solves slowing each other down can be told apart.
Both timings are end to end through :func:`gnosys_drake.batch.run_batch`, results file included:
serial is ``workers=1`` (in this process, nothing spawned), parallel is ``workers=2`` (two
spawned processes, their start-up included). Anchor: the ideal 2.0; the target is at least 1.8.

The memory: ``GNOSYS_MEMORY`` if set, else ``out/memory`` (learnt there first if missing).
"""

from __future__ import annotations

import os
import tempfile
import time
from pathlib import Path

from gnosys_drake.batch import read_results, run_batch, without_timing
from gnosys_drake.learning.phases import load_or_learn
from gnosys_drake.world.examples import scenario_path

WORKERS = 2
# Researchers batch hundreds of variants; 12 keeps the run near 3 min while each worker's
# start-up (2-3 s: import Drake, load the memory) is a small part of its ~55 s share.
JOBS = 12


def _copies(source: Path, n: int, folder: Path) -> list[Path]:
    text = source.read_text()
    out = []
    for i in range(n):
        path = folder / f"{i:02d}_{source.name}"
        path.write_text(text.replace("\nname: ", f"\nname: copy{i}_", 1))
        out.append(path)
    return out


def run(quick: bool = False) -> dict:
    memory_dir = Path(os.environ.get("GNOSYS_MEMORY") or "out/memory")
    t0 = time.perf_counter()
    _, learnt = load_or_learn(memory_dir, "small", seed=0)
    learn_seconds = time.perf_counter() - t0
    name, n, imagine_only = ("magnetic_sticks.yaml", 4, True) if quick else ("stacking.yaml", JOBS, False)
    with tempfile.TemporaryDirectory(prefix="gnosys-bench-batch-") as tmp:
        tmp = Path(tmp)
        files = _copies(scenario_path(name), n, tmp)
        seconds, results = {}, {}
        for label, workers in (("serial", 1), ("parallel", WORKERS)):
            out = tmp / f"{label}.jsonl"
            t = time.perf_counter()
            summary = run_batch(files, memory_dir, out, imagine_only=imagine_only, workers=workers, progress=False)
            seconds[label] = time.perf_counter() - t
            records = read_results(out)
            results[label] = {r["scenario"]: without_timing(r) for r in records}
            if summary.errors:
                raise RuntimeError(f"batch benchmark: {summary.errors} solves failed: {summary.failed[0]['error']}")
        job_seconds = sum(r["seconds"] for r in read_results(tmp / "serial.jsonl"))
        busy: dict = {}
        for r in read_results(tmp / "parallel.jsonl"):
            busy[r["pid"]] = busy.get(r["pid"], 0.0) + r["seconds"]
    return {
        "batch": {
            "scenarios": n,
            "workers": WORKERS,
            "serial_seconds": round(seconds["serial"], 2),
            "parallel_seconds": round(seconds["parallel"], 2),
            "speedup": round(seconds["serial"] / seconds["parallel"], 3),
            "target_speedup": 1.8,
            "solve": f"{'imagine-only' if imagine_only else 'physical'} {name} (renamed copies)",
            "mean_solve_seconds": round(job_seconds / n, 2),
            # In parallel: each solve's own time (slower than serial when the two workers contend
            # for memory bandwidth or another program takes a core), and the rest of the wall time
            # (spawning the workers, importing Drake, loading the memory, the results file).
            "mean_solve_seconds_parallel": round(sum(busy.values()) / n, 2),
            "parallel_overhead_seconds": round(seconds["parallel"] - max(busy.values()), 2),
            "same_results": results["serial"] == results["parallel"],
            "cores": os.cpu_count(),
            **({"learn_memory_seconds": round(learn_seconds, 1)} if learnt else {}),
        }
    }
