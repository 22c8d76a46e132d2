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

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "diagrams"))
sys.path.insert(0, str(ROOT))

CASES = ("trap_case_1", "trap_case_2", "trap_case_3")


class _Recorder:
    """Wraps a pusher and records every push's command."""

    def __init__(self, pusher):
        self.p, self.commands = pusher, []

    def push(self, side, displacement):
        self.commands.append((side, displacement))
        return self.p.push(side, displacement)

    def __getattr__(self, name):
        return getattr(self.p, name)


def case_episode(su, name, with_experiences, physical, seed=0):
    from gnosys_drake.benchmarks import push as bench
    from gnosys_drake.cli import scenario_path
    from gnosys_drake.world.scenario import load_scenario

    sc = load_scenario(scenario_path(f"{name}.yaml"))
    trap, ball = (
        sc.traps[0].at,
        float(sc.table.groove_fraction(next(o for o in sc.objects if o.name == bench.BALL).pose[0])),
    )
    if physical:
        from gnosys_drake.diagram import build_diagram
        from gnosys_drake.skills.push import GroovePusher

        pusher = GroovePusher(build_diagram(sc, "physical"), bench.STICK, bench.BALL)
        pusher.take_stick()
    else:
        pusher = bench.mental_trap_pusher(su, trap)
    rec = _Recorder(pusher)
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


def trials_figure(su, physical, path_png):
    runs = [("trap_case_1", False), ("trap_case_1", True), ("trap_case_2", True), ("trap_case_3", True)]
    fig, axes = plt.subplots(1, len(runs), figsize=(4 * len(runs), 4.5), sharey=False)
    t = su.scenario.table
    lines = []
    for ax, (name, exp) in zip(axes, runs):
        ep, trap, ball, explored = case_episode(su, name, exp, physical)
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
        ax.axvline(lo - 0.03, color="tab:green", ls=":")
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
    fig.suptitle(f"Trials with traps (Fig. 17.12), {'physical' if physical else 'mental'} world")
    fig.savefig(path_png, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return lines


def fields_figure(su, path_png, trap_places=(0.25, 0.4, 0.6, 0.75)):
    from pushing import reward_panel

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
    fig.suptitle("Experience fields and value fields that change with the trap's place (Fig. 17.13)")
    fig.tight_layout()
    fig.savefig(path_png, dpi=100, bbox_inches="tight")
    plt.close(fig)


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
