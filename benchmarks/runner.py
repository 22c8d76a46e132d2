"""Runs the named benchmarks; each module ``benchmarks/NAME.py`` has ``run(quick) -> dict`` and,
if it compares against a third-party package, ``ANCHORS`` (see :mod:`._anchors`)."""

from __future__ import annotations

import importlib
import pkgutil
from pathlib import Path

from ._anchors import MissingAnchor, require

_HERE = Path(__file__).resolve().parent
AVAILABLE = sorted(
    m.name for m in pkgutil.iter_modules([str(_HERE)]) if m.name not in ("runner",) and not m.name.startswith("_")
)

__all__ = ["AVAILABLE", "MissingAnchor", "check_anchors", "run_benchmarks"]


def check_anchors(names) -> list:
    """The benchmark modules of ``names``, after checking every one's anchors are installed
    (:class:`MissingAnchor` otherwise): all are checked before the first one runs."""
    modules = [importlib.import_module(f"gnosys_drake.benchmarks.{name}") for name in names]
    for name, module in zip(names, modules):
        require(name, getattr(module, "ANCHORS", {}))
    return modules


def run_benchmarks(names, quick: bool = False) -> dict:
    results = {}
    for module in check_anchors(names):
        results.update(module.run(quick=quick))
    return results
