"""Which code learnt a memory: a fingerprint of everything that shapes what learning produces.

A memory's arrays can have the right layout and still be the product of older learning code
(an older pushing model, another exploration policy, edited models). Such a memory loads, but
plans with it may differ from what this code would learn. The memory header therefore records
:func:`code_provenance`; :meth:`gnosys_drake.robot.memory.Memory.stale_reason` compares it with
the running code's, the demo (whose ``out/memory`` is a cache) relearns on a mismatch, and
``solve``, the notebooks and the scripts say so in one line.

The fingerprint hashes the package's sources that learning runs (the executive, imagination,
solve and its trace in ``mind/``, the figures in ``viz/``, the CLI and the batch runner do not change
what is learnt, so editing them keeps memories current), the SDFormat models, the example
scenarios (learning happens on one, and the training traps keep away from all their traps),
and the versions of numpy and Drake. The test suite keys its cached
memory on the same fingerprint.
"""

from __future__ import annotations

import hashlib
from functools import lru_cache
from pathlib import Path

from . import __version__
from .models import models_dir
from .world.examples import examples_dir

PACKAGE = Path(__file__).resolve().parent
# Parts of the package that never run while learning: planning and acting on a memory
# (robot/ — the store, the PMP mind, the command source — does run).
_NOT_LEARNING = (
    "viz",
    "benchmarks",
    "mind/executive.py",
    "mind/imagination.py",
    "mind/solve.py",
    "mind/trace.py",
    "batch.py",
    "cli.py",
    "_files.py",
    "provenance.py",
    # the experimenter's instruments: generated scenarios and their ground truth
    "generate.py",
    "world/reach_oracle.py",
)


def learning_sources() -> list[Path]:
    """The files whose content the fingerprint covers, in a fixed order."""
    files = []
    for f in sorted(PACKAGE.rglob("*.py")):
        rel = f.relative_to(PACKAGE)
        if "__pycache__" in rel.parts or rel.parts[0] in _NOT_LEARNING or rel.as_posix() in _NOT_LEARNING:
            continue
        files.append(f)
    models = models_dir()
    files += sorted(p for p in models.rglob("*") if p.is_file() and p.suffix in (".sdf", ".xml", ".obj", ".mtl"))
    # The learning scenario, and every example: the training traps keep away from the
    # examples' traps (learning/pushing.py: evaluation_trap_places), so an example's trap that
    # moves can move them.
    files += sorted(examples_dir().glob("*.yaml"))
    return files


@lru_cache(maxsize=1)
def learning_fingerprint() -> str:
    """16 hex digits of SHA-256 over :func:`learning_sources` (names and bytes) and the versions
    of numpy and Drake."""
    import numpy
    import pydrake

    h = hashlib.sha256(f"numpy {numpy.__version__}; drake {getattr(pydrake, '__version__', '')}".encode())
    root = PACKAGE.parent
    for f in learning_sources():
        try:
            name = str(f.relative_to(root))
        except ValueError:
            name = f.name
        h.update(name.encode())
        h.update(f.read_bytes())
    return h.hexdigest()[:16]


def code_provenance() -> dict:
    """What the memory header records about the code that learnt it."""
    return {"gnosys_drake": __version__, "learning": learning_fingerprint()}
