"""Generalisation: generated scenario families, imagined and solved in batch, against the truth.

Scenarios nobody tuned for are drawn by :mod:`gnosys_drake.generate` from a fixed seed,
with the expected outcome of each decided from the true geometry (``expected.json``). With each
memory, every scenario is imagined (``run_batch(imagine_only=True)``, 2 workers) and a smaller
number solved physically (the first ``physical`` expected-solvable ones of each family and as many
expected-impossible ones, which cost no action); per family and overall the report gives:

* ``imagined_accuracy``: the imagined outcome (feasible/impossible) agrees with the manifest;
* ``impossible_detected_rate``: expected-impossible scenarios judged impossible with 0 actions
  (over the imagined runs; a physical solve of an infeasible plan acts on nothing either);
* ``physical_success_rate``: physical successes among the expected-solvable ones solved
  physically, ``first_attempt_rate`` those with no failed attempt; ``failed_attempts`` and what
  the world said (``failures``), ``balls_lost`` (a groove ball that ended below the groove floor
  where the manifest says a way existed), wall and simulated seconds.

Anchors (issue 15's acceptance, full mode): imagined accuracy 1.0, impossible detected 1.0,
physical success ≥ 0.95 overall and ≥ 0.90 in every family, first attempt ≥ 0.90, no ball lost.
Full mode: memories learnt with seeds 0, 1, 2 (``GNOSYS_MEMORY`` or ``out/memory`` for seed 0,
``out/memory-seed1``, ``out/memory-seed2``, learnt there if missing: ~4 min each), 50 imagined
scenarios per family and memory; physically, per family, 10 expected-solvable and 10
expected-impossible ones (where a family has them) with seed 0, and 5 and 5 with the others.
The magnetic-stick family's sticks are coloured, per memory, as that memory's play found sticks
join (only the colour: the truth of lengths and reach holds).
Quick mode: the seed-0 memory only, 2 imagined and 1 physical per family.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

from gnosys_drake.batch import read_results, run_batch
from gnosys_drake.generate import FAMILIES, read_manifest, write_families
from gnosys_drake.learning.phases import load_or_learn
from gnosys_drake.robot.affordance import JoinAffordance
from gnosys_drake.world.scenario import load_scenario

from ._memories import QUICK_SEEDS, SEEDS, memory_folder

WORKERS = 2
SEED = 15  # the scenarios' seed (issue 15)
FULL = {"imagined": 50, "physical": {0: 10, 1: 5, 2: 5}, "memories": SEEDS}
QUICK = {"imagined": 2, "physical": {0: 1}, "memories": QUICK_SEEDS}
TARGETS = {
    "imagined_accuracy": 1.0,
    "impossible_detected_rate": 1.0,
    "physical_success_rate": 0.95,
    "min_family_success_rate": 0.90,
    "first_attempt_rate": 0.90,
    "balls_lost": 0,
}


def run(quick: bool = False, imagined: int | None = None, physical: dict | None = None, memories=None) -> dict:
    """The ``generalize`` section. ``imagined`` (per family and memory), ``physical`` ({memory
    seed: per family}) and ``memories`` (their seeds) override the mode's sizes."""

    sizes = QUICK if quick else FULL
    imagined = sizes["imagined"] if imagined is None else imagined
    memories = tuple(sizes["memories"] if memories is None else memories)
    physical = dict(sizes["physical"] if physical is None else physical)
    families = list(FAMILIES)
    t_all = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="gnosys-bench-generalize-") as tmp:
        tmp = Path(tmp)
        t0 = time.perf_counter()
        write_families(families, imagined, SEED, tmp / "scenarios")
        generate_seconds = time.perf_counter() - t0
        manifest = read_manifest(tmp / "scenarios")
        files = sorted(tmp / "scenarios" / name for name in manifest)
        runs, used = [], []
        for seed in memories:
            folder = memory_folder(seed)
            memory, learnt = load_or_learn(folder, "small", seed=seed)
            look = _colour_look(memory)
            used.append(
                {
                    "seed": seed,
                    "folder": str(folder),
                    "learnt_now": learnt,
                    "stale": memory.stale_reason(),
                    "magnetic_sticks_coloured": look,
                }
            )
            mine = _dressed(files, manifest, look, tmp / f"dressed-{seed}")
            runs.append(_one_memory(seed, folder, mine, manifest, physical.get(seed, 0), tmp))
        files_by_name = {f.name: f for f in files}
        per_memory = {}
        for run in runs:
            tallies = {fam: _tally([run], manifest, files_by_name, fam) for fam in families}
            per_memory[f"seed{run['seed']}"] = {
                **_headline(tallies),
                "imagined_wall_seconds": round(run["imagined_wall"], 1),
                "physical_wall_seconds": round(run["physical_wall"], 1),
            }
        tallies = {fam: _tally(runs, manifest, files_by_name, fam) for fam in families}
    expected = [e["expected"] for e in manifest.values()]
    return {
        "generalize": {
            "families": families,
            # physical solves per family with the seed-0 memory: this many expected-solvable and as
            # many expected-impossible ones (where the family has them)
            "scenarios_per_family": physical.get(0, 0),
            "memories": used,
            **_headline(tallies),
            "targets": TARGETS,
            "imagined_per_family": imagined,
            "physical_per_family": {f"seed{k}": v for k, v in physical.items()},
            "scenario_seed": SEED,
            "expected_impossible": expected.count("impossible"),
            "expected_success": expected.count("success"),
            "per_memory": per_memory,
            "per_family": {fam: _row(t) for fam, t in tallies.items()},
            "generate_seconds": round(generate_seconds, 1),
            "wall_seconds": round(time.perf_counter() - t_all, 1),
            "sim_seconds": round(sum(t["sim_seconds"] for t in tallies.values()), 1),
            "workers": WORKERS,
        }
    }


