"""The spatial map's figures: its topology after exploration (Fig. 17.7) and its value fields
with the trajectories the Move skill drove to goals (Fig. 17.10). Shared by
``diagrams/spatial_map.py``, notebook 03 and the gallery (:mod:`gnosys_drake.viz.gallery`)."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from ..skills.move import move

#: The goals of Fig. 17.10's four panels: the playground's corners and sides, round the table.
GOALS = [(1.1, 1.1), (-1.15, 0.3), (0.2, 1.05), (1.15, -0.6)]

TABLE_COLOR = (0.72, 0.55, 0.36)


def draw_playground(ax, sc) -> None:
    """The playground seen from above: the walls' inner outline, the table, the obstacles."""
    from matplotlib.patches import Rectangle

    h = 0.5 * sc.playground.size - sc.playground.wall_thickness
    ax.add_patch(Rectangle((-h, -h), 2 * h, 2 * h, fill=False, lw=2, color="0.3"))
    t = sc.table
    ax.add_patch(
        Rectangle(
            (t.center[0] - t.length / 2, t.center[1] - t.width / 2), t.length, t.width, color=TABLE_COLOR, alpha=0.8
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


def topology(sm, sc, path, dpi: int = 120, title: str | None = None) -> None:
    """Fig. 17.7: the map's neurons and lateral connections over the playground, to ``path``."""
    from matplotlib.collections import LineCollection

    g = sm.map
    e = g.edges()
    fig, ax = plt.subplots(figsize=(6, 6))
    draw_playground(ax, sc)
    ax.add_collection(LineCollection(np.stack([g.sensory[e[:, 0]], g.sensory[e[:, 1]]], axis=1), lw=0.4, color="0.4"))
    s = g.sensory[g.active]
    ax.plot(s[:, 0], s[:, 1], ".", ms=2.5, color="tab:blue")
    ax.set_title(title or f"Spatial map (Fig. 17.7): {g.n_nodes} neurons, {len(e)} connections")
    ax.set(xlabel="x (m)", ylabel="y (m)")
    fig.savefig(path, dpi=dpi, bbox_inches="tight")
    plt.close(fig)


def value_fields(sm, sc, runs, path, dpi: int = 110, title: str = "Value fields and trajectories (Fig. 17.10)") -> None:
    """Fig. 17.10: per (goal, run) the value field (17.20) over the map's neurons and the path
    driven there; ``run`` holds ``trajectory`` ((K,2) base x, y), ``reason`` and ``length``."""
    fig, axes = plt.subplots(2, 2, figsize=(10, 10))
    g = sm.map
    s = g.sensory[g.active]
    for ax, (goal, result) in zip(axes.ravel(), runs):
        draw_playground(ax, sc)
        v = sm.value_field(goal)[g.active]
        sc_ = ax.scatter(s[:, 0], s[:, 1], c=np.log10(np.maximum(v, 1e-30)), s=6, cmap="viridis")
        tr = np.array(result["trajectory"])
        ax.plot(tr[:, 0], tr[:, 1], "-", color="tab:red", lw=1.8)
        ax.plot(*tr[0], "o", color="tab:red", ms=6)
        ax.plot(*goal, "*", color="gold", ms=14, mec="k")
        ax.set_title(f"goal ({goal[0]:.2f}, {goal[1]:.2f}): {result['reason']}, {result['length']:.2f} m", fontsize=10)
        fig.colorbar(sc_, ax=ax, shrink=0.7, label="log10 value (17.20)")
    fig.suptitle(title)
    fig.savefig(path, dpi=dpi, bbox_inches="tight")
    plt.close(fig)


class BaseRecorder:
    """Wraps a world and records the base position after every advance (for the trajectories)."""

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


def walk_to_goals(sm, world, goals=GOALS, log=None) -> list:
    """Drive ``world`` with the Move skill to each goal in turn from where it stands; the
    (goal, run) pairs :func:`value_fields` draws (``run`` also has ``dist_iter`` and ``beta_min``)."""
    rec = BaseRecorder(world)
    runs = []
    for goal in goals:
        rec.trajectory = [np.asarray(world.output("base_pose"))[:2].copy()]
        r = move(rec, sm, goal)
        beta_min = float(r.beta.min()) if len(r.beta) else float("nan")
        runs.append(
            (
                goal,
                {
                    "trajectory": rec.trajectory,
                    "reason": r.reason,
                    "length": r.path_length,
                    "dist_iter": int(r.dist_iter),
                    "beta_min": beta_min,
                },
            )
        )
        if log is not None:
            log(f"goal {goal}: {r.reason}, path {r.path_length:.2f} m, {r.dist_iter} neurons, beta min {beta_min:.3f}")
    return runs
