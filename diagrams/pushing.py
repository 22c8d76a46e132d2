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

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import FancyArrowPatch, Rectangle  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def load_memory(folder=None, quick=False):
    """The memory from ``folder`` / ``GNOSYS_MEMORY``, or learnt now (tiny budget when quick)."""
    from gnosys_drake.mind.memory import Memory

    folder = folder or os.environ.get("GNOSYS_MEMORY")
    if folder:
        return Memory.load(folder)
    if not quick:
        from gnosys_drake.learning.phases import learn_memory

        return learn_memory("small", seed=0)
    from gnosys_drake.learning.phases import learning_scenario
    from gnosys_drake.learning.pushing import PushingBudget, learn_pushing
    from gnosys_drake.learning.spatial_map import SpatialMap, learn_spatial_map_phase

    sc = learning_scenario()
    rng = np.random.default_rng(0)
    arrays, params = learn_spatial_map_phase(sc, "paper", rng=rng)
    memory = Memory()
    memory.put("spatial_map", arrays, params, 0)
    tiny = PushingBudget(
        explore_episodes=12, explore_pushes=8, reward_trials=30, trap_configs=PushingBudget().trap_configs[:2]
    )
    pushing = learn_pushing(sc, SpatialMap.from_arrays(arrays, sc), rng, tiny)
    for name, section in pushing.sections().items():
        memory.put(name, section, {"budget": "tiny"}, 0)
    return memory


def _groove(ax, su, traps=()):
    t = su.scenario.table
    lo, hi = t.groove_x_range
    ax.axvspan(lo, su.get.reach_limits[0] - 0.03, color="tab:green", alpha=0.08)
    ax.axvspan(su.get.reach_limits[1] + 0.03, hi, color="tab:green", alpha=0.08)
    for trap in traps:
        c = t.groove_x(trap)
        ax.axvspan(c - 0.05, c + 0.05, color="k", alpha=0.25)
    ax.set_xlim(lo, hi)


def sms_panel(ax, su):
    m = su.model
    g = m.map
    a = m.active
    known = m.known_moves
    src, slot = np.nonzero(known)
    dst = g.neighbors[src, slot]
    side = g.motor[src, slot, 0]
    for i, j, s in zip(src, dst, side):
        x0, x1 = g.sensory[i, 0], g.sensory[j, 0]
        ax.add_patch(
            FancyArrowPatch(
                (x0, 0),
                (x1, 0),
                connectionstyle=f"arc3,rad={0.6 if s < 0 else -0.6}",
                arrowstyle="-|>",
                mutation_scale=6,
                lw=0.6,
                color="tab:blue" if s < 0 else "tab:orange",
                alpha=0.7,
            )
        )
    ax.plot(g.sensory[a, 0], np.zeros(a.sum()), "o", ms=3, color="k")
    _groove(ax, su)
    ax.set_ylim(-0.1, 0.1)
    ax.set_yticks([])
    ax.plot([], [], color="tab:blue", label="stick left of the ball (side −1)")
    ax.plot([], [], color="tab:orange", label="stick right of the ball (side +1)")
    ax.legend(fontsize=7, loc="upper center", ncol=2)
    ax.set_title(
        f"Pushing SMS: {int(a.sum())} neurons, {len(src)} learnt pushes (connections with motor weights)", fontsize=9
    )


def reward_panel(ax, su, traps=(), label="default"):
    m = su.model
    a = m.active
    o = np.argsort(m.sensory[a])
    x = m.sensory[a][o]
    r = su.pushing.reward(traps)
    v = m.value_field(r)
    ax.bar(x, r[a][o], width=0.01, color="tab:green", alpha=0.6, label=f"reward R ({label})")
    ax2 = ax.twinx()
    ax2.plot(x, v[a][o], "-", color="tab:purple", label="value v* (17.20)")
    ax2.set_ylabel("value", fontsize=8)
    _groove(ax, su, traps)
    ax.set_ylabel("reward", fontsize=8)
    ax.legend(fontsize=7, loc="upper left")
    ax2.legend(fontsize=7, loc="upper right")
    return v


