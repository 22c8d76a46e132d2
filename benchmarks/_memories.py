"""The memories the benchmarks score, one per learning seed, and how their figures combine.

Issue 14 item 5: a figure measured with one memory says as much about that seed's luck as about
the learning. ``bench plan``, ``bench push`` and ``bench generalize`` run over memories learnt
with seeds 0, 1 and 2 (quick mode: seed 0 alone) and report, under each existing name, the
worst seed's figure, with every seed's own figures beside it (``per_seed``).
"""

from __future__ import annotations

import os
from pathlib import Path

SEEDS = (0, 1, 2)
QUICK_SEEDS = (0,)


def memory_folder(seed: int) -> Path:
    """Where the small-budget memory learnt with ``seed`` is kept: ``GNOSYS_MEMORY`` (or
    ``out/memory``, the demo's) for seed 0, ``out/memory-seed<N>`` for the others."""
    if seed == 0:
        return Path(os.environ.get("GNOSYS_MEMORY") or "out/memory")
    return Path(f"out/memory-seed{seed}")


def worst_of(per_seed: list, lower_is_better=(), higher_is_better=()) -> dict:
    """One dict: seed 0's values, where for the named keys the worst seed's value replaces it
    (the largest of ``lower_is_better``, the smallest of ``higher_is_better``; None values,
    such as a rate with nothing to count, are left out of the comparison)."""
    out = dict(per_seed[0])
    for keys, pick in ((lower_is_better, max), (higher_is_better, min)):
        for key in keys:
            values = [d[key] for d in per_seed if d.get(key) is not None]
            if values:
                out[key] = pick(values)
    return out
