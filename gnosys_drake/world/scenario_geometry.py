"""A scenario's geometry: the robot's fixed dimensions, footprints and their overlaps, and the
whole-scenario checks (geometry and references between fields) that raise :class:`ScenarioError`.

The lowest of the scenario's modules: :mod:`.scenario_schema` (the dataclasses, whose ``with_*``
validate through these checks) and :mod:`.scenario_reader` build on it."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .scenario_schema import ObjectSpec, Scenario, Table

# The robot's fixed dimensions (../shared/reference/katana.md: a common research platform).
BASE_LENGTH = 0.51
BASE_WIDTH = 0.50
BASE_HEIGHT = 0.28
BASE_CLEARANCE = 0.01
# Where the arm's base frame sits on the chassis, in the base frame (x forward).
ARM_MOUNT_XYZ = (0.12, 0.0, BASE_CLEARANCE + BASE_HEIGHT)


class ScenarioError(ValueError):
    """A scenario file that cannot be used; the message names the field and the problem."""


# --------------------------------------------------------------------------------------------
# Whole-scenario checks: geometry and references between fields


def _footprint_corners(x, y, yaw, hx, hy):
    c, s = math.cos(yaw), math.sin(yaw)
    return [(x + c * dx - s * dy, y + s * dx + c * dy) for dx, dy in ((hx, hy), (-hx, hy), (-hx, -hy), (hx, -hy))]


def _rect_overlap(corners_a, corners_b) -> bool:
    """Separating-axis test of two convex quadrilaterals given by their corners."""
    for poly in (corners_a, corners_b):
        for i in range(4):
            (x0, y0), (x1, y1) = poly[i], poly[(i + 1) % 4]
            nx, ny = y0 - y1, x1 - x0
            pa = [nx * px + ny * py for px, py in corners_a]
            pb = [nx * px + ny * py for px, py in corners_b]
            if max(pa) < min(pb) or max(pb) < min(pa):
                return False
    return True


def table_corners(table: Table, margin: float = 0.0):
    hx, hy = table.half_extents()
    return _footprint_corners(table.center[0], table.center[1], 0.0, hx + margin, hy + margin)


def _check_scenario(s: Scenario) -> None:
    where = s.source
    half = 0.5 * s.playground.size - s.playground.wall_thickness
    hx, hy = s.table.half_extents()
    tx, ty = s.table.center
    if abs(tx) + hx > half - 0.6 or abs(ty) + hy > half - 0.6:
        raise ScenarioError(
            f"{where}: table: the table must leave at least 0.6 m for the robot between it and every wall"
        )
    _check_traps(s, where)
    _check_obstacles(s, where)
    names = set()
    for i, spec in enumerate(s.objects):
        at = f"{where}.objects[{i}]"
        if spec.name in names:
            raise ScenarioError(f"{at}.name: duplicate object name {spec.name!r}")
        names.add(spec.name)
        _check_placement(s, spec, f"{at} ({spec.name})")
    _check_robot(s, where)
    if s.goal is not None:
        g = s.goal
        if g.object not in names:
            raise ScenarioError(
                f"{where}.goal.object: no object named {g.object!r} in objects ({', '.join(sorted(names)) or 'none'})"
            )
        if g.target is not None and g.target not in names:
            raise ScenarioError(f"{where}.goal.target: no object named {g.target!r} in objects")
        if g.target == g.object:
            raise ScenarioError(f"{where}.goal.target: cannot stack {g.object!r} on itself")


def _check_traps(s: Scenario, where: str) -> None:
    groove = s.table.groove_length
    spans = []
    for i, trap in enumerate(s.traps):
        half = 0.5 * trap.length / groove
        if trap.at - half < 0.0 or trap.at + half > 1.0:
            raise ScenarioError(
                f"{where}.traps[{i}].at: the trap ({trap.length:g} m long) must lie inside the groove (0…1), got "
                f"{trap.at:g}"
            )
        spans.append((trap.at - half, trap.at + half, i))
    spans.sort()
    for (a0, a1, i), (b0, b1, j) in zip(spans, spans[1:]):
        if b0 < a1:
            raise ScenarioError(f"{where}.traps[{j}].at: overlaps traps[{i}]")


def _check_obstacles(s: Scenario, where: str) -> None:
    half = 0.5 * s.playground.size - s.playground.wall_thickness
    names = {spec.name for spec in s.objects}
    for i, ob in enumerate(s.obstacles):
        at = f"{where}.obstacles[{i}] ({ob.name})"
        corners = ob.corners()
        if any(abs(cx) > half or abs(cy) > half for cx, cy in corners):
            raise ScenarioError(
                f"{at}.center: the box must lie inside the walls (their inner faces are at ±{half:g} m)"
            )
        if _rect_overlap(corners, table_corners(s.table)):
            raise ScenarioError(f"{at}.center: the box overlaps the table")
        if ob.name in names:
            raise ScenarioError(f"{at}.name: duplicate name {ob.name!r} (objects and obstacles share names)")
        names.add(ob.name)
        for spec in s.objects:
            if spec.place == "floor":
                hx, hy = spec.footprint_half_extents()
                if _rect_overlap(corners, _footprint_corners(*spec.pose, hx, hy)):
                    raise ScenarioError(f"{at}.center: the box overlaps the object {spec.name!r}")


def _check_placement(s: Scenario, spec: ObjectSpec, at: str) -> None:
    half = 0.5 * s.playground.size - s.playground.wall_thickness
    x, y, yaw = spec.pose
    hx, hy = spec.footprint_half_extents()
    corners = _footprint_corners(x, y, yaw, hx, hy)
    outer = 0.5 * s.playground.size
    inside = all(abs(cx) < half and abs(cy) < half for cx, cy in corners)
    beyond = all(max(abs(cx), abs(cy)) > outer for cx, cy in corners)
    if not inside and not (beyond and spec.place == "floor"):
        # An object may lie on the floor beyond the enclosure (a goal the robot cannot get
        # to, which the planner must recognise), but never inside a wall.
        raise ScenarioError(f"{at}.pose: in the playground's wall (the walls' inner faces are at ±{half:g} m)")
    if max(abs(x), abs(y)) > 10.0:
        raise ScenarioError(f"{at}.pose: more than 10 m from the playground's centre")
    table = s.table
    if spec.place == "floor":
        if _rect_overlap(corners, table_corners(table, margin=0.005)):
            raise ScenarioError(
                f"{at}.pose: the object is inside the table (place it on the floor clear of the table, or use place: "
                "table)"
            )
    elif spec.place == "table":
        thx, thy = table.half_extents()
        if any(abs(cx - table.center[0]) > thx or abs(cy - table.center[1]) > thy for cx, cy in corners):
            raise ScenarioError(f"{at}.pose: not on the table top (it overhangs the table's edge)")
        gx0, gx1 = table.groove_x_range
        gw = 0.5 * table.groove_width + 0.005
        groove = [
            (gx1, table.center[1] + gw),
            (gx0, table.center[1] + gw),
            (gx0, table.center[1] - gw),
            (gx1, table.center[1] - gw),
        ]
        if _rect_overlap(corners, groove):
            raise ScenarioError(
                f"{at}.pose: lies over the groove (objects on the table must be clear of it; balls go in it with "
                "place: groove)"
            )
    else:  # groove
        if 2.0 * spec.radius >= table.groove_width:
            raise ScenarioError(
                f"{at}.radius: a ball of radius {spec.radius:g} m does not fit the {table.groove_width:g} m groove"
            )
        frac = table.groove_fraction(x)
        margin = (spec.radius + 0.002) / table.groove_length
        if frac < margin or frac > 1.0 - margin:
            raise ScenarioError(f"{at}.at: the ball must lie inside the groove, clear of its ends")
        for i, trap in enumerate(s.traps):
            half_t = 0.5 * trap.length / table.groove_length
            if abs(frac - trap.at) < half_t:
                raise ScenarioError(f"{at}.at: the ball starts over traps[{i}] (it would fall in at once)")
    for other in s.objects:
        if other.name == spec.name or other.place != spec.place:
            continue
        ox, oy, oyaw = other.pose
        ohx, ohy = other.footprint_half_extents()
        if spec.place != "groove" and _rect_overlap(
            corners, _footprint_corners(ox, oy, oyaw, ohx + 0.002, ohy + 0.002)
        ):
            raise ScenarioError(f"{at}.pose: overlaps the object {other.name!r}")
        if spec.place == "groove" and abs(ox - x) < spec.radius + other.radius + 0.002:
            raise ScenarioError(f"{at}.at: overlaps the ball {other.name!r} in the groove")


def _check_robot(s: Scenario, where: str) -> None:
    x, y, theta = s.robot.pose
    corners = _footprint_corners(x, y, theta, 0.5 * BASE_LENGTH, 0.5 * BASE_WIDTH)
    half = 0.5 * s.playground.size - s.playground.wall_thickness
    if any(abs(cx) > half for cx, _ in corners) or any(abs(cy) > half for _, cy in corners):
        raise ScenarioError(f"{where}.robot.pose: the base is outside the playground or in a wall")
    if _rect_overlap(corners, table_corners(s.table, margin=0.01)):
        raise ScenarioError(f"{where}.robot.pose: the base overlaps the table")
    for ob in s.obstacles:
        if _rect_overlap(corners, ob.corners()):
            raise ScenarioError(f"{where}.robot.pose: the base overlaps the obstacle {ob.name!r}")
    for spec in s.objects:
        if spec.place == "floor":
            ox, oy, oyaw = spec.pose
            hx, hy = spec.footprint_half_extents()
            if _rect_overlap(corners, _footprint_corners(ox, oy, oyaw, hx, hy)):
                raise ScenarioError(f"{where}.robot.pose: the base stands on the object {spec.name!r}")
