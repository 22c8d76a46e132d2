"""The spatial map's figures (issue 4): its topology after exploration (Fig. 17.7) and value
fields with the trajectories the Move skill drove to several goals (Fig. 17.10).

    python diagrams/spatial_map.py [--quick] [--out DIR] [--seed N] [--physical]

Writes ``spatial_map_topology.png`` and ``spatial_map_value_fields.png`` to DIR (default
``out/``). ``--quick``: a short exploration (6,000 steps) and the kinematic stand-in; default:
the chapter's 23,350 steps, trajectories driven in the mental world (``--physical``: in the
physical world).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from gnosys_drake.viz.spatial_figures import GOALS, BaseRecorder, topology, value_fields, walk_to_goals

ROOT = Path(__file__).resolve().parents[1]
# Notebook 03 calls these through this script's module.
_Recorder = BaseRecorder
__all__ = ["GOALS", "_Recorder", "topology", "value_fields", "main"]


def main(argv=None):
    from gnosys_drake.learning.spatial_map import CHAPTER_STEPS, learn_spatial_map
    from gnosys_drake.skills.move import KinematicBase
    from gnosys_drake.world.free_space import BaseFreeSpace
    from gnosys_drake.world.scenario import load_scenario

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--out", default="out")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--physical", action="store_true")
    a = ap.parse_args(argv)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    sc = load_scenario(ROOT / "scenarios" / "playground.yaml")
    sm, info = learn_spatial_map(sc, 6000 if a.quick else CHAPTER_STEPS, rng=np.random.default_rng(a.seed))
    topology(sm, sc, out / "spatial_map_topology.png")
    if a.quick:
        world = KinematicBase(BaseFreeSpace(sc), sc.robot.pose)  # the stand-in world's truth
    else:
        from gnosys_drake.diagram import build_diagram

        world = build_diagram(
            sc.with_objects([o for o in sc.objects if o.place != "floor"]), "physical" if a.physical else "mental"
        )
    runs = walk_to_goals(sm, world, GOALS, log=print)
    value_fields(sm, sc, runs, out / "spatial_map_value_fields.png")
    print(f"map: {info['neurons']} neurons after {info['steps']} steps; figures in {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
