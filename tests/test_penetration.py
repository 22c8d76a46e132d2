"""The penetration measure (issue 13 item 3, its judge): how deep objects go into the static
surfaces during a physical run.

The penetration monitor (world/penetration.py) samples every 40 ms of a physical run: point-pair
penetrations of objects into the table, groove, floor and walls, and, by signed distance, the
pairs the world filters out of contact (a stick's or cylinder's main shape against the static
surfaces: today only its support spheres touch them). The solve report carries the deepest as
``physical.max_penetration_mm``. These tests put objects into the table to show the measure is
real, and read it where today's contact geometry holds and where it does not; the bound over
a whole solve is read off Push–Move–Reach's physical run in test_executive_physical.py (one
solve for all its checks).
"""

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw
from solve_helpers import example_scenario

from gnosys_drake.diagram import build_diagram
from gnosys_drake.world.penetration import PENETRATION_PERIOD, PenetrationMonitor


def _query(gd):
    sg = gd.world.scene_graph
    return sg.get_query_output_port().Eval(gd.diagram.GetSubsystemContext(sg, gd.context))


def test_a_stick_put_into_the_table_reads_as_deep_as_it_went(repo_root):
    s = example_scenario(repo_root, "two_sticks")
    gd = build_diagram(s, "physical")
    monitor, k = gd.world.penetration, s.object_names().index("short_stick")
    X = gd.world.pp.object_pose(gd.world.plant_context(gd.world_context), "short_stick")
    # At rest on the table (0.5 mm of air at the start, then settled): nothing deep.
    gd.advance(0.3)
    depth, _, _ = gd.world.max_penetration(gd.world_context)
    assert depth * 1000 <= 0.5
    # 6 mm down into the table top, in the context: the monitor's query reads it (the stick's
    # bottom face, 6.5 mm below where it was placed with its 0.5 mm of air), although the
    # stick's box is filtered out of contact with the table.
    sunk = RigidTransform(X.rotation(), X.translation() - [0.0, 0.0, 0.0065])
    gd.world.pp.set_object_pose(gd.world.plant_context(gd.world_context), "short_stick", sunk)
    got, which = monitor.deepest(_query(gd))
    assert which == k and got == pytest.approx(0.006, abs=0.0006)
    # …and the sampler keeps it: the next periodic sample records it with its time and object.
    t = gd.context.get_time()
    gd.simulator.AdvanceTo(t + PENETRATION_PERIOD + 0.001)
    depth, when, name = gd.world.max_penetration(gd.world_context)
    assert name == "short_stick" and depth > 0.004 and t <= when <= t + PENETRATION_PERIOD + 0.001
    # A fresh context starts the measure again.
    gd.reset()
    assert gd.world.max_penetration(gd.world_context) == (0.0, 0.0, None)


def test_only_objects_into_static_surfaces_count(repo_root):
    """Two objects overlapping each other are not penetration of an object into a static surface."""
    s = example_scenario(repo_root, "two_sticks")
    gd = build_diagram(s, "physical")
    ctx = gd.world.plant_context(gd.world_context)
    X_long = gd.world.pp.object_pose(ctx, "long_stick")
    # The short stick crossing the long one 5 mm deep, both clear of the table.
    up = RigidTransform(X_long.rotation(), X_long.translation() + [0.0, 0.0, 0.05])
    gd.world.pp.set_object_pose(ctx, "long_stick", up)
    across = RigidTransform(RollPitchYaw(0.0, 0.0, np.pi / 2), up.translation() + [0.0, 0.0, 0.015])
    gd.world.pp.set_object_pose(ctx, "short_stick", across)
    q = _query(gd)
    assert any(p.depth > 0.004 for p in q.ComputePointPairPenetration()), "the sticks do overlap"
    assert gd.world.penetration.deepest(q) == (0.0, -1)
    with pytest.raises(ValueError, match="period must be positive"):
        PenetrationMonitor({}, [], period=0.0)


@pytest.mark.parametrize("name", ["two_sticks", "stacking"])
def test_sticks_and_cylinders_at_rest_read_little(repo_root, name):
    """Resting on their support spheres for 2 s, nothing tips or sinks: under half a millimetre.
    A judge of the world reads the true poses (the perceived ones carry the camera's 3 mm)."""
    gd = build_diagram(example_scenario(repo_root, name), "physical")
    p0 = gd.output("object_poses_true").reshape(-1, 7).copy()
    gd.advance(2.0)
    p1 = gd.output("object_poses_true").reshape(-1, 7)
    assert np.all(np.linalg.norm(p1[:, :3] - p0[:, :3], axis=1) < 0.001)
    assert gd.world.max_penetration(gd.world_context)[0] * 1000 <= 0.5


def test_the_measure_sees_a_stick_pass_into_the_tables_edge(repo_root):
    """Today's contact geometry lets a stick pass into the table: let go across the table's edge
    (0.30 m along y, its centre 3 cm over the table), only its inner end's support spheres find
    the table and it tips through the edge (docs/decisions.md, "Contact geometry of tools":
    109 mm). The measure reads it."""
    s = example_scenario(repo_root, "two_sticks")
    gd = build_diagram(s, "physical")
    ctx = gd.world.plant_context(gd.world_context)
    edge_y = s.table.center[1] - s.table.width / 2
    X = RigidTransform(RollPitchYaw(0.0, 0.0, -np.pi / 2), [0.3, edge_y + 0.03, s.table.height + 0.0105])
    gd.world.pp.set_object_pose(ctx, "short_stick", X)
    gd.advance(1.5)
    depth, _, name = gd.world.max_penetration(gd.world_context)
    assert name == "short_stick" and depth > 0.02
