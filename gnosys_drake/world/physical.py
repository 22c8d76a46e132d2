"""The physical world: the TRUE playground, simulated by a discrete MultibodyPlant with contact.

It is a Diagram with the World ports of :mod:`gnosys_drake.world.ports`. Inside: the plant and
SceneGraph; drivers that turn commands into the plant's PD desired states (the base as a
velocity servo that cannot push through the table or the walls, the arm as PD position servos
within the KATANA's limits, the fingers); perception from the plant's state.

Magnetic ends attract by a force system (:mod:`gnosys_drake.world.magnets`). Grasping, and the
bond of magnetic ends that touch (and its break under load), change the plant's constraints;
:meth:`PhysicalWorld.supervise` does that between simulation steps (the runner in
:mod:`gnosys_drake.diagram` calls it). A grasp is by contact: the fingers close on the object,
and the lock engages only while both squeeze it, read from the plant's contact results
(:mod:`gnosys_drake.world.grasp`).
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

from .grasp import FingerContacts, GraspMonitor, fingers_closed_on
from .magnets import BREAK_HOLD, REJOIN_AFTER, MagneticAttraction, bond_load, break_bond, form_bond
from .penetration import PenetrationMonitor, object_and_static_geometries
from .perception import PoseCamera
from .plant import (
    ARM_JOINTS,
    FINGER_CLOSED,
    FINGER_OPEN,
    PlaygroundPlant,
    add_playground,
    deactivate_all_constraints,
    filter_table_strips,
    release_grasp,
    retarget_grasp,
)
from .ports import BASE_MAX_SPEED, BASE_MAX_TURN_RATE, BodyPosesToObjectPoses, HeldObjectRegister, pose_to_vector
from .scenario import Scenario

# The gripper command above which the fingers are commanded closed (a pre-shape, skills/reach.py
# ``preshape``, is a partly open hand: the robot does not mean to hold with it).
GRIPPER_CLOSED = 0.9


class StateWriteDuringTask(RuntimeError):
    """A write of the physical world's state (a pose, a posture, a fresh context) while a task runs."""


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
        filter_table_strips(pp, scene_graph)  # the chassis meets one box a slab, the rest the strips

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

        # Magnets: their pull on the sticks, as forces into the plant.
        self.magnets = None
        if pp.magnet_pairs:
            body_index = {name: int(body.index()) for name, body in pp.object_bodies.items()}
            q_start = {name: joint.position_start() for name, joint in pp.object_joints.items()}
            attraction = MagneticAttraction(
                pp.magnet_pairs, pp.magnet_bonds, body_index, q_start, plant.num_multibody_states()
            )
            self.magnets = builder.AddNamedSystem("magnetic_attraction", attraction)
            builder.Connect(plant.get_state_output_port(), self.magnets.get_input_port())
            builder.Connect(self.magnets.get_output_port(), plant.get_applied_spatial_force_input_port())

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
        # A judge, not perception: how deep objects sink into the static surfaces (reports, tests).
        self.penetration = builder.AddNamedSystem(
            "penetration_monitor", PenetrationMonitor(*object_and_static_geometries(pp))
        )
        builder.Connect(scene_graph.get_query_output_port(), self.penetration.get_input_port())
        builder.ExportOutput(plant.get_contact_results_output_port(), "contact_results")
        self.diagram = builder.Build()
        self.diagram.set_name("physical_world")
        self.fingers = FingerContacts(plant, pp.arm, [pp.object_bodies[s.name] for s in scenario.objects])
        self.grasp = GraspMonitor()  # the grasp's state and its reason in words (world/grasp.py)
        self.joined: set[tuple[str, str]] = set()  # the stick pairs bonded now
        self.magnet_events: list[dict] = []  # joins and breaks since initialize(), with time and load
        # The largest load a bond carried since initialize(), sampled, and held for BREAK_HOLD.
        self.peak_bond_load = {"pull": 0.0, "shear": 0.0, "moment": 0.0, "held_pull": 0.0, "held_moment": 0.0}
        self._recent_loads: list = []
        self._supervised_at = -np.inf
        self.resets: list[str] = []  # the state writes since initialize() (reset_object, reset_robot)
        self.task: str | None = None  # the task running (a solve): no state writes then

    # ----------------------------------------------------------------------------------------
    # Between-step supervision: grasp and magnets

    def initialize(self, world_context) -> None:
        plant_context = self.diagram.GetMutableSubsystemContext(self.plant, world_context)
        deactivate_all_constraints(self.pp, plant_context)
        self.held_register.set_held(self.diagram.GetMutableSubsystemContext(self.held_register, world_context), -1)
        if self.magnets is not None:
            magnets_context = self.diagram.GetMutableSubsystemContext(self.magnets, world_context)
            for k in range(len(self.pp.magnet_bonds)):
                self.magnets.set_bonded_pair(magnets_context, k, -1)
                self.magnets.set_broken_at(magnets_context, k, -np.inf)
                self.magnets.set_overloaded_since(magnets_context, k, np.inf)
        self.joined = set()
        self.magnet_events = []
        self.peak_bond_load = dict.fromkeys(self.peak_bond_load, 0.0)
        self._recent_loads = []
        self._supervised_at = -np.inf
        self.resets = []
        self.grasp.reset()
        self.penetration.reset(self.diagram.GetMutableSubsystemContext(self.penetration, world_context))

    # ----------------------------------------------------------------------------------------
    # Writes of the simulated state. During a task (a solve, from begin_task) the world changes by
    # simulation only: a write raises StateWriteDuringTask. Between learning episodes an
    # experimenter may still put things back; each such write goes through here and is counted,
    # in words, until the next initialize() (a fresh context).

    def begin_task(self, what: str) -> None:
        """From now on (until :meth:`end_task`) the state changes only by simulation."""
        self.task = what

    def end_task(self) -> None:
        self.task = None

    def _refuse_during_task(self, write: str) -> None:
        if self.task is not None:
            raise StateWriteDuringTask(
                f"{write} during {self.task}: once a task runs, the physical world changes only by simulation"
            )

    def reset_object(self, world_context, name: str, X_WO, why: str) -> None:
        """Put object ``name`` at ``X_WO`` at rest (a write, counted with ``why``; refused during a task)."""
        self._refuse_during_task(f"putting the {name} at a pose ({why})")
        self.pp.set_object_pose(self.plant_context(world_context), name, X_WO)
        self.resets.append(f"{why}: the {name} put at a pose")

    def reset_grip(self, world_context, name: str, X_WO, why: str) -> None:
        """Put object ``name`` at ``X_WO`` at rest between the fingers and close them on it (a
        write, counted with ``why``; refused during a task): an experimenter's hand puts it into
        the robot's closed hand. The lock engages at once; the supervisor lets go if the
        fingers, commanded closed, do not squeeze it within RELEASE_AFTER. Raises ValueError if
        the object at ``X_WO`` is not between the fingers."""
        self._refuse_during_task(f"putting the {name} into the hand ({why})")
        ctx = self.plant_context(world_context)
        self.pp.set_object_pose(ctx, name, X_WO)
        query_context = self.diagram.GetMutableSubsystemContext(self.scene_graph, world_context)
        body = self.pp.object_bodies[name]
        fingers_closed_on(
            self.plant, ctx, self.scene_graph.get_query_output_port(), query_context, self.pp.arm, body, FINGER_OPEN
        )
        index = self.scenario.object_names().index(name)
        retarget_grasp(self.pp, ctx, name)
        self.held_register.set_held(self.diagram.GetMutableSubsystemContext(self.held_register, world_context), index)
        self.grasp.lost_at = None
        self.grasp.reason = f"put into the closed hand ({why}): the {name}"
        self.resets.append(f"{why}: the {name} put at a pose in the closed hand")

    def reset_robot(self, world_context, why: str, base=None, arm=None) -> None:
        """Put the base at ``base`` (x, y, θ) and/or the arm at ``arm`` (a write, counted; refused
        during a task)."""
        self._refuse_during_task(f"putting the robot in a posture ({why})")
        ctx = self.plant_context(world_context)
        if base is not None:
            self.pp.set_base_pose(ctx, base)
        if arm is not None:
            self.pp.set_arm_positions(ctx, arm)
        self.resets.append(f"{why}: the robot put in a posture")

    def supervise(self, world_context) -> None:
        """Apply the grasp by contact (world/grasp.py) and bond magnetic ends that touch, break
        overloaded bonds.

        The robot means to hold while its ``grasp`` and ``gripper`` commands are both high; the
        lock engages on the object both fingers then squeeze (each ≥ PRESS_THRESHOLD, for
        ENGAGE_AFTER), and lets go when either command falls or the squeeze has been lost for
        RELEASE_AFTER.
        """
        plant_context = self.diagram.GetMutableSubsystemContext(self.plant, world_context)
        held_context = self.diagram.GetMutableSubsystemContext(self.held_register, world_context)
        held = self.held_register.held(held_context)
        want = self._command(world_context, "grasp", 0.5) and self._command(world_context, "gripper", GRIPPER_CLOSED)
        results = self.plant.get_contact_results_output_port().Eval(plant_context) if want else None
        inward = self.fingers.inward(plant_context) if want else None
        names = self.scenario.object_names()
        now = float(world_context.get_time())
        hold = self.grasp.decide(now, held, want, self.fingers, results, inward, names)
        if hold != held:
            if held >= 0:
                release_grasp(self.pp, plant_context)
            if hold >= 0:
                retarget_grasp(self.pp, plant_context, names[hold])
            self.held_register.set_held(held_context, hold)
        self._join_magnets(world_context, plant_context)

    def _command(self, world_context, name: str, above: float) -> bool:
        """Whether command input ``name`` (grasp, gripper) is above ``above``; unconnected is low."""
        port = self.diagram.GetInputPort(name)
        return bool(port.HasValue(world_context) and port.Eval(world_context)[0] > above)

    def finger_presses(self, world_context) -> dict:
        """The fingers' normal forces (N, r and l) on each object they touch now, by name."""
        ctx = self.plant_context(world_context)
        results = self.plant.get_contact_results_output_port().Eval(ctx)
        names = self.scenario.object_names()
        return {names[i]: p.normal.copy() for i, p in self.fingers.presses(results, self.fingers.inward(ctx)).items()}

    def _join_magnets(self, world_context, plant_context) -> None:
        """Bond magnetic ends that touch; break bonds overloaded for BREAK_HOLD."""
        if self.magnets is None:
            return
        magnets_context = self.diagram.GetMutableSubsystemContext(self.magnets, world_context)
        time = float(world_context.get_time())
        pairs = self.pp.magnet_pairs
        # The runner supervises before and after each advance: once per instant is enough (a
        # bond's load costs a look at the plant's next step, ~1 ms).
        again = time == self._supervised_at
        self._supervised_at = time
        for k, (bond, held) in enumerate(zip(self.pp.magnet_bonds, self.magnets.bonded_pairs(magnets_context))):
            if held >= 0:
                if again:
                    continue
                load = self._bond_load(world_context, plant_context, bond, pairs[held])
                self._note_load(load)
                since = self.magnets.overloaded_since(magnets_context, k)
                if not load.overloaded():
                    self.magnets.set_overloaded_since(magnets_context, k, np.inf)
                elif since == np.inf:
                    self.magnets.set_overloaded_since(magnets_context, k, time)
                elif time - since >= BREAK_HOLD - 1e-9:
                    break_bond(self.plant, plant_context, bond)
                    self.magnets.set_bonded_pair(magnets_context, k, -1)
                    self.magnets.set_broken_at(magnets_context, k, time)
                    self.magnets.set_overloaded_since(magnets_context, k, np.inf)
                    self.joined.discard((bond.a, bond.b))
                    self.magnet_events.append({"t": time, "event": "break", "pair": (bond.a, bond.b), **vars(load)})
                continue
            X_WA = self.pp.object_pose(plant_context, bond.a)
            X_WB = self.pp.object_pose(plant_context, bond.b)
            if time < self.magnets.broken_at(magnets_context, k) + REJOIN_AFTER:
                continue
            candidates = [(i, p) for i, p in enumerate(pairs) if (p.a, p.b) == (bond.a, bond.b)]
            V_WA = self.pp.object_bodies[bond.a].EvalSpatialVelocityInWorld(plant_context)
            V_WB = self.pp.object_bodies[bond.b].EvalSpatialVelocityInWorld(plant_context)
            for i, pair in candidates:
                if pair.touching(X_WA, X_WB, V_WA, V_WB):
                    bodies = (self.pp.object_bodies[bond.a], self.pp.object_bodies[bond.b])
                    form_bond(self.plant, plant_context, bond, pair, *bodies)
                    self.magnets.set_bonded_pair(magnets_context, k, i)
                    self.joined.add((bond.a, bond.b))
                    gap, angle = pair.alignment(X_WA, X_WB)
                    self.magnet_events.append(
                        {"t": time, "event": "join", "pair": (bond.a, bond.b), "gap": gap, "angle": angle}
                    )
                    break

    def _bond_load(self, world_context, plant_context, bond, pair):
        """The bond's load, measured on the stick the hand does not hold (the hand's forces on
        the held one are not known to the measurement); the other bonds' pull on it subtracted."""
        held = self.held_register.held(self.diagram.GetMutableSubsystemContext(self.held_register, world_context))
        on = bond.a if held >= 0 and self.scenario.objects[held].name == bond.b else bond.b
        magnets_context = self.diagram.GetMutableSubsystemContext(self.magnets, world_context)
        applied = self.magnets.get_output_port().Eval(magnets_context)
        return bond_load(self.plant, plant_context, bond, pair, on=on, applied=applied)

    def _note_load(self, load) -> None:
        peak = self.peak_bond_load
        for key in ("pull", "shear", "moment"):
            peak[key] = max(peak[key], getattr(load, key))
        self._recent_loads = (self._recent_loads + [load])[-int(round(BREAK_HOLD / 0.01)) - 1 :]
        peak["held_pull"] = max(peak["held_pull"], min(x.pull for x in self._recent_loads))
        peak["held_moment"] = max(peak["held_moment"], min(x.moment for x in self._recent_loads))

    def bond_loads(self, world_context) -> dict:
        """The load each bond carries now (world/magnets.py BondLoad), by stick pair."""
        if self.magnets is None:
            return {}
        plant_context = self.plant_context(world_context)
        held = self.magnets.bonded_pairs(self.diagram.GetMutableSubsystemContext(self.magnets, world_context))
        return {
            (b.a, b.b): self._bond_load(world_context, plant_context, b, self.pp.magnet_pairs[i])
            for b, i in zip(self.pp.magnet_bonds, held)
            if i >= 0
        }

    def max_penetration(self, world_context) -> tuple[float, float, str | None]:
        """(depth m, simulated time s, object name or None) of the deepest penetration of an
        object into a static surface sampled since initialize() (world/penetration.py)."""
        depth, t, which = self.penetration.get_output_port().Eval(
            self.diagram.GetSubsystemContext(self.penetration, world_context)
        )
        return float(depth), float(t), (self.scenario.objects[int(which)].name if which >= 0 else None)

    def object_poses(self, plant_context) -> np.ndarray:
        poses = [pose_to_vector(self.pp.object_pose(plant_context, s.name)) for s in self.scenario.objects]
        return np.concatenate(poses) if poses else np.zeros(0)

    def plant_context(self, world_context):
        return self.diagram.GetMutableSubsystemContext(self.plant, world_context)


def _feedthrough_affine(D: np.ndarray, y0: np.ndarray) -> AffineSystem:
    """y = D u + y0, stateless."""
    return AffineSystem(np.zeros((0, 0)), np.zeros((0, D.shape[1])), np.zeros(0), np.zeros((D.shape[0], 0)), D, y0)
