"""The chapter's figures from a learnt memory (``gnosys-drake figures``, ``make figures``).

:func:`write_gallery` writes one small PNG per figure (one function each below) and
``gallery.json``, the numbers each figure shows (neurons, errors, outcomes), which
``docs/figures.md`` quotes. The physical runs are real solves
(:func:`gnosys_drake.mind.solve.solve` on the shipped scenarios, traced by
:class:`~gnosys_drake.mind.trace.PhysicalTrace`); ``quick`` skips them (the plans are imagined
only, Fig. 17.4 is left out), pushes the trap cases in the mental world and walks the spatial
map's goals with the kinematic stand-in, for the tests.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..benchmarks import push as bench
from ..diagram import build_diagram
from ..mind.solve import solve
from ..mind.trace import PhysicalTrace
from ..provenance import learning_fingerprint
from ..robot.affordance import JoinAffordance
from ..skills.move import KinematicBase
from ..skills.spatial_map import SpatialMap
from ..world.examples import scenario_path, sticks_dressed_as
from ..world.free_space import BaseFreeSpace
from ..world.scenario import load_scenario

#: Every figure's file, in the chapter's order (quick mode leaves out those marked physical).
FIGURES = {
    "fig17_04_manipulations.png": "physical",
    "fig17_07_spatial_map.png": "",
    "fig17_10_value_fields.png": "",
    "fig17_11_pushing_sms.png": "",
    "fig17_12_trap_trials.png": "",
    "fig17_13_experience_fields.png": "",
    "fig17_14_push_move_reach.png": "",
    "two_sticks.png": "",
    "bettys_hook.png": "",
}
MAX_BYTES = 300_000  # a figure's PNG, at most
DPI = 90


@dataclass
class Run:
    """A solve of a shipped scenario: its report and, when it acted, its physical trace."""

    scenario: object
    report: dict
    trace: object = None


@dataclass
class Gallery:
    """What the figures are drawn from: the memory, where to write, and the solves made so far."""

    out: Path
    memory: object
    quick: bool = False
    log: object = print
    runs: dict = field(default_factory=dict)

    def run(self, name: str) -> Run:
        """The solve of ``scenarios/<name>.yaml`` (physical unless quick), made once. Betty's
        hook (``magnetic_sticks``) is laid out with its sticks looking like those the memory's
        play found join (:meth:`join_look`): which sticks join is what the robot learnt."""
        if name not in self.runs:
            scenario = load_scenario(scenario_path(f"{name}.yaml"))
            if name == "magnetic_sticks":
                scenario = sticks_dressed_as(scenario, self.join_look())
            trace = None if self.quick else PhysicalTrace()
            self.log(f"solving {name} ({'imagined only' if self.quick else 'imagine, then act'}) ...")
            report = solve(scenario, self.memory, imagine_only=self.quick, trace=trace)
            self.log(f"  {report['outcome']}: {report['reason']}")
            self.runs[name] = Run(scenario, report, trace)
        return self.runs[name]

    def join_look(self) -> list[str]:
        """The perceived features that the memory's play found predict joining (its rule)."""
        return JoinAffordance.from_memory(self.memory).rule()


def write_gallery(out, memory, quick: bool = False, log=print) -> dict:
    """Write the figures (:data:`FIGURES`) and ``gallery.json`` into ``out``; returns the numbers
    per figure file. Each PNG is checked to be at most :data:`MAX_BYTES`."""
    import matplotlib

    matplotlib.use("Agg")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    g = Gallery(out, memory, quick, log)
    numbers = {}
    for name, needs in FIGURES.items():
        if quick and needs == "physical":
            continue
        log(f"{name} ...")
        try:
            numbers[name] = DRAW[name](g, out / name)
        except GalleryError as exc:
            raise GalleryError(f"{name}: {exc}") from None
        size = (out / name).stat().st_size
        if size > MAX_BYTES:
            raise RuntimeError(f"{name} is {size} bytes, more than {MAX_BYTES}: lower its size or dpi")

    summary = {
        "quick": quick,
        "memory": {"code": memory.code, "this_code": learning_fingerprint(), "stale": memory.stale_reason()},
        "figures": numbers,
    }
    (out / "gallery.json").write_text(json.dumps(summary, indent=2, default=_plain) + "\n")
    return numbers


