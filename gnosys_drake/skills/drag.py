"""Dragging a stick nearer on the table, in either world's terms (planned with the PMP, made by
contact in the physical world).

A stick lying 0.41–0.55 m from the arm's pan axis (0.25–0.39 m in from the table's edge) cannot
be grasped by the usual across grasp (skills/grip.py): the PMP, asked only for the stick across
the fingers, takes an approach nearly level out there, and the fingers close along a line
steeper than CLOSING_STEEPEST (the lower one lands on the table). The arm can grasp it across
all the same with its approach pitched down (skills/grip.py PITCHES: its three lifts give the TCP's
place and pitch in the arm's plane, the wrist roll turns the fingers across the stick): the
closing line is then 90° − pitch steep, as in the grasps that hold nearer in (40–47°).

Such a grasp is used to *drag* the stick, not to lift it: the hand closes across it at the point
where it is tangential to the arm (the base first walks along the table so that this is the
stick's middle, and back after), pulls it along the arm's radial on the table to DRAG_TO from the
pan axis (short PMP reaches, the pitch held; the stick slides on the table, held by the fingers'
squeeze), lets go, rises and folds the arm. The stick lies then where the drawing grasp works
(skills/grip.py ``grasp_for_drawing``). Nothing is written into the world's state: the stick
moves because the fingers hold it and the arm moves.

:func:`plan_drag` is what both the imagination and the Actor ask (the stick's perceived pose,
the table and the robot's own body only); :func:`drag` acts it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..pmp.katana import HOME, HOME_FOLDED, katana_chain
from ..pmp.relaxation import reach as pmp_reach
from .grip import (
    CLOSING_STEEPEST,
    END_MARGIN,
    GRASP_ABOVE,
    PITCHES,
    StickGrasp,
    approach_field,
    close_on_stick,
    grasp_hold,
    laid_on_table,
    let_go_and_fold,
    roll_across,
    stick_axis,
    tangential_shift,
    walk_along_x,
)
from .reach import GRASP_WITHIN, arm_base_pose, held_index, object_pose, reach

# m from the pan axis to the dragged stick's grip point when it is let go, tried in this order: the
# drawing grasp (the PMP's own approach, 5 cm from an end) closes at most CLOSING_STEEPEST steep to
# about 0.38 m out.
DRAG_TO = (0.34, 0.30)
DRAG_STEP = 0.04  # m the hand pulls per reach
DRAG_LEAST = 0.03  # m: a stick this near DRAG_TO already is not dragged
DRAG_MOVED = 0.6  # of the planned pull the stick must have come, or the drag failed
DRAG_RISE = 0.08  # m the empty hand rises after letting go


@dataclass
class Drag:
    """A planned drag (:func:`plan_drag`): ``grasp`` (the pitched grasp across, its ``q`` with the
    roll that turns the fingers across the stick), ``shift`` (m along x the base walks to make the
    grip point the stick's middle, and back), ``pitch`` (rad), ``path`` (world, the hand's points
    from the grip to ``to``), and ``laid`` ((x, y, yaw): the stick's centre and yaw when let go)."""

    grasp: StickGrasp
    shift: float
    pitch: float
    path: np.ndarray
    laid: tuple

    @property
    def to(self) -> np.ndarray:
        return self.path[-1]

    @property
    def length(self) -> float:
        return float(np.linalg.norm((self.path[-1] - self.path[0])[:2]))


def plan_drag(scenario, spec, c, u, axis_z: float, base_pose, q0, prefer=None) -> Drag | None:
    """Imagine dragging the stick ``spec`` (its axis through ``c`` along the horizontal unit ``u``
    at height ``axis_z``) nearer, from the base at ``base_pose`` (the arm at ``q0``), with the PMP
    and the robot's own body only: the walk along x that makes the stick tangential to the arm at
    its middle (beside the table's sides; :func:`~gnosys_drake.skills.grip.tangential_shift`),
    the first pull DRAG_TO that leaves the stick on the table (``laid_on_table``), and the first
    pitch of PITCHES (``prefer`` first) at which the PMP gets the hand over the grip, to it
    and along the whole pull within GRASP_WITHIN, its closing line no steeper than
    CLOSING_STEEPEST. None: no drag (or the stick is already within DRAG_LEAST of DRAG_TO)."""
    c, u = np.asarray(c, float), np.asarray(u, float)
    chain = katana_chain()
    shift = tangential_shift(base_pose, c, u, 0.0)
    stand = np.asarray(base_pose, float) + [shift, 0.0, 0.0]
    X_WA = arm_base_pose(stand)
    X_AW = X_WA.inverse()
    pan = X_WA.translation()
    half = spec.length / 2 - END_MARGIN
    s = float(np.clip(np.dot((pan - c)[:2], u[:2]), -half, half))
    grip = c + s * u
    grip[2] = axis_z
    radial = (grip - pan) * [1.0, 1.0, 0.0]
    rho = float(np.linalg.norm(radial))
    radial /= rho
    pitches = list(PITCHES)
    if prefer is not None:
        pitches.sort(key=lambda p: abs(p - prefer) > 1e-6)
    for to in DRAG_TO:
        pull = rho - to
        if pull < DRAG_LEAST:
            continue
        if not laid_on_table(scenario, spec, c - pull * radial, u):
            continue
        steps = max(1, int(np.ceil(pull / DRAG_STEP)))
        path = np.array([grip - (k / steps) * pull * radial for k in range(steps + 1)])
        path[:, 2] = axis_z + 0.002
        points = np.vstack([path[:1] + [0.0, 0.0, GRASP_ABOVE], path])
        local = np.array([X_AW @ p for p in points])
        for pitch in pitches:
            axis, direction = approach_field(radial, pitch)
            field = np.concatenate([axis, X_AW.rotation() @ np.asarray(direction)])
            result = pmp_reach(chain, np.asarray(q0, float), local, orientation=field, retry_from=(HOME, HOME_FOLDED))
            if np.max(result.distance) > GRASP_WITHIN:
                continue
            R_WA = X_WA.rotation().matrix()
            rolled = [(sense, roll_across(chain, result.q[1], R_WA, sense * u)) for sense in (1.0, -1.0)]
            rolled = [(sense, q) for sense, q in rolled if q is not None]
            if not rolled:
                continue
            sense, q = min(rolled, key=lambda sq: abs(sq[1][4] - result.q[1][4]))
            closing = abs((R_WA @ chain.state(q).R_tcp[0])[2, 1])
            if closing > np.sin(CLOSING_STEEPEST) + 1e-9:
                continue
            at = path[0].copy()
            at[2] = axis_z
            grasp = StickGrasp(at, (axis, direction), s, "pitched", q, None, tuple(sense * u), float(closing))
            moved = c - pull * radial
            laid = (float(moved[0]), float(moved[1]), float(np.arctan2(u[1], u[0])))
            return Drag(grasp, shift, float(pitch), path, laid)
    return None


def drag(gd, index: int, prefer=None) -> Drag:
    """Drag the stick ``index`` nearer (:func:`plan_drag`, planned again from what is perceived
    now; ``prefer`` the pitch imagined): walk along the table to grip it at its middle, bring the
    hand over it with the approach pitched, roll the fingers across it, come down and close,
    pull it along the table in DRAG_STEP reaches, let go, rise, fold the arm and walk back. The
    world changes by simulation only. Returns the plan acted; RuntimeError (in words) when none
    is found, the hand does not close on the stick, or the stick does not come along."""
    spec = gd.world.scenario.objects[index]
    name = spec.name
    c, u = stick_axis(gd, index)
    axis_z = object_pose(gd, index).translation()[2]
    base = np.asarray(gd.output("base_pose"), float)
    plan = plan_drag(gd.world.scenario, spec, c, u, axis_z, base, gd.output("arm_position_measured"), prefer)
    if plan is None:
        raise RuntimeError(f"no grasp across the {name} to drag it nearer is within the arm's reach from here")
    start_x = float(base[0])
    if plan.shift:
        walk_along_x(gd, start_x + plan.shift)
    r = close_on_stick(gd, index, plan.grasp)
    if held_index(gd) != index:
        raise RuntimeError(f"the hand did not close on the {name} to drag it ({r.status}, {r.error:.3f} m off)")
    hold = grasp_hold(plan.grasp)
    for point in plan.path[1:]:
        reach(gd, point, **hold)
        if held_index(gd) != index:
            moved = float(np.linalg.norm((stick_axis(gd, index)[0] - c)[:2]))
            raise RuntimeError(
                f"the {name} slipped from the hand while it was dragged ({moved:.2f} m of {plan.length:.2f} m)"
            )
    let_go_and_fold(gd, hold, DRAG_RISE)
    if plan.shift:
        walk_along_x(gd, start_x)
    moved = float(np.linalg.norm((stick_axis(gd, index)[0] - c)[:2]))
    if moved < DRAG_MOVED * plan.length:
        raise RuntimeError(f"the {name} came only {moved:.2f} m of the {plan.length:.2f} m it was dragged")
    return plan
