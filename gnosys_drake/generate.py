"""Scenario families drawn at random, each scenario with its expected outcome from the true geometry.

The generator is the experimenter. For each family in :data:`FAMILIES` it draws, from a
``numpy.random.Generator``, a scenario (a dict :func:`~gnosys_drake.world.scenario.scenario_from_dict`
accepts) and decides, from the geometry alone, whether the goal can be achieved: ``"success"``
or ``"impossible"``, with a short ``why``. :func:`write_families` writes the scenario files and,
apart from them, the manifest ``expected.json`` (file, family, seed, expected outcome, why): the
robot's Mind reads the scenario and nothing else, so the expected outcome never goes in it.

The ground truth (:class:`Truth`) states the physical criteria the skills rest on, computed
independently of the robot's internal models:

* *reach*: a target is reached when the KATANA's closest approach to it (least squares on the
  shipped model, :mod:`~gnosys_drake.world.reach_oracle`) is within ``GRASP_TOLERANCE``, from
  a stand the chassis fits (beside the table, ``STAND_CLEARANCE`` from it; on the floor,
  anywhere facing the target, clear of walls, table and objects);
* *pushing*: a stick pushes when it is at least ``PUSH_MIN_LENGTH`` long (held ``PUSH_GRIP``
  from its tip with room for the hand) and its middle is within reach; two magnetic sticks that
  are both within reach join into one tool of their summed length (only magnetic ends hold); a
  short stick within reach draws a long one lying out of reach on the same side of the groove
  when its tip gets ``DRAW_BEYOND`` past the long stick's far face;
* *traps*: a pushed ball is lost in a hole it passes over on its way to where the hand reaches
  it from an end of the table; a hole wholly inside that graspable zone is never met;
* *walls*: an object beyond the walls cannot be got, nor a place beyond them reached.

Where the truth is genuinely ambiguous (a target within ``MARGIN`` of a reach limit, a stick
length within ``LENGTH_MARGIN`` of the pushing minimum, a hole less than ``TRAP_MARGIN`` beyond
a graspable zone's edge or within ``MARGIN`` before it, a ball within ``BALL_HOLE_GAP`` of a
hole) the draw is thrown away and drawn again (:class:`Redraw`), rather than guessed;
``MAX_TRIES`` bounds the redraws.
"""

from __future__ import annotations

import json
import math
import zlib
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Callable

import numpy as np
import yaml

from .learning.phases import learning_scenario
from .learning.pushing import end_stands, hand_reach_limits
from .learning.pushing import training_trap_intervals as intervals
from .world.reach_oracle import shared_oracle
from .world.scenario import (
    ARM_MOUNT_XYZ,
    BASE_LENGTH,
    BASE_WIDTH,
    Scenario,
    ScenarioError,
    _footprint_corners,
    _rect_overlap,
    scenario_from_dict,
    table_corners,
)

# -- the physical criteria ---------------------------------------------------------------------

GRASP_TOLERANCE = 0.005  # m: a hand this close to the object's centre closes on it (the fingers close over 2 cm)
STAND_CLEARANCE = 0.025  # m the chassis keeps from the table's edge when standing beside it
# From a table edge to the arm's pan axis, for a base facing the table STAND_CLEARANCE from it.
EDGE_TO_PAN = BASE_LENGTH / 2 + STAND_CLEARANCE - ARM_MOUNT_XYZ[0]
FLOOR_CLEARANCE = 0.02  # m a standing chassis keeps from walls, table, obstacles and objects on the floor
# m: a floor target nearer the table's side than this is ambiguous (redrawn): the hand comes down
# over it with the wrist (2.8-3 cm in radius) beside the table's edge, and whether the arm clears
# the edge depends on the posture (the imagination keeps the links' axes 5 cm from the table it
# sees: mind/imagination.py ARM_TABLE_CLEARANCE).
TABLE_ARM_MARGIN = 0.08
# m: the same for a wall's inner face: no stand faces a target that near a wall, so the arm
# reaches it from beside, links passing close to the wall (the generator models the chassis, not
# the links; a ball 7 cm from a wall: the stands the oracle fits all had the unfolding arm strike it).
WALL_ARM_MARGIN = TABLE_ARM_MARGIN
PUSH_GRIP = 0.35  # m: the pushing grip holds the stick this far from its tip (tip in the groove, hand over the table)
PUSH_MIN_LENGTH = PUSH_GRIP + 0.05  # m: a stick shorter leaves no room for the hand
DRAW_BEYOND = 0.035  # m past the long stick's far face where the drawing tip goes down
DRAW_TIP_HEIGHT = 0.008  # m above the table top the drawing tip moves
DRAW_GRIP_FROM_END = 0.05  # m from its back end the hand holds a drawing stick (across the fingers)
DRAW_MAX_TURN = 0.25  # rad: a long stick turned further from the groove's direction is not drawn in broadside
STAND_OFF_HEADING = math.radians(55.0)  # the most a floor target lies to one side of the chassis' heading
PLACE_LIFT = 0.02  # m above its resting height the hand lowers a carried object before letting go
STACK_GAP = 0.004  # m between the stacked object and the target's top when placed
DOWN = (0.0, 0.0, -1.0)  # the approach direction for grasping and placing from above (stacking)

