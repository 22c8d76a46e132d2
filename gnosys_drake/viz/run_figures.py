"""Figures of physical runs (solves with a :class:`~gnosys_drake.mind.trace.PhysicalTrace`):
the imagined plan beside the physical run, seen from above (Fig. 17.14, the two-stick paradigm,
Betty's hook), and the arm's postures at chosen moments, in 3-D (Fig. 17.4's manipulations)."""

from __future__ import annotations

from dataclasses import dataclass

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Rectangle

from ..mind.executive import _object_point
from ..mind.imagination import Imagination
from ..pmp.katana import katana_chain
from ..skills.spatial_map import SpatialMap
from ..world.scenario import ARM_MOUNT_XYZ, BASE_HEIGHT, BASE_LENGTH, BASE_WIDTH
from .spatial_figures import TABLE_COLOR

STEP_COLORS = plt.get_cmap("tab10").colors


def _rgb(spec):
    return spec.rgba[:3]


def _yaw_rotation(qw, qx, qy, qz) -> np.ndarray:
    """The rotation matrix of a unit quaternion (w, x, y, z)."""
    return np.array(
        [
            [1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * qw), 2 * (qx * qz + qy * qw)],
            [2 * (qx * qy + qz * qw), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qx * qw)],
            [2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw), 1 - 2 * (qx * qx + qy * qy)],
        ]
    )


def stick_ends(pose7, length: float) -> np.ndarray:
    """(2,3) world positions of a stick's two ends (its long axis is its local x)."""
    p = np.asarray(pose7[:3], float)
    q = np.asarray(pose7[3:], float)
    axis = _yaw_rotation(*(q / np.linalg.norm(q)))[:, 0]
    return np.stack([p - 0.5 * length * axis, p + 0.5 * length * axis])


def arm_points(base_pose, q) -> np.ndarray:
    """(n+2,3) world points of the arm at base pose (x, y, θ) and joints ``q``: the arm's base,
    each joint's origin, the TCP (the PMP chain's forward kinematics)."""
    st = katana_chain().state(np.asarray(q, float))
    local = np.vstack([[0.0, 0.0, 0.0], st.origins[0], st.p_tcp[0]])
    x, y, th = np.asarray(base_pose, float)
    c, s = np.cos(th), np.sin(th)
    R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return np.asarray([x, y, 0.0]) + (local + np.asarray(ARM_MOUNT_XYZ)) @ R.T


def tcp_path(trace, k0: int, k1: int) -> np.ndarray:
    """(k1-k0, 3) TCP positions over samples k0 … k1-1."""
    return np.array([arm_points(trace.base[k], trace.arm[k])[-1] for k in range(k0, k1)])


# -- the plan beside the run, from above ----------------------------------------------------------


def _table(ax, scenario) -> None:
    t = scenario.table
    hx, hy = t.half_extents()
    ax.add_patch(Rectangle((t.center[0] - hx, t.center[1] - hy), 2 * hx, 2 * hy, color=TABLE_COLOR, alpha=0.8))
    lo, hi = t.groove_x_range
    ax.plot([lo, hi], [t.center[1]] * 2, "-", color=(0.45, 0.3, 0.15), lw=3, solid_capstyle="butt")
    for x in scenario.trap_x():
        ax.plot(x, t.center[1], "s", ms=9, color="k")
    ax.plot([], [], "s", ms=7, color="k", label="trap")


def _base_box(ax, pose, color, alpha=0.35) -> None:
    from matplotlib.transforms import Affine2D

    x, y, th = pose
    r = Rectangle((-BASE_LENGTH / 2, -BASE_WIDTH / 2), BASE_LENGTH, BASE_WIDTH, color=color, alpha=alpha, lw=0)
    r.set_transform(Affine2D().rotate(th).translate(x, y) + ax.transData)
    ax.add_patch(r)


def _objects_top(ax, scenario, poses, alpha=1.0, label=True) -> None:
    for spec, pose in zip(scenario.objects, poses):
        if spec.type == "stick":
            e = stick_ends(pose, spec.length)
            ax.plot(e[:, 0], e[:, 1], "-", color=_rgb(spec), lw=3, alpha=alpha, solid_capstyle="butt")
        else:
            ax.plot(pose[0], pose[1], "o", color=_rgb(spec), ms=7, mec="k", mew=0.5, alpha=alpha)
        if label:
            ax.annotate(spec.name.replace("_", " "), pose[:2], fontsize=6, xytext=(3, 4), textcoords="offset points")


