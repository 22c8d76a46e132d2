"""The mental world: the same playground models, used for kinematics and geometry only.

Nothing here is simulated by a physics engine. The base moves kinematically where it is
commanded (it does not enter the table or the walls), the arm is where the PMP puts it, a held
object moves with the hand, a released one comes to rest on what is below it, and every other
object stays where it is unless a learnt forward model (the pushing SMS, issue 5) moves it. The
mental world can therefore be wrong about the physical one, which is the point: a contradiction
between the two is what makes the robot learn.

It exports the same ports as the physical world (:mod:`gnosys_drake.world.ports`).
"""

from __future__ import annotations

import numpy as np
from pydrake.geometry import SceneGraph
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import BasicVector, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import ConstantVectorSource
from pydrake.systems.rendering import MultibodyPositionToGeometryPose

from .hand import _quat, object_between_fingers
from .plant import (
    FINGER_CLOSED,
    FINGER_OPEN,
    HOME_POSTURE,
    PlaygroundPlant,
    add_playground,
    filter_table_strips,
    initial_object_pose,
)
from .ports import BASE_MAX_SPEED, BASE_MAX_TURN_RATE, pose_to_vector
from .scenario import BASE_LENGTH, BASE_WIDTH, Scenario, _footprint_corners, _rect_overlap, table_corners

MENTAL_PERIOD = 0.01  # s, the mental world's update period


