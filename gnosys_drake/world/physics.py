"""A scenario's ``physics:`` section: Drake's own configuration structs for the physical world.

The section has two optional parts, each a mapping of the fields of a Drake config struct:

- ``plant``: :class:`pydrake.multibody.plant.MultibodyPlantConfig` (time step, contact model,
  discrete contact approximation, penetration allowance, …), applied by
  ``AddMultibodyPlant(config, builder)`` (which calls ``ApplyMultibodyPlantConfig``);
- ``simulator``: :class:`pydrake.systems.analysis.SimulatorConfig` (integration scheme,
  accuracy, target real-time rate, …), applied with ``ApplySimulatorConfig`` to the simulator
  of every physical-world diagram.

Fields left out keep this project's defaults: :data:`DEFAULT_PLANT` (a 2 ms discrete plant, point
contact, SAP; docs/decisions.md, "Contact and time step") over ``MultibodyPlantConfig()``, and
``SimulatorConfig()`` (what a plain ``Simulator`` does). The mental world is kinematic and takes
none of these: it is the robot's imagination, not a physics engine.

The values are checked here, with one message naming the field, so that a bad setting fails
when the scenario is read rather than deep inside Drake when the world is built. Drake is
imported only when a physics section is read or a config is made, so reading a scenario stays
light.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable

# This project's plant settings where they differ from MultibodyPlantConfig().
DEFAULT_PLANT = {
    "time_step": 0.002,
    "contact_model": "point",
    "discrete_contact_approximation": "sap",
    "sap_near_rigid_threshold": 0.3,
}

# Text fields with a closed set of values (Drake's own names). The grasp and the magnets are
# SAP constraints, which no other discrete approximation supports.
_PLANT_CHOICES = {
    "contact_model": ("point", "hydroelastic", "hydroelastic_with_fallback"),
    "discrete_contact_approximation": ("sap",),
    "contact_surface_representation": ("polygon", "triangle"),
}
# Number fields that must be positive (a continuous plant, time_step 0, cannot run the PD
# servos the drivers command, nor the SAP constraints).
_POSITIVE = {"time_step", "penetration_allowance", "stiction_tolerance", "max_step_size", "accuracy"}
_NON_NEGATIVE = {"sap_near_rigid_threshold", "start_time", "target_realtime_rate"}

Fail = Callable[[str, str], None]


def _fields(config_type) -> dict[str, type]:
    return {f.name: f.type for f in config_type.__fields__}


def _check(part: str, config_type, data: dict, fail: Fail, choices: dict) -> tuple[tuple[str, Any], ...]:
    """The (field, value) pairs of ``data``, checked against ``config_type``'s fields."""
    fields = _fields(config_type)
    items = []
    for key, value in data.items():
        at = f"{part}.{key}"
        kind = fields.get(key)
        if kind is None:
            fail(at, f"unknown field (known fields: {', '.join(sorted(fields))})")
        if kind is bool:
            if not isinstance(value, bool):
                fail(at, f"must be true or false, got {value!r}")
        elif kind is float:
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                fail(at, f"must be a number, got {value!r}")
            value = float(value)
            if key in _POSITIVE and value <= 0.0:
                fail(at, f"must be positive, got {value:g}")
            if key in _NON_NEGATIVE and value < 0.0:
                fail(at, f"must be at least 0, got {value:g}")
        elif kind is str:
            allowed = choices.get(key)
            if allowed is not None and value not in allowed:
                fail(at, f"must be one of {', '.join(allowed)}, got {value!r}")
            if not isinstance(value, str):
                fail(at, f"must be a text value, got {value!r}")
        items.append((key, value))
    return tuple(items)


@dataclass(frozen=True)
class Physics:
    """The physical world's settings: overrides of Drake's config structs, as (field, value)."""

    plant: tuple[tuple[str, Any], ...] = ()
    simulator: tuple[tuple[str, Any], ...] = ()

    @classmethod
    def from_mapping(cls, data: dict, fail: Fail) -> "Physics":
        """Read a ``physics:`` mapping; ``fail(field, problem)`` raises the scenario's error."""
        for key in data:
            if key not in ("plant", "simulator"):
                fail(str(key), "unknown field (known fields: plant, simulator)")
        from pydrake.multibody.plant import MultibodyPlantConfig
        from pydrake.systems.analysis import GetIntegrationSchemes, SimulatorConfig

        parts = {}
        for part, config_type, choices in (
            ("plant", MultibodyPlantConfig, _PLANT_CHOICES),
            ("simulator", SimulatorConfig, {"integration_scheme": tuple(GetIntegrationSchemes())}),
        ):
            value = data.get(part)
            if value is None:
                parts[part] = ()
            elif not isinstance(value, dict):
                fail(part, f"must be a mapping of fields, got {type(value).__name__}")
            else:
                parts[part] = _check(part, config_type, value, fail, choices)
        return cls(**parts)

    def plant_config(self):
        """``MultibodyPlantConfig()`` with :data:`DEFAULT_PLANT`, then the scenario's fields."""
        from pydrake.multibody.plant import MultibodyPlantConfig

        return MultibodyPlantConfig(**{**DEFAULT_PLANT, **dict(self.plant)})

    def simulator_config(self):
        """``SimulatorConfig()`` with the scenario's fields."""
        from pydrake.systems.analysis import SimulatorConfig

        return SimulatorConfig(**dict(self.simulator))
