"""The pushing grip and the arm's pushing postures: where the base stands to push, the held
stick's slope into the groove, and the PMP postures that put its tip there (low) and lift it out
(high). Below both :mod:`.push` (the Push primitive) and :mod:`.grip` (which grips a stick so
that these postures are reachable)."""

from __future__ import annotations

import numpy as np

from ..pmp.katana import HOME, HOME_FOLDED, katana_chain
from ..pmp.relaxation import reach as pmp_reach
from .reach import arm_base_pose

STICK_TILT = np.deg2rad(50.0)  # the held stick's slope down into the groove
GRIP_FROM_TIP = 0.35  # the hand holds the stick this far from its tip
# The pushing grip (docs/decisions.md, "Grips by manipulation"): the stick across the fingers,
# along the TCP's z axis (the fingers close along y), its tip toward −z; the stick then lies in
# the arm's vertical plane, the fingers closing across that plane, the approach pointing up and
# forward 40° above the horizontal. A stick grasped across from above is turned into it by the
# wrist roll and the lifts alone.
PUSH_TIP_IN_TCP = (0.0, 0.0, -GRIP_FROM_TIP)
TIP_ABOVE_GROOVE = 0.032  # the tip's centre this far above the groove's floor: at the ball's height
LIFT = 0.07  # how high the tip is raised out of the groove between pushes


def pushing_stand_y(scenario, facing: int = 1) -> float:
    """Where the base stands to push: the chassis 2.5 cm from the table's edge, on its −y side
    facing +y (``facing`` +1, where pushing was learnt) or on its +y side facing −y (−1)."""
    table = scenario.table
    return table.center[1] - facing * (table.width / 2 + 0.255 + 0.025)


def pushing_postures(gd, tip_in_tcp=None, stand_y: float | None = None, facing: int = 1):
    """The arm's joint angles (low: the tip in the groove, TIP_ABOVE_GROOVE over its floor; high:
    lifted LIFT out of it) for a stick whose tip is at ``tip_in_tcp`` from the hand (TCP frame;
    default the pushing grip's, GRIP_FROM_TIP along −z: the stick across the fingers): PMP reaches
    of the hand with the wrist field that turns that vector onto the stick's slope STICK_TILT in
    the arm's plane. The pose does not depend on x, since the base carries the arm along, nor on
    ``facing`` (:func:`pushing_facing`): the PMP works in the arm's own frame, and the stand on
    the +y side is the −y one turned half round the groove's line.
    Raises RuntimeError if the PMP does not reach them. ``gd``: a diagram, or the scenario itself
    (the imagination's: only its table is used, and the robot's own body)."""
    scenario = getattr(getattr(gd, "world", None), "scenario", gd)
    stand_y = pushing_stand_y(scenario, facing) if stand_y is None else stand_y
    v = np.asarray(PUSH_TIP_IN_TCP if tip_in_tcp is None else tip_in_tcp, float)
    reach_len = float(np.linalg.norm(v))
    # The arm's base frame at the stand (the robot's own body: the arm's mount on the base).
    X_AW = arm_base_pose([0.0, stand_y, facing * np.pi / 2]).inverse()
    slope = push_slope(facing)
    tip = np.array([0.0, scenario.table.center[1], scenario.table.groove_floor_z + TIP_ABOVE_GROOVE])
    hand_low = tip - reach_len * slope
    targets = np.array([X_AW @ hand_low, X_AW @ (hand_low + [0.0, 0.0, LIFT])])
    direction = X_AW.rotation() @ slope
    chain = katana_chain()
    result = pmp_reach(chain, HOME, targets, orientation=(v / reach_len, direction), retry_from=(HOME_FOLDED,))
    # The wrist field must hold too: the stick sloping into the groove, not only the hand there.
    R = chain.state(result.q).R_tcp
    slope_error = np.degrees(np.arccos(np.clip(R @ (v / reach_len) @ direction, -1.0, 1.0)))
    if not np.all(result.reached) or np.max(slope_error) > 2.0:
        raise RuntimeError(
            f"the pushing grip is out of the arm's reach (hand {1000 * np.max(result.distance):.0f} mm short, "
            f"stick's slope {np.max(slope_error):.1f}° off) with the tip {reach_len:.2f} m from the hand"
        )
    return result.q[0], result.q[1]


def push_slope(facing: int = 1) -> np.ndarray:
    """The held stick's direction, hand → tip, in the world: down at STICK_TILT in the arm's
    vertical plane, toward the groove (+y when ``facing`` +1, −y when −1)."""
    return np.array([0.0, facing * np.cos(STICK_TILT), -np.sin(STICK_TILT)])


def pushing_postures_reachable(gd, tip_in_tcp) -> bool:
    """Does the PMP reach the pushing postures for a tip at ``tip_in_tcp`` from the hand?
    (``gd`` a diagram or a scenario, as :func:`pushing_postures`.)"""
    try:
        pushing_postures(gd, tip_in_tcp)
    except RuntimeError:
        return False
    return True
