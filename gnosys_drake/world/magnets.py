"""Magnetic stick ends in the physical world: an attraction, a bond where the ends touch, a break.

Three parts, all physics (the Mind never reads ``magnetic``; docs/decisions.md, "Magnets as
forces"):

- **Attraction.** Each magnetic end face carries four poles; a pole of one end pulls the
  matching pole of another magnetic end (the one it meets when the two lie end to end) with

      F(d) = F_MAX · (D0 / (D0 + d))² · taper(d),   taper = 1 for d ≤ R_FULL, falling linearly
                                                    to 0 at RANGE,

  split evenly over the four poles (d the pole-to-pole distance). Equal and opposite forces at
  the poles, so ends near each other are drawn together *and* turned face to face.
  :class:`MagneticAttraction` computes them as ``ExternallyAppliedSpatialForce`` for the plant's
  ``applied_spatial_force`` input.
- **Bond.** Where two ends touch (their face centres within JOIN_GAP, their axes within
  JOIN_ANGLE of end to end, at rest against each other within JOIN_SPEED), the world's
  supervisor switches on a truss of nine compliant distance constraints (SAP, implicit, so stiff
  links are stable at the plant's 2 ms) between three points of each stick near the joint (two
  triangles round the axis), at their lengths of that moment. The pair then moves as one tool;
  its attraction is off (the bond stands for the magnets in contact).
- **Break.** The bond's load is measured on the stick the hand does not hold, by Newton–Euler:
  the force and moment that stick's motion in the plant's last step took, less gravity, its
  contacts and the applied forces, is what the bond exerted on it (:func:`bond_load`; the axial
  pull, the shear and the bending moment about the joint). When the pull exceeds BREAK_PULL, or
  the bending BREAK_MOMENT, for BREAK_HOLD, the supervisor switches the bond off and the sticks
  come apart (their attraction acts again).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import DistanceConstraintParams, ExternallyAppliedSpatialForce
from pydrake.multibody.tree import BodyIndex
from pydrake.systems.framework import LeafSystem

from .scenario import ObjectSpec

# Attraction (the force law above). 3 N at contact draws a 50 g stick lying on the table (its
# friction is 0.5 × 0.05 kg × g = 0.25 N) from 4 cm away: F(3 cm) = 0.48 N, F(4 cm) = 0.33 N.
MAGNET_PULL_MAX = 3.0  # N, F(0), all four poles together
MAGNET_PULL_SCALE = 0.02  # m, D0: the force halves by 0.8 cm, quarters by 2 cm
MAGNET_FULL_RANGE = 0.04  # m, R_FULL: beyond it the force tapers off ...
MAGNET_RANGE = 0.05  # m, ... to nothing at RANGE
POLE_OFFSET = 0.35  # poles at ± this share of the thickness from the axis, in y and z
# Bond: where the ends touch and face each other.
JOIN_GAP = 0.001  # m between the two end faces' centres
JOIN_ANGLE = np.deg2rad(1.5)  # between the pair's relative orientation and end to end
JOIN_SPEED = 0.02  # m/s: the faces at rest against each other (a bond formed mid-bounce is torn)
# The links: stiff enough that the joined tool is as rigid as a weld to the robot (at 1e5 N/m a
# link the couple's lift saw the other stick rise 2.9 cm for the hand's 4.9: judged not joined),
# damped (time constant 0.4 ms).
BOND_STIFFNESS = 1e6  # N/m per link
BOND_DAMPING = 400.0  # N s/m per link
# Break: the bond lets go when its axial pull exceeds BREAK_PULL, or its bending moment
# BREAK_MOMENT, for BREAK_HOLD (three supervisions): a load held that long pulls the faces apart,
# where an impact's spike lasts a step or two. Betty's hook loads it with at most 15 N held (75 N
# in single samples, as the arm swings the 0.60 m tool into the pushing posture); bending held
# above 1.2 N m only in the couple's last centimetre down, which tears the bond formed on the way
# (the other stick's far end on the table) and it re-forms at rest 0.11 s later (docs/decisions.md). A torn bond may
# form again REJOIN_AFTER later, where its ends then touch at rest (at once, the torn faces would
# re-bond in the very supervision that tore them, under the load that tore them).
BREAK_PULL = 30.0  # N
BREAK_MOMENT = 1.2  # N m
BREAK_HOLD = 0.03  # s
REJOIN_AFTER = 0.1  # s
# The truss's points: on each stick a triangle round the axis, BOND_INSET in from its end face,
# of radius BOND_RADIUS; the two triangles turned 60° from each other.
BOND_INSET = 0.008  # m
BOND_LINKS = 9
BOND_RADIUS = 0.007  # m


@dataclass
class MagnetPair:
    """One way two magnetic sticks can join: end ``end_a`` of ``a`` to end ``end_b`` of ``b``."""

    a: str
    b: str
    end_a: int  # −1 or +1: which end (x = end·length/2 in the stick's frame)
    end_b: int
    X_AB: RigidTransform  # the pose of b in a's frame when joined, faces touching
    length_a: float
    length_b: float
    thickness: float

    def face_a(self) -> np.ndarray:
        """The centre of a's end face, in a's frame."""
        return np.array([self.end_a * self.length_a / 2, 0.0, 0.0])

    def face_b(self) -> np.ndarray:
        return np.array([self.end_b * self.length_b / 2, 0.0, 0.0])

    def poles(self) -> tuple[np.ndarray, np.ndarray]:
        """(poles of a's end in a's frame, the matching poles of b's end in b's frame), 4 × 3
        each: pole k of a lies on pole k of b when the pair is end to end."""
        h = POLE_OFFSET * self.thickness
        p_A = np.array([self.face_a() + [0.0, sy * h, sz * h] for sy in (-1, 1) for sz in (-1, 1)])
        X_BA = self.X_AB.inverse()
        return p_A, np.array([X_BA @ p for p in p_A])

    def alignment(self, X_WA: RigidTransform, X_WB: RigidTransform) -> tuple[float, float]:
        """(distance between the two end faces' centres, angle from end to end) at these poses."""
        gap = float(np.linalg.norm(X_WA @ self.face_a() - X_WB @ self.face_b()))
        R_error = (self.X_AB.rotation().inverse() @ X_WA.rotation().inverse() @ X_WB.rotation()).matrix()
        angle = float(np.arccos(np.clip((np.trace(R_error) - 1.0) / 2.0, -1.0, 1.0)))
        return gap, angle

    def touching(self, X_WA: RigidTransform, X_WB: RigidTransform, V_WA=None, V_WB=None) -> bool:
        """The end faces touch, face each other and (given the sticks' spatial velocities) rest
        against each other: where a bond forms."""
        gap, angle = self.alignment(X_WA, X_WB)
        if not (gap < JOIN_GAP and angle < JOIN_ANGLE):
            return False
        if V_WA is None:
            return True
        v_a = V_WA.Shift(X_WA.rotation() @ self.face_a()).translational()
        v_b = V_WB.Shift(X_WB.rotation() @ self.face_b()).translational()
        return bool(np.linalg.norm(v_b - v_a) < JOIN_SPEED)


@dataclass
class Bond:
    """The truss that holds two magnetic sticks together once their ends touch: one per pair of
    magnetic sticks (two sticks touch at one pair of ends at a time), nine distance constraints
    whose points and rest lengths are set in the plant's context at each join."""

    a: str
    b: str
    constraints: list = field(default_factory=list)  # MultibodyConstraintId, 9


def magnet_pairs(magnetic: list[ObjectSpec]) -> list[MagnetPair]:
    """Every way two of the ``magnetic`` sticks can join (four end pairs per two sticks)."""
    out = []
    for sa, sb in itertools.combinations(magnetic, 2):
        for end_a, end_b in itertools.product((-1, 1), (-1, 1)):
            # b continues a beyond a's end `end_a`; b's end `end_b` touches it, so b points
            # away: b's axis is a's if b's touching end faces back (end_b = −end_a), else reversed.
            flip = RotationMatrix() if end_b == -end_a else RotationMatrix.MakeZRotation(np.pi)
            offset = end_a * (sa.length / 2 + sb.length / 2)
            X_AB = RigidTransform(flip, [offset, 0.0, 0.0])
            thickness = min(sa.thickness, sb.thickness)
            out.append(MagnetPair(sa.name, sb.name, end_a, end_b, X_AB, sa.length, sb.length, thickness))
    return out


def declare_bonds(plant, bodies: dict, magnetic: list[ObjectSpec]) -> list[Bond]:
    """Before Finalize: one bond per pair of magnetic sticks, nine placeholder distance
    constraints (retargeted at each join, :func:`form_bond`; inactive until then)."""
    bonds = []
    for sa, sb in itertools.combinations(magnetic, 2):
        bond = Bond(sa.name, sb.name)
        for _ in range(BOND_LINKS):
            a, b = bodies[sa.name], bodies[sb.name]
            cid = plant.AddDistanceConstraint(a, [0.0, 0.0, 0.0], b, [0.1, 0.0, 0.0], 0.1, BOND_STIFFNESS, BOND_DAMPING)
            bond.constraints.append(cid)
        bonds.append(bond)
    return bonds


def _bond_points(pair: MagnetPair) -> tuple[np.ndarray, np.ndarray]:
    """The truss's three points on a and three on b (each stick's frame), round the joint."""

    def triangle(side: float, start: float) -> np.ndarray:
        angles = start + np.deg2rad([0.0, 120.0, 240.0])
        x = pair.face_a()[0] + side * pair.end_a * BOND_INSET
        return np.array([[x, BOND_RADIUS * np.cos(t), BOND_RADIUS * np.sin(t)] for t in angles])

    X_BA = pair.X_AB.inverse()
    return triangle(-1.0, np.pi / 2), np.array([X_BA @ p for p in triangle(1.0, np.pi / 6)])


def _links(pair: MagnetPair) -> list:
    """The truss's nine links (point on a, point on b): each of a's three points to each of b's.
    (Six, an octahedron, are rigid too and cost SAP less, 0.34 against 0.52 s wall per simulated
    second bonded; with them Betty's hook failed a grasp of the pushed ball once, 4.9 cm off.)"""
    p_A, p_B = _bond_points(pair)
    return list(itertools.product(p_A, p_B))


def form_bond(plant, context, bond: Bond, pair: MagnetPair, body_a, body_b) -> None:
    """Switch ``bond`` on for ``pair``, its links at the lengths of the two ends *flush*: b at
    ``pair.X_AB`` in a's frame, the end faces touching face to face, centre on centre. Magnets on
    flat end faces pull the faces flat against each other, so the joint's rest shape is the
    straight pair whatever small offset (< JOIN_GAP) and bend (< JOIN_ANGLE) the ends met with;
    the links draw them flush within a few steps (the free stick moves a fraction of a
    millimetre). Held at the pose they met in, a pair that met bent by 1° (the held stick
    tilted in the grip, the other's end lifted to it by the magnets) lay on the table as a tent,
    its centre 2.7 mm off end to end (docs/decisions.md). Flush, the faces overlap by nothing,
    so the bond carries no preload at rest either (6.6 N with the contact's overlap kept)."""
    for cid, (p, q) in zip(bond.constraints, _links(pair)):
        length = float(np.linalg.norm(p - pair.X_AB @ q))
        params = DistanceConstraintParams(body_a.index(), p, body_b.index(), q, length, BOND_STIFFNESS, BOND_DAMPING)
        plant.SetDistanceConstraintParams(context, cid, params)
        plant.SetConstraintActiveStatus(context, cid, True)


def break_bond(plant, context, bond: Bond) -> None:
    for cid in bond.constraints:
        plant.SetConstraintActiveStatus(context, cid, False)


@dataclass
class BondLoad:
    """What a bond carries (:func:`bond_load`): ``pull`` (N) the axial force separating the
    faces (negative: pressing them together), ``shear`` (N) across the axis, ``moment`` (N m)
    bending the joint (about b's end face's centre)."""

    pull: float
    shear: float
    moment: float

    def overloaded(self) -> bool:
        """Beyond what the magnets hold (BREAK_PULL, BREAK_MOMENT)."""
        return self.pull > BREAK_PULL or self.moment > BREAK_MOMENT


def bond_load(plant, context, bond: Bond, pair: MagnetPair, on: str | None = None, applied=()) -> BondLoad:
    """The load ``bond`` (formed for ``pair``) carried in the plant's last step, from the motion
    of one of its sticks (``on``, default b; the one the hand does not hold): Newton–Euler, the
    force and moment it took to move that stick as it moved, less gravity, its contacts with all
    but its partner (from the plant's contact results; the end faces' contact is the joint's) and
    the ``applied`` forces (ExternallyAppliedSpatialForce and the
    plant's generalized force input, if set), is what the bond exerted on it.

    (The links' own law, stiffness × stretch + damping × rate, does not give it: at these
    stiffnesses SAP treats them as near-rigid, and k × stretch read 2 kN while the tool swung.)"""
    on = bond.b if on is None else on
    body = plant.GetBodyByName(on)
    X_WO = body.EvalPoseInWorld(context)
    V_WO, A_WO = body.EvalSpatialVelocityInWorld(context), body.EvalSpatialAccelerationInWorld(context)
    M_O = body.CalcSpatialInertiaInBodyFrame(context)
    R = X_WO.rotation().matrix()
    I_W = R @ M_O.CalcRotationalInertia().CopyToFullMatrix3() @ R.T  # about the body origin (its centre)
    m, w = M_O.get_mass(), V_WO.rotational()
    force = m * A_WO.translational() - m * plant.gravity_field().gravity_vector()
    moment = I_W @ A_WO.rotational() + np.cross(w, I_W @ w)  # about the body origin
    origin = X_WO.translation()

    def external(f, at):  # take a force ``f`` applied at ``at`` (world) off
        nonlocal force, moment
        force = force - f
        moment = moment - np.cross(at - origin, f)

    # The two end faces touch while bonded: their contact and the bond's links carry the joint's
    # load together (SAP shares it between them), so it is the joint's, not an external force.
    # Taken off as external, a push with the joined tool, which presses the faces together, read
    # as the links' tension alone: 15–16 N "pull" for seconds at a time in the push step, 53 N pressing the
    # ball, and the bond broke by BREAK_PULL during the push (docs/decisions.md, "The bond's
    # load with its faces in contact").
    partner = plant.GetBodyByName(bond.a if on == bond.b else bond.b).index()
    results = plant.get_contact_results_output_port().Eval(context)
    for i in range(results.num_point_pair_contacts()):
        info = results.point_pair_contact_info(i)
        if partner in (info.bodyA_index(), info.bodyB_index()):
            continue
        if body.index() in (info.bodyA_index(), info.bodyB_index()):
            sign = 1.0 if info.bodyB_index() == body.index() else -1.0  # contact_force is on B
            external(sign * info.contact_force(), info.contact_point())
    for i in range(results.num_hydroelastic_contacts()):
        info = results.hydroelastic_contact_info(i)
        surface = info.contact_surface()
        ids = (surface.id_M(), surface.id_N())
        bodies = [plant.GetBodyFromFrameId(_frame_of(plant, context, g)) for g in ids]
        if any(b is not None and b.index() == partner for b in bodies):
            continue
        if any(b is not None and b.index() == body.index() for b in bodies):
            F = info.F_Ac_W()  # on the body of geometry M, at the centroid
            sign = 1.0 if bodies[0] is not None and bodies[0].index() == body.index() else -1.0
            external(sign * F.translational(), surface.centroid())
            moment = moment - sign * F.rotational()
    for f in applied:
        if f.body_index == body.index():
            external(f.F_Bq_W.translational(), X_WO @ f.p_BoBq_B)
            moment = moment - f.F_Bq_W.rotational()
    port = plant.get_applied_generalized_force_input_port()
    if port.HasValue(context):
        joint_forces = port.Eval(context)
        for j in plant.GetJointIndices():
            joint = plant.get_joint(j)
            if joint.child_body().index() == body.index() and joint.num_velocities() == 6:
                tau = joint_forces[joint.velocity_start() : joint.velocity_start() + 6]
                external(np.asarray(tau[3:]), origin)
                moment = moment - np.asarray(tau[:3])
    # What is left was the bond's, on this stick; as a load on b, about b's end face's centre.
    joint_point = plant.GetBodyByName(bond.b).EvalPoseInWorld(context) @ pair.face_b()
    moment_joint = moment + np.cross(origin - joint_point, force)
    if on != bond.b:
        force, moment_joint = -force, -moment_joint
    X_WA = plant.GetBodyByName(bond.a).EvalPoseInWorld(context)
    axis = X_WA.rotation() @ np.array([pair.end_a, 0.0, 0.0])  # out of a's end, toward b
    pull = float(-force @ axis)  # the bond holds b back: b is being pulled away by as much
    shear = float(np.linalg.norm(force + pull * axis))
    bending = float(np.linalg.norm(moment_joint - (moment_joint @ axis) * axis))
    return BondLoad(pull, shear, bending)


def _frame_of(plant, context, geometry_id):
    inspector = plant.get_geometry_query_input_port().Eval(context).inspector()
    return inspector.GetFrameId(geometry_id)


def attraction(d: float) -> float:
    """F(d) (N), the pull between two magnetic ends whose poles are ``d`` (m) apart (all poles)."""
    if d >= MAGNET_RANGE:
        return 0.0
    taper = 1.0 if d <= MAGNET_FULL_RANGE else (MAGNET_RANGE - d) / (MAGNET_RANGE - MAGNET_FULL_RANGE)
    return MAGNET_PULL_MAX * (MAGNET_PULL_SCALE / (MAGNET_PULL_SCALE + d)) ** 2 * taper


class MagneticAttraction(LeafSystem):
    """The magnets' pull as forces on the sticks (the force law of the module's doc).

    Input ``plant_state`` (the plant's positions and velocities: the sticks' poses are read off
    their free joints' quaternions and positions, which costs far less per step than the
    ``body_poses`` port's list of transforms); output ``magnet_forces`` (a list of
    ``ExternallyAppliedSpatialForce`` for the plant's ``applied_spatial_force``). Discrete state
    ``bonds``, per bond (stick pair) the index into ``pairs`` of the end pair it holds or −1,
    ``broken_at``, per bond the time of its last break (−inf: never), and ``overloaded_since``,
    per bond since when its load has been beyond the break's (+inf: it is not), written by the
    world's supervisor: a bonded pair's ends do not attract (the bond holds them).
    """

    def __init__(self, pairs: list[MagnetPair], bonds: list[Bond], body_index: dict, q_start: dict, state_size: int):
        """``body_index`` and ``q_start`` (where its free joint's [qw qx qy qz x y z] start in the
        plant's positions) per stick name; ``state_size`` the plant's state's size."""
        super().__init__()
        self._bond_of = [next(k for k, b in enumerate(bonds) if (b.a, b.b) == (p.a, p.b)) for p in pairs]
        self._bodies = [(BodyIndex(body_index[p.a]), BodyIndex(body_index[p.b])) for p in pairs]
        self._q_start = {BodyIndex(body_index[n]): q_start[n] for n in q_start}
        self._poles = [p.poles() for p in pairs]
        self._faces = [(p.face_a(), p.face_b()) for p in pairs]
        # A pole lies within this of its face's centre: faces farther apart than RANGE plus
        # twice this pull nothing (the cheap test that skips most pairs at most steps).
        self._reach = [MAGNET_RANGE + 2.0 * float(np.linalg.norm(p.poles()[0][0] - p.face_a())) for p in pairs]
        self.bonds_index = self.DeclareDiscreteState(-np.ones(len(bonds)))
        self.broken_index = self.DeclareDiscreteState(np.full(len(bonds), -np.inf))
        self.overloaded_index = self.DeclareDiscreteState(np.full(len(bonds), np.inf))
        self.DeclareVectorInputPort("plant_state", state_size)
        self.DeclareAbstractOutputPort(
            "magnet_forces", lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]), self._calc
        )

    def bonded_pairs(self, context) -> list[int]:
        """Per bond, the index of the end pair it holds, or −1."""
        return [int(round(v)) for v in context.get_discrete_state(self.bonds_index).get_value()]

    def set_bonded_pair(self, context, k: int, pair_index: int) -> None:
        state = context.get_mutable_discrete_state(self.bonds_index)
        values = state.get_value().copy()
        values[k] = float(pair_index)
        state.set_value(values)

    def broken_at(self, context, k: int) -> float:
        return float(context.get_discrete_state(self.broken_index).get_value()[k])

    def set_broken_at(self, context, k: int, time: float) -> None:
        _set(context, self.broken_index, k, time)

    def overloaded_since(self, context, k: int) -> float:
        return float(context.get_discrete_state(self.overloaded_index).get_value()[k])

    def set_overloaded_since(self, context, k: int, time: float) -> None:
        _set(context, self.overloaded_index, k, time)

    def _calc(self, context, output) -> None:
        x = self.get_input_port(0).Eval(context)
        bonded = context.get_discrete_state(self.bonds_index).get_value()
        forces = []
        for k, ((ia, ib), (p_A, p_B), (c_A, c_B)) in enumerate(zip(self._bodies, self._poles, self._faces)):
            if bonded[self._bond_of[k]] >= 0:
                continue
            qa = x[self._q_start[ia] : self._q_start[ia] + 7]
            qb = x[self._q_start[ib] : self._q_start[ib] + 7]
            # Cheap test first, in plain floats (the faces' centres lie on the sticks' x axes).
            fa, fb = _on_x_axis(qa, c_A[0]), _on_x_axis(qb, c_B[0])
            if math.dist(fa, fb) >= self._reach[k]:
                continue
            R_A, R_B = _rotation(qa[:4]), _rotation(qb[:4])
            spans = (p_B @ R_B.T + qb[4:]) - (p_A @ R_A.T + qa[4:])
            dists = np.linalg.norm(spans, axis=1)
            for p, q, span, d in zip(p_A, p_B, spans, dists):
                if d < 1e-9 or d >= MAGNET_RANGE:
                    continue
                f_W = attraction(float(d)) / len(p_A) * span / d  # on a, toward b's pole
                forces.append(_force(ia, p, f_W))
                forces.append(_force(ib, q, -f_W))
        output.set_value(forces)