def _initial_poses(scenario) -> np.ndarray:
    """The objects' poses (K=1, n, 7) as the scenario lays them out (yaw about z)."""
    out = []
    for spec in scenario.objects:
        p = _object_point(scenario, spec.name)
        h = 0.5 * spec.pose[2]
        out.append([*p, np.cos(h), 0.0, 0.0, np.sin(h)])
    return np.array(out)


@dataclass
class ImaginedPlan:
    """What the figure draws of a plan: the walks on the spatial map, each step's place, and the
    pushes as the pushing SMS anticipates them (ball x per push)."""

    walks: list  # (K,2) waypoints per move step
    stands: list  # (x, y, θ) per move step
    pushes: list  # (object, [x per push], end)
    marks: list  # (step index, skill, (x, y)) where each step acts


def imagine_plan(scenario, memory, plan: list) -> ImaginedPlan:
    """Replay the report's plan in imagination: the walks the spatial map navigates and the
    pushes the pushing SMS anticipates (as :func:`~gnosys_drake.mind.solve.solve` imagined them)."""
    im = Imagination.from_memory(scenario, memory)
    pose = tuple(scenario.robot.pose)
    walks, stands, pushes, marks = [], [], [], []
    for i, step in enumerate(plan):
        skill = step["skill"]
        if skill == "move":
            nav = im.spatial.navigate(pose[:2], tuple(step["to"][:2]))
            walks.append(np.asarray(nav.waypoints).reshape(-1, 2) if nav.reachable else np.zeros((0, 2)))
            pose = tuple(step["to"])
            stands.append(pose)
            marks.append((i, skill, pose[:2]))
        elif skill == "push" and "anticipated_x" in step:
            bx = scenario.object(step["object"]).pose[0]
            facing = step.get("facing", 1)
            p = im.imagine_push(bx, scenario.trap_x(), facing=facing)
            if p.end != step.get("to_end", p.end):
                p = im.imagine_push(bx, scenario.trap_x(), toward=step["to_end"], facing=facing)
            pushes.append((step["object"], list(p.path), p.end))
            marks.append((i, skill, (bx, scenario.table.center[1])))
        elif skill == "push" and "draw_to" in step:
            start = scenario.object(step["object"]).pose[:2]
            pushes.append((step["object"], [tuple(start), tuple(step["draw_to"][:2])], 0))
            marks.append((i, "draw", tuple(step["draw_to"][:2])))
        elif "at" in step:
            marks.append((i, skill, tuple(step["at"][:2])))
    return ImaginedPlan(walks, stands, pushes, marks)


def _steps_legend(ax, plan) -> None:
    ax.plot([], [], "*", color="0.3", ms=9, label="ball's imagined end")
    ax.plot([], [], "x", color="0.3", ms=7, mew=2, label="where a grasp acts")
    ax.plot([], [], "s", color="0.3", ms=8, alpha=0.35, label="robot: start, stands")
    for i, step in enumerate(plan):
        label = f"{i + 1} {step['skill']} {step['object'] or ''}".strip()
        if step["skill"] == "push" and "draw_to" in step:
            label = f"{i + 1} draw {step['object']} in"
        ax.plot([], [], "-", color=STEP_COLORS[i % 10], lw=3, label=label)
    ax.legend(fontsize=6, loc="upper center", ncol=3, framealpha=0.85)