class MentalWorldSystem(LeafSystem):
    """Kinematic imagination of the playground, as discrete state updated every MENTAL_PERIOD.

    State: ``base`` (x, y, θ), ``arm`` (5 joint angles), ``gripper`` (0…1), ``objects`` (7 per
    object: position and quaternion), ``held`` (index or −1, then the held object's pose in the
    TCP frame as 7 numbers).
    """

    def __init__(self, pp: PlaygroundPlant):
        super().__init__()
        self.pp = pp
        self.scenario = pp.scenario
        self._plant_context = pp.plant.CreateDefaultContext()
        n = len(self.scenario.objects)
        objects0 = (
            np.concatenate([pose_to_vector(initial_object_pose(self.scenario, s)) for s in self.scenario.objects])
            if n
            else np.zeros(0)
        )
        self.base_index = self.DeclareDiscreteState(np.array(self.scenario.robot.pose, float))
        self.arm_index = self.DeclareDiscreteState(np.array(HOME_POSTURE, float))
        self.gripper_index = self.DeclareDiscreteState(np.zeros(1))
        self.objects_index = self.DeclareDiscreteState(objects0)
        self.held_index = self.DeclareDiscreteState(np.concatenate([[-1.0], np.zeros(7)]))
        self.DeclareVectorInputPort("base_velocity", 3)
        self.DeclareVectorInputPort("arm_position", 5)
        self.DeclareVectorInputPort("gripper", 1)
        self.DeclareVectorInputPort("grasp", 1)
        self.DeclareStateOutputPort("base_pose", self.base_index)
        self.DeclareStateOutputPort("arm_position_measured", self.arm_index)
        self.DeclareStateOutputPort("object_poses", self.objects_index)
        self.DeclareVectorOutputPort("held_object", 1, self._calc_held)
        self.DeclareVectorOutputPort("plant_positions", pp.plant.num_positions(), self._calc_positions)
        self.DeclarePeriodicDiscreteUpdateEvent(MENTAL_PERIOD, 0.0, self._update)
        lower = pp.plant.GetPositionLowerLimits()
        upper = pp.plant.GetPositionUpperLimits()
        starts = pp.arm_joint_indices()
        self._arm_lower, self._arm_upper = lower[starts], upper[starts]

    # -- kinematics -------------------------------------------------------------------------

    def _set_robot(self, base, arm, gripper):
        pp = self.pp
        pp.set_base_pose(self._plant_context, base)
        fingers = FINGER_OPEN + float(gripper) * (FINGER_CLOSED - FINGER_OPEN)
        pp.set_arm_positions(self._plant_context, arm, fingers)

    def tcp_pose(self, base, arm) -> RigidTransform:
        self._set_robot(base, arm, 0.0)
        return self.pp.tcp_frame.CalcPoseInWorld(self._plant_context)

    def base_free(self, pose) -> bool:
        corners = _footprint_corners(pose[0], pose[1], pose[2], 0.5 * BASE_LENGTH, 0.5 * BASE_WIDTH)
        half = 0.5 * self.scenario.playground.size - self.scenario.playground.wall_thickness
        if any(abs(cx) > half or abs(cy) > half for cx, cy in corners):
            return False
        return not _rect_overlap(corners, table_corners(self.scenario.table))

    def rest_pose(self, X_WO: RigidTransform, index: int) -> RigidTransform:
        """Where a released object comes to rest: on the groove floor, the table top or the floor,
        whichever is below it, lying level with its yaw kept."""
        spec = self.scenario.objects[index]
        table = self.scenario.table
        x, y, _ = X_WO.translation()
        yaw = RollPitchYaw(X_WO.rotation()).yaw_angle()
        hx, hy = table.half_extents()
        on_table = abs(x - table.center[0]) <= hx and abs(y - table.center[1]) <= hy
        in_groove = on_table and abs(y - table.center[1]) < table.groove_width / 2 and spec.type == "ball"
        support = table.groove_floor_z if in_groove else (table.height if on_table else 0.0)
        return RigidTransform(RollPitchYaw(0.0, 0.0, yaw), [x, y, support + spec.rest_height()])

    # -- update -----------------------------------------------------------------------------

    def _update(self, context, discrete_state):
        base = context.get_discrete_state(self.base_index).get_value().copy()
        v = np.clip(
            self.get_input_port(0).Eval(context),
            -np.array([BASE_MAX_SPEED, BASE_MAX_SPEED, BASE_MAX_TURN_RATE]),
            [BASE_MAX_SPEED, BASE_MAX_SPEED, BASE_MAX_TURN_RATE],
        )
        proposal = base + MENTAL_PERIOD * v
        if self.base_free(proposal):
            base = proposal
        arm = np.clip(self.get_input_port(1).Eval(context), self._arm_lower, self._arm_upper)
        gripper = float(np.clip(self.get_input_port(2).Eval(context)[0], 0.0, 1.0))
        want = self.get_input_port(3).Eval(context)[0] > 0.5
        objects = context.get_discrete_state(self.objects_index).get_value().copy()
        held = context.get_discrete_state(self.held_index).get_value().copy()
        index = int(round(held[0]))
        X_WT = self.tcp_pose(base, arm)
        if want and index < 0:
            index = object_between_fingers(self.scenario, X_WT, objects)
            if index >= 0:
                X_WO = RigidTransform(_quat(objects[7 * index + 3 : 7 * index + 7]), objects[7 * index : 7 * index + 3])
                held = np.concatenate([[index], pose_to_vector(X_WT.inverse() @ X_WO)])
        elif not want and index >= 0:
            X_WO = X_WT @ RigidTransform(_quat(held[4:8]), held[1:4])
            objects[7 * index : 7 * index + 7] = pose_to_vector(self.rest_pose(X_WO, index))
            held = np.concatenate([[-1.0], np.zeros(7)])
            index = -1
        if index >= 0:
            X_WO = X_WT @ RigidTransform(_quat(held[4:8]), held[1:4])
            objects[7 * index : 7 * index + 7] = pose_to_vector(X_WO)
        discrete_state.get_mutable_vector(self.base_index).set_value(base)
        discrete_state.get_mutable_vector(self.arm_index).set_value(arm)
        discrete_state.get_mutable_vector(self.gripper_index).set_value([gripper])
        discrete_state.get_mutable_vector(self.objects_index).set_value(objects)
        discrete_state.get_mutable_vector(self.held_index).set_value(held)

    # -- outputs ----------------------------------------------------------------------------

    def _calc_held(self, context, output: BasicVector):
        output.SetFromVector([context.get_discrete_state(self.held_index).get_value()[0]])

    def _calc_positions(self, context, output: BasicVector):
        pp = self.pp
        base = context.get_discrete_state(self.base_index).get_value()
        arm = context.get_discrete_state(self.arm_index).get_value()
        gripper = context.get_discrete_state(self.gripper_index).get_value()[0]
        self._set_robot(base, arm, gripper)
        objects = context.get_discrete_state(self.objects_index).get_value()
        for k, spec in enumerate(self.scenario.objects):
            pp.object_joints[spec.name].SetPose(
                self._plant_context, RigidTransform(_quat(objects[7 * k + 3 : 7 * k + 7]), objects[7 * k : 7 * k + 3])
            )
        output.SetFromVector(pp.plant.GetPositions(self._plant_context))


