"""A light physical world for the base alone: where the spatial map's exploration drives.

The experimenter builds it from the scenario (the robot's head never sees it): a discrete
MultibodyPlant + SceneGraph with the enclosure's walls, the table and the scenario's static
obstacles (the SDFormat of :mod:`gnosys_drake.world.sdf_models`, as the physical world has them)
and the mobile base (``models/sdf/gnosys_base.sdf``: its collision box on two prismatic joints
and a revolute one), but no arm and no movable objects. The base is actuated as in the physical
world (:mod:`gnosys_drake.world.physical`): velocity servos on its three joints (the model's
``drake:controller_gains`` p = 0, d = 300), the command bounded by ``BASE_MAX_SPEED`` and
``BASE_MAX_TURN_RATE``.

What the robot gets from it is what a real base gets: its sensed pose (odometry) and a bumper,
the contact force on the chassis from the plant's contact results (the generalized contact
forces on the base's joints, and where a bump is felt, the contact points of the point pairs).
Nothing here answers "is this pose free": a bump is felt when it happens.

Time step (docs/decisions.md, "Exploration by bumping"): 40 ms, coarse, because the
exploration is 23,350 moves long and a step of this plant costs ~0.1–0.25 ms whatever its size
(Drake's per-step overhead: about the same with no geometry at all). SAP's implicit servo and
contact are stable there (the base's velocity lag m/d ≈ 0.05 s is about a step); a bump is felt
one step after the chassis first overlaps (the contact of a step is found where the step
starts, and the sampled reading comes after it), up to two steps' travel in (4 cm at the top
speed, into SAP's compliant contact), and the overlap is pushed out in the next steps.
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, EventStatus

from ..models import add_package, package_url
from .ports import BASE_MAX_SPEED, BASE_MAX_TURN_RATE
from .scenario import Scenario
from .sdf_models import enclosure_sdf, obstacle_sdf, table_sdf, trap_intervals_in_table_frame

BASE_WORLD_TIME_STEP = 0.04  # s
BUMP_FORCE = 5.0  # N: a contact force on the chassis above this is a bump


class BaseWorld:
    """The base and the static structure of ``scenario`` in a small Drake simulation."""

    kind = "base"

    def __init__(self, scenario: Scenario, time_step: float = BASE_WORLD_TIME_STEP):
        self.scenario = scenario
        self.time_step = float(time_step)
        builder = DiagramBuilder()
        config = MultibodyPlantConfig(
            time_step=self.time_step, contact_model="point", discrete_contact_approximation="sap"
        )
        plant, scene_graph = AddMultibodyPlant(config, builder)
        plant.set_name("base_world_plant")
        parser = Parser(plant)
        add_package(parser)
        parser.AddModelsFromString(enclosure_sdf(scenario.playground), "sdf")
        # The table of one box a slab: the strips are for the objects, which the base world has
        # none of (the physical world filters them against the chassis, world/plant.py
        # ``filter_table_strips``), so the chassis meets the same table in both worlds.
        parser.AddModelsFromString(
            table_sdf(scenario.table, trap_intervals_in_table_frame(scenario), strips=False), "sdf"
        )
        for ob in scenario.obstacles:
            parser.AddModelsFromString(obstacle_sdf(ob), "sdf")
        (self.base,) = parser.AddModelsFromUrl(package_url("gnosys_base.sdf"))
        plant.Finalize()
        self.plant, self.scene_graph = plant, scene_graph
        self.diagram = builder.Build()
        self.diagram.set_name("base_world")
        self.simulator = Simulator(self.diagram)
        self.context = self.simulator.get_mutable_context()
        self.plant_context = plant.GetMyMutableContextFromRoot(self.context)
        self._command = plant.get_desired_state_input_port(self.base)
        self._force = plant.get_generalized_contact_forces_output_port(self.base)
        self._contacts = plant.get_contact_results_output_port()
        self._limit = np.array([BASE_MAX_SPEED, BASE_MAX_SPEED, BASE_MAX_TURN_RATE])
        self.steps = 0  # plant steps simulated since the last reset
        self._desired = np.zeros(6)
        self._log_poses: list = []
        self._log_forces: list = []
        self._log_touched: list = []
        self.last_touched = np.zeros(0, bool)
        self._stop_on_bump = True
        self.reset(scenario.robot.pose)

    def reset(self, pose) -> None:
        """Put the base at rest at ``pose`` (x, y, θ) (the experimenter, before exploring)."""
        self.context.SetTime(0.0)
        self.plant.SetPositions(self.plant_context, self.base, np.asarray(pose, float))
        self.plant.SetVelocities(self.plant_context, self.base, np.zeros(3))
        self._command.FixValue(self.plant_context, np.zeros(6))
        self.simulator.clear_monitor()
        self.simulator.Initialize()
        self.simulator.set_monitor(self._monitor)
        self.steps = 0

    def pose(self) -> np.ndarray:
        """The sensed base pose (x, y, θ)."""
        return self.plant.GetPositions(self.plant_context, self.base).copy()

    def step(self, velocity) -> tuple[np.ndarray, float]:
        """Command the base velocity (vx, vy, ω) in the world frame (bounded as in the physical
        world) for one time step; returns (sensed pose, contact force felt on the chassis, N)."""
        poses, forces, _ = self.drive(velocity, 1)
        return poses[-1], float(forces[-1])

    def drive(self, velocity, steps: int, stop_on_bump: bool = True):
        """Command the base velocity (vx, vy, ω) (bounded as in the physical world) for ``steps``
        time steps, the bumper read after each (a simulator monitor: a bump ends the advance at
        once). Returns (poses (k, 3), forces (k,), bumped) for the k ≤ steps steps run;
        ``last_touched`` (k,) says whether the chassis touched anything by each reading (a
        contact pair, whatever its force: a base backing out of an overlap reads 0 N)."""
        v = np.clip(np.asarray(velocity, float), -self._limit, self._limit)
        self._desired[3:] = v
        self._command.FixValue(self.plant_context, self._desired)
        self._log_poses.clear()
        self._log_forces.clear()
        self._log_touched.clear()
        self._stop_on_bump = stop_on_bump
        self.simulator.AdvanceTo((self.steps + steps) * self.time_step)
        k = len(self._log_forces)
        self.steps += k
        forces = np.array(self._log_forces)
        self.last_touched = np.array(self._log_touched, bool)
        return np.array(self._log_poses).reshape(k, 3), forces, bool(k and forces[-1] > BUMP_FORCE)

    def _monitor(self, context):
        # Called after every step: the odometry and the bumper's reading.
        q = self.plant.GetPositions(self.plant_context, self.base)
        f = self._force.Eval(self.plant_context)
        force = math.hypot(f[0], f[1])
        self._log_poses.append(q)
        self._log_forces.append(force)
        self._log_touched.append(self._contacts.Eval(self.plant_context).num_point_pair_contacts() > 0)
        if self._stop_on_bump and force > BUMP_FORCE:
            return EventStatus.ReachedTermination(self.diagram, "bump")
        return EventStatus.Succeeded()

    def contact_force(self) -> float:
        """|(Fx, Fy)| of the contact force on the base's joints (the bumper's reading)."""
        f = self._force.Eval(self.plant_context)
        return float(np.hypot(f[0], f[1]))

    def contact_points(self) -> np.ndarray:
        """(n, 2) where the chassis touches something now (the contact points in the plane)."""
        results = self._contacts.Eval(self.plant_context)
        pts = [results.point_pair_contact_info(i).contact_point()[:2] for i in range(results.num_point_pair_contacts())]
        return np.array(pts, float).reshape(-1, 2)
