"""Reading a scenario: YAML text or a mapping to a validated :class:`~.scenario_schema.Scenario`,
each bad field reported as one :class:`~.scenario_geometry.ScenarioError` line that names it."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import yaml

from .physics import Physics
from .scenario_geometry import ScenarioError, _check_scenario
from .scenario_schema import (
    COLORS,
    GOAL_TYPES,
    OBJECT_TYPES,
    PLACES,
    Goal,
    ObjectSpec,
    Obstacle,
    Perception,
    Playground,
    RobotStart,
    Scenario,
    Table,
    Trap,
)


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