def _colour_look(memory) -> str | None:
    """The colour that the memory's play found predicts joining, if its rule has one."""

    colours = [f.split("=", 1)[1] for f in JoinAffordance.from_memory(memory).rule() if f.startswith("color=")]
    return colours[0] if colours else None


def _dressed(files, manifest, colour, folder) -> list:
    """``files`` with the magnetic-stick family's sticks in ``colour`` (copies in ``folder``):
    which colour joins is what each memory's play found (docs/decisions.md, "Play from what is
    perceivable"), as ``bench plan`` lays out Betty's hook. Only the colour changes, so the
    manifest's truth (lengths, reach) holds; with no colour in the rule the files stay as drawn. The
    experimenter reads ``magnetic`` from the file (the robot never does)."""
    import yaml

    if colour is None:
        return list(files)
    folder.mkdir(parents=True, exist_ok=True)
    out = []
    for f in files:
        if manifest[f.name]["family"] != "magnetic_sticks":
            out.append(f)
            continue
        data = yaml.safe_load(f.read_text())
        for obj in data.get("objects", []):
            # Only the magnetic ones: a plain stick keeps the look that tells it apart (white).
            if obj.get("type") == "stick" and obj.get("magnetic"):
                obj["color"] = colour
        copy = folder / f.name
        copy.write_text(yaml.safe_dump(data, sort_keys=False))
        out.append(copy)
    return out


def _one_memory(seed, folder, files, manifest, n_physical, tmp) -> dict:
    out = tmp / f"imagined-{seed}.jsonl"
    t0 = time.perf_counter()
    run_batch(files, folder, out, imagine_only=True, workers=WORKERS, progress=False)
    imagined_wall = time.perf_counter() - t0
    imagined = {Path(r["scenario"]).name: r for r in read_results(out)}
    chosen = []
    for family in sorted({e["family"] for e in manifest.values()}):
        names = sorted(n for n, e in manifest.items() if e["family"] == family)
        for outcome in ("success", "impossible"):
            chosen += [n for n in names if manifest[n]["expected"] == outcome][:n_physical]
    physical = {}
    physical_wall = 0.0
    if chosen:
        out = tmp / f"physical-{seed}.jsonl"
        t0 = time.perf_counter()
        by_name = {f.name: f for f in files}
        run_batch([by_name[n] for n in chosen], folder, out, workers=WORKERS, progress=False)
        physical_wall = time.perf_counter() - t0
        physical = {Path(r["scenario"]).name: r for r in read_results(out)}
    return {
        "seed": seed,
        "imagined": imagined,
        "physical": physical,
        "imagined_wall": imagined_wall,
        "physical_wall": physical_wall,
    }


def _imagined_outcome(record) -> str:
    if record.get("status") != "ok":
        return "error"
    return "impossible" if record["report"]["outcome"] == "impossible" else "success"


def _balls_lost(record, scenario_file) -> int:
    """Groove balls that ended below the groove floor (in a trap)."""

    if record.get("status") != "ok":
        return 0
    scenario = load_scenario(scenario_file)
    final = record["report"]["final"]["objects"]
    floor = scenario.table.groove_floor_z - 0.01
    return sum(1 for s in scenario.objects if s.place == "groove" and final[s.name][2] < floor)