# -- the margins that keep ambiguous draws out -------------------------------------------------

MARGIN = 0.03  # m either side of a reach limit
TOOL_GRID = 0.02  # m between the held-tool lengths whose reach bands are computed (Truth.tool_outer)
LENGTH_MARGIN = 0.02  # m either side of PUSH_MIN_LENGTH
TRAP_MARGIN = 0.10  # m beyond a graspable zone's edge a hole may still be met (a push moves ~5.5 cm, then stops)
BALL_HOLE_GAP = 0.03  # m between the ball and a hole's edge (room for the stick's tip)
MAX_TRIES = 500


class GenerationError(RuntimeError):
    """A family drew no valid, unambiguous scenario within MAX_TRIES (a defect of the family)."""


class Redraw(Exception):
    """A draw whose truth is ambiguous (within one of the stated margins): drawn again."""


@dataclass(frozen=True)
class Expected:
    outcome: str  # "success" | "impossible"
    why: str


# ---------------------------------------------------------------------------------------------
# The ground truth


class Truth:
    """The experimenter's knowledge of the true geometry (never the Mind's)."""

    def __init__(self, oracle=None):
        if oracle is None:
            oracle = shared_oracle()
        self.oracle = oracle

    def band(self, height: float, offset=(0.0, 0.0, 0.0), approach=None) -> tuple[float, float]:
        return self.oracle.reach_band(height, GRASP_TOLERANCE, offset=offset, approach=approach)

    def tool_outer(self, height: float, length: float) -> float:
        """The outer reach radius at ``height`` of the tip of a tool held ``length`` along the
        TCP's −z (the drawing grip), interpolated linearly between bands on a TOOL_GRID grid of
        lengths. Each band is ~35 closest-approach solves; drawn per stick length, the two-stick
        family took 605 s for 8 scenarios, every other family together under a minute (session 12). Measured against
        the exact band at five lengths from 0.18 to 0.30 m: within 1.5 mm, under the band's own
        2 mm bisection and far under MARGIN."""
        lo = math.floor(length / TOOL_GRID + 1e-9) * TOOL_GRID
        outer = [self.band(height, offset=(0.0, 0.0, -round(g, 4)))[1] for g in (lo, lo + TOOL_GRID)]
        return float(outer[0] + (outer[1] - outer[0]) * (length - lo) / TOOL_GRID)

    @staticmethod
    def classify(rho: float, outer: float, what: str) -> bool:
        """Within reach (True), out of reach (False), or too near the limit to tell (Redraw)."""
        if rho <= outer - MARGIN:
            return True
        if rho >= outer + MARGIN:
            return False
        raise Redraw(f"{what} lies {rho - outer:+.3f} m from the reach limit")

    # -- the table --------------------------------------------------------------------------

    @staticmethod
    def table_rho(scenario: Scenario, x: float, y: float) -> float:
        """The least horizontal distance from the arm's pan axis to (x, y) on the table, over
        the stands beside its four edges."""
        t = scenario.table
        hx, hy = t.half_extents()
        cx, cy = t.center
        depth = min(x - (cx - hx), (cx + hx) - x, y - (cy - hy), (cy + hy) - y)
        return depth + EDGE_TO_PAN

    def stick_points(self, spec, n: int = 21) -> list[tuple[float, float]]:
        """Points along the stick's centre line, end to end."""
        x, y, yaw = spec.pose
        return [
            (x + s * math.cos(yaw), y + s * math.sin(yaw)) for s in np.linspace(-spec.length / 2, spec.length / 2, n)
        ]

    def stick_in_reach(self, scenario: Scenario, spec) -> bool:
        """The stick's middle within reach (True); the whole stick beyond reach (False); else Redraw
        (a robot might grasp it off its middle)."""
        outer = self.band(scenario.table.height + spec.rest_height())[1]
        mid = self.table_rho(scenario, spec.pose[0], spec.pose[1])
        if mid <= outer - MARGIN:
            return True
        nearest = min(self.table_rho(scenario, px, py) for px, py in self.stick_points(spec))
        if nearest >= outer + MARGIN:
            return False
        raise Redraw(f"the {spec.name} is partly within reach")

    # -- the groove -------------------------------------------------------------------------

    def groove_zones(self, scenario: Scenario, ball) -> tuple[float, float, float]:
        """(b_minus, b_plus, outer): the ball is within reach from the table's −x end for
        x ≤ b_minus and from its +x end for x ≥ b_plus; ``outer`` is the reach radius at the
        ball's height."""
        t = scenario.table
        outer = self.band(t.groove_floor_z + ball.radius)[1]
        hx, _ = t.half_extents()
        return t.center[0] - hx - EDGE_TO_PAN + outer, t.center[0] + hx + EDGE_TO_PAN - outer, outer

    def groove_goal(self, scenario: Scenario, ball) -> Expected:
        """Getting a ball that lies in the groove into the hand."""
        t = scenario.table
        x = ball.pose[0]
        b_minus, b_plus, outer = self.groove_zones(scenario, ball)
        rho = self.table_rho(scenario, x, ball.pose[1])
        if self.classify(rho, outer, f"the {ball.name}"):
            end = "−x" if x - b_minus < b_plus - x else "+x"
            return Expected("success", f"the ball (x={x:.2f}) is within the hand's reach from the table's {end} end")
        holes = [(t.groove_x(tr.at) - tr.length / 2, t.groove_x(tr.at) + tr.length / 2) for tr in scenario.traps]
        for lo, hi in holes:
            if lo - BALL_HOLE_GAP < x < hi + BALL_HOLE_GAP:
                raise Redraw("the ball lies next to a hole")
        tools = self.tools(scenario, exclude=ball.name)
        if not tools:
            sticks = [s for s in scenario.objects if s.type == "stick"]
            longest = max((s.length for s in sticks), default=0.0)
            plain = [s.name for s in sticks if s.length < PUSH_MIN_LENGTH and not s.magnetic]
            joined = sum(s.length for s in sticks if s.length < PUSH_MIN_LENGTH) >= PUSH_MIN_LENGTH
            note = f"; joined they would be, but the {', '.join(plain)} is not magnetic" if joined and plain else ""
            return Expected(
                "impossible",
                f"the ball (x={x:.2f}) is out of reach and no stick the robot can get, alone or joined, is "
                f"{PUSH_MIN_LENGTH:.2f} m long ({len(sticks)} sticks, the longest {longest:.2f} m){note}",
            )
        free, blocked, unsure = [], [], []
        for end, edge in ((-1, b_minus), (1, b_plus)):
            # The ball travels from x to the zone's edge; a hole it passes over swallows it. A
            # hole whose first-met edge lies before the edge (beyond MARGIN, the edge's own
            # uncertainty) is met; one beyond the edge by less than TRAP_MARGIN (where pushing
            # may carry the ball before it stops) leaves that end unsure.
            meets, doubt = [], False
            for lo, hi in holes:
                if (end < 0 and hi > x) or (end > 0 and lo < x):
                    continue  # on the other side of the ball
                before = (hi - edge) if end < 0 else (edge - lo)  # how far the hole starts before the edge
                if before > MARGIN:
                    meets.append((lo + hi) / 2)
                elif before > -TRAP_MARGIN:
                    doubt = True
            if meets:
                blocked.append((end, sorted(meets, key=lambda m: abs(m - x))))
            else:
                (unsure if doubt else free).append(end)
        if not free and unsure:
            raise Redraw("a hole's edge is near a graspable zone's edge")
        if not free:
            where = ", ".join(f"{t.groove_fraction(ms[0]):.2f}" for _, ms in blocked)
            return Expected(
                "impossible", f"traps at {where} of the groove block both ends: pushed either way the ball falls in"
            )
        tool = tools[0]
        ends = " or ".join("−x" if e < 0 else "+x" for e in free)
        return Expected("success", f"the ball (x={x:.2f}) is out of reach; {tool} can push it to the {ends} end")

    def tools(self, scenario: Scenario, exclude: str) -> list[str]:
        """The pushing tools the robot can get, described (single sticks, magnetic pairs, drawn sticks)."""
        sticks = [s for s in scenario.objects if s.type == "stick" and s.name != exclude]
        for s in sticks:
            if abs(s.length - PUSH_MIN_LENGTH) < LENGTH_MARGIN:
                raise Redraw(f"the {s.name} is about as long as pushing needs")
        reach = {s.name: self.stick_in_reach(scenario, s) for s in sticks}
        long_ = [s for s in sticks if s.length >= PUSH_MIN_LENGTH]
        short = [s for s in sticks if s.length < PUSH_MIN_LENGTH]
        out = [f"the {s.name} ({s.length:.2f} m, within reach)" for s in long_ if reach[s.name]]
        mags = [s for s in short if s.magnetic and reach[s.name]]
        for i, a in enumerate(mags):
            for b in mags[i + 1 :]:
                total = a.length + b.length
                if abs(total - PUSH_MIN_LENGTH) < LENGTH_MARGIN:
                    raise Redraw("two magnetic sticks join to about the pushing minimum")
                if total >= PUSH_MIN_LENGTH:
                    out.append(f"the {a.name} and {b.name} joined ({total:.2f} m; magnetic ends hold)")
        gy = scenario.table.center[1]
        for s in long_:
            if reach[s.name]:
                continue
            for d in sticks:
                if d is s or not reach[d.name]:
                    continue
                if np.sign(s.pose[1] - gy) != np.sign(d.pose[1] - gy):
                    continue  # a stick is never drawn across the groove
                turn = abs((s.pose[2] + math.pi / 2) % math.pi - math.pi / 2)
                if turn > DRAW_MAX_TURN:
                    raise Redraw(f"the {s.name} lies turned across (would it draw in?)")
                if self.drawable(scenario, d, s):
                    out.append(f"the {s.name} ({s.length:.2f} m) drawn within reach by the {d.name}")
        return out

    def drawable(self, scenario: Scenario, short, long_) -> bool:
        """Whether the short stick's tip, held for drawing, gets DRAW_BEYOND past the long stick's
        far face (the side toward the groove), over the table, short of the groove."""
        t = scenario.table
        gy = t.center[1]
        side = 1.0 if long_.pose[1] > gy else -1.0
        x, y, yaw = long_.pose
        half_across = abs(math.sin(yaw)) * long_.length / 2 + abs(math.cos(yaw)) * long_.thickness / 2
        far_y = y - side * (half_across + DRAW_BEYOND)
        if side * (far_y - gy) < t.groove_width / 2 + 0.005:
            raise Redraw(f"the {long_.name} lies so near the groove that the tip would go into it")
        height = t.height + DRAW_TIP_HEIGHT
        # The drawing grip's tool (skills/draw.py): the stick across the fingers, tip toward −z.
        outer = self.tool_outer(height, short.length - DRAW_GRIP_FROM_END)
        rho = self.table_rho(scenario, x, far_y)
        return self.classify(rho, outer, f"the {long_.name}'s far face, for the {short.name}'s tip")

    # -- the floor --------------------------------------------------------------------------

    def floor_stand(
        self, scenario: Scenario, xy, height: float, approach=None, carried: str | None = None, size: float = 0.035
    ) -> bool:
        """Whether the chassis can stand on the floor so that the hand reaches (xy, height): True
        when some stand with the target MARGIN inside the reach band fits, False when none fits
        anywhere in the band, else Redraw. A stand faces the target or has it up to
        STAND_OFF_HEADING to one side (the arm pans), with the target (``size`` m across from its
        centre) clear of the chassis' own footprint, and the chassis clear of walls, table,
        obstacles and the objects on the floor (all but ``carried``)."""
        t = scenario.table
        if height < t.height:
            hx, hy = t.half_extents()
            off = max(abs(xy[0] - t.center[0]) - hx, abs(xy[1] - t.center[1]) - hy)
            if off < TABLE_ARM_MARGIN:
                raise Redraw(f"the target on the floor lies {off:.3f} m from the table (would the arm clear its edge?)")
            inner_face = 0.5 * scenario.playground.size - scenario.playground.wall_thickness
            off = inner_face - max(abs(xy[0]), abs(xy[1]))
            if 0.0 <= off < WALL_ARM_MARGIN:
                raise Redraw(f"the target on the floor lies {off:.3f} m from a wall (would the arm clear it?)")
        inner, outer = self.band(height, approach=approach)
        if outer <= 0.0:
            return False
        boxes = [table_corners(scenario.table, margin=FLOOR_CLEARANCE)]
        boxes += [_grown(ob.corners(), FLOOR_CLEARANCE) for ob in scenario.obstacles]
        for spec in scenario.objects:
            if spec.place == "floor" and spec.name != carried and tuple(spec.pose[:2]) != tuple(xy):
                hx, hy = spec.footprint_half_extents()
                boxes.append(_footprint_corners(*spec.pose, hx + FLOOR_CLEARANCE, hy + FLOOR_CLEARANCE))
        wall = 0.5 * scenario.playground.size - scenario.playground.wall_thickness - FLOOR_CLEARANCE
        front = BASE_LENGTH / 2 - ARM_MOUNT_XYZ[0] + size + 0.01  # the chassis' front, ahead of the pan axis
        side = BASE_WIDTH / 2 + size + 0.01

        def fits(rho, a, phi):
            if rho * math.cos(phi) < front and rho * abs(math.sin(phi)) < side:
                return False  # the target would lie under the chassis
            heading = a - phi
            ax, ay = xy[0] - rho * math.cos(a), xy[1] - rho * math.sin(a)
            cx, cy = ax - ARM_MOUNT_XYZ[0] * math.cos(heading), ay - ARM_MOUNT_XYZ[0] * math.sin(heading)
            chassis = _footprint_corners(cx, cy, heading, BASE_LENGTH / 2, BASE_WIDTH / 2)
            if any(abs(px) > wall or abs(py) > wall for px, py in chassis):
                return False
            return not any(_rect_overlap(chassis, box) for box in boxes)

        angles = np.linspace(0.0, 2.0 * math.pi, 48, endpoint=False)
        phis = np.array([0.0, 1.0, -1.0, 2.0, -2.0, 3.0, -3.0]) * STAND_OFF_HEADING / 3.0

        def any_fit(rhos):
            return any(fits(r, a, p) for r in rhos for a in angles for p in phis)

        if any_fit(np.arange(inner + MARGIN, outer - MARGIN + 1e-9, 0.02)):
            return True
        if not any_fit(np.arange(inner, outer + 1e-9, 0.005)):
            return False
        raise Redraw("a stand fits only near a reach limit")

    def floor_grasp(self, scenario: Scenario, spec, approach=None) -> bool:
        hx, hy = spec.footprint_half_extents()
        return self.floor_stand(scenario, spec.pose[:2], spec.rest_height(), approach=approach, size=max(hx, hy))

    def goal(self, scenario: Scenario) -> Expected:
        """The expected outcome of the scenario's goal."""
        g = scenario.goal
        half = 0.5 * scenario.playground.size
        for name in filter(None, (g.object, g.target)):
            spec = scenario.object(name)
            if max(abs(spec.pose[0]), abs(spec.pose[1])) > half:
                return Expected(
                    "impossible",
                    f"the {name} lies beyond the walls (x={spec.pose[0]:.2f}, y={spec.pose[1]:.2f})",
                )
        spec = scenario.object(g.object)
        if g.type == "fetch" and max(abs(g.place[0]), abs(g.place[1])) > half:
            return Expected("impossible", f"the place ({g.place[0]:.2f}, {g.place[1]:.2f}) lies beyond the walls")
        if g.type == "stack":
            target = scenario.object(g.target)
            if not self.floor_grasp(scenario, spec, approach=DOWN):
                return Expected("impossible", f"the hand cannot grasp the {spec.name} from above from any stand")
            top = target.rest_height() * 2 + spec.rest_height() + STACK_GAP
            if not self.floor_stand(scenario, target.pose[:2], top, approach=DOWN, carried=spec.name):
                return Expected("impossible", f"the hand cannot reach above the {target.name} from any stand")
            return Expected("success", f"the {spec.name} is graspable from above and the {target.name}'s top reachable")
        if spec.place == "groove":
            got = self.groove_goal(scenario, spec)
        elif spec.place == "floor":
            got = (
                Expected("success", f"the {spec.name} is within reach from a stand on the floor")
                if self.floor_grasp(scenario, spec)
                else Expected("impossible", f"no stand on the floor brings the {spec.name} within reach")
            )
        else:
            got = (
                Expected("success", f"the {spec.name} is within reach from beside the table")
                if self.stick_in_reach(scenario, spec)
                else Expected("impossible", f"the {spec.name} is beyond reach from every side of the table")
            )
        if g.type != "fetch" or got.outcome != "success":
            return got
        if not self.floor_stand(scenario, g.place, spec.rest_height() + PLACE_LIFT, carried=spec.name):
            return Expected(
                "impossible", f"no stand brings the place ({g.place[0]:.2f}, {g.place[1]:.2f}) within reach"
            )
        return Expected("success", f"{got.why}; the place ({g.place[0]:.2f}, {g.place[1]:.2f}) is within reach")


