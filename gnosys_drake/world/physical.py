"""The physical world: the TRUE playground, simulated by a discrete MultibodyPlant with contact.

It is a Diagram with the World ports of :mod:`gnosys_drake.world.ports`. Inside: the plant and
SceneGraph; drivers that turn commands into the plant's PD desired states (the base as a
velocity servo that cannot push through the table or the walls, the arm as PD position servos
within the KATANA's limits, the fingers); perception from the plant's state.

Grasping and magnetic coupling change the plant's constraints; :meth:`PhysicalWorld.supervise`
does that between simulation steps (the runner in :mod:`gnosys_drake.diagram` calls it).
"""

from __future__ import annotations

import numpy as np
from pydrake.multibody.plant import AddMultibodyPlant
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import (
    AffineSystem,
    MatrixGain,
    Multiplexer,
    PassThrough,
    Saturation,
)

from .hand import object_between_fingers
from .perception import PoseCamera
from .plant import (
    ARM_JOINTS,
    FINGER_CLOSED,
    FINGER_OPEN,
    PlaygroundPlant,
    add_playground,
    deactivate_all_constraints,
    filter_flat_contacts,
    release_grasp,
    retarget_grasp,
)
from .ports import BASE_MAX_SPEED, BASE_MAX_TURN_RATE, BodyPosesToObjectPoses, HeldObjectRegister, pose_to_vector
from .scenario import Scenario

# Magnetic ends join when they are this close and this well aligned (docs/decisions.md,
# "Magnetic coupling": activating a weld far from its pose makes the pair jump).
MAGNET_CAPTURE_DISTANCE = 0.006  # m
MAGNET_CAPTURE_ANGLE = np.deg2rad(4.0)