class MentalWorld:
    """Builds the mental world's Diagram (same ports as :class:`PhysicalWorld`)."""

    kind = "mental"

    def __init__(self, scenario: Scenario):
        self.scenario = scenario
        builder = DiagramBuilder()
        scene_graph = builder.AddNamedSystem("scene_graph", SceneGraph())
        # The plant is used for kinematics and geometry only: it is registered with SceneGraph
        # for its shapes but is not part of the diagram, so nothing ever integrates it.
        plant = MultibodyPlant(0.0)
        plant.set_name("mental_plant")
        plant.RegisterAsSourceForSceneGraph(scene_graph)
        self.pp = add_playground(plant, scenario, grasping=False)
        filter_table_strips(self.pp, scene_graph)  # the same pairs as the physical world's
        self.plant, self.scene_graph = plant, scene_graph
        self.system = builder.AddNamedSystem("imagination", MentalWorldSystem(self.pp))
        to_pose = builder.AddNamedSystem(
            "geometry_poses", MultibodyPositionToGeometryPose(plant, input_multibody_state=False)
        )
        builder.Connect(self.system.GetOutputPort("plant_positions"), to_pose.get_input_port())
        builder.Connect(to_pose.get_output_port(), scene_graph.get_source_pose_port(plant.get_source_id()))
        for name in ("base_velocity", "arm_position", "gripper", "grasp"):
            builder.ExportInput(self.system.GetInputPort(name), name)
        for name in ("base_pose", "arm_position_measured", "object_poses", "held_object"):
            builder.ExportOutput(self.system.GetOutputPort(name), name)
        # The imagination perceives its own state exactly: its truth is what it perceives.
        builder.ExportOutput(self.system.GetOutputPort("object_poses"), "object_poses_true")
        traps = builder.AddNamedSystem("trap_sensor", ConstantVectorSource(np.array(scenario.trap_x(), float)))
        builder.ExportOutput(traps.get_output_port(), "traps")
        builder.ExportOutput(scene_graph.get_query_output_port(), "query_object")
        self.diagram = builder.Build()
        self.diagram.set_name("mental_world")

    def initialize(self, world_context) -> None:
        """Nothing to arm: the mental world keeps all its state in discrete variables."""

    def supervise(self, world_context) -> None:
        """The mental world's grasps happen in its own discrete update."""

    def system_context(self, world_context):
        return self.diagram.GetMutableSubsystemContext(self.system, world_context)

    def set_state(self, world_context, *, base=None, arm=None, objects=None) -> None:
        """Start an imagination from a perceived state (e.g. the physical world's)."""
        ctx = self.system_context(world_context)
        s = self.system
        if base is not None:
            ctx.get_mutable_discrete_state(s.base_index).set_value(np.asarray(base, float))
        if arm is not None:
            ctx.get_mutable_discrete_state(s.arm_index).set_value(np.asarray(arm, float))
        if objects is not None:
            ctx.get_mutable_discrete_state(s.objects_index).set_value(np.asarray(objects, float))