def _grown(corners, margin):
    cx = sum(p[0] for p in corners) / 4
    cy = sum(p[1] for p in corners) / 4
    out = []
    for px, py in corners:
        dx, dy = px - cx, py - cy
        n = math.hypot(dx, dy) or 1.0
        out.append((px + margin * dx / n * math.sqrt(2), py + margin * dy / n * math.sqrt(2)))
    return out


# ---------------------------------------------------------------------------------------------
# Drawing scenarios


def _r(v) -> float:
    return round(float(v), 4)


def _u(rng, lo, hi) -> float:
    return _r(rng.uniform(lo, hi))


def _ball(at) -> dict:
    return {"name": "green_ball", "type": "ball", "color": "green", "place": "groove", "at": _r(at)}


def _stick(name, length, pose, color="blue", magnetic=False) -> dict:
    d = {"name": name, "type": "stick", "color": color, "length": _r(length), "place": "table"}
    if magnetic:
        d["magnetic"] = True
    d["pose"] = [_r(v) for v in pose]
    return d


def _cylinder(name, xy, color, tall: bool) -> dict:
    radius, height = (0.035, 0.10) if tall else (0.03, 0.08)
    return {
        "name": name,
        "type": "cylinder",
        "color": color,
        "radius": radius,
        "height": height,
        "place": "floor",
        "pose": [_r(xy[0]), _r(xy[1]), 0.0],
    }


