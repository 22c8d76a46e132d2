"""A scenario's schema: the frozen dataclasses one experiment is made of (playground, table, traps,
objects, obstacles, robot start, goal, physics, perception) and the vocabularies their fields take."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

from .physics import Physics
from .scenario_geometry import (
    BASE_HEIGHT,
    BASE_LENGTH,
    BASE_WIDTH,
    _check_obstacles,
    _check_placement,
    _check_robot,
    _check_traps,
    _footprint_corners,
)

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
