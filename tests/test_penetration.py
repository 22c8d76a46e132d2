"""The penetration measure and the contact geometry it judges (issue 13 item 3): how deep
objects go into the static surfaces during a physical run.

The penetration monitor (world/penetration.py) samples every 20 ms of a physical run the
point-pair penetrations of objects into the table, groove, floor and walls; sticks and
cylinders touch those with their full shapes (and corner support spheres), so what it reads is
what contact sees. The solve report carries the deepest as ``physical.max_penetration_mm``.
These tests put objects into the table to show the measure is real, and read it where a stick
rests or is let go across the table's edge; the ≤ 2 mm bound over whole example solves is
asserted in each paradigm's physical test (test_executive_physical.py, test_two_sticks.py,
test_tool_paradigms.py: one solve for all its checks).
"""

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw
from solve_helpers import example_scenario

from gnosys_drake.diagram import build_diagram
from gnosys_drake.world.penetration import PENETRATION_PERIOD, PenetrationMonitor

BOUND_MM = 2.0  # issue 13 item 3: no object deeper into the table, groove or floor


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
    # bottom face, 6.5 mm below where it was placed with its 0.5 mm of air).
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


@pytest.mark.parametrize("centre_in", [0.03, -0.04], ids=["centre_on_the_table", "centre_over_the_floor"])
def test_a_stick_let_go_across_the_tables_edge_does_not_pass_into_it(repo_root, centre_in):
    """A 0.30 m stick let go across the table's edge (along y, its centre 3 cm in or 4 cm out):
    with corner spheres alone its inner end's spheres found the table and it tipped through the
    edge (109 mm, 58 mm). Its box touches the table now: it rests on the edge within 2 mm, or
    slides off it and falls 0.4 m to the floor, whose impact dents it by what one 2 ms step at
    ~2.8 m/s lets through (2.2 mm; docs/decisions.md, "Full contact geometry of tools")."""
    s = example_scenario(repo_root, "two_sticks")
    gd = build_diagram(s, "physical")
    ctx = gd.world.plant_context(gd.world_context)
    edge_y = s.table.center[1] - s.table.width / 2
    X = RigidTransform(RollPitchYaw(0.0, 0.0, -np.pi / 2), [0.3, edge_y + centre_in, s.table.height + 0.0105])
    gd.world.pp.set_object_pose(ctx, "short_stick", X)
    gd.advance(1.5)
    depth, _, name = gd.world.max_penetration(gd.world_context)
    z = gd.output("object_poses_true").reshape(-1, 7)[s.object_names().index("short_stick"), 2]
    print(f"centre {centre_in:+.2f} m in: deepest {1000 * depth:.2f} mm ({name}), the stick's centre at z = {z:.3f} m")
    if centre_in > 0:
        assert z > s.table.height, "it stays on the table"
        assert depth * 1000 <= BOUND_MM
    else:
        assert z < 0.02, "it slid off onto the floor"
        assert depth * 1000 <= 2 * BOUND_MM, "the fall's impact, not a pass through the edge"
