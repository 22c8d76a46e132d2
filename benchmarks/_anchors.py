"""The benchmarks' third-party anchors: a benchmark module lists the packages it compares
against in ``ANCHORS`` (import name → distribution); :func:`require` checks them all before any
benchmark spends time, so a missing anchor is one clear error, never a ``null`` in the results."""

from __future__ import annotations

import importlib

INSTALL_HINT = "`make bench` or `pip install gnosys_drake[bench]` (from a checkout: pip install -e '.[bench]')"


class MissingAnchor(RuntimeError):
    """A benchmark's anchor package is not installed (the CLI reports it and exits 2)."""


def require(benchmark: str, anchors: dict) -> None:
    """Import every anchor of ``benchmark`` (``{import name: distribution}``); raise
    :class:`MissingAnchor` naming the missing distributions and how to install them."""
    missing = []
    for module, distribution in anchors.items():
        try:
            importlib.import_module(module)
        except ImportError:
            missing.append(distribution)
    if missing:
        raise MissingAnchor(
            f"benchmark {benchmark} needs its anchor {', '.join(missing)}, which is not installed: "
            f"install the bench extra with {INSTALL_HINT}"
        )
