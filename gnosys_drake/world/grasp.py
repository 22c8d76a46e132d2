"""Grasping by contact (physical world): what the two fingers squeeze, read from the plant's
contact results.

The fingers' PD servos are commanded closed (world/physical.py) and stop on whatever they meet;
friction between the fingers and the object holds it. For numerical robustness a lock (the
distance-constraint truss of :func:`~gnosys_drake.world.plant.retarget_grasp`) may tie the
object to the gripper, but only while both fingers (bodies ``katana_finger_r_link`` and
``katana_finger_l_link``) press on it with a normal force of at least PRESS_THRESHOLD each, the
two normal forces on the object pointing against each other (squeezed between them, not touched
from outside). :class:`GraspMonitor` engages the lock once that squeeze has lasted ENGAGE_AFTER
while the robot means to hold (the ``grasp`` and ``gripper`` commands high) and lets go when
either command falls or the squeeze has been lost for RELEASE_AFTER. Nothing is held through
open fingers or from a distance: an object the fingers do not press is never locked.

Point contact (PointPairContactInfo) and hydroelastic contact (HydroelasticContactInfo) are
read alike: the force each finger puts on each object and its normal component.
(docs/decisions.md, "Grasping by contact".)
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

FINGER_BODIES = ("katana_finger_r_link", "katana_finger_l_link")
FINGER_JOINTS = ("katana_r_finger", "katana_l_finger")  # the joints that turn them, in that order
# Each finger's pad faces the other along its link's −y (models/sdf/katana.sdf: the pad box sits at
# +0.02 m on each link's y, the links mirrored), so the pad's inward normal is −y of its link.
# Each finger must press on the object at least this hard along its pad's normal (N). The
# fingers' PD servos saturate at their 0.5 N m effort limit on anything they close on: ~5.9 N at
# the fingertips, 0.085 m from the finger joints (the squeezes measured are in docs/decisions.md,
# "Grasping by contact"). A hand resting on an object, or brushing it, presses along its
# approach, not along the pads' normals; PRESS_THRESHOLD sits well below a squeeze.
PRESS_THRESHOLD = 2.5  # N
# Once held, the object is kept while both fingers still press it at least this hard (N): the
# fingers squeeze a box stick across its edges (the closing line leans 50° from its faces at a
# 40° approach) and slide slowly round them under the lock; their press wavers about 2.5 N.
HOLD_THRESHOLD = 1.0
# The lock engages once the squeeze has lasted this long (s; the supervisor looks every 10 ms):
# the first finger to arrive pushes the object toward the other, and a finger closing on an edge
# chatters (on and off the stick from one 10 ms look to the next).
ENGAGE_AFTER = 0.01
# A held object is let go once the fingers have not squeezed it for this long (s); shorter losses
# (a finger chattering on an edge while the hand moves) keep the hold.
RELEASE_AFTER = 0.05


@dataclass
class FingerPress:
    """What the two fingers do to one object: per finger (r, l), the force it puts on the object
    along its pad's inward normal (N; negative if the object is pushed against the pad's back),
    and the whole force (N, world frame, friction included)."""

    normal: np.ndarray  # (2,)
    force: np.ndarray  # (2, 3)

    @property
    def squeezed(self) -> bool:
        """Both fingers press at least PRESS_THRESHOLD on it, toward each other."""
        return bool(np.min(self.normal) >= PRESS_THRESHOLD)

    @property
    def still_squeezed(self) -> bool:
        """Both fingers press at least HOLD_THRESHOLD on it (a held object is kept)."""
        return bool(np.min(self.normal) >= HOLD_THRESHOLD)

    def words(self) -> str:
        return f"{self.normal[0]:.1f} N / {self.normal[1]:.1f} N"


class FingerContacts:
    """Reads, out of a MultibodyPlant's ContactResults, how the fingers press on the objects.

    ``object_bodies`` is each object's RigidBody in the scenario's order.
    """

    def __init__(self, plant, arm, object_bodies: list):
        self._plant = plant
        self._fingers = [plant.GetBodyByName(n, arm) for n in FINGER_BODIES]
        self._finger_of = {int(b.index()): k for k, b in enumerate(self._fingers)}
        self._object_of = {int(body.index()): i for i, body in enumerate(object_bodies)}
        self._body_of_geometry = {}
        for body in self._fingers + list(object_bodies):
            for gid in plant.GetCollisionGeometriesForBody(body):
                self._body_of_geometry[gid.get_value()] = int(body.index())

    def inward(self, plant_context) -> np.ndarray:
        """(2, 3): each finger pad's inward normal in the world (−y of its link)."""
        return np.array([-b.EvalPoseInWorld(plant_context).rotation().matrix()[:, 1] for b in self._fingers])

    def presses(self, contact_results, inward: np.ndarray) -> dict[int, FingerPress]:
        """Every object a finger touches (by index), with what each finger does to it;
        ``inward`` from :meth:`inward`."""
        out: dict[int, FingerPress] = {}

        def add(finger_body: int, object_body: int, f_on_object: np.ndarray) -> None:
            i = self._object_of[object_body]
            k = self._finger_of[finger_body]
            press = out.setdefault(i, FingerPress(np.zeros(2), np.zeros((2, 3))))
            press.force[k] += f_on_object
            press.normal[k] += float(f_on_object @ inward[k])

        for n in range(contact_results.num_point_pair_contacts()):
            info = contact_results.point_pair_contact_info(n)
            a, b = int(info.bodyA_index()), int(info.bodyB_index())
            pair = self._pair(a, b)
            if pair is None:
                continue
            f_B = np.asarray(info.contact_force())  # the force on B, at the contact point
            add(*pair, f_B if pair[1] == b else -f_B)
        for n in range(contact_results.num_hydroelastic_contacts()):
            info = contact_results.hydroelastic_contact_info(n)
            surface = info.contact_surface()
            a = self._body_of_geometry.get(surface.id_M().get_value())
            b = self._body_of_geometry.get(surface.id_N().get_value())
            pair = None if a is None or b is None else self._pair(a, b)
            if pair is None:
                continue
            f_A = np.asarray(info.F_Ac_W().translational())  # the force on M's body, at the centroid
            add(*pair, f_A if pair[1] == a else -f_A)
        return out

    def squeezed(self, contact_results, inward) -> tuple[int, dict[int, FingerPress]]:
        """(the object both fingers squeeze, the hardest-pressed if several, or −1; every press)."""
        presses = self.presses(contact_results, inward)
        best, best_force = -1, 0.0
        for i, press in presses.items():
            if press.squeezed and np.min(press.normal) > best_force:
                best, best_force = i, float(np.min(press.normal))
        return best, presses

    def _pair(self, a: int, b: int):
        """(finger body, object body) if the contact is between a finger and an object."""
        if a in self._finger_of and b in self._object_of:
            return a, b
        if b in self._finger_of and a in self._object_of:
            return b, a
        return None


