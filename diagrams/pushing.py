"""The pushing internal model's figure (Fig. 17.11): the pushing SMS, the learnt default reward
and value field along the groove, and a mental push-then-move (the ball's trajectory in the
pushing SMS, then the walk to that end on the spatial map).

    python diagrams/pushing.py [--quick] [--out DIR] [--memory DIR]

Writes ``pushing_sms.png`` to DIR (default ``out/``). The memory: ``--memory DIR`` or the env
``GNOSYS_MEMORY`` (a folder with ``memory.npz`` from ``gnosys-drake learn``); without either it
is learnt here (``--quick``: a tiny pushing budget, about a minute; default: ``learn_memory``'s
small budget, about three).
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from gnosys_drake.viz.pushing_figures import figure, mental_push, reward_panel, sms_panel, walk_panel  # noqa: E402

# Notebook 04 calls these through this script's module.
__all__ = ["figure", "load_memory", "mental_push", "reward_panel", "sms_panel", "walk_panel", "main"]


def load_memory(folder=None, quick=False):
    """The memory from ``folder`` / ``GNOSYS_MEMORY``, or learnt now (tiny budget when quick)."""
    from gnosys_drake.robot.memory import Memory

    folder = folder or os.environ.get("GNOSYS_MEMORY")
    if folder:
        return Memory.load(folder)
    if not quick:
        from gnosys_drake.learning.phases import learn_memory

        return learn_memory("small", seed=0)
    from gnosys_drake.learning.phases import learning_scenario
    from gnosys_drake.learning.pushing import PushingBudget, learn_pushing
    from gnosys_drake.learning.spatial_map import learn_spatial_map_phase
    from gnosys_drake.skills.spatial_map import SpatialMap

    sc = learning_scenario()
    rng = np.random.default_rng(0)
    arrays, params = learn_spatial_map_phase(sc, "paper", rng=rng)
    memory = Memory()
    memory.put("spatial_map", arrays, params, 0)
    tiny = PushingBudget(explore_episodes=12, explore_pushes=8, reward_trials=30, trap_configs=2)
    pushing = learn_pushing(sc, SpatialMap.from_arrays(arrays), rng, tiny)
    for name, section in pushing.sections().items():
        memory.put(name, section, {"budget": "tiny"}, 0)
    memory.put("run", pushing.run_record(), {"budget": "tiny"}, 0)
    return memory


def main(argv=None):
    from gnosys_drake.models import ensure_offline_parsing

    ensure_offline_parsing()
    from gnosys_drake.benchmarks import push as bench
    from gnosys_drake.skills.spatial_map import SpatialMap

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--out", default="out")
    ap.add_argument("--memory", default=None)
    a = ap.parse_args(argv)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    memory = load_memory(a.memory, a.quick)
    su = bench.setup(memory)
    spatial = SpatialMap.from_arrays(memory.get("spatial_map").arrays)
    for x0, n, end, path in figure(su, spatial, out / "pushing_sms.png"):
        print(f"mental push from {x0:+.3f}: {n} pushes, end {end:+d}, ball at {path[-1]:+.3f}")
    print(f"pushing SMS: {int(su.model.active.sum())} neurons; figure in {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
