"""How deep the objects sink into the static surfaces: a judge of the contact geometry.

:class:`PenetrationMonitor` reads SceneGraph's ``query_object`` every ``period`` simulated
seconds and keeps the largest penetration depth of any movable object's collision geometry
(balls, sticks, cylinders, their support spheres) into a static one (the table's pieces: top
slabs, groove floor, end lips, pedestal; the enclosure's floor and walls; the obstacles).
The pairs come from ``QueryObject.ComputePointPairPenetration`` (the broad phase finds the
overlapping ones, so a sample costs little when nothing overlaps). They are exactly the pairs
the plant's contact sees: sticks and cylinders touch the static surfaces with their full shapes
(docs/decisions.md, "Full contact geometry of tools"); the table's side slabs are there twice,
as one box for the chassis and as three strips for everything else (world/plant.py
``filter_table_strips``), and an object meets the strips, which fill the same volume. So a shape
cannot pass into the table unmeasured — nor without a contact force.

It is a measure for tests and the solve report (``physical.max_penetration_mm``), never an
input of the robot's head.
"""

from __future__ import annotations

import numpy as np
from pydrake.common.value import Value
from pydrake.geometry import QueryObject
from pydrake.systems.framework import BasicVector, LeafSystem

# Sample period (simulated s): a multiple of the plant's 2 ms step and of the supervisor's
# 10 ms, so samples fall on the plant's own update times. With no filtered pairs to measure one
# by one a sample costs ~30 µs (docs/decisions.md, "Full contact geometry of tools"), so it is
# every 20 ms (was 40): an impact's dent lasts a few steps.
PENETRATION_PERIOD = 0.02


class PenetrationMonitor(LeafSystem):
    """Largest penetration of an object into a static surface, sampled periodically.

    Input ``query_object`` (SceneGraph's); discrete state and output ``max_penetration``:
    [depth (m), simulated time of that sample (s), index of the object (−1: none yet)].
    ``object_geometries`` maps each object's index to its collision GeometryIds;
    ``static_geometries`` is the set of static collision GeometryIds.
    """

    def __init__(self, object_geometries: dict, static_geometries, period: float = PENETRATION_PERIOD):
        super().__init__()
        if not period > 0:
            raise ValueError(f"the penetration monitor's period must be positive, got {period}")
        self._object_of = {gid: k for k, gids in object_geometries.items() for gid in gids}
        self._static = set(static_geometries)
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
        return best, which

    def _sample(self, context, discrete_state) -> None:
        old = discrete_state.get_vector(self._state).get_value()
        depth, which = self.deepest(self._query.Eval(context))
        if depth > old[0]:
            discrete_state.get_mutable_vector(self._state).SetFromVector([depth, context.get_time(), float(which)])


def object_and_static_geometries(pp) -> tuple[dict, list]:
    """The collision GeometryIds of each object (by its index in the scenario) and of every
    static model (table, enclosure, obstacles) of a playground plant ``pp``."""
    plant = pp.plant
    static = []
    for instance in (pp.table, plant.GetModelInstanceByName("enclosure"), *pp.obstacles):
        for index in plant.GetBodyIndices(instance):
            static += plant.GetCollisionGeometriesForBody(plant.get_body(index))
    objects = {
        k: list(plant.GetCollisionGeometriesForBody(pp.object_bodies[spec.name]))
        for k, spec in enumerate(pp.scenario.objects)
    }
    return objects, static
