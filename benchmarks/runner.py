"""Runs the named benchmarks; each module ``benchmarks/NAME.py`` has ``run(quick) -> dict``."""

from __future__ import annotations

import importlib
import pkgutil
from pathlib import Path

_HERE = Path(__file__).resolve().parent
AVAILABLE = sorted(
    m.name for m in pkgutil.iter_modules([str(_HERE)]) if m.name not in ("runner",) and not m.name.startswith("_")
)


def run_benchmarks(names, quick: bool = False) -> dict:
    results = {}
    for name in names:
        module = importlib.import_module(f"gnosys_drake.benchmarks.{name}")
        results.update(module.run(quick=quick))
    return results