def _plain(value):
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f"not JSON: {type(value).__name__}")


# -- one function per figure ------------------------------------------------------------------


def manipulations(g: Gallery, path) -> dict:
    """Fig. 17.4 (a)-(d): stacking, a stick grasped with a given wrist orientation, the stick
    used as a tool to reach the ball, two magnetic sticks coupled; each a moment of a physical
    solve, the arm drawn by the PMP chain's forward kinematics of its measured joints."""
    # deferred: matplotlib's pyplot, after write_gallery chose the Agg backend
    from .run_figures import manipulations_figure

    moments, numbers = [], {}
    for pick in (_stacked, _stick_grasped, _stick_at_ball, _sticks_coupled):
        moment, found = pick(g)
        moments.append(moment)
        numbers.update(found)
    title = "Fig. 17.4: the PMP's manipulations, physically (arm drawn from measured joints)"
    manipulations_figure(moments, path, dpi=DPI, title=title)
    return numbers


def _moment(title: str, run: Run, k: int, k_from: int, note: str, ghosts: bool = True, focus=()):
    # deferred: matplotlib's pyplot, after write_gallery chose the Agg backend
    from .run_figures import Moment

    return Moment(title, run.scenario, run.trace, k, k_from, _ghosts(k_from, k) if ghosts else (), note, focus)


def _stacked(g: Gallery):
    """(a) the end of the place step of ``stacking.yaml``: the yellow cylinder on the purple."""
    run = g.run("stacking")
    tr, names = run.trace, run.scenario.object_names()
    grasp, place = _span(tr, "grasp"), _span(tr, "place")
    k = tr.at(place.end)
    yellow, purple = (tr.objects[k][names.index(n)][:3] for n in ("yellow_cylinder", "purple_cylinder"))
    off = 1000 * float(np.hypot(*(yellow[:2] - purple[:2])))
    note = f"{off:.1f} mm off the purple's axis; outcome {run.report['outcome']}"
    title = "(a) stacking: the yellow cylinder put on the purple one"
    return _moment(title, run, k, tr.at(grasp.start), note), {"stack_off_axis_mm": round(off, 1)}


def _stick_grasped(g: Gallery):
    """(b) in Push-Move-Reach, the sample where the grip on the blue stick closes."""
    run = g.run("push_move_reach")
    tr = run.trace
    stick = run.scenario.object_names().index("blue_stick")
    grasp = _span(tr, "grasp")
    held = [k for k in range(tr.at(grasp.start), tr.at(grasp.end) + 1) if tr.held[k] == stick]
    if not held:
        raise GalleryError("push_move_reach: the hand never held the blue stick in its first grasp")
    k = held[0]
    note = "the hand comes down over the stick and closes"
    return _moment("(b) grasping the blue stick, fingers across it", run, k, tr.at(grasp.start), note), {}


def _stick_at_ball(g: Gallery):
    """(c) in Push-Move-Reach's push, the sample where the stick's nearer end is closest to the ball."""
    # deferred: matplotlib's pyplot, after write_gallery chose the Agg backend
    from .run_figures import stick_ends

    run = g.run("push_move_reach")
    tr, names = run.trace, run.scenario.object_names()
    stick, ball = names.index("blue_stick"), names.index("green_ball")
    length = run.scenario.object("blue_stick").length
    push = _span(tr, "push")
    ks = np.arange(tr.at(push.start), tr.at(push.end) + 1)
    gap = [
        min(np.linalg.norm(e - tr.objects[k][ball][:3]) for e in stick_ends(tr.objects[k][stick], length)) for k in ks
    ]
    k = int(ks[int(np.argmin(gap))])
    note = f"stick's end {1000 * min(gap):.0f} mm from the ball's centre (touching: 25 mm radius + 10 mm)"
    title = "(c) the stick as a tool: its far end at the ball in the groove"
    moment = _moment(title, run, k, tr.at(push.start), note, ghosts=False, focus=(tuple(tr.objects[k][ball][:2]),))
    return moment, {"tool_tip_to_ball_mm": round(1000 * float(min(gap)), 1)}