@dataclass
class GraspMonitor:
    """The grasp's state between supervisor calls: what is squeezed since when, when the held
    object's squeeze was lost, and the reason of the last decision in words (reports, tests)."""

    squeezing: int = -1
    squeezing_since: float = 0.0
    lost_at: float | None = None
    reason: str = "open: nothing in the hand"
    events: list = field(default_factory=list)  # (t, "hold"/"let go", object index, reason)

    def reset(self) -> None:
        self.squeezing, self.squeezing_since, self.lost_at = -1, 0.0, None
        self.reason = "open: nothing in the hand"
        self.events = []

    def decide(self, now: float, held: int, want: bool, fingers: FingerContacts, contact_results, inward, names) -> int:
        """The object to hold after this call (−1 none), from the commands (``want``: grasp and
        gripper both high), what is held now and the fingers' presses (``inward``: the pads'
        normals, FingerContacts.inward)."""
        if not want and held < 0:
            self.squeezing = -1
            self.reason = "open: nothing in the hand"
            return -1
        if not want:
            self.lost_at = None
            self.reason = f"let go: the {names[held]} (the command to hold fell)"
            self.events.append((now, "let go", held, self.reason))
            return -1
        index, presses = fingers.squeezed(contact_results, inward)
        if held >= 0:
            press = presses.get(held)
            if press is not None and press.still_squeezed:
                self.lost_at = None
                self.reason = f"squeezed {press.words()}: the {names[held]}"
                return held
            if self.lost_at is None:
                self.lost_at = now
            words = "no finger touches it" if press is None else f"{press.words()}"
            if now - self.lost_at < RELEASE_AFTER - 1e-9:
                self.reason = f"squeeze lost for {1000 * (now - self.lost_at):.0f} ms ({words}): the {names[held]}"
                return held
            self.lost_at = None
            self.reason = f"let go: the {names[held]} (not squeezed for {1000 * RELEASE_AFTER:.0f} ms, {words})"
            self.events.append((now, "let go", held, self.reason))
            return -1
        if index < 0 or index != self.squeezing:
            self.squeezing, self.squeezing_since = index, now
        if index < 0:
            touched = ", ".join(f"the {names[i]} {p.words()}" for i, p in sorted(presses.items()))
            self.reason = "closed, nothing squeezed" + (f" (pressed: {touched})" if touched else "")
            return -1
        press = presses[index]
        if now - self.squeezing_since >= ENGAGE_AFTER - 1e-9:
            self.lost_at = None
            self.reason = f"squeezed {press.words()}: the {names[index]}"
            self.events.append((now, "hold", index, self.reason))
            return index
        self.reason = f"squeezing {press.words()} for {1000 * (now - self.squeezing_since):.0f} ms: the {names[index]}"
        return -1


