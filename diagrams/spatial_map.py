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

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402
from matplotlib.patches import Rectangle  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
GOALS = [(1.1, 1.1), (-1.15, 0.3), (0.2, 1.05), (1.15, -0.6)]


def _playground(ax, sc):
    h = 0.5 * sc.playground.size - sc.playground.wall_thickness
    ax.add_patch(Rectangle((-h, -h), 2 * h, 2 * h, fill=False, lw=2, color="0.3"))
    t = sc.table
    ax.add_patch(
        Rectangle(
            (t.center[0] - t.length / 2, t.center[1] - t.width / 2),
            t.length,
            t.width,
            color=(0.72, 0.55, 0.36),
            alpha=0.8,
        )
    )
    for ob in sc.obstacles:
        ax.add_patch(
            Rectangle(
                (ob.center[0] - ob.size[0] / 2, ob.center[1] - ob.size[1] / 2),
                ob.size[0],
                ob.size[1],
                color=(0.55, 0.35, 0.15),
            )
        )
    ax.set_aspect("equal")
    ax.set_xlim(-h - 0.05, h + 0.05)
    ax.set_ylim(-h - 0.05, h + 0.05)


def topology(sm, sc, path):
    g = sm.map
    e = g.edges()
    fig, ax = plt.subplots(figsize=(6, 6))
    _playground(ax, sc)
    ax.add_collection(LineCollection(np.stack([g.sensory[e[:, 0]], g.sensory[e[:, 1]]], axis=1), lw=0.4, color="0.4"))
    s = g.sensory[g.active]
    ax.plot(s[:, 0], s[:, 1], ".", ms=2.5, color="tab:blue")
    ax.set_title(f"Spatial map (Fig. 17.7): {g.n_nodes} neurons, {len(e)} connections")
    fig.savefig(path, dpi=120, bbox_inches="tight")
    plt.close(fig)


def value_fields(sm, sc, runs, path):
    fig, axes = plt.subplots(2, 2, figsize=(10, 10))
    g = sm.map
    s = g.sensory[g.active]
    for ax, (goal, result) in zip(axes.ravel(), runs):
        _playground(ax, sc)
        v = sm.value_field(goal)[g.active]
        sc_ = ax.scatter(s[:, 0], s[:, 1], c=np.log10(np.maximum(v, 1e-30)), s=6, cmap="viridis")
        tr = np.array(result["trajectory"])
        ax.plot(tr[:, 0], tr[:, 1], "-", color="tab:red", lw=1.8)
        ax.plot(*goal, "*", color="gold", ms=14, mec="k")
        ax.set_title(f"goal ({goal[0]:.2f}, {goal[1]:.2f}): {result['reason']}, {result['length']:.2f} m")
        fig.colorbar(sc_, ax=ax, shrink=0.7, label="log10 value (17.20)")
    fig.suptitle("Value fields and trajectories (Fig. 17.10)")
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)


class _Recorder:
    """Wraps a world and records the base position after every advance."""

    def __init__(self, gd):
        self.gd, self.trajectory = gd, []

    def command(self, **kw):
        self.gd.command(**kw)

    def advance(self, s):
        t = self.gd.advance(s)
        self.trajectory.append(np.asarray(self.gd.output("base_pose"))[:2].copy())
        return t

    def output(self, name):
        return self.gd.output(name)

    def __getattr__(self, name):
        return getattr(self.gd, name)


def main(argv=None):
    from gnosys_drake.learning.spatial_map import CHAPTER_STEPS, SpatialMap
    from gnosys_drake.skills.move import KinematicBase, move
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
    sm, info = SpatialMap.learn(sc, 6000 if a.quick else CHAPTER_STEPS, rng=np.random.default_rng(a.seed))
    topology(sm, sc, out / "spatial_map_topology.png")
    if a.quick:
        world = KinematicBase(sm.free, sc.robot.pose)
    else:
        from gnosys_drake.diagram import build_diagram

        world = build_diagram(
            sc.with_objects([o for o in sc.objects if o.place != "floor"]), "physical" if a.physical else "mental"
        )
    rec = _Recorder(world)
    runs = []
    for goal in GOALS:
        rec.trajectory = [np.asarray(world.output("base_pose"))[:2].copy()]
        r = move(rec, sm, goal)
        runs.append((goal, {"trajectory": rec.trajectory, "reason": r.reason, "length": r.path_length}))
        print(
            f"goal {goal}: {r.reason}, path {r.path_length:.2f} m, {r.dist_iter} neurons, "
            f"beta min {r.beta.min() if len(r.beta) else float('nan'):.3f}"
        )
    value_fields(sm, sc, runs, out / "spatial_map_value_fields.png")
    print(f"map: {info['neurons']} neurons after {info['steps']} steps; figures in {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
