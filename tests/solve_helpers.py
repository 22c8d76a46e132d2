"""Test helpers for the solve tests: the example scenarios by name, reports without their times."""

from __future__ import annotations

from gnosys_drake.world.scenario import load_scenario

TIMING = {"seconds", "wall_seconds", "sim_seconds"}


def example_scenario(repo_root, name):
    return load_scenario(repo_root / "scenarios" / f"{name}.yaml")


def strip_timing(report):
    """The report without its wall-clock and simulated times (what the same seed repeats)."""
    if isinstance(report, dict):
        return {k: strip_timing(v) for k, v in report.items() if k not in TIMING}
    if isinstance(report, list):
        return [strip_timing(v) for v in report]
    return report