def _floor_ball(name, xy, color) -> dict:
    return {"name": name, "type": "ball", "color": color, "place": "floor", "pose": [_r(xy[0]), _r(xy[1]), 0.0]}


def _table_pose(rng, side=None, yaw=None) -> list:
    """A random pose on the default table's top, on one side of the groove (−1/+1, random if None)."""
    side = rng.choice([-1, 1]) if side is None else side
    y = side * rng.uniform(0.06, 0.58)
    yaw = rng.uniform(-math.pi / 2, math.pi / 2) if yaw is None else yaw
    return [_r(rng.uniform(-0.78, 0.78)), _r(y), _r(yaw)]


def _floor_xy(rng, half=1.45, keep=0.05) -> tuple[float, float]:
    """A random point on the floor inside the walls (the validator keeps it off the table)."""
    return _u(rng, -half + keep, half - keep), _u(rng, -half + keep, half - keep)


ROBOT_RANGE = 1.08  # m: the base's centre within ±this of the middle keeps every corner inside the walls


def _floor_place(rng, keep=0.3) -> tuple[float, float]:
    """A random place on the floor inside the walls and at least 5 cm clear of the table."""
    while True:
        x, y = _floor_xy(rng, keep=keep)
        if abs(x) > 0.85 or abs(y) > 0.65:  # the default table's half extents + 5 cm
            return x, y


