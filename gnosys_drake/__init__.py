"""gnosys_drake: the GNOSYS cognitive robot (Mohan, Morasso, Metta, Kasderidis, 2011) on Drake.

Layers (one folder each): ``world`` (scenario, models, physical and mental worlds),
``pmp`` (Passive Motion Paradigm), ``sms`` (sensorimotor spaces and value fields),
``skills`` (reach, move, push bound to the robot), ``robot`` (memory store, perception, the Mind
diagram), ``learning`` (developmental phases), ``mind`` (imagination, executive, solve), ``viz``
(Meshcat and figures); docs/architecture.md, "The layers".

The public API, in the order a script uses it::

    from gnosys_drake import learn_memory, load_scenario, solve, Memory, build_diagram

    memory = learn_memory("small", seed=0)            # or Memory.load("out/memory")
    report = solve(load_scenario("scenarios/push_move_reach.yaml"), memory)
    gd = build_diagram(load_scenario(...), "mental")  # the one diagram, on either world

The names are imported on first use, so ``import gnosys_drake`` does not load Drake.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

__version__ = "0.1.0"

__all__ = ["build_diagram", "load_scenario", "Memory", "learn_memory", "solve"]

_WHERE = {
    "build_diagram": "gnosys_drake.diagram",
    "load_scenario": "gnosys_drake.world.scenario",
    "Memory": "gnosys_drake.robot.memory",
    "learn_memory": "gnosys_drake.learning.phases",
    "solve": "gnosys_drake.mind.solve",
}

if TYPE_CHECKING:
    from .diagram import build_diagram
    from .learning.phases import learn_memory
    from .mind.solve import solve
    from .robot.memory import Memory
    from .world.scenario import load_scenario


def __getattr__(name: str):
    if name in _WHERE:
        import importlib

        value = getattr(importlib.import_module(_WHERE[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'gnosys_drake' has no attribute {name!r}")


def __dir__():
    return sorted(list(globals()) + __all__)