def plan_beside_run(scenario, memory, report: dict, trace, path, title: str, dpi: int = 100) -> dict:
    """The imagined plan (left) beside the physical run (right), from above; a strip below
    with each step's physical duration. ``trace`` None: imagined only (the right panel says so).
    Returns the numbers the figure shows (imagined and physical ball end, steps, outcome)."""
    plan = report["plan"]
    imagined = imagine_plan(scenario, memory, plan)
    fig = plt.figure(figsize=(11, 6.2))
    gs = fig.add_gridspec(2, 2, height_ratios=(5, 1))
    axes = [fig.add_subplot(gs[0, 0]), fig.add_subplot(gs[0, 1])]
    im = axes[0]
    g_spatial = _spatial_neurons(scenario, memory)
    for ax in axes:
        ax.plot(g_spatial[:, 0], g_spatial[:, 1], ".", ms=1, color="0.82")
        _table(ax, scenario)
        # Room above the playground for the legends.
        ax.set(aspect="equal", xlim=(-1.5, 1.5), ylim=(-1.5, 1.9), xlabel="x (m)")
    axes[0].set_ylabel("y (m)")
    _objects_top(im, scenario, _initial_poses(scenario))
    _base_box(im, scenario.robot.pose, "0.4")
    move_steps = [i for i, s in enumerate(plan) if s["skill"] == "move"]
    for i, walk, stand in zip(move_steps, imagined.walks, imagined.stands):
        c = STEP_COLORS[i % 10]
        if len(walk):
            im.plot(walk[:, 0], walk[:, 1], "-", color=c, lw=2)
        _base_box(im, stand, c)
    numbers = {"outcome": report["outcome"], "plan": [s["skill"] for s in plan]}
    for name, xs, end in imagined.pushes:
        step = next(i for i, s in enumerate(plan) if s["skill"] == "push" and s["object"] == name)
        c = STEP_COLORS[step % 10]
        if end or "anticipated_x" in plan[step]:
            y = scenario.table.center[1]
            im.plot(xs, np.full(len(xs), y), "o-", color=c, ms=4, lw=1.5)
            im.plot(xs[-1], y, "*", color=c, ms=13, mec="k")
            numbers[f"{name}_imagined_x"] = round(float(xs[-1]), 3)
            numbers[f"{name}_imagined_pushes"] = len(xs) - 1
        else:
            (x0, y0), (x1, y1) = xs
            im.annotate("", (x1, y1), (x0, y0), arrowprops=dict(arrowstyle="-|>", color=c, lw=2))
    for i, skill, xy in imagined.marks:
        if skill in ("grasp", "couple", "place"):
            im.plot(*xy, "x", color=STEP_COLORS[i % 10], ms=9, mew=2)
    im.set_title(f"imagined: {len(plan)} steps, {report['mental']['trials']} mental trials", fontsize=10)
    _steps_legend(im, plan)
    ph = axes[1]
    strip = fig.add_subplot(gs[1, :])
    if trace is None or not trace.t:
        _objects_top(ph, scenario, _initial_poses(scenario), alpha=0.4, label=False)
        ph.text(0, 0.9, "not run physically\n(short mode)", ha="center", fontsize=11)
        ph.set_title("physical run: none", fontsize=10)
        strip.axis("off")
    else:
        numbers.update(_draw_run(ph, strip, scenario, report, trace, plan))
    fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return numbers


def _spatial_neurons(scenario, memory) -> np.ndarray:
    g = SpatialMap.from_arrays(memory.get("spatial_map").arrays).map
    return g.sensory[g.active]