def mental_push(su, x0, traps=(), max_pushes=60):
    """The ball's path when the pushing SMS imagines pushing from ``x0`` by the value field."""
    m = su.model
    v = m.value_field(su.pushing.reward(traps))
    policy = m.planned_commands(v)
    path, cmds = [float(x0)], []
    x = float(x0)
    for _ in range(max_pushes):
        if su.get.graspable(x):
            break
        p = m.plan(x, v, policy)
        if p is None or abs(p.anticipated_x - x) < 1e-5:
            break
        cmds.append((p.side, p.displacement))
        x = p.anticipated_x
        path.append(x)
    return path, cmds, su.get.graspable(x)


def walk_panel(ax, su, spatial, path, end):
    sc = su.scenario
    t = sc.table
    g = spatial.map
    s = g.sensory[g.active]
    ax.plot(s[:, 0], s[:, 1], ".", ms=1.5, color="0.6")
    ax.add_patch(
        Rectangle(
            (t.center[0] - t.length / 2, t.center[1] - t.width / 2),
            t.length,
            t.width,
            color=(0.72, 0.55, 0.36),
            alpha=0.8,
        )
    )
    ax.plot(path, np.full(len(path), t.center[1]), "o-", color="tab:green", ms=3, label="ball (pushes)")
    start = (path[0], su.stand_y)
    ax.plot(*start, "s", color="tab:blue", ms=8, label="robot while pushing")
    if end:
        goal = su.get.stand[end][:2]
        nav = spatial.navigate(start, goal)
        w = nav.waypoints
        if len(w):
            ax.plot(w[:, 0], w[:, 1], "-", color="tab:red", lw=2, label=f"walk: {len(nav.neurons)} neurons")
        ax.plot(*goal, "*", color="gold", ms=14, mec="k", label="stand to grasp")
    ax.set_aspect("equal")
    ax.legend(fontsize=7, loc="lower right")


def figure(su, spatial, path_png, starts=(0.1, -0.12)):
    fig = plt.figure(figsize=(11, 9))
    ax1 = fig.add_subplot(3, 2, (1, 2))
    sms_panel(ax1, su)
    ax2 = fig.add_subplot(3, 2, (3, 4))
    reward_panel(ax2, su)
    ax2.set_title("Learnt default reward (17.21 over the trials) and its value field along the groove", fontsize=9)
    ax3 = fig.add_subplot(3, 2, 5)
    ax4 = fig.add_subplot(3, 2, 6)
    info = []
    for x0, color in zip(starts, ("tab:red", "tab:blue")):
        path, cmds, end = mental_push(su, x0)
        ax3.plot(path, np.arange(len(path)), "o-", ms=3, color=color, label=f"from x={x0:+.2f}: end {end:+d}")
        info.append((x0, len(cmds), end, path))
    _groove(ax3, su)
    ax3.set_xlabel("ball x along the groove (m)")
    ax3.set_ylabel("push")
    ax3.legend(fontsize=7)
    ax3.set_title("Mental pushes (the ball in the pushing SMS)", fontsize=9)
    x0, n, end, path = info[0]
    walk_panel(ax4, su, spatial, path, end)
    ax4.set_title("… then the walk on the spatial map to that end", fontsize=9)
    fig.suptitle("Fig. 17.11: pushing, then moving, in the mental space")
    fig.savefig(path_png, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return info


def main(argv=None):
    from gnosys_drake.models import ensure_offline_parsing

    ensure_offline_parsing()
    from gnosys_drake.benchmarks import push as bench
    from gnosys_drake.learning.spatial_map import SpatialMap

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--out", default="out")
    ap.add_argument("--memory", default=None)
    a = ap.parse_args(argv)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    memory = load_memory(a.memory, a.quick)
    su = bench.setup(memory)
    spatial = SpatialMap.from_arrays(memory.get("spatial_map").arrays, su.scenario)
    for x0, n, end, path in figure(su, spatial, out / "pushing_sms.png"):
        print(f"mental push from {x0:+.3f}: {n} pushes, end {end:+d}, ball at {path[-1]:+.3f}")
    print(f"pushing SMS: {int(su.model.active.sum())} neurons; figure in {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
