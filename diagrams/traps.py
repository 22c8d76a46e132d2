"""Trials with traps and the learnt experience fields (Figs. 17.12–17.13).

    python diagrams/traps.py [--quick] [--out DIR] [--memory DIR] [--physical]

Writes ``traps_trials.png`` (the chapter's three trap cases: the ball's place push by push,
exploration pushes marked; case 1 also with the default field alone, which meets the trap) and
``traps_fields.png`` (the stored experience fields R_E, and the value field 17.20 from
17.22's reward for traps at several places) to DIR. Episodes run in the physical world
(``--quick``: in the mental world, the pushing SMS's anticipation, unless ``--physical``).
The memory as in ``diagrams/pushing.py``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "diagrams"))
sys.path.insert(0, str(ROOT))

from gnosys_drake.viz.pushing_figures import CASES, case_episode, fields_figure, trials_figure  # noqa: E402

# Notebook 04 calls these through this script's module.
__all__ = ["CASES", "case_episode", "fields_figure", "trials_figure", "main"]


def main(argv=None):
    from gnosys_drake.models import ensure_offline_parsing

    ensure_offline_parsing()
    from pushing import load_memory

    from gnosys_drake.benchmarks import push as bench

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--out", default="out")
    ap.add_argument("--memory", default=None)
    ap.add_argument("--physical", action="store_true")
    a = ap.parse_args(argv)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    su = bench.setup(load_memory(a.memory, a.quick))
    for line in trials_figure(su, a.physical or not a.quick, out / "traps_trials.png"):
        print(line)
    fields_figure(su, out / "traps_fields.png")
    print(f"{su.pushing.experiences.count} experiences; figures in {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