def _draw_run(ax, strip, scenario, report, trace, plan) -> dict:
    a = trace.arrays()
    t, base, objects = a["t"], a["base"], a["objects"]
    _objects_top(ax, scenario, objects[0], alpha=0.35, label=False)
    _base_box(ax, base[0], "0.4")
    numbers = {}
    for j, span in enumerate(trace.steps):
        # The spans follow the plan step by step (after a replan they go on counting past it).
        c = STEP_COLORS[j % 10]
        k0, k1 = trace.at(span.start), trace.at(span.end) + 1
        ax.plot(base[k0:k1, 0], base[k0:k1, 1], "-", color=c, lw=2)
        for n, spec in enumerate(scenario.objects):
            seg = objects[k0:k1, n, :2]
            if np.ptp(seg, axis=0).max() > 0.01:
                # A held stick's centre wanders as the arm works: drawn faint, under the balls'.
                thin = spec.type == "stick"
                ax.plot(seg[:, 0], seg[:, 1], "-", color=c, lw=0.6 if thin else 2.0, alpha=0.45 if thin else 1.0)
        strip.barh(0, span.end - span.start, left=span.start, color=c, edgecolor="k", lw=0.4)
        if span.end - span.start > 0.06 * max(t[-1], 1e-9):
            strip.text((span.start + span.end) / 2, 0, span.skill, ha="center", va="center", fontsize=7)
    _objects_top(ax, scenario, objects[-1])
    _base_box(ax, base[-1], "k", alpha=0.25)
    ax.plot([], [], "-", color="0.3", lw=2, label="base's path (colour: step)")
    ax.plot([], [], "-", color="0.3", lw=1, label="objects' paths")
    ax.plot([], [], "s", ms=8, color="0.4", alpha=0.35, label="start (pale), end (dark)")
    ax.legend(fontsize=6, loc="upper center", ncol=2, framealpha=0.85)
    strip.set(yticks=[], xlabel="simulated time (s)", xlim=(0, t[-1]))
    strip.set_title("physical steps in time", fontsize=8)
    p = report["physical"]
    ax.set_title(
        f"physical: {report['outcome']}, {p['actions']} actions, {p['contradictions']} contradictions, "
        f"{p['sim_seconds']:.0f} s simulated",
        fontsize=10,
    )
    for n, spec in enumerate(scenario.objects):
        push = [s for s in trace.steps if s.skill == "push" and s.object == spec.name]
        if push and any(s["skill"] == "push" and s["object"] == spec.name and "anticipated_x" in s for s in plan):
            numbers[f"{spec.name}_physical_x"] = round(float(objects[trace.at(push[-1].end), n, 0]), 3)
    numbers.update(
        actions=p["actions"],
        contradictions=p["contradictions"],
        explorations=p["explorations"],
        sim_seconds=p["sim_seconds"],
        failed_attempts=p["failed_attempts"],
        held=report["final"]["held"],
    )
    return numbers


# -- the arm's postures, in 3-D (Fig. 17.4) ---------------------------------------------------------


def _objects_3d(ax, scenario, poses, window) -> None:
    (x0, x1), (y0, y1) = window
    for spec, pose in zip(scenario.objects, poses):
        if not (x0 <= pose[0] <= x1 and y0 <= pose[1] <= y1):
            continue  # a 3-D axes does not clip
        c = _rgb(spec)
        if spec.type == "stick":
            e = stick_ends(pose, spec.length)
            ax.plot(e[:, 0], e[:, 1], e[:, 2], "-", color=c, lw=4, solid_capstyle="butt")
            # Its ends marked, so two sticks joined end to end show as two.
            ax.scatter(e[:, 0], e[:, 1], e[:, 2], s=14, color=c, edgecolor="k", depthshade=False)
        elif spec.type == "cylinder":
            z = pose[2]
            ax.plot([pose[0]] * 2, [pose[1]] * 2, [z - spec.height / 2, z + spec.height / 2], "-", color=c, lw=9)
        else:
            ax.scatter([pose[0]], [pose[1]], [pose[2]], s=60, color=c, edgecolor="k", depthshade=False)


def _arm_3d(ax, base_pose, q, alpha=1.0, lw=3.0) -> None:
    pts = arm_points(base_pose, q)
    ax.plot(pts[:, 0], pts[:, 1], pts[:, 2], "-o", color="tab:orange", lw=lw, ms=lw, alpha=alpha)


def _base_3d(ax, base_pose) -> None:
    x, y, th = base_pose
    c, s = np.cos(th), np.sin(th)
    corners = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1], [-1, -1]]) * [BASE_LENGTH / 2, BASE_WIDTH / 2]
    xy = corners @ np.array([[c, s], [-s, c]]) + [x, y]
    for z in (0.0, BASE_HEIGHT):
        ax.plot(xy[:, 0], xy[:, 1], [z] * 5, "-", color="0.3", lw=0.8)
    for x, y in xy[:4]:
        ax.plot([x, x], [y, y], [0.0, BASE_HEIGHT], "-", color="0.3", lw=0.8)


@dataclass
class Moment:
    """One panel of the manipulations figure: a run's sample ``k`` (drawn solid), with the
    postures at ``ghosts`` (faded) and the TCP's path from ``k_from`` to ``k``."""

    title: str
    scenario: object
    trace: object
    k: int
    k_from: int
    ghosts: tuple = ()
    note: str = ""
    focus: tuple = ()  # (x, y) points the view must hold besides the arm


