"""Imagine, then act, over every example scenario (issue 6's targets).

Side by side: the imagination's time (anchor: Push-Move-Reach imagined in under 100 ms: the
median of repeated warm imaginations of it alone), the physical execution's real-time factor,
what was solved and what was detected impossible; per scenario the imagination's time in its
solve (its first in this run, after the Push-Move-Reach warm-up: compiled code and caches are
warm), its failed physical attempts and what the world said each time, and which code learnt
the memory the run used. Over the memories learnt with seeds 0, 1 and 2 (quick mode: seed 0),
each existing figure is the worst seed's; ``per_seed`` has each seed's own section.
"""

from __future__ import annotations

import statistics
import time
from pathlib import Path

from gnosys_drake.learning.phases import load_or_learn
from gnosys_drake.mind.solve import imagine, solve
from gnosys_drake.robot.affordance import JoinAffordance
from gnosys_drake.world.examples import scenario_path, sticks_dressed_as
from gnosys_drake.world.scenario import load_scenario

from ._memories import QUICK_SEEDS, SEEDS, memory_folder, worst_of

IMPOSSIBLE = ("two_traps", "no_long_tool", "outside_playground")


def run(quick: bool = False) -> dict:
    """The ``plan`` section over the memories of ``SEEDS`` (quick: seed 0 alone): under each
    existing name the worst seed's figure, each seed's own section in ``per_seed``."""

    per_seed = []
    for seed in QUICK_SEEDS if quick else SEEDS:
        folder = memory_folder(seed)
        memory, _ = load_or_learn(folder, "small", seed=seed)
        per_seed.append({"seed": seed, **_one_memory(memory, folder, quick)})
    section = worst_of(
        per_seed,
        lower_is_better=("mental_ms_median", "mental_ms_max", "physical_failed_attempts"),
        higher_is_better=("solved_rate", "impossible_detected_rate", "real_time_factor"),
    )
    section.pop("seed")
    section["seeds"] = len(per_seed)
    section["per_seed"] = per_seed
    return {"plan": section}


def _one_memory(memory, memory_dir: Path, quick: bool) -> dict:
    stale = memory.stale_reason()
    folder = scenario_path("push_move_reach.yaml").parent
    names = sorted(p.stem for p in folder.glob("*.yaml"))
    if quick:
        names = ["push_move_reach", "two_traps", "stacking"]
    pmr = load_scenario(folder / "push_move_reach.yaml")
    imagine(pmr, memory)  # warm: numba caches, the PMP schedule
    mental_ms = []
    for _ in range(3 if quick else 10):
        t0 = time.perf_counter()
        imagine(pmr, memory)
        mental_ms.append(1000 * (time.perf_counter() - t0))
    solved = detected = solvable = impossible = failed_attempts = 0
    sim = wall = 0.0
    per = {}
    # Betty's hook is asked with sticks that look like those the memory's play found join (its
    # rule, seeded play worlds: docs/decisions.md, "Play from what is perceivable"); with no
    # rule the example stays as it is, and is not solved.
    look = JoinAffordance.from_memory(memory).rule()
    for name in names:
        scenario = load_scenario(folder / f"{name}.yaml")
        if name == "magnetic_sticks":
            scenario = sticks_dressed_as(scenario, look)
        report = solve(scenario, memory)
        phys = report["physical"]
        per[name] = {
            "outcome": report["outcome"],
            "reason": report["reason"][:160],
            "mental_ms": round(1000 * report["mental"]["seconds"], 1),  # in this solve
            "mental_trials": report["mental"]["trials"],
            "actions": phys["actions"],
            "failed_attempts": phys["failed_attempts"],
            "failures": [f[:160] for f in phys["failures"]],
            "sim_seconds": phys["sim_seconds"],
            "wall_seconds": phys["wall_seconds"],
            "real_time_factor": round(phys["sim_seconds"] / phys["wall_seconds"], 3) if phys["wall_seconds"] else None,
        }
        if name == "magnetic_sticks":
            per[name]["sticks_dressed_as"] = look
        # A memory whose play found no perceivable feature that predicts joining (seed 1's play
        # world: every stick blue, the magnetic ones 0.25 and 0.35 m, the plain one 0.30 m) has
        # no reason to plan a join: for it Betty's hook is impossible, and saying so before
        # acting is the right answer (docs/decisions.md, "Play from what is perceivable").
        expected_impossible = name in IMPOSSIBLE or (name == "magnetic_sticks" and not look)
        per[name]["expected"] = "impossible" if expected_impossible else "success"
        if expected_impossible:
            impossible += 1
            detected += report["outcome"] == "impossible" and report["physical"]["actions"] == 0
        else:
            solvable += 1
            solved += report["outcome"] == "success"
        failed_attempts += phys["failed_attempts"]
        sim += report["physical"]["sim_seconds"]
        wall += report["physical"]["wall_seconds"]
    return {
        "scenarios": len(names),
        "solved_rate": round(solved / max(solvable, 1), 3),
        "impossible_detected_rate": round(detected / max(impossible, 1), 3),
        # Push-Move-Reach alone, warm, median of repeated imaginations (the target's anchor)
        "mental_ms_median": round(statistics.median(mental_ms), 2),
        "mental_ms_max": round(max(mental_ms), 2),
        "mental_ms_target": 100.0,
        "physical_failed_attempts": failed_attempts,
        "real_time_factor": round(sim / wall, 3) if wall else None,
        "per_scenario": per,
        "memory": {"folder": str(memory_dir), "code": memory.code, "stale": stale},
    }