def _tally(records, manifest, files_by_name, kind) -> dict:
    t = {
        "imagined": 0,
        "imagined_correct": 0,
        "impossible": 0,
        "impossible_detected": 0,
        "solvable_run": 0,
        "solved": 0,
        "first_attempt": 0,
        "failed_attempts": 0,
        "balls_lost": 0,
        "impossible_run": 0,
        "impossible_run_detected": 0,
        "wall_seconds": 0.0,
        "sim_seconds": 0.0,
        "mismatches": [],
        "failures": [],
    }
    for run in records:
        for name, rec in run["imagined"].items():
            entry = manifest[name]
            if entry["family"] != kind:
                continue
            got = _imagined_outcome(rec)
            t["imagined"] += 1
            t["imagined_correct"] += got == entry["expected"]
            if entry["expected"] == "impossible":
                t["impossible"] += 1
                ok = got == "impossible" and rec["report"]["physical"]["actions"] == 0
                t["impossible_detected"] += ok
            if got != entry["expected"] and len(t["mismatches"]) < 4:
                why = rec["report"]["reason"] if rec.get("status") == "ok" else rec.get("error", "")
                t["mismatches"].append(
                    f"m{run['seed']} {name}: expected {entry['expected']} ({entry['why'][:90]}); "
                    f"imagined {got}: {why[:140]}"
                )
        for name, rec in run["physical"].items():
            entry = manifest[name]
            if entry["family"] != kind:
                continue
            report = rec.get("report") or {}
            phys = report.get("physical", {})
            t["wall_seconds"] += phys.get("wall_seconds", 0.0)
            t["sim_seconds"] += phys.get("sim_seconds", 0.0)
            if entry["expected"] == "impossible":
                t["impossible_run"] += 1
                t["impossible_run_detected"] += report.get("outcome") == "impossible" and phys.get("actions") == 0
                continue
            t["solvable_run"] += 1
            success = report.get("outcome") == "success"
            t["solved"] += success
            t["first_attempt"] += success and phys.get("failed_attempts", 0) == 0
            t["failed_attempts"] += phys.get("failed_attempts", 0)
            t["balls_lost"] += _balls_lost(rec, files_by_name[name])
            if not success and len(t["failures"]) < 4:
                said = report.get("reason") if rec.get("status") == "ok" else rec.get("error", "")
                t["failures"].append(f"m{run['seed']} {name}: {report.get('outcome', 'error')}: {str(said)[:160]}")
    return t


def _rate(num, den):
    return round(num / den, 3) if den else None


def _row(t) -> dict:
    return {
        "imagined": t["imagined"],
        "imagined_accuracy": _rate(t["imagined_correct"], t["imagined"]),
        "impossible": t["impossible"],
        "impossible_detected_rate": _rate(t["impossible_detected"], t["impossible"]),
        "solvable_run": t["solvable_run"],
        "physical_success_rate": _rate(t["solved"], t["solvable_run"]),
        "first_attempt_rate": _rate(t["first_attempt"], t["solvable_run"]),
        "failed_attempts": t["failed_attempts"],
        "balls_lost": t["balls_lost"],
        "impossible_run_detected": f"{t['impossible_run_detected']}/{t['impossible_run']}",
        "wall_seconds": round(t["wall_seconds"], 1),
        "sim_seconds": round(t["sim_seconds"], 1),
        "imagined_mismatches": t["mismatches"],
        "physical_failures": t["failures"],
    }


def _headline(tallies: dict) -> dict:
    """The overall rates over the families' tallies, and the least family success rate."""
    total = {k: sum(t[k] for t in tallies.values()) for k in _SUMMED}
    family_rates = [_rate(t["solved"], t["solvable_run"]) for t in tallies.values() if t["solvable_run"]]
    return {
        "imagined_accuracy": _rate(total["imagined_correct"], total["imagined"]),
        "impossible_detected_rate": _rate(total["impossible_detected"], total["impossible"]),
        "physical_success_rate": _rate(total["solved"], total["solvable_run"]),
        "min_family_success_rate": min(family_rates) if family_rates else None,
        "first_attempt_rate": _rate(total["first_attempt"], total["solvable_run"]),
        "failed_attempts": total["failed_attempts"],
        "balls_lost": total["balls_lost"],
        "imagined": total["imagined"],
        "solvable_run": total["solvable_run"],
    }


_SUMMED = (
    "imagined",
    "imagined_correct",
    "impossible",
    "impossible_detected",
    "solvable_run",
    "solved",
    "first_attempt",
    "failed_attempts",
    "balls_lost",
)