def _robot(rng) -> dict:
    """The robot anywhere on the floor, facing anywhere (the validator keeps it off the table)."""
    return {
        "pose": [_u(rng, -ROBOT_RANGE, ROBOT_RANGE), _u(rng, -ROBOT_RANGE, ROBOT_RANGE), _u(rng, -math.pi, math.pi)]
    }


def _out_of_reach_at(rng) -> float:
    """A groove fraction away from both ends' graspable zones (with this table, about 0.30–0.70)."""
    return rng.uniform(0.33, 0.67)


@lru_cache(maxsize=1)
def training_trap_intervals() -> tuple:
    """The groove-fraction intervals the robot's training traps are drawn from
    (:func:`gnosys_drake.learning.pushing.training_trap_intervals`, both sides of the ball, on
    the learning scenario's table): the generator's traps stay out of them, so that no
    generated scenario puts a trap where a memory may have trained (issue 14 item 5)."""
    sc = learning_scenario()
    limits = hand_reach_limits(sc, end_stands(sc))
    return tuple(sorted(iv for side in (-1, 1) for iv in intervals(sc.table, limits, side)))


def _apart(rng, draw) -> float:
    """``draw(rng)`` again until it falls outside every training interval (rejection: the
    distribution is the drawn one restricted to the rest of the groove)."""
    for _ in range(MAX_TRIES * 10):
        at = _r(draw(rng))
        if not any(a <= at <= b for a, b in training_trap_intervals()):
            return at
    raise RuntimeError("no trap place outside the training intervals")