def _sticks_coupled(g: Gallery):
    """(d) the end of the couple step of ``magnetic_sticks.yaml``: sticks a and b end to end."""
    run = g.run("magnetic_sticks")
    tr, sc = run.trace, run.scenario
    couple = _span(tr, "couple")
    k = tr.at(couple.end)
    a, b = (tr.objects[k][sc.object_names().index(n)] for n in ("red_stick_a", "red_stick_b"))
    la, lb = sc.object("red_stick_a").length, sc.object("red_stick_b").length
    gap = _end_gap(a, b, la, lb)
    note = f"ends {1000 * gap:.1f} mm apart: one {la + lb:.2f} m tool"
    look = " and ".join(g.join_look()) or "no rule"
    title = f"(d) coupling two magnetic sticks end to end (dressed as play found joins: {look})"
    moment = _moment(title, run, k, tr.at(couple.start), note, focus=(tuple(b[:2]),))
    return moment, {"couple_end_gap_mm": round(1000 * gap, 1)}


def spatial_map(g: Gallery, path) -> dict:
    """Fig. 17.7: the learnt spatial map's neurons and lateral connections."""
    # deferred: matplotlib's pyplot, after write_gallery chose the Agg backend
    from .spatial_figures import topology

    sm, sc = _spatial(g)
    params = g.memory.get("spatial_map").params
    n, e = int(sm.map.n_nodes), int(len(sm.map.edges()))
    steps = params.get("steps")
    after = f" after {steps:,} exploration steps" if steps else ""
    topology(sm, sc, path, dpi=DPI, title=f"Spatial map (Fig. 17.7): {n} neurons, {e} connections{after}")
    return {"neurons": n, "connections": e, "exploration_steps": steps, "budget": params.get("budget")}


def value_fields(g: Gallery, path) -> dict:
    """Fig. 17.10: value fields toward four goals and the Move skill's walks there (in the
    mental world; quick: the kinematic stand-in)."""
    # deferred: matplotlib's pyplot, after write_gallery chose the Agg backend
    from .spatial_figures import GOALS, walk_to_goals
    from .spatial_figures import value_fields as draw

    sm, sc = _spatial(g)
    if g.quick:
        # The stand-in world's truth (a figure, not the Mind).
        world, where = KinematicBase(BaseFreeSpace(sc), sc.robot.pose), "kinematic stand-in"
    else:
        world = build_diagram(sc.with_objects([o for o in sc.objects if o.place != "floor"]), "mental")
        where = "mental world"
    runs = walk_to_goals(sm, world, GOALS, log=g.log)
    draw(sm, sc, runs, path, dpi=70, title=f"Value fields and Move's trajectories (Fig. 17.10), {where}")
    return {
        "world": where,
        "goals": [
            {"goal": list(goal), "reason": r["reason"], "length_m": round(r["length"], 3), "dist_iter": r["dist_iter"]}
            for goal, r in runs
        ],
    }


def pushing_sms(g: Gallery, path) -> dict:
    """Fig. 17.11: the pushing SMS, its learnt default reward and value field, mental pushes
    and the walk to where the ball ends."""
    # deferred: matplotlib's pyplot, after write_gallery chose the Agg backend
    from .pushing_figures import figure

    su, spatial = _pushing(g)
    info = figure(su, spatial, path, dpi=DPI)
    return {
        "neurons": int(su.model.active.sum()),
        "learnt_pushes": int(su.model.known_moves.sum()),
        "mental_pushes": [{"from_x": x0, "pushes": n, "end": end, "ball_x": round(p[-1], 3)} for x0, n, end, p in info],
    }


def trap_trials(g: Gallery, path) -> dict:
    """Fig. 17.12: the three trap cases pushed by the value field (case 1 also with the default
    reward alone), physically (quick: in the mental world)."""
    # deferred: matplotlib's pyplot, after write_gallery chose the Agg backend
    from .pushing_figures import trials_figure

    su, _ = _pushing(g)
    episodes = []
    lines = trials_figure(su, not g.quick, path, dpi=DPI, episodes=episodes)
    for line in lines:
        g.log(f"  {line}")
    return {
        "world": "mental" if g.quick else "physical",
        "runs": [
            {
                "case": name,
                "reward": "learnt" if learnt else "default",
                "lost": bool(ep.lost),
                "end": int(ep.end),
                "contradictions": int(ep.contradictions),
                "explorations": int(ep.explorations),
                "pushes": int(ep.pushes),
            }
            for name, learnt, ep in episodes
        ],
    }