def _on_x_axis(q, along: float) -> tuple[float, float, float]:
    """The world position of the point ``along`` the x axis of a body whose free joint's
    positions are ``q`` = [qw qx qy qz x y z] (a unit quaternion, as Drake keeps it)."""
    w, x, y, z, px, py, pz = (float(v) for v in q)
    n = w * w + x * x + y * y + z * z
    return (
        px + along * (1 - 2 * (y * y + z * z) / n),
        py + along * 2 * (x * y + w * z) / n,
        pz + along * 2 * (x * z - w * y) / n,
    )


def _rotation(wxyz) -> np.ndarray:
    """The rotation matrix of a quaternion [w x y z] (normalised first)."""
    w, x, y, z = np.asarray(wxyz, float) / np.linalg.norm(wxyz)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def _set(context, index, k: int, value: float) -> None:
    state = context.get_mutable_discrete_state(index)
    values = state.get_value().copy()
    values[k] = value
    state.set_value(values)


def _force(body_index, p_BoBq_B, f_W) -> ExternallyAppliedSpatialForce:
    out = ExternallyAppliedSpatialForce()
    out.body_index = body_index
    out.p_BoBq_B = np.asarray(p_BoBq_B, float)
    out.F_Bq_W = SpatialForce(np.zeros(3), np.asarray(f_W, float))
    return out