class PhysicalWorld:
    """Builds the physical world's Diagram and keeps the handles its supervisor needs."""

    kind = "physical"

    def __init__(self, scenario: Scenario, perception_seed: int | None = None):
        """``perception_seed``: the camera's noise seed (default the scenario's ``seed``)."""
        self.scenario = scenario
        # The scenario's physics section (world/physics.py); AddMultibodyPlant applies it with
        # ApplyMultibodyPlantConfig. The PD servos' gains come with the models (SDF
        # drake:controller_gains), per actuator.
        self.config = scenario.physics.plant_config()
        builder = DiagramBuilder()
        plant, scene_graph = AddMultibodyPlant(self.config, builder)
        plant.set_name("physical_plant")
        self.pp: PlaygroundPlant = add_playground(plant, scenario, grasping=True)
        self.plant, self.scene_graph = plant, scene_graph
        pp = self.pp
        filter_flat_contacts(pp, scene_graph)

        # Base: saturated velocity command → PD desired state (positions unused, kp = 0).
        limit = np.array([BASE_MAX_SPEED, BASE_MAX_SPEED, BASE_MAX_TURN_RATE])
        base_sat = builder.AddNamedSystem("base_velocity_limit", Saturation(-limit, limit))
        base_state = builder.AddNamedSystem("base_desired_state", MatrixGain(np.vstack([np.zeros((3, 3)), np.eye(3)])))
        builder.Connect(base_sat.get_output_port(), base_state.get_input_port())
        builder.Connect(base_state.get_output_port(), plant.get_desired_state_input_port(pp.base))
        builder.ExportInput(base_sat.get_input_port(), "base_velocity")

        # Arm: joint angles clamped to the limits; gripper 0…1 → finger angles.
        lower = np.array([plant.GetJointByName(n, pp.arm).position_lower_limits()[0] for n in ARM_JOINTS])
        upper = np.array([plant.GetJointByName(n, pp.arm).position_upper_limits()[0] for n in ARM_JOINTS])
        arm_sat = builder.AddNamedSystem("arm_joint_limits", Saturation(lower, upper))
        grip_sat = builder.AddNamedSystem("gripper_limits", Saturation(np.zeros(1), np.ones(1)))
        D = np.zeros((14, 6))
        D[:5, :5] = np.eye(5)
        D[5:7, 5] = FINGER_CLOSED - FINGER_OPEN
        y0 = np.zeros(14)
        y0[5:7] = FINGER_OPEN
        mux = builder.AddNamedSystem("arm_command_mux", Multiplexer([5, 1]))
        builder.Connect(arm_sat.get_output_port(), mux.get_input_port(0))
        builder.Connect(grip_sat.get_output_port(), mux.get_input_port(1))
        arm_state = builder.AddNamedSystem("arm_desired_state", _feedthrough_affine(D, y0))
        builder.Connect(mux.get_output_port(), arm_state.get_input_port())
        builder.Connect(arm_state.get_output_port(), plant.get_desired_state_input_port(pp.arm))
        builder.ExportInput(arm_sat.get_input_port(), "arm_position")
        builder.ExportInput(grip_sat.get_input_port(), "gripper")

        # Grasp command: read by the supervisor between steps (it changes constraints).
        grasp = builder.AddNamedSystem("grasp_command", PassThrough(1))
        builder.ExportInput(grasp.get_input_port(), "grasp")

        # Perception.
        pick_base = builder.AddNamedSystem("base_pose_sensor", MatrixGain(np.hstack([np.eye(3), np.zeros((3, 3))])))
        builder.Connect(plant.get_state_output_port(pp.base), pick_base.get_input_port())
        builder.ExportOutput(pick_base.get_output_port(), "base_pose")
        pick_arm = builder.AddNamedSystem("arm_sensor", MatrixGain(np.hstack([np.eye(5), np.zeros((5, 9))])))
        builder.Connect(plant.get_state_output_port(pp.arm), pick_arm.get_input_port())
        builder.ExportOutput(pick_arm.get_output_port(), "arm_position_measured")
        # Objects and traps: the camera's noisy frames reach the Mind (world/perception.py); the
        # exact poses are exported as object_poses_true, for tests and reports only.
        bodies = [pp.object_bodies[s.name].index() for s in scenario.objects]
        truth = builder.AddNamedSystem("object_pose_truth", BodyPosesToObjectPoses(bodies))
        builder.Connect(plant.get_body_poses_output_port(), truth.get_input_port())
        builder.ExportOutput(truth.get_output_port(), "object_poses_true")
        seed = scenario.seed if perception_seed is None else perception_seed
        self.camera = builder.AddNamedSystem("camera", PoseCamera(bodies, scenario.trap_x(), scenario.perception, seed))
        builder.Connect(plant.get_body_poses_output_port(), self.camera.get_input_port())
        builder.ExportOutput(self.camera.GetOutputPort("object_poses"), "object_poses")
        builder.ExportOutput(self.camera.GetOutputPort("traps"), "traps")
        self.held_register = builder.AddNamedSystem("held_object", HeldObjectRegister())
        builder.ExportOutput(self.held_register.get_output_port(), "held_object")
        builder.ExportOutput(scene_graph.get_query_output_port(), "query_object")
        builder.ExportOutput(plant.get_contact_results_output_port(), "contact_results")
        self.diagram = builder.Build()
        self.diagram.set_name("physical_world")
        self.joined: set[tuple[str, str]] = set()
        self.resets: list[str] = []  # the state writes since initialize() (reset_object, reset_robot)

    # ----------------------------------------------------------------------------------------
    # Between-step supervision: grasp and magnets

    def initialize(self, world_context) -> None:
        plant_context = self.diagram.GetMutableSubsystemContext(self.plant, world_context)
        deactivate_all_constraints(self.pp, plant_context)
        self.held_register.set_held(self.diagram.GetMutableSubsystemContext(self.held_register, world_context), -1)
        self.joined = set()
        self.resets = []

    # ----------------------------------------------------------------------------------------
    # Writes of the simulated state. During a task the world should change by simulation only;
    # every write that a skill still makes (the regrips, docs/decisions.md "Pushing grip") or an
    # experimenter makes between learning episodes goes through here and is counted, in words,
    # until the next initialize() (a fresh context). The solve report's ``physical.resets``.

    def reset_object(self, world_context, name: str, X_WO, why: str) -> None:
        """Put object ``name`` at ``X_WO`` at rest (a write, counted with ``why``)."""
        self.pp.set_object_pose(self.plant_context(world_context), name, X_WO)
        self.resets.append(f"{why}: the {name} put at a pose")

    def reset_robot(self, world_context, why: str, base=None, arm=None) -> None:
        """Put the base at ``base`` (x, y, θ) and/or the arm at ``arm`` (a write, counted)."""
        ctx = self.plant_context(world_context)
        if base is not None:
            self.pp.set_base_pose(ctx, base)
        if arm is not None:
            self.pp.set_arm_positions(ctx, arm)
        self.resets.append(f"{why}: the robot put in a posture")

    def supervise(self, world_context) -> None:
        """Apply the grasp command and join magnetic ends that have met."""
        plant_context = self.diagram.GetMutableSubsystemContext(self.plant, world_context)
        held_context = self.diagram.GetMutableSubsystemContext(self.held_register, world_context)
        held = self.held_register.held(held_context)
        want = (
            self.diagram.GetInputPort("grasp").HasValue(world_context)
            and self.diagram.GetInputPort("grasp").Eval(world_context)[0] > 0.5
        )
        if want and held < 0:
            X_WT = self.pp.tcp_frame.CalcPoseInWorld(plant_context)
            index = object_between_fingers(self.scenario, X_WT, self.object_poses(plant_context))
            if index >= 0:
                retarget_grasp(self.pp, plant_context, self.scenario.objects[index].name)
                self.held_register.set_held(held_context, index)
        elif not want and held >= 0:
            release_grasp(self.pp, plant_context)
            self.held_register.set_held(held_context, -1)
        self._join_magnets(plant_context)

    def _join_magnets(self, plant_context) -> None:
        for pair in self.pp.magnet_pairs:
            key = (pair.a, pair.b)
            if key in self.joined:
                continue
            X_WA = self.pp.object_pose(plant_context, pair.a)
            X_WB = self.pp.object_pose(plant_context, pair.b)
            error = pair.X_AB.inverse() @ X_WA.inverse() @ X_WB
            if (
                np.linalg.norm(error.translation()) < MAGNET_CAPTURE_DISTANCE
                and error.rotation().ToAngleAxis().angle() < MAGNET_CAPTURE_ANGLE
            ):
                self.plant.SetConstraintActiveStatus(plant_context, pair.constraint, True)
                self.joined.add(key)

    def object_poses(self, plant_context) -> np.ndarray:
        poses = [pose_to_vector(self.pp.object_pose(plant_context, s.name)) for s in self.scenario.objects]
        return np.concatenate(poses) if poses else np.zeros(0)

    def plant_context(self, world_context):
        return self.diagram.GetMutableSubsystemContext(self.plant, world_context)


def _feedthrough_affine(D: np.ndarray, y0: np.ndarray) -> AffineSystem:
    """y = D u + y0, stateless."""
    return AffineSystem(np.zeros((0, 0)), np.zeros((0, D.shape[1])), np.zeros(0), np.zeros((D.shape[0], 0)), D, y0)