# How far the fingers are put into an object they are closed on by an experimenter's reset (m): a
# hair, so that the first simulation step already finds them pressing.
RESET_PRESS_DEPTH = 2e-4


def fingers_closed_on(plant, plant_context, query_port, query_context, arm, body, open_angle: float) -> np.ndarray:
    """The two finger angles (rad) at which each finger, closing from ``open_angle``, presses
    RESET_PRESS_DEPTH into ``body`` where it now lies (signed distances from SceneGraph,
    bisection). For putting an object into the closed hand by a reset (between learning
    episodes, or a test's set-up); raises ValueError if the object is in the way of the open
    fingers or not between them. Leaves the fingers at those angles, at rest."""
    targets = plant.GetCollisionGeometriesForBody(body)
    angles = np.zeros(2)
    for k, name in enumerate(FINGER_BODIES):
        joint = plant.GetJointByName(FINGER_JOINTS[k], arm)
        geometries = plant.GetCollisionGeometriesForBody(plant.GetBodyByName(name, arm))

        def gap(angle: float) -> float:
            joint.set_angle(plant_context, angle)
            query = query_port.Eval(query_context)
            return (
                min(query.ComputeSignedDistancePairClosestPoints(a, b).distance for a in geometries for b in targets)
                + RESET_PRESS_DEPTH
            )

        lo, hi = joint.position_lower_limits()[0], open_angle
        if gap(hi) <= 0:
            raise ValueError(f"the {body.name()} is in the way of the open {name}")
        if gap(lo) > 0:
            raise ValueError(f"the {body.name()} is not between the fingers: the {name} closes on air")
        for _ in range(20):  # 0.74 rad / 2^20: under a micrometre at the fingertip
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if gap(mid) <= 0 else (lo, mid)
        angles[k] = lo
        joint.set_angle(plant_context, lo)
        joint.set_angular_rate(plant_context, 0.0)
    return angles
