"""The pushing SMS's figures: the map, its learnt reward and value field, a mental
push-then-move (Fig. 17.11); the trap cases pushed by the value field (Fig. 17.12); the stored
experience fields and the value fields that change with the trap's place (Fig. 17.13). Shared by
``diagrams/pushing.py``, ``diagrams/traps.py``, notebook 04 and the gallery."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import FancyArrowPatch, Rectangle

from gnosys_drake.benchmarks import push as bench
from gnosys_drake.diagram import build_diagram
from gnosys_drake.skills.push import GroovePusher
from gnosys_drake.world.examples import scenario_path
from gnosys_drake.world.scenario import load_scenario

from .spatial_figures import TABLE_COLOR

CASES = ("trap_case_1", "trap_case_2", "trap_case_3")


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
            color=TABLE_COLOR,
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


def figure(su, spatial, path_png, starts=(0.1, -0.12), dpi: int = 110):
    """Fig. 17.11 to ``path_png``; per start (x0, pushes, end, path) of its mental push."""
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
    fig.savefig(path_png, dpi=dpi, bbox_inches="tight")
    plt.close(fig)
    return info


class PushRecorder:
    """Wraps a pusher and records every push's command."""

    def __init__(self, pusher):
        self.p, self.commands = pusher, []

    def push(self, side, displacement):
        self.commands.append((side, displacement))
        return self.p.push(side, displacement)

    def __getattr__(self, name):
        return getattr(self.p, name)


def case_episode(su, name, with_experiences, physical, seed=0):
    sc = load_scenario(scenario_path(f"{name}.yaml"))
    trap, ball = (
        sc.traps[0].at,
        float(sc.table.groove_fraction(next(o for o in sc.objects if o.name == bench.BALL).pose[0])),
    )
    if physical:
        pusher = GroovePusher(build_diagram(sc, "physical"), bench.STICK, bench.BALL)
        pusher.take_stick()
    else:
        pusher = bench.mental_trap_pusher(su, trap)
    rec = PushRecorder(pusher)
    ep = bench.trap_episode(su, rec, trap, ball, seed=seed, with_experiences=with_experiences)
    # A push was exploration where it differs from the plan at that place (the plan is a
    # deterministic function of the ball's place and the value field).
    reward = su.pushing.reward([trap]) if with_experiences else su.pushing.default_reward
    v = su.model.value_field(reward)
    policy = su.model.planned_commands(v)
    explored = []
    for x, (side, d) in zip(ep.path, rec.commands):
        p = su.model.plan(x, v, policy)
        explored.append(p is None or p.side != side or abs(p.displacement - d) > 1e-9)
    return ep, trap, ball, np.array(explored, bool)


def trials_figure(su, physical, path_png, dpi: int = 110, episodes: list | None = None):
    """Fig. 17.12 to ``path_png`` (episodes in the physical or the mental world); one summary
    line per run. ``episodes``, a list, receives (name, learnt, episode) per run."""
    runs = [("trap_case_1", False), ("trap_case_1", True), ("trap_case_2", True), ("trap_case_3", True)]
    fig, axes = plt.subplots(1, len(runs), figsize=(4 * len(runs), 4.5), sharey=False)
    t = su.scenario.table
    lines = []
    for ax, (name, exp) in zip(axes, runs):
        ep, trap, ball, explored = case_episode(su, name, exp, physical)
        if episodes is not None:
            episodes.append((name, exp, ep))
        path = np.array(ep.path)
        k = np.arange(len(path))
        ax.plot(path, k, "-", color="0.5", lw=1)
        ax.plot(path[:1], k[:1], "o", color="tab:green", ms=7)
        if len(explored):
            ax.plot(path[1:][explored], k[1:][explored], "x", color="tab:red", ms=6, label="exploration push")
            ax.plot(path[1:][~explored], k[1:][~explored], "o", color="tab:blue", ms=3, label="planned push")
        c = t.groove_x(trap)
        ax.axvspan(c - 0.05, c + 0.05, color="k", alpha=0.25, label="trap")
        lo, hi = su.get.reach_limits
        ax.axvline(lo - 0.03, color="tab:green", ls=":", label="hand reaches beyond")
        ax.axvline(hi + 0.03, color="tab:green", ls=":")
        ax.set_xlim(*t.groove_x_range)
        outcome = "ball lost" if ep.lost else (f"end {ep.end:+d}" if ep.end else "no end")
        ax.set_title(
            f"{name} ({'learnt' if exp else 'default only'})\n{outcome}, {ep.contradictions} contradictions, "
            f"{ep.explorations} exploration pushes",
            fontsize=8,
        )
        ax.set_xlabel("ball x (m)")
        ax.legend(fontsize=6)
        lines.append(
            f"{name} {'learnt' if exp else 'default'}: first push {ep.first_direction:+d}, {outcome}, "
            f"contradictions {ep.contradictions}, explorations {ep.explorations}, pushes {ep.pushes}"
        )
    axes[0].set_ylabel("push")
    fig.suptitle(f"Trials with traps (Fig. 17.12), {'physical' if physical else 'mental'} world", y=1.03)
    fig.savefig(path_png, dpi=dpi, bbox_inches="tight")
    plt.close(fig)
    return lines


def fields_figure(su, path_png, trap_places=(0.25, 0.4, 0.6, 0.75), dpi: int = 100):
    """Fig. 17.13 to ``path_png``: the stored experience fields, then per trap place the reward
    (17.22) and its value field."""
    e = su.pushing.experiences
    m = su.model
    a = m.active
    o = np.argsort(m.sensory[a])
    x = m.sensory[a][o]
    fig, axes = plt.subplots(1 + len(trap_places), 1, figsize=(9, 2.3 * (1 + len(trap_places))))
    ax = axes[0]
    cmap = plt.get_cmap("viridis")
    for k in range(e.count):
        ax.plot(x, e.fields[k][a][o], "-", color=cmap(e.traps[k]), label=f"R_E, trap {e.traps[k]:.2f}")
    ax.axhline(0, color="k", lw=0.5)
    ax.set_xlim(*su.scenario.table.groove_x_range)
    ax.legend(fontsize=6, ncol=4)
    ax.set_title(f"{e.count} stored experience fields (negative where the ball was lost)", fontsize=9)
    for ax, trap in zip(axes[1:], trap_places):
        reward_panel(ax, su, traps=[trap], label=f"17.22, trap {trap:.2f}")
        ax.set_title(f"trap at {trap:.2f}", fontsize=8)
    axes[-1].set_xlabel("ball x along the groove (m); traps at fractions 0…1 of the groove")
    fig.suptitle("Experience fields and value fields that change with the trap's place (Fig. 17.13)")
    fig.tight_layout()
    fig.savefig(path_png, dpi=dpi, bbox_inches="tight")
    plt.close(fig)
