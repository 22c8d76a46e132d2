"""The example scenarios shipped with the package: the chapter's set-ups (``scenarios/``).

In a source checkout (editable install) they are ``<repo>/scenarios/*.yaml``; in a wheel, the
data package ``gnosys_drake.scenarios``. Either way ``gnosys-drake solve push_move_reach`` finds
them by name, as :func:`find_scenario` does for every command that takes a scenario.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

from .scenario import ScenarioError

_PACKAGE = Path(__file__).resolve().parent.parent


@lru_cache(maxsize=1)
def examples_dir() -> Path:
    """The folder that holds the example scenario files."""
    for folder in (_PACKAGE.parent / "scenarios", _PACKAGE / "scenarios"):
        if any(folder.glob("*.yaml")):
            return folder
    raise FileNotFoundError(
        f"gnosys_drake's example scenarios not found (looked in {_PACKAGE.parent / 'scenarios'} "
        f"and {_PACKAGE / 'scenarios'}); reinstall the package"
    )


def example_names() -> list[str]:
    """The examples' names (file stems), sorted."""
    return sorted(p.stem for p in examples_dir().glob("*.yaml"))


def scenario_path(name: str) -> Path:
    """A shipped example, by file name (``push_move_reach.yaml``) or name (``push_move_reach``)."""
    path = examples_dir() / (name if name.endswith(".yaml") else f"{name}.yaml")
    if not path.is_file():
        raise ScenarioError(f"{name}: no such example scenario (examples: {', '.join(example_names())})")
    return path


def find_scenario(argument: str | Path) -> Path:
    """A scenario file: ``argument`` itself when it names a file, else the example of that name."""
    path = Path(argument)
    if path.is_file():
        return path
    if path.parent == Path(".") and path.suffix in ("", ".yaml"):
        try:
            return scenario_path(path.name)
        except ScenarioError:
            pass
    raise ScenarioError(
        f"{argument}: no such scenario file, nor an example scenario of that name "
        f"(examples: {', '.join(example_names())})"
    )


def dressed_as(spec, wanted) -> object:
    """``spec`` (an ObjectSpec) changed to show the ``wanted`` features (``key=value`` as the
    robot's perception names them, robot/perceived.py: ``color=green``, ``length=0.30``): the
    experimenter's way to lay out objects that look like those a memory's play found join (its
    rule). ``shape`` cannot change; only the look (colour, length, thickness) is set."""
    from dataclasses import replace

    changes = {}
    for feature in wanted:
        key, value = feature.split("=", 1)
        if key == "color":
            changes["color"] = value
        elif key in ("length", "thickness") and spec.type == "stick":
            changes[key] = float(value)
        elif key == "shape" and value != spec.type:
            raise ValueError(f"the {spec.name} is a {spec.type}; it cannot be dressed as a {value}")
    return replace(spec, **changes)


def sticks_dressed_as(scenario, wanted):
    """``scenario`` with every stick :func:`dressed_as` ``wanted`` (validated as any change)."""
    return scenario.with_objects([dressed_as(o, wanted) if o.type == "stick" else o for o in scenario.objects])
