"""Scenario files: one experiment in the playground, as YAML.

A scenario names the playground and table sizes, the groove and its traps, the objects and
where they lie (floor, table top or groove), the robot's start pose and the goal. The format
is documented in ``docs/scenario-format.md``; :func:`load_scenario` validates a file and raises
:class:`ScenarioError` with one line that names the field and the problem.

Positions along the groove are given, like the chapter's 0…300 scale, as a fraction ``at`` in
0…1 from the groove's −x end to its +x end, or as a world ``x`` in metres.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import yaml

from .physics import Physics

# The robot's fixed dimensions (../shared/reference/katana.md: a common research platform).
BASE_LENGTH = 0.51
BASE_WIDTH = 0.50
BASE_HEIGHT = 0.28
BASE_CLEARANCE = 0.01
# Where the arm's base frame sits on the chassis, in the base frame (x forward).
ARM_MOUNT_XYZ = (0.12, 0.0, BASE_CLEARANCE + BASE_HEIGHT)

OBJECT_TYPES = ("ball", "stick", "cylinder")
PLACES = ("floor", "table", "groove")
GOAL_TYPES = ("reach", "grasp", "push", "fetch", "stack")
COLORS = {
    "green": (0.1, 0.75, 0.2, 1.0),
    "red": (0.85, 0.1, 0.1, 1.0),
    "blue": (0.15, 0.3, 0.9, 1.0),
    "yellow": (0.95, 0.85, 0.1, 1.0),
    "orange": (0.95, 0.5, 0.05, 1.0),
    "purple": (0.55, 0.2, 0.75, 1.0),
    "white": (0.92, 0.92, 0.92, 1.0),
    "black": (0.1, 0.1, 0.1, 1.0),
    "brown": (0.55, 0.35, 0.15, 1.0),
}


class ScenarioError(ValueError):
    """A scenario file that cannot be used; the message names the field and the problem."""


@dataclass(frozen=True)
class Playground:
    size: float = 3.0  # square enclosure, centred on the world origin
    wall_height: float = 0.30
    wall_thickness: float = 0.05


@dataclass(frozen=True)
class Table:
    center: tuple[float, float] = (0.0, 0.0)
    length: float = 1.6  # along x, the groove's direction
    width: float = 1.2  # along y
    height: float = 0.40  # top surface
    groove_width: float = 0.06
    groove_depth: float = 0.04
    end_wall: float = 0.02  # the lips that close the groove at both ends
    trap_depth: float = 0.12  # how far below the groove floor a trap's pit goes

    @property
    def groove_length(self) -> float:
        return self.length - 2.0 * self.end_wall

    @property
    def groove_x_range(self) -> tuple[float, float]:
        half = 0.5 * self.groove_length
        return self.center[0] - half, self.center[0] + half

    @property
    def groove_floor_z(self) -> float:
        return self.height - self.groove_depth

    def groove_x(self, at: float) -> float:
        """World x of a groove fraction (0 at the −x end, 1 at the +x end)."""
        x0, x1 = self.groove_x_range
        return x0 + at * (x1 - x0)

    def groove_fraction(self, x: float) -> float:
        x0, x1 = self.groove_x_range
        return (x - x0) / (x1 - x0)

    def half_extents(self) -> tuple[float, float]:
        return 0.5 * self.length, 0.5 * self.width


@dataclass(frozen=True)
class Trap:
    at: float  # groove fraction of the hole's centre
    length: float = 0.10  # along the groove


@dataclass(frozen=True)
class ObjectSpec:
    name: str
    type: str  # ball | stick | cylinder
    place: str  # floor | table | groove
    pose: tuple[float, float, float]  # x, y, yaw (world); for the groove, y is the groove's
    color: str = "green"
    radius: float = 0.025  # ball, cylinder
    height: float = 0.08  # cylinder
    length: float = 0.70  # stick
    thickness: float = 0.02  # stick's square cross-section
    magnetic: bool = False  # stick
    mass: float = 0.05

    @property
    def rgba(self) -> tuple[float, float, float, float]:
        return COLORS[self.color]

    def footprint_half_extents(self) -> tuple[float, float]:
        """Half extents of the object's footprint in its own (yawed) frame."""
        if self.type == "stick":
            return 0.5 * self.length, 0.5 * self.thickness
        return self.radius, self.radius

    def rest_height(self) -> float:
        """Height of the object's centre above its supporting surface."""
        if self.type == "ball":
            return self.radius
        if self.type == "cylinder":
            return 0.5 * self.height
        return 0.5 * self.thickness


