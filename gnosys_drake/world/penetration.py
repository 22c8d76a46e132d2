"""How deep the objects sink into the static surfaces: a judge of the contact geometry.

:class:`PenetrationMonitor` reads SceneGraph's ``query_object`` every ``period`` simulated
seconds and keeps the largest penetration depth of any movable object's collision geometry
(balls, sticks, cylinders, their support spheres) into a static one (the table's pieces: top
slabs, groove floor, end lips, pedestal; the enclosure's floor and walls; the obstacles).
Pairs that contact sees come from ``QueryObject.ComputePointPairPenetration`` (the broad phase
finds the overlapping ones, so a sample costs little when nothing overlaps); pairs that the
world filters out of contact (a stick's or cylinder's main shape against the static surfaces,
world/plant.py ``filter_flat_contacts``) are measured one by one with
``ComputeSignedDistancePairClosestPoints``, which ignores filters: a shape that passes into the
table with no force is measured all the same.

It is a measure for tests and the solve report (``physical.max_penetration_mm``), never an
input of the robot's head.
"""

from __future__ import annotations

import numpy as np
from pydrake.common.value import Value
from pydrake.geometry import QueryObject
from pydrake.systems.framework import BasicVector, LeafSystem

# Sample period (simulated s): a multiple of the plant's 2 ms step and of the supervisor's
# 10 ms, so samples fall on the plant's own update times (docs/decisions.md, "Contact geometry
# of tools": its cost measured).
PENETRATION_PERIOD = 0.04


class PenetrationMonitor(LeafSystem):
    """Largest penetration of an object into a static surface, sampled periodically.

    Input ``query_object`` (SceneGraph's); discrete state and output ``max_penetration``:
    [depth (m), simulated time of that sample (s), index of the object (−1: none yet)].
    ``object_geometries`` maps each object's index to its collision GeometryIds;
    ``static_geometries`` is the set of static collision GeometryIds; ``filtered`` lists the
    (object GeometryId, static GeometryId) pairs excluded from contact, measured by signed
    distance.
    """

    def __init__(self, object_geometries: dict, static_geometries, filtered=(), period: float = PENETRATION_PERIOD):
        super().__init__()
        if not period > 0:
            raise ValueError(f"the penetration monitor's period must be positive, got {period}")
        self._object_of = {gid: k for k, gids in object_geometries.items() for gid in gids}
        self._static = set(static_geometries)
        self._filtered = [(a, b, self._object_of[a]) for a, b in filtered]
        self._query = self.DeclareAbstractInputPort("query_object", Value(QueryObject()))
        self._state = self.DeclareDiscreteState(BasicVector(np.array([0.0, 0.0, -1.0])))
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._sample)
        self.DeclareStateOutputPort("max_penetration", self._state)

    def reset(self, context) -> None:
        """Forget the samples so far (a fresh start of the measure in ``context``)."""
        context.SetDiscreteState(np.array([0.0, 0.0, -1.0]))

    def deepest(self, query: QueryObject) -> tuple[float, int]:
        """(depth m, object index) of the deepest object–static overlap now; (0, −1) if none."""
        best, which = 0.0, -1
        for pair in query.ComputePointPairPenetration():
            a, b = pair.id_A, pair.id_B
            if a in self._static:
                a, b = b, a
            k = self._object_of.get(a)
            if k is not None and b in self._static and pair.depth > best:
                best, which = pair.depth, k
        for a, b, k in self._filtered:
            depth = -query.ComputeSignedDistancePairClosestPoints(a, b).distance
            if depth > best:
                best, which = depth, k
        return best, which

    def _sample(self, context, discrete_state) -> None:
        old = discrete_state.get_vector(self._state).get_value()
        depth, which = self.deepest(self._query.Eval(context))
        if depth > old[0]:
            discrete_state.get_mutable_vector(self._state).SetFromVector([depth, context.get_time(), float(which)])


def object_and_static_geometries(pp, scene_graph) -> tuple[dict, list, list]:
    """The collision GeometryIds of each object (by its index in the scenario) and of every
    static model (table, enclosure, obstacles) of a playground plant ``pp``, and the (object,
    static) pairs that the scene graph's collision filters exclude from contact."""
    plant = pp.plant
    static = []
    for instance in (pp.table, plant.GetModelInstanceByName("enclosure"), *pp.obstacles):
        for index in plant.GetBodyIndices(instance):
            static += plant.GetCollisionGeometriesForBody(plant.get_body(index))
    objects = {
        k: list(plant.GetCollisionGeometriesForBody(pp.object_bodies[spec.name]))
        for k, spec in enumerate(pp.scenario.objects)
    }
    inspector = scene_graph.model_inspector()
    filtered = [(a, b) for gids in objects.values() for a in gids for b in static if inspector.CollisionFiltered(a, b)]
    return objects, static, filtered
