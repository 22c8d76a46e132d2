"""Scenario files: one experiment in the playground, as YAML.

A scenario names the playground and table sizes, the groove and its traps, the objects and
where they lie (floor, table top or groove), the robot's start pose and the goal. The format
is documented in ``docs/scenario-format.md``; :func:`load_scenario` validates a file and raises
:class:`ScenarioError` with one line that names the field and the problem.

Positions along the groove are given, like the chapter's 0…300 scale, as a fraction ``at`` in
0…1 from the groove's −x end to its +x end, or as a world ``x`` in metres.

Three modules, one job each, and this one re-exports their names: :mod:`.scenario_schema` (the
dataclasses and the vocabularies of their fields), :mod:`.scenario_reader` (YAML and mappings to a
validated scenario, the field-naming errors) and :mod:`.scenario_geometry` (the robot's fixed
dimensions, footprints, and the whole-scenario geometric checks).
"""

from __future__ import annotations

from .scenario_geometry import (
    ARM_MOUNT_XYZ,
    BASE_CLEARANCE,
    BASE_HEIGHT,
    BASE_LENGTH,
    BASE_WIDTH,
    ScenarioError,
    _check_obstacles,
    _check_placement,
    _check_robot,
    _check_scenario,
    _check_traps,
    _footprint_corners,
    _rect_overlap,
    table_corners,
)
from .scenario_reader import (
    _TOP_FIELDS,
    _goal,
    _object,
    _obstacle,
    _perception,
    _playground,
    _Reader,
    _robot,
    _table,
    _trap,
    load_scenario,
    parse_scenario,
    scenario_from_dict,
)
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

__all__ = [
    "BASE_LENGTH",
    "BASE_WIDTH",
    "BASE_HEIGHT",
    "BASE_CLEARANCE",
    "ARM_MOUNT_XYZ",
    "OBJECT_TYPES",
    "PLACES",
    "GOAL_TYPES",
    "COLORS",
    "ScenarioError",
    "Playground",
    "Table",
    "Trap",
    "ObjectSpec",
    "RobotStart",
    "Goal",
    "Obstacle",
    "Perception",
    "Scenario",
    "load_scenario",
    "parse_scenario",
    "_TOP_FIELDS",
    "scenario_from_dict",
    "_Reader",
    "_playground",
    "_table",
    "_trap",
    "_object",
    "_obstacle",
    "_perception",
    "_robot",
    "_goal",
    "_footprint_corners",
    "_rect_overlap",
    "table_corners",
    "_check_scenario",
    "_check_traps",
    "_check_obstacles",
    "_check_placement",
    "_check_robot",
]