def _traps(rng, n) -> list[dict]:
    return [{"at": _apart(rng, lambda g: g.uniform(0.05, 0.95)), "length": _u(rng, 0.06, 0.16)} for _ in range(n)]


def draw_groove_ball(rng) -> dict:
    """The ball anywhere in the groove, 0–3 traps anywhere outside the training intervals, one
    stick of 0.15–0.9 m anywhere."""
    return {
        "traps": _traps(rng, int(rng.integers(0, 4))),
        "objects": [
            _ball(rng.uniform(0.03, 0.97)),
            _stick("blue_stick", rng.uniform(0.15, 0.9), _table_pose(rng)),
        ],
        "goal": {"type": "grasp", "object": "green_ball"},
    }


def draw_two_traps(rng) -> dict:
    """Two traps and a long stick within reach; half the draws put a trap on each side of the ball."""
    if rng.random() < 0.5:  # one on each side, near the ball (the chapter's open question)
        at = rng.uniform(0.42, 0.58)
        traps = [
            {"at": _apart(rng, lambda g, s=s: at + s * g.uniform(0.06, 0.14)), "length": _u(rng, 0.06, 0.10)}
            for s in (-1, 1)
        ]
    else:  # both on one side: one near the ball, one beyond it; the other end free
        s = int(rng.choice([-1, 1]))
        at = 0.5 - s * rng.uniform(0.0, 0.12)
        near = _apart(rng, lambda g: at + s * g.uniform(0.06, 0.10))
        far = _apart(rng, lambda g: near + s * g.uniform(0.08, 0.14))
        traps = [{"at": _r(near), "length": _u(rng, 0.06, 0.10)}, {"at": _r(far), "length": _u(rng, 0.06, 0.10)}]
    stick = _stick("blue_stick", rng.uniform(0.6, 0.9), _table_pose(rng, yaw=rng.uniform(-0.3, 0.3)))
    return {"traps": traps, "objects": [_ball(at), stick], "goal": {"type": "grasp", "object": "green_ball"}}


def draw_no_long_stick(rng) -> dict:
    """The ball out of reach and only sticks too short to push (1–2, plain)."""
    sticks = [
        _stick(f"short_stick_{k}", rng.uniform(0.15, 0.37), _table_pose(rng), color="blue")
        for k in range(int(rng.integers(1, 3)))
    ]
    return {
        "traps": _traps(rng, int(rng.integers(0, 2))),
        "objects": [_ball(_out_of_reach_at(rng)), *sticks],
        "goal": {"type": "grasp", "object": "green_ball"},
    }


def _beyond_walls(rng) -> tuple[float, float]:
    along = rng.uniform(-2.0, 2.0)
    across = rng.choice([-1, 1]) * rng.uniform(1.65, 2.6)
    return (across, along) if rng.random() < 0.5 else (along, across)


