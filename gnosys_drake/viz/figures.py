"""Figures of the internal models, shared by the demo, the diagram scripts and the notebooks."""

from __future__ import annotations

import numpy as np

from gnosys_drake.mind.imagination import Imagination


def push_move_reach_figure(scenario, memory, report: dict, path) -> None:
    """Fig. 17.14's internal side: the imagined ball path in the pushing SMS over its value field
    (with the scenario's traps), and the imagined walks on the spatial map."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    im = Imagination.from_memory(scenario, memory)
    model = im.pushing.model
    fr = [scenario.table.groove_fraction(t) for t in scenario.trap_x()]
    values = model.value_field(im.pushing.reward(fr))
    order = np.argsort(np.where(model.active, model.sensory, np.inf))[: model.map.n_nodes]
    ball = (
        next(s for s in report["plan"] if s["skill"] == "push")["object"]
        if any(s["skill"] == "push" for s in report["plan"])
        else None
    )
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.2))
    ax = axes[0]
    ax.plot(model.sensory[order], values[order], "-", color="0.5", label="value field (17.20)")
    for t in scenario.trap_x():
        ax.axvspan(t - 0.05, t + 0.05, color="k", alpha=0.25, label="trap")
    if ball is not None:
        push = im.imagine_push(scenario.object(ball).pose[0], scenario.trap_x())
        vx = np.interp(push.path, model.sensory[order], values[order])
        ax.plot(push.path, vx, "o-", color="tab:green", label="imagined ball path")
    ax.set(xlabel="ball x along the groove (m)", ylabel="value", title="pushing SMS: the imagined push")
    ax.legend(fontsize=8)
    ax = axes[1]
    g = im.spatial.map
    e = g.edges()
    ax.plot(g.sensory[e.T, 0], g.sensory[e.T, 1], "-", color="0.85", lw=0.5)
    hx, hy = scenario.table.half_extents()
    ax.add_patch(
        plt.Rectangle((scenario.table.center[0] - hx, scenario.table.center[1] - hy), 2 * hx, 2 * hy, color="tan")
    )
    pose = np.array(scenario.robot.pose[:2])
    for step in report["plan"]:
        if step["skill"] == "move":
            nav = im.spatial.navigate(tuple(pose), tuple(step["to"][:2]))
            if nav.reachable and len(nav.waypoints):
                ax.plot(nav.waypoints[:, 0], nav.waypoints[:, 1], "-", color="tab:blue", lw=2)
            pose = np.array(step["to"][:2])
            ax.plot(*pose, "s", color="tab:blue")
    ax.set(aspect="equal", title="spatial map: the imagined walks", xlim=(-1.5, 1.5), ylim=(-1.5, 1.5))
    fig.suptitle(f"{scenario.name}: {report['outcome']}")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