def _table_3d(ax, scenario, window) -> None:
    """The table's top (clipped to the ``window`` ((x0, x1), (y0, y1)): a 3-D axes does not clip),
    its groove and traps."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    t = scenario.table
    hx, hy = t.half_extents()
    cx, cy = t.center
    (wx0, wx1), (wy0, wy1) = window
    x0, x1 = max(cx - hx, wx0), min(cx + hx, wx1)
    y0, y1 = max(cy - hy, wy0), min(cy + hy, wy1)
    if x0 >= x1 or y0 >= y1:
        return
    z = t.height
    top = [(x0, y0, z), (x1, y0, z), (x1, y1, z), (x0, y1, z)]
    ax.add_collection3d(Poly3DCollection([top], color=TABLE_COLOR, alpha=0.35, lw=0))
    lo, hi = max(t.groove_x_range[0], wx0), min(t.groove_x_range[1], wx1)
    if lo < hi and wy0 <= cy <= wy1:
        ax.plot([lo, hi], [cy] * 2, [z] * 2, "-", color=(0.45, 0.3, 0.15), lw=2)
        for x in scenario.trap_x():
            if lo <= x <= hi:
                ax.plot([x], [cy], [z], "s", color="k", ms=5)


def manipulations_figure(moments: list, path, dpi: int = 100, title: str = "") -> None:
    """Fig. 17.4: per moment a 3-D view of the arm (the PMP chain's FK of the measured joints),
    the table and the objects as the physical world had them, seen from the arm's side."""
    fig = plt.figure(figsize=(10, 8.6))
    for j, m in enumerate(moments):
        ax = fig.add_subplot(2, 2, j + 1, projection="3d")
        sc, tr = m.scenario, m.trace
        arm = arm_points(tr.base[m.k], tr.arm[m.k])
        # The window holds the arm and what it holds or reaches for (the moment's focus).
        pts = np.vstack([arm[:, :2], np.asarray(m.focus, float).reshape(-1, 2)])
        centre = 0.5 * (pts.min(axis=0) + pts.max(axis=0))
        r = max(0.4, 0.5 * np.ptp(pts, axis=0).max() + 0.08)
        window = ((centre[0] - r, centre[0] + r), (centre[1] - r, centre[1] + r))
        _table_3d(ax, sc, window)
        for k in m.ghosts:
            _arm_3d(ax, tr.base[k], tr.arm[k], alpha=0.25, lw=1.5)
        _arm_3d(ax, tr.base[m.k], tr.arm[m.k])
        _base_3d(ax, tr.base[m.k])
        _objects_3d(ax, sc, tr.objects[m.k], window)
        if m.k > m.k_from:
            p = tcp_path(tr, m.k_from, m.k + 1)
            ax.plot(p[:, 0], p[:, 1], p[:, 2], ":", color="tab:blue", lw=1.2)
        ax.set(xlim=window[0], ylim=window[1], zlim=(0.0, 0.8))
        ax.set_box_aspect((1, 1, 1))
        for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
            axis.pane.fill = False
            axis.pane.set_edgecolor("0.85")
        ax.grid(False)
        # Looking at the arm from its side and a little behind it, from above.
        reach = np.arctan2(*(arm[-1, :2] - arm[0, :2])[::-1])
        ax.view_init(elev=24, azim=np.rad2deg(reach) - 125)
        ax.locator_params(nbins=4)
        ax.tick_params(labelsize=6, pad=0)
        ax.set_title(m.title + (f"\n{m.note}" if m.note else ""), fontsize=9)
    if title:
        fig.suptitle(title, fontsize=11)
    from matplotlib.lines import Line2D

    keys = [
        Line2D([], [], color="tab:orange", lw=3, marker="o", ms=3, label="arm at the moment (joints, TCP)"),
        Line2D([], [], color="tab:orange", lw=1.5, alpha=0.3, label="arm earlier in the step"),
        Line2D([], [], color="tab:blue", ls=":", label="the hand's (TCP's) path"),
        Line2D([], [], color="0.3", lw=0.8, label="the robot's base"),
        Line2D([], [], color=TABLE_COLOR, lw=6, alpha=0.5, label="table top, groove"),
    ]
    fig.legend(handles=keys, loc="lower center", ncol=5, fontsize=7, frameon=False, bbox_to_anchor=(0.55, 0))
    fig.tight_layout(rect=(0, 0.03, 1, 1))
    fig.text(0.01, 0.005, "axes: world frame, metres", fontsize=6, color="0.4")
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