@dataclass(frozen=True)
class RobotStart:
    pose: tuple[float, float, float] = (-1.0, -1.0, 0.0)  # x, y, θ of the base
    base_size: tuple[float, float, float] = (BASE_LENGTH, BASE_WIDTH, BASE_HEIGHT)


@dataclass(frozen=True)
class Goal:
    type: str
    object: str
    target: str | None = None  # stack: the object to stack on
    place: tuple[float, float] | None = None  # fetch: where to bring the object (x, y)


@dataclass(frozen=True)
class Obstacle:
    """A static box on the floor that the base must go round (e.g. a world change)."""

    name: str
    center: tuple[float, float]  # x, y of the box's centre on the floor
    size: tuple[float, float, float]  # length along its x, width along its y, height
    yaw: float = 0.0
    color: str = "brown"

    @property
    def rgba(self) -> tuple[float, float, float, float]:
        return COLORS[self.color]

    def corners(self):
        return _footprint_corners(self.center[0], self.center[1], self.yaw, 0.5 * self.size[0], 0.5 * self.size[1])


@dataclass(frozen=True)
class Perception:
    """The physical world's camera (world/perception.py): how noisy what it reports is.

    Every frame, each object's position gets independent Gaussian noise of ``position_sigma``
    (m) on each world axis and its orientation a rotation by a Gaussian rotation vector of
    ``orientation_sigma`` (rad) on each axis; each trap's position along the groove gets
    ``position_sigma``. ``rate`` frames per second. 0 noise is allowed (experiments)."""

    position_sigma: float = 0.003
    orientation_sigma: float = math.radians(1.0)
    rate: float = 25.0


@dataclass(frozen=True)
class Scenario:
    name: str
    description: str = ""
    playground: Playground = field(default_factory=Playground)
    table: Table = field(default_factory=Table)
    traps: tuple[Trap, ...] = ()
    objects: tuple[ObjectSpec, ...] = ()
    robot: RobotStart = field(default_factory=RobotStart)
    goal: Goal | None = None
    seed: int = 0
    source: str = "<memory>"
    obstacles: tuple[Obstacle, ...] = ()
    physics: Physics = field(default_factory=Physics)
    perception: Perception = field(default_factory=Perception)

    def object(self, name: str) -> ObjectSpec:
        for spec in self.objects:
            if spec.name == name:
                return spec
        raise KeyError(name)

    def object_names(self) -> list[str]:
        return [spec.name for spec in self.objects]

    def trap_x(self) -> list[float]:
        return [self.table.groove_x(t.at) for t in self.traps]

    def with_traps(self, traps) -> "Scenario":
        """The same scenario with other traps (validated), e.g. to move a trap."""
        new = replace(self, traps=tuple(traps))
        _check_traps(new, new.source)
        return new

    def with_obstacles(self, obstacles) -> "Scenario":
        """The same scenario with other static obstacles (validated): a changed world."""
        new = replace(self, obstacles=tuple(obstacles))
        _check_obstacles(new, new.source)
        _check_robot(new, new.source)
        return new

    def with_objects(self, objects) -> "Scenario":
        new = replace(self, objects=tuple(objects))
        for i, spec in enumerate(new.objects):
            _check_placement(new, spec, f"{new.source}: objects[{i}] ({spec.name})")
        return new