def draw_outside_walls(rng) -> dict:
    """A goal beyond the walls: its object (reach, grasp, fetch, stack) or a fetch's place."""
    kind = str(rng.choice(["reach", "grasp", "fetch", "stack", "fetch_place"]))
    inside = _floor_xy(rng, keep=0.35)
    if kind == "stack":
        objs = [
            _cylinder("yellow_cylinder", _beyond_walls(rng), "yellow", tall=False),
            _cylinder("purple_cylinder", inside, "purple", tall=True),
        ]
        if rng.random() < 0.5:  # the target beyond the walls instead
            objs[0]["pose"][:2], objs[1]["pose"][:2] = list(inside), [_r(v) for v in _beyond_walls(rng)]
        return {"objects": objs, "goal": {"type": "stack", "object": "yellow_cylinder", "target": "purple_cylinder"}}
    if kind == "fetch_place":
        return {
            "objects": [_floor_ball("red_ball", inside, "red")],
            "goal": {"type": "fetch", "object": "red_ball", "place": [_r(v) for v in _beyond_walls(rng)]},
        }
    goal = {"type": kind, "object": "red_ball"}
    if kind == "fetch":
        goal["place"] = list(_floor_place(rng))
    return {"objects": [_floor_ball("red_ball", _beyond_walls(rng), "red")], "goal": goal}


def _clutter(rng, n) -> list[dict]:
    colors = ["orange", "purple", "white", "black"]
    return [
        _cylinder(f"{colors[k]}_cylinder", _floor_xy(rng), colors[k], tall=bool(rng.random() < 0.5)) for k in range(n)
    ]


def draw_floor_reach(rng) -> dict:
    """Reach or grasp a ball or a cylinder anywhere on the floor, 0–2 other cylinders about."""
    if rng.random() < 0.5:
        target = _floor_ball("red_ball", _floor_xy(rng), "red")
    else:
        target = _cylinder("yellow_cylinder", _floor_xy(rng), "yellow", tall=False)
    kind = str(rng.choice(["reach", "grasp"]))
    return {
        "objects": [target, *_clutter(rng, int(rng.integers(0, 3)))],
        "goal": {"type": kind, "object": target["name"]},
    }


def draw_floor_fetch(rng) -> dict:
    """Fetch a floor ball, a cylinder, or a groove ball near an end, to any floor place."""
    pick = rng.random()
    if pick < 0.4:
        target = _floor_ball("red_ball", _floor_xy(rng), "red")
    elif pick < 0.7:
        target = _cylinder("yellow_cylinder", _floor_xy(rng), "yellow", tall=False)
    else:
        end = rng.choice([-1, 1])
        target = _ball(0.5 + end * rng.uniform(0.34, 0.47))
    return {
        "objects": [target, *_clutter(rng, int(rng.integers(0, 2)))],
        "goal": {"type": "fetch", "object": target["name"], "place": list(_floor_place(rng))},
    }


def draw_floor_stack(rng) -> dict:
    """Stack a cylinder on another, both anywhere on the floor."""
    a = _floor_xy(rng, keep=0.1)
    if rng.random() < 0.5:  # near each other, as in Fig. 17.4a
        b = (_r(a[0] + rng.uniform(-0.35, 0.35)), _r(a[1] + rng.uniform(-0.35, 0.35)))
    else:
        b = _floor_xy(rng, keep=0.1)
    return {
        "objects": [
            _cylinder("yellow_cylinder", a, "yellow", tall=False),
            _cylinder("purple_cylinder", b, "purple", tall=True),
        ],
        "goal": {"type": "stack", "object": "yellow_cylinder", "target": "purple_cylinder"},
    }


def draw_two_sticks(rng) -> dict:
    """A short stick within reach, a long one beyond the hand on the same side, the ball out of reach."""
    side = int(rng.choice([-1, 1]))
    short = _stick("short_stick", rng.uniform(0.22, 0.36), _table_pose(rng, side=side, yaw=rng.uniform(-0.4, 0.4)))
    # Wholly beyond the hand (from the sides the hand reaches to about 0.13 m from the groove's
    # line, from the table's ends to about 0.33 m from the middle), and long enough to push.
    length = rng.uniform(0.45, 0.58)
    room = 0.30 - length / 2
    long_pose = [_u(rng, -room, room), _r(side * rng.uniform(0.075, 0.10)), _u(rng, -0.04, 0.04)]
    long_ = _stick("long_stick", length, long_pose)
    return {"objects": [_ball(_out_of_reach_at(rng)), short, long_], "goal": {"type": "grasp", "object": "green_ball"}}


def draw_magnetic_sticks(rng) -> dict:
    """Two short red sticks within reach on one side; joined they are long enough. In a third of
    the draws one of them is not magnetic, and then it looks so: it is white (no play world has
    white sticks, so no memory's rule says white sticks join). A plain stick that looked like a
    magnetic one could not be told apart before trying: the imagination would rightly plan the
    join, and "impossible with 0 actions" would ask it to know what it cannot perceive."""
    side = int(rng.choice([-1, 1]))
    la, lb = rng.uniform(0.2, 0.36), rng.uniform(0.2, 0.36)
    y = side * rng.uniform(0.25, 0.5)
    x0 = rng.uniform(-0.6, 0.6 - la - lb - 0.3)
    gap = rng.uniform(0.1, 0.3)
    plain = rng.random() < 1 / 3
    a = _stick("red_stick_a", la, [x0 + la / 2, y, rng.uniform(-0.2, 0.2)], color="red", magnetic=True)
    b = _stick(
        "white_stick_b" if plain else "red_stick_b",
        lb,
        [x0 + la + gap + lb / 2, y + rng.uniform(-0.05, 0.05), rng.uniform(-0.2, 0.2)],
        "white" if plain else "red",
        not plain,
    )
    return {"objects": [_ball(_out_of_reach_at(rng)), a, b], "goal": {"type": "grasp", "object": "green_ball"}}