def experience_fields(g: Gallery, path) -> dict:
    """Fig. 17.13: the stored experience fields and the value fields for traps at four places."""
    # deferred: matplotlib's pyplot, after write_gallery chose the Agg backend
    from .pushing_figures import fields_figure

    su, _ = _pushing(g)
    fields_figure(su, path, dpi=70)
    e = su.pushing.experiences
    return {"experiences": int(e.count), "traps": [round(float(t), 3) for t in e.traps[: e.count]]}


def _plan_figure(g: Gallery, path, name: str, title: str) -> dict:
    # deferred: matplotlib's pyplot, after write_gallery chose the Agg backend
    from .run_figures import plan_beside_run

    run = g.run(name)
    return plan_beside_run(run.scenario, g.memory, run.report, run.trace, path, title, dpi=DPI)


def push_move_reach(g: Gallery, path) -> dict:
    """Fig. 17.14: Push-Move-Reach imagined, beside its physical run."""
    return _plan_figure(g, path, "push_move_reach", "Fig. 17.14: Push-Move-Reach, imagined (left) and done (right)")


def two_sticks(g: Gallery, path) -> dict:
    """The two-stick paradigm: the short stick draws the long one in, the long one pushes."""
    return _plan_figure(g, path, "two_sticks", "The two-stick paradigm, imagined (left) and done (right)")


def bettys_hook(g: Gallery, path) -> dict:
    """Betty's hook: two magnetic sticks joined into a tool long enough to push the ball."""
    look = " and ".join(g.join_look()) or "no rule"
    title = f"Betty's hook (magnetic sticks joined; they look as play found joins: {look}), imagined and done"
    return _plan_figure(g, path, "magnetic_sticks", title)


DRAW = {
    "fig17_04_manipulations.png": manipulations,
    "fig17_07_spatial_map.png": spatial_map,
    "fig17_10_value_fields.png": value_fields,
    "fig17_11_pushing_sms.png": pushing_sms,
    "fig17_12_trap_trials.png": trap_trials,
    "fig17_13_experience_fields.png": experience_fields,
    "fig17_14_push_move_reach.png": push_move_reach,
    "two_sticks.png": two_sticks,
    "bettys_hook.png": bettys_hook,
}


# -- helpers ----------------------------------------------------------------------------------


class GalleryError(RuntimeError):
    """A figure cannot be drawn from this memory's runs (a physical run failed, or took no such
    step): the message names the figure's run and what it lacked."""


def _span(trace, skill: str):
    """The first executed step of ``skill``."""
    for step in trace.steps:
        if step.skill == skill:
            return step
    done = ", ".join(s.skill for s in trace.steps) or "none"
    raise GalleryError(f"the physical run took no {skill} step (its steps: {done})")


def _ghosts(k0: int, k1: int, count: int = 3) -> tuple:
    """``count`` sample indices evenly between k0 and k1 (k1 left out): the faded postures."""
    return tuple(int(k) for k in np.linspace(k0, k1, count + 1)[:-1])


def _end_gap(a, b, length_a: float, length_b: float) -> float:
    """The smallest distance between an end of stick ``a`` and an end of stick ``b`` (poses)."""
    # deferred: matplotlib's pyplot, after write_gallery chose the Agg backend
    from .run_figures import stick_ends

    return float(min(np.linalg.norm(p - q) for p in stick_ends(a, length_a) for q in stick_ends(b, length_b)))


def _spatial(g: Gallery):
    sc = load_scenario(scenario_path("playground.yaml"))
    return SpatialMap.from_arrays(g.memory.get("spatial_map").arrays), sc


def _pushing(g: Gallery):
    su = bench.setup(g.memory)
    return su, SpatialMap.from_arrays(g.memory.get("spatial_map").arrays)