# --------------------------------------------------------------------------------------------
# Loading and validation


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario YAML file."""
    path = Path(path)
    where = str(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ScenarioError(f"{where}: no such scenario file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ScenarioError(f"{where}: cannot read the file ({exc.__class__.__name__})") from None
    return parse_scenario(text, source=where)


def parse_scenario(text: str, source: str = "<string>") -> Scenario:
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        at = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        problem = getattr(exc, "problem", None) or "invalid YAML"
        raise ScenarioError(f"{source}: YAML syntax error{at}: {problem}") from None
    return scenario_from_dict(data, source=source)


_TOP_FIELDS = {
    "name",
    "description",
    "playground",
    "table",
    "traps",
    "objects",
    "obstacles",
    "robot",
    "goal",
    "seed",
    "physics",
    "perception",
}


def scenario_from_dict(data: Any, source: str = "<dict>") -> Scenario:
    if not isinstance(data, dict):
        raise ScenarioError(f"{source}: the file must be a mapping of fields (name, table, objects, …)")
    r = _Reader(data, source)
    r.only(_TOP_FIELDS)
    name = r.string("name", required=True)
    description = r.string("description", default="")
    seed = r.integer("seed", default=0, minimum=0)
    playground = _playground(r.section("playground"))
    table = _table(r.section("table"))
    traps = tuple(_trap(t) for t in r.items("traps"))
    objects = tuple(_object(o, table) for o in r.items("objects"))
    obstacles = tuple(_obstacle(o) for o in r.items("obstacles"))
    robot = _robot(r.section("robot"))
    goal_reader = r.section("goal", required=False)
    goal = _goal(goal_reader) if goal_reader is not None else None
    physics_reader = r.section("physics")
    physics = Physics() if physics_reader is None else Physics.from_mapping(physics_reader.data, physics_reader.fail)
    perception = _perception(r.section("perception"), physics)
    scenario = Scenario(
        name=name,
        description=description,
        playground=playground,
        table=table,
        traps=traps,
        objects=objects,
        robot=robot,
        goal=goal,
        seed=seed,
        source=source,
        obstacles=obstacles,
        physics=physics,
        perception=perception,
    )
    _check_scenario(scenario)
    return scenario


class _Reader:
    """Typed access to one mapping of the file, with the path of each field for errors."""

    def __init__(self, data: dict, where: str):
        self.data = data
        self.where = where

    def fail(self, key: str | None, problem: str):
        at = f"{self.where}.{key}" if key else self.where
        raise ScenarioError(f"{at}: {problem}")

    def only(self, allowed: set[str]):
        for key in self.data:
            if key not in allowed:
                known = ", ".join(sorted(allowed))
                self.fail(str(key), f"unknown field (known fields: {known})")

    def has(self, key: str) -> bool:
        return key in self.data and self.data[key] is not None

    def number(self, key, default=None, required=False, minimum=None, maximum=None, positive=False):
        if not self.has(key):
            if required:
                self.fail(key, "missing (a number is required)")
            return default
        value = self.data[key]
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            self.fail(key, f"must be a number, got {value!r}")
        value = float(value)
        if positive and value <= 0.0:
            self.fail(key, f"must be positive, got {value:g}")
        if minimum is not None and value < minimum:
            self.fail(key, f"must be at least {minimum:g}, got {value:g}")
        if maximum is not None and value > maximum:
            self.fail(key, f"must be at most {maximum:g}, got {value:g}")
        return value

    def integer(self, key, default=None, minimum=None):
        if not self.has(key):
            return default
        value = self.data[key]
        if isinstance(value, bool) or not isinstance(value, int):
            self.fail(key, f"must be a whole number, got {value!r}")
        if minimum is not None and value < minimum:
            self.fail(key, f"must be at least {minimum}, got {value}")
        return value

    def string(self, key, default=None, required=False, choices=None):
        if not self.has(key):
            if required:
                self.fail(key, "missing (a text value is required)")
            return default
        value = self.data[key]
        if not isinstance(value, str) or not value.strip():
            self.fail(key, f"must be a non-empty text, got {value!r}")
        if choices is not None and value not in choices:
            self.fail(key, f"must be one of {', '.join(choices)}, got {value!r}")
        return value

    def boolean(self, key, default=False):
        if not self.has(key):
            return default
        value = self.data[key]
        if not isinstance(value, bool):
            self.fail(key, f"must be true or false, got {value!r}")
        return value

    def vector(self, key, n, default=None, required=False, names="numbers"):
        if not self.has(key):
            if required:
                self.fail(key, f"missing (a list of {n} {names} is required)")
            return default
        value = self.data[key]
        if (
            not isinstance(value, (list, tuple))
            or len(value) != n
            or any(isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) for v in value)
        ):
            self.fail(key, f"must be a list of {n} {names}, got {value!r}")
        return tuple(float(v) for v in value)

    def section(self, key, required=False):
        if not self.has(key):
            if required:
                self.fail(key, "missing section")
            return None if not required else None
        value = self.data[key]
        if not isinstance(value, dict):
            self.fail(key, f"must be a mapping of fields, got {type(value).__name__}")
        return _Reader(value, f"{self.where}.{key}")

    def items(self, key):
        if not self.has(key):
            return []
        value = self.data[key]
        if not isinstance(value, list):
            self.fail(key, f"must be a list, got {type(value).__name__}")
        readers = []
        for i, item in enumerate(value):
            if not isinstance(item, dict):
                raise ScenarioError(f"{self.where}.{key}[{i}]: must be a mapping of fields, got {item!r}")
            readers.append(_Reader(item, f"{self.where}.{key}[{i}]"))
        return readers


def _playground(r: _Reader | None) -> Playground:
    if r is None:
        return Playground()
    r.only({"size", "wall_height", "wall_thickness"})
    d = Playground()
    return Playground(
        size=r.number("size", d.size, minimum=2.0, maximum=20.0),
        wall_height=r.number("wall_height", d.wall_height, positive=True, maximum=2.0),
        wall_thickness=r.number("wall_thickness", d.wall_thickness, positive=True, maximum=0.5),
    )


def _table(r: _Reader | None) -> Table:
    if r is None:
        return Table()
    r.only({"center", "length", "width", "height", "groove_width", "groove_depth", "end_wall", "trap_depth"})
    d = Table()
    table = Table(
        center=r.vector("center", 2, d.center),
        length=r.number("length", d.length, minimum=0.4, maximum=5.0),
        width=r.number("width", d.width, minimum=0.3, maximum=5.0),
        height=r.number("height", d.height, minimum=0.2, maximum=0.8),
        groove_width=r.number("groove_width", d.groove_width, minimum=0.02, maximum=0.3),
        groove_depth=r.number("groove_depth", d.groove_depth, minimum=0.01, maximum=0.15),
        end_wall=r.number("end_wall", d.end_wall, minimum=0.005, maximum=0.2),
        trap_depth=r.number("trap_depth", d.trap_depth, minimum=0.03, maximum=0.15),
    )
    if table.groove_width >= table.width - 0.1:
        r.fail("groove_width", f"must leave at least 5 cm of table on each side (width {table.width:g})")
    if table.groove_depth + table.trap_depth > table.height - 0.05:
        r.fail("trap_depth", "groove and trap are deeper than the table is tall")
    return table


def _trap(r: _Reader) -> Trap:
    r.only({"at", "length"})
    return Trap(
        at=r.number("at", required=True, minimum=0.0, maximum=1.0),
        length=r.number("length", 0.10, minimum=0.06, maximum=0.5),
    )


def _object(r: _Reader, table: Table) -> ObjectSpec:
    r.only(
        {"name", "type", "place", "pose", "at", "color", "radius", "height", "length", "thickness", "magnetic", "mass"}
    )
    name = r.string("name", required=True)
    kind = r.string("type", required=True, choices=OBJECT_TYPES)
    place = r.string("place", default="floor", choices=PLACES)
    color = r.string(
        "color", default={"ball": "green", "stick": "blue", "cylinder": "yellow"}[kind], choices=tuple(COLORS)
    )
    defaults = ObjectSpec(name=name, type=kind, place=place, pose=(0.0, 0.0, 0.0))
    radius = r.number("radius", 0.025 if kind == "ball" else 0.03, minimum=0.01, maximum=0.2)
    height = r.number("height", defaults.height, minimum=0.02, maximum=0.5)
    length = r.number("length", defaults.length, minimum=0.1, maximum=2.0)
    thickness = r.number("thickness", defaults.thickness, minimum=0.01, maximum=0.05)
    magnetic = r.boolean("magnetic", False)
    default_mass = {"ball": 0.05, "stick": 0.08, "cylinder": 0.10}[kind]
    mass = r.number("mass", default_mass, positive=True, maximum=0.5)
    if kind != "stick" and r.has("magnetic"):
        r.fail("magnetic", "only sticks can be magnetic")
    if kind != "stick" and (r.has("length") or r.has("thickness")):
        r.fail("length" if r.has("length") else "thickness", f"applies to sticks only, not a {kind}")
    if kind != "cylinder" and r.has("height"):
        r.fail("height", f"applies to cylinders only, not a {kind}")
    if kind == "stick" and r.has("radius"):
        r.fail("radius", "a stick has length and thickness, not radius")
    if place == "groove":
        if r.has("pose"):
            r.fail("pose", "an object in the groove is placed by 'at' (0…1 along the groove), not pose")
        if kind != "ball":
            r.fail("place", f"only balls go in the groove, not a {kind}")
        at = r.number("at", required=True, minimum=0.0, maximum=1.0)
        pose = (table.groove_x(at), table.center[1], 0.0)
    else:
        if r.has("at"):
            r.fail("at", "applies to objects in the groove only (use pose: [x, y, yaw])")
        pose = r.vector("pose", 3, required=True, names="numbers (x, y, yaw)")
    return ObjectSpec(
        name=name,
        type=kind,
        place=place,
        pose=pose,
        color=color,
        radius=radius,
        height=height,
        length=length,
        thickness=thickness,
        magnetic=magnetic,
        mass=mass,
    )


def _obstacle(r: _Reader) -> Obstacle:
    r.only({"name", "center", "size", "yaw", "color"})
    size = r.vector("size", 3, required=True, names="numbers (length, width, height)")
    for k, v in zip(("length", "width", "height"), size):
        if not 0.02 <= v <= 3.0:
            r.fail("size", f"{k} must be 0.02 … 3 m, got {v:g}")
    return Obstacle(
        name=r.string("name", required=True),
        center=r.vector("center", 2, required=True, names="numbers (x, y)"),
        size=size,
        yaw=r.number("yaw", 0.0, minimum=-10.0, maximum=10.0),
        color=r.string("color", default="brown", choices=tuple(COLORS)),
    )


def _perception(r: _Reader | None, physics: Physics) -> Perception:
    """The ``perception:`` section: sigmas in mm and degrees, the frame rate in Hz (at most one
    frame per physics step)."""
    if r is None:
        return Perception()
    r.only({"position_sigma_mm", "orientation_sigma_deg", "rate_hz"})
    d = Perception()
    step = float(dict(physics.plant).get("time_step", 0.002))
    return Perception(
        position_sigma=r.number("position_sigma_mm", default=1000 * d.position_sigma, minimum=0.0, maximum=50.0)
        / 1000.0,
        orientation_sigma=math.radians(
            r.number("orientation_sigma_deg", default=math.degrees(d.orientation_sigma), minimum=0.0, maximum=20.0)
        ),
        rate=r.number("rate_hz", default=d.rate, positive=True, maximum=1.0 / step),
    )


def _robot(r: _Reader | None) -> RobotStart:
    if r is None:
        return RobotStart()
    r.only({"pose"})
    return RobotStart(pose=r.vector("pose", 3, RobotStart().pose, names="numbers (x, y, theta)"))


def _goal(r: _Reader) -> Goal:
    r.only({"type", "object", "target", "place"})
    kind = r.string("type", required=True, choices=GOAL_TYPES)
    obj = r.string("object", required=True)
    target = r.string("target", required=kind == "stack")
    place = r.vector("place", 2, required=kind == "fetch", names="numbers (x, y)")
    if kind != "stack" and target is not None:
        r.fail("target", "applies to stack goals only")
    if kind != "fetch" and place is not None:
        r.fail("place", "applies to fetch goals only")
    return Goal(type=kind, object=obj, target=target, place=place)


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