@dataclass(frozen=True)
class Family:
    """A family of scenarios: its name and how to draw one."""

    name: str
    draw: Callable  # rng -> the scenario's traps, objects and goal (a partial dict); the robot is drawn apart


FAMILIES: dict[str, Family] = {
    f.name: f
    for f in (
        Family("groove_ball", draw_groove_ball),
        Family("two_traps", draw_two_traps),
        Family("no_long_stick", draw_no_long_stick),
        Family("outside_walls", draw_outside_walls),
        Family("floor_reach", draw_floor_reach),
        Family("floor_fetch", draw_floor_fetch),
        Family("floor_stack", draw_floor_stack),
        Family("two_sticks", draw_two_sticks),
        Family("magnetic_sticks", draw_magnetic_sticks),
    )
}


@dataclass(frozen=True)
class Generated:
    family: str
    index: int
    data: dict  # the scenario, as scenario_from_dict takes it
    expected: Expected
    tries: int


def family_rng(family: str, seed: int, index: int) -> np.random.Generator:
    """The generator of one scenario: the same (family, seed, index) gives the same scenario,
    whichever other families are drawn with it."""
    return np.random.default_rng([int(seed), zlib.crc32(family.encode()), int(index)])


def generate(family: str, rng: np.random.Generator, index: int = 0, truth: Truth | None = None) -> Generated:
    """Draw one scenario of ``family`` and its expected outcome; redraw (at most MAX_TRIES) on an
    invalid scenario or an ambiguous truth."""
    if family not in FAMILIES:
        raise KeyError(f"unknown scenario family {family!r} (families: {', '.join(FAMILIES)})")
    fam = FAMILIES[family]
    truth = truth or Truth()
    name = f"{family}_{index:03d}"
    last = ""
    for tries in range(1, MAX_TRIES + 1):
        data = {"name": name, "description": f"generated scenario {index} of the {family} family", "seed": 0}
        data.update(fam.draw(rng))
        data["robot"] = _robot(rng)
        data["seed"] = int(rng.integers(0, 2**31 - 1))
        data = {k: data[k] for k in ("name", "description", "seed", "traps", "objects", "robot", "goal") if k in data}
        try:
            scenario = scenario_from_dict(data, source=name)
            expected = truth.goal(scenario)
        except (ScenarioError, Redraw) as exc:
            last = str(exc)
            continue
        return Generated(family, index, data, expected, tries)
    raise GenerationError(f"{family}: no valid, unambiguous scenario in {MAX_TRIES} draws (last: {last})")


def scenario_yaml(data: dict) -> str:
    return yaml.safe_dump(data, sort_keys=False, default_flow_style=None, width=120, allow_unicode=True)


def write_families(families, count: int, seed: int, out: str | Path, truth: Truth | None = None) -> dict:
    """Write ``count`` scenarios of each family into ``out`` (``FAMILY_NNN.yaml``) and the manifest
    ``expected.json``; return the manifest. The same arguments give the same bytes."""
    unknown = [f for f in families if f not in FAMILIES]
    if unknown:
        raise KeyError(f"unknown scenario family {', '.join(unknown)} (families: {', '.join(FAMILIES)}, or all)")
    if count < 1:
        raise ValueError(f"count must be at least 1, got {count}")
    if seed < 0:
        raise ValueError(f"seed must be >= 0, got {seed}")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    truth = truth or Truth()
    entries = []
    for family in families:
        for i in range(count):
            g = generate(family, family_rng(family, seed, i), index=i, truth=truth)
            path = out / f"{g.data['name']}.yaml"
            path.write_text(scenario_yaml(g.data), encoding="utf-8")
            entries.append(
                {
                    "file": path.name,
                    "family": family,
                    "seed": seed,
                    "index": i,
                    "expected": g.expected.outcome,
                    "why": g.expected.why,
                }
            )
    manifest = {"generator": "gnosys_drake.generate", "seed": seed, "count": count, "scenarios": entries}
    (out / MANIFEST).write_text(json.dumps(manifest, indent=2, ensure_ascii=False) + "\n", encoding="utf-8")
    return manifest


MANIFEST = "expected.json"


def read_manifest(folder: str | Path) -> dict:
    """The manifest written by :func:`write_families`: {file name: entry}."""
    data = json.loads((Path(folder) / MANIFEST).read_text(encoding="utf-8"))
    return {e["file"]: e for e in data["scenarios"]}
