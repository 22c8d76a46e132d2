"""The one diagram factory: a Mind wired to a World.

``build_diagram(scenario, world="physical")`` and ``build_diagram(scenario, world="mental")``
give the same Mind connected to the same World ports (:mod:`gnosys_drake.world.ports`),
implemented by the physical world (a MultibodyPlant with contact: the true playground) or the
mental world (the same models used for kinematics only, moved by what the robot learnt). This is
the ``MakeHardwareStation(scenario, hardware=...)`` pattern of the ``manipulation`` package.

Build a diagram once and reuse it with fresh contexts (:meth:`GnosysDiagram.reset`): Python
systems are never freed in this Drake version.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator
from pydrake.systems.framework import DiagramBuilder

from .robot.command_source import CommandSource
from .robot.perception_filter import PerceptionFilter
from .viz.meshcat import add_visualizer
from .world.mental import MentalWorld
from .world.physical import PhysicalWorld, StateWriteDuringTask
from .world.ports import INPUTS, OUTPUTS
from .world.scenario import Scenario

# How often (simulated seconds) the world's supervisor applies grasp and magnet events.
SUPERVISE_PERIOD = 0.01


def make_world(scenario: Scenario, world: str = "physical", perception_seed: int | None = None):
    """The world named ``world`` for ``scenario``; the physical one takes the scenario's physics
    and perception (its camera's noise seeded by ``perception_seed``, default the scenario's)."""
    if world == "physical":
        return PhysicalWorld(scenario, perception_seed)
    if world == "mental":
        return MentalWorld(scenario)
    raise ValueError(f"world must be 'physical' or 'mental', got {world!r}")


@dataclass
class GnosysDiagram:
    diagram: object
    world: object
    mind: object
    world_system: object
    meshcat: object = None
    visualizers: list = field(default_factory=list)
    simulator: Simulator = None
    # The plant's state at the end of the last advance while a task runs (begin_task), or None.
    _task_state: np.ndarray = None
    perception: object = None  # the Mind's PerceptionFilter (physical world), or None

    def reset(self):
        """A fresh context at the scenario's initial state (refused while a task runs)."""
        if self._task_state is not None:
            raise StateWriteDuringTask("a fresh context during a task: the world changes only by simulation")
        self.simulator = Simulator(self.diagram)
        if self.world.kind == "physical":
            ApplySimulatorConfig(self.world.scenario.physics.simulator_config(), self.simulator)
        context = self.simulator.get_mutable_context()
        self.world.initialize(self.world_context)
        self.simulator.Initialize()
        return context

    def begin_task(self, what: str) -> None:
        """From now on the physical world's state changes only by simulation: its pose writes
        raise (PhysicalWorld.begin_task), and every advance checks that the plant's state at
        its start is the one the previous advance ended with (a write by any other path)."""
        if self.world.kind != "physical":
            return
        self.world.begin_task(what)
        self._task_state = self._plant_state()

    def end_task(self) -> None:
        if self.world.kind == "physical":
            self.world.end_task()
        self._task_state = None

    def _plant_state(self) -> np.ndarray:
        plant = self.world.plant
        return plant.GetPositionsAndVelocities(self.diagram.GetSubsystemContext(plant, self.context)).copy()

    def _check_untouched(self) -> None:
        if self._task_state is None:
            return
        now = self._plant_state()
        if not np.array_equal(now, self._task_state):
            moved = float(np.max(np.abs(now - self._task_state)))
            raise StateWriteDuringTask(
                f"the physical world's state was written between two advances during {self.world.task} "
                f"(by up to {moved:.3g} in its positions/velocities): it changes only by simulation"
            )

    @property
    def context(self):
        return self.simulator.get_mutable_context()

    @property
    def world_context(self):
        return self.diagram.GetMutableSubsystemContext(self.world_system, self.simulator.get_mutable_context())

    @property
    def mind_context(self):
        return self.diagram.GetMutableSubsystemContext(self.mind, self.simulator.get_mutable_context())

    def command(self, **values) -> None:
        for name, value in values.items():
            self.mind.set(self.mind_context, name, value)

    def advance(self, duration: float, until=None) -> float:
        """Simulate ``duration`` seconds, supervising the world every SUPERVISE_PERIOD.

        ``until(self)`` may end the advance early when it returns True. Returns the time.
        """
        self._check_untouched()
        sim = self.simulator
        end = sim.get_context().get_time() + duration
        while sim.get_context().get_time() < end - 1e-9:
            self.world.supervise(self.world_context)
            sim.AdvanceTo(min(end, sim.get_context().get_time() + SUPERVISE_PERIOD))
            if until is not None and until(self):
                break
        self.world.supervise(self.world_context)
        if self._task_state is not None:
            self._task_state = self._plant_state()
        return sim.get_context().get_time()

    def output(self, name: str) -> np.ndarray:
        """What the Mind perceives on the World's port ``name``; the object poses and traps of
        the physical world through the Mind's perception filter (robot/perception_filter.py).
        Tests and reports read the truth on ``object_poses_true``."""
        if self.perception is not None and self.perception.HasOutputPort(name):
            context = self.diagram.GetMutableSubsystemContext(self.perception, self.simulator.get_mutable_context())
            return self.perception.GetOutputPort(name).Eval(context)
        port = self.world_system.GetOutputPort(name)
        return port.Eval(self.world_context)

    @property
    def plant(self):
        return self.world.plant


def build_diagram(
    scenario: Scenario, world="physical", mind=None, meshcat=None, prefix=None, perception_seed: int | None = None
) -> GnosysDiagram:
    """Wire ``mind`` (default: a :class:`CommandSource`) to ``world`` ("physical", "mental" or a
    world object) and, with ``meshcat``, a visualizer under ``prefix`` (default the world's kind).
    A physical world's object poses and traps reach the Mind through its perception filter."""
    builder = DiagramBuilder()
    w = make_world(scenario, world, perception_seed) if isinstance(world, str) else world
    world_system = builder.AddNamedSystem(f"{w.kind}_world", w.diagram)
    mind = mind if mind is not None else CommandSource()
    builder.AddNamedSystem("mind", mind)
    for name in INPUTS:
        builder.Connect(mind.GetOutputPort(name), world_system.GetInputPort(name))
    # Perception the mind asks for: world outputs to the mind's inputs of the same name.
    for name in OUTPUTS:
        if mind.HasInputPort(name):
            builder.Connect(world_system.GetOutputPort(name), mind.GetInputPort(name))
    perception = None
    if w.kind == "physical":
        perception = builder.AddNamedSystem(
            "perception_filter",
            PerceptionFilter(len(w.scenario.objects), len(w.scenario.traps), w.scenario.perception),
        )
        for name in ("object_poses", "traps", "held_object", "base_pose", "arm_position_measured"):
            builder.Connect(world_system.GetOutputPort(name), perception.GetInputPort(name))
    visualizers = []
    if meshcat is not None:
        visualizers.append(
            add_visualizer(
                builder, world_system.GetOutputPort("query_object"), meshcat, prefix or w.kind, w.kind == "mental"
            )
        )
    diagram = builder.Build()
    diagram.set_name(f"gnosys_{w.kind}")
    gd = GnosysDiagram(diagram, w, mind, world_system, meshcat, visualizers, perception=perception)
    gd.reset()
    return gd
