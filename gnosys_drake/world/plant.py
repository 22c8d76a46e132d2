"""The playground as a MultibodyPlant: enclosure, table with traps, mobile base with the KATANA
arm, and the scenario's objects. Both worlds build their plant here, so the mental world is made
of the very same models as the physical one.

Model and frame names (the contract in DESIGN.md): model instances ``gnosys_base``, ``katana``,
``table``, ``enclosure`` and one per object, named like the object; the base's joints
``base_x``, ``base_y``, ``base_theta``; the arm's ``katana_motor1_pan`` …
``katana_motor5_wrist_roll`` and fingers ``katana_r_finger``, ``katana_l_finger``; frames
``katana_base`` and ``katana_tcp``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import DistanceConstraintParams, MultibodyPlant
from pydrake.multibody.tree import QuaternionFloatingJoint

from ..models import add_package, package_url
from .magnets import break_bond, declare_bonds, magnet_pairs
from .scenario import ObjectSpec, Scenario
from .sdf_models import enclosure_sdf, object_sdf, obstacle_sdf, table_sdf, trap_intervals_in_table_frame

ARM_JOINTS = (
    "katana_motor1_pan",
    "katana_motor2_lift",
    "katana_motor3_lift",
    "katana_motor4_lift",
    "katana_motor5_wrist_roll",
)
FINGER_JOINTS = ("katana_r_finger", "katana_l_finger")
BASE_JOINTS = ("base_x", "base_y", "base_theta")
# Finger angles (rad): open, and the closed command. The fingers' limits are −0.44 … 0.30. Closed
# is commanded past where the pads meet (about −0.2 rad): on anything between them the PD servos
# then saturate at their effort limit and squeeze with ~5.9 N each (world/grasp.py); commanded
# to −0.15, a finger on a 2 cm stick stopped 0.005 rad short of its target and pressed 0.7 N.
FINGER_OPEN = 0.30
FINGER_CLOSED = -0.30
# The finger's geometry at its tip (models/sdf/katana.sdf): the pad's centre line is
# FINGER_PAD_OFFSET from the finger joint's axis across, the finger FINGER_LENGTH long, the pad
# FINGER_PAD_THICKNESS thick. The pads' inner faces at the tips are then
# ±(FINGER_PAD_OFFSET − FINGER_PAD_THICKNESS / 2 + FINGER_LENGTH sin(angle)) across the TCP.
FINGER_PAD_OFFSET = 0.02
FINGER_LENGTH = 0.085
FINGER_PAD_THICKNESS = 0.008


def gripper_for_opening(half_gap: float) -> float:
    """The gripper command (0 open … 1 closed) at which the pads' inner faces at the tips are
    ``half_gap`` (m) either side of the TCP: a pre-shape of the open hand."""
    s = (half_gap - FINGER_PAD_OFFSET + FINGER_PAD_THICKNESS / 2) / FINGER_LENGTH
    angle = float(np.arcsin(np.clip(s, -1.0, 1.0)))
    return float(np.clip((FINGER_OPEN - angle) / (FINGER_OPEN - FINGER_CLOSED), 0.0, 1.0))


# A rolling ball in point contact has no rolling resistance and would keep its speed; linear
# damping of its free motion stands in for rolling resistance, so that a pushed ball stops
# within about a centimetre once the stick stops (docs/decisions.md, "Rolling resistance").
BALL_TRANSLATIONAL_DAMPING = 0.25  # N s / m
BALL_ANGULAR_DAMPING = 2e-5  # N m s
# Grasp: a held object is tied to the gripper by a rigid truss of distance constraints from
# three gripper points to three object points (docs/decisions.md, "Grasping").
GRASP_GRIPPER_POINTS = np.array([[0.06, 0.0, 0.0], [0.0, 0.05, 0.0], [0.0, 0.0, 0.05]])
GRASP_OBJECT_OFFSETS = np.array([[0.12, 0.0, 0.0], [0.05, 0.06, 0.0], [0.05, 0.0, 0.06]])


@dataclass
class PlaygroundPlant:
    """Handles into a finalized playground plant."""

    plant: MultibodyPlant
    scenario: Scenario
    base: object  # ModelInstanceIndex
    arm: object
    table: object
    objects: dict  # name -> ModelInstanceIndex
    object_bodies: dict  # name -> RigidBody
    object_joints: dict  # name -> QuaternionFloatingJoint
    grasp_constraints: list = field(default_factory=list)
    magnet_pairs: list = field(default_factory=list)  # world/magnets.py MagnetPair: every way two can join
    magnet_bonds: list = field(default_factory=list)  # world/magnets.py Bond: one per pair of magnetic sticks
    obstacles: list = field(default_factory=list)  # ModelInstanceIndex of each static obstacle

    @property
    def gripper(self):
        return self.plant.GetBodyByName("katana_gripper_link", self.arm)

    @property
    def tcp_frame(self):
        return self.plant.GetFrameByName("katana_tcp", self.arm)

    def arm_joint_indices(self):
        return [self.plant.GetJointByName(n, self.arm).position_start() for n in ARM_JOINTS]

    def set_base_pose(self, context, pose) -> None:
        self.plant.SetPositions(context, self.base, np.asarray(pose, float))

    def base_pose(self, context) -> np.ndarray:
        return self.plant.GetPositions(context, self.base).copy()

    def set_arm_positions(self, context, q, fingers: float = FINGER_OPEN) -> None:
        full = np.concatenate([np.asarray(q, float), [fingers, fingers]])
        self.plant.SetPositions(context, self.arm, full)

    def arm_positions(self, context) -> np.ndarray:
        return self.plant.GetPositions(context, self.arm)[:5].copy()

    def object_pose(self, context, name: str) -> RigidTransform:
        return self.object_bodies[name].EvalPoseInWorld(context)

    def set_object_pose(self, context, name: str, X_WO: RigidTransform) -> None:
        joint = self.object_joints[name]
        joint.SetPose(context, X_WO)
        joint.set_translational_velocity(context, np.zeros(3))
        joint.set_angular_velocity(context, np.zeros(3))


def initial_object_pose(scenario: Scenario, spec: ObjectSpec) -> RigidTransform:
    """Where an object starts: resting on its support (floor, table top or groove floor)."""
    x, y, yaw = spec.pose
    support = {"floor": 0.0, "table": scenario.table.height, "groove": scenario.table.groove_floor_z}[spec.place]
    # 0.5 mm of air, so that nothing starts in contact and the first steps are quiet.
    z = support + spec.rest_height() + 0.0005
    return RigidTransform(RollPitchYaw(0.0, 0.0, yaw), [x, y, z])


def add_playground(plant: MultibodyPlant, scenario: Scenario, *, grasping: bool = True) -> PlaygroundPlant:
    """Add every model of the scenario to ``plant`` and finalize it.

    ``grasping`` declares the grasp and magnet constraints (SAP only), used by the physical
    world; the mental world moves held objects kinematically and needs none. The servos' PD
    gains come with the models (SDF ``drake:controller_gains``).
    """
    parser = Parser(plant)
    add_package(parser)
    (enclosure,) = parser.AddModelsFromString(enclosure_sdf(scenario.playground), "sdf")
    # Static models are welded to the world at their SDF pose.
    (table,) = parser.AddModelsFromString(table_sdf(scenario.table, trap_intervals_in_table_frame(scenario)), "sdf")
    obstacles = [parser.AddModelsFromString(obstacle_sdf(ob), "sdf")[0] for ob in scenario.obstacles]
    (base,) = parser.AddModelsFromUrl(package_url("gnosys_base.sdf"))
    (arm,) = parser.AddModelsFromUrl(package_url("katana.sdf"))
    plant.WeldFrames(plant.GetFrameByName("arm_mount", base), plant.GetFrameByName("katana_base", arm))
    objects, bodies, joints = {}, {}, {}
    for spec in scenario.objects:
        (instance,) = parser.AddModelsFromString(object_sdf(spec), "sdf")
        body = plant.GetBodyByName(spec.name, instance)
        damping = (BALL_ANGULAR_DAMPING, BALL_TRANSLATIONAL_DAMPING) if spec.type == "ball" else (0.0, 0.0)
        joint = plant.AddJoint(
            QuaternionFloatingJoint(f"{spec.name}_free", plant.world_frame(), body.body_frame(), damping[0], damping[1])
        )
        objects[spec.name], bodies[spec.name], joints[spec.name] = instance, body, joint
    pp = PlaygroundPlant(plant, scenario, base, arm, table, objects, bodies, joints, obstacles=obstacles)
    if grasping:
        gripper = pp.gripper
        for _ in range(len(GRASP_GRIPPER_POINTS) * len(GRASP_OBJECT_OFFSETS)):
            # Placeholders (gripper to world), retargeted at each grasp and inactive until then.
            pp.grasp_constraints.append(
                plant.AddDistanceConstraint(gripper, [0.0, 0.0, 0.0], plant.world_body(), [0.0, 0.0, 1.0], 1.0)
            )
        # Magnets: the attraction is a force (world/magnets.py); the bond a truss of compliant
        # distance constraints per pair of magnetic sticks, switched on where their ends touch.
        magnetic = [s for s in scenario.objects if s.type == "stick" and s.magnetic]
        pp.magnet_pairs = magnet_pairs(magnetic)
        pp.magnet_bonds = declare_bonds(plant, bodies, magnetic)
    for name, instance in objects.items():
        X = initial_object_pose(scenario, scenario.object(name))
        joints[name].SetDefaultPose(X)
    plant.Finalize()
    _set_default_robot(pp)
    return pp


def _set_default_robot(pp: PlaygroundPlant) -> None:
    plant = pp.plant
    x, y, theta = pp.scenario.robot.pose
    plant.GetJointByName("base_x", pp.base).set_default_translation(x)
    plant.GetJointByName("base_y", pp.base).set_default_translation(y)
    plant.GetJointByName("base_theta", pp.base).set_default_angle(theta)
    for name, q in zip(ARM_JOINTS + FINGER_JOINTS, HOME_POSTURE + (FINGER_OPEN, FINGER_OPEN)):
        plant.GetJointByName(name, pp.arm).set_default_angle(q)


# The arm's resting posture: folded up above the base, clear of the table and of the floor.
HOME_POSTURE = (0.0, 1.9, -2.0, -1.4, 0.0)


def retarget_grasp(pp: PlaygroundPlant, context, name: str) -> None:
    """Tie object ``name`` rigidly to the gripper at their current relative pose."""
    plant = pp.plant
    gripper, body = pp.gripper, pp.object_bodies[name]
    X_WG = gripper.EvalPoseInWorld(context)
    X_WO = body.EvalPoseInWorld(context)
    X_OW = X_WO.inverse()
    ids = iter(pp.grasp_constraints)
    for p_G in GRASP_GRIPPER_POINTS:
        p_W = X_WG @ p_G
        for offset in GRASP_OBJECT_OFFSETS:
            q_W = X_WG @ offset
            params = DistanceConstraintParams(
                gripper.index(), p_G, body.index(), X_OW @ q_W, float(np.linalg.norm(p_W - q_W)), np.inf, 0.0
            )
            cid = next(ids)
            plant.SetDistanceConstraintParams(context, cid, params)
            plant.SetConstraintActiveStatus(context, cid, True)


def release_grasp(pp: PlaygroundPlant, context) -> None:
    for cid in pp.grasp_constraints:
        pp.plant.SetConstraintActiveStatus(context, cid, False)


def deactivate_all_constraints(pp: PlaygroundPlant, context) -> None:
    release_grasp(pp, context)
    for bond in pp.magnet_bonds:
        break_bond(pp.plant, context, bond)


def filter_table_strips(pp: PlaygroundPlant, scene_graph) -> None:
    """The table's side slabs: the chassis touches each as one box, everything else (the arm,
    the fingers, the objects) as its three strips (world/sdf_models.py ``table_sdf``).

    The strips are a device of point contact for objects that lie across a slab's edges; the
    chassis, whose corners go centimetres into the table at a bump, would feel contacts at the
    strips' inner faces, 2 cm inside the table, where one box gives none (docs/decisions.md,
    "The chassis and the strips"). So the chassis meets the table as the base world has it.
    """
    from pydrake.geometry import CollisionFilterDeclaration, GeometrySet
    from pydrake.multibody.tree import BodyIndex

    plant = pp.plant
    inspector = scene_graph.model_inspector()
    whole, strips = [], []
    for gid in plant.GetCollisionGeometriesForBody(plant.GetBodyByName("table", pp.table)):
        name = inspector.GetName(gid).split("::")[-1]
        if name in ("slab_left_collision", "slab_right_collision"):
            whole.append(gid)
        elif name.startswith("slab_"):
            strips.append(gid)
    if not strips:
        return
    chassis_body = plant.GetBodyByName("base_link", pp.base)
    chassis = list(plant.GetCollisionGeometriesForBody(chassis_body))
    static = {pp.table, plant.GetModelInstanceByName("enclosure"), *pp.obstacles}
    others = []
    for index in range(plant.num_bodies()):
        body = plant.get_body(BodyIndex(index))
        if body.index() in (plant.world_body().index(), chassis_body.index()) or body.model_instance() in static:
            continue
        others += plant.GetCollisionGeometriesForBody(body)
    manager = scene_graph.collision_filter_manager()
    manager.Apply(CollisionFilterDeclaration().ExcludeBetween(GeometrySet(strips), GeometrySet(chassis)))
    manager.Apply(CollisionFilterDeclaration().ExcludeBetween(GeometrySet(whole), GeometrySet(others)))
