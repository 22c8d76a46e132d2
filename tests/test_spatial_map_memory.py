"""learn_spatial_map_phase → Memory → SpatialMap.from_arrays; scenario obstacles validated."""

from pathlib import Path

import numpy as np
import pytest

from gnosys_drake.learning.spatial_map import learn_spatial_map_phase
from gnosys_drake.robot.memory import Memory
from gnosys_drake.skills.spatial_map import SpatialMap
from gnosys_drake.world.free_space import BaseFreeSpace
from gnosys_drake.world.scenario import ScenarioError, load_scenario, parse_scenario

SCENARIO = Path(__file__).resolve().parents[1] / "scenarios" / "playground.yaml"


def test_phase_saves_and_rebuilds_the_map(tmp_path):
    sc = load_scenario(SCENARIO)
    calls = []
    arrays, params = learn_spatial_map_phase(
        sc, "small", np.random.default_rng(3), progress=lambda d, t: calls.append((d, t))
    )
    assert calls[-1] == (2, 2) and params["steps"] == 3000 and params["budget"] == "small"
    m = Memory()
    m.put("spatial_map", arrays, params, seed=3)
    m.save(tmp_path)
    back = SpatialMap.from_arrays(Memory.load(tmp_path).get("spatial_map").arrays)
    sm = SpatialMap.from_arrays(arrays)
    np.testing.assert_array_equal(back.map.sensory, sm.map.sensory)
    np.testing.assert_array_equal(back.map.neighbors, sm.map.neighbors)
    # The learnt free space comes back with it (the grid of swept and felt cells).
    np.testing.assert_array_equal(back.free.grid.swept, sm.free.grid.swept)
    np.testing.assert_array_equal(back.free.grid.felt, sm.free.grid.felt)
    assert params["bumps"] > 0 and params["felt_cells"] > 0 and params["swept_cells"] > 10_000
    pose = np.r_[sc.robot.pose]
    assert back.free.is_free(pose[None])[0] and not back.free.is_free([[*sc.table.center, 0.0]])[0]
    with pytest.raises(ValueError, match="budget"):
        learn_spatial_map_phase(sc, "huge", np.random.default_rng(0))
    with pytest.raises(ValueError, match="missing"):
        SpatialMap.from_arrays({"learnt_boxes": np.zeros((0, 5)), "spatial_format": np.array([2])})
    # A map saved before the free space was learnt (no format, no grid): learn again.
    old = {k: v for k, v in arrays.items() if not k.startswith(("grid_", "free_", "spatial_format"))}
    with pytest.raises(ValueError, match="run `gnosys-drake learn` again"):
        SpatialMap.from_arrays(old)


def test_imagining_a_plan_never_reads_the_true_free_space(repo_root, learnt_memory, monkeypatch):
    """The Mind plans with the free space it learnt: with BaseFreeSpace (the scenario's geometry,
    the tests' oracle) made to fail, a memory still loads and Push–Move–Reach is imagined."""
    from gnosys_drake.mind.solve import solve
    from gnosys_drake.world import free_space

    def refuse(self, *args, **kwargs):
        raise AssertionError("the Mind constructed BaseFreeSpace (the true geometry)")

    monkeypatch.setattr(free_space.BaseFreeSpace, "__init__", refuse)
    sc = load_scenario(repo_root / "scenarios" / "push_move_reach.yaml")
    report = solve(sc, learnt_memory, imagine_only=True)
    assert report["outcome"] == "success", report["reason"]
    assert [s["skill"] for s in report["plan"]] == ["move", "grasp", "push", "release", "move", "grasp"]
    with pytest.raises(AssertionError, match="BaseFreeSpace"):
        free_space.BaseFreeSpace(sc)  # the patch is in force


BASE = "name: t\nrobot: {pose: [-1.0, -1.0, 0.0]}\n"


def test_obstacles_parse_and_are_validated():
    sc = parse_scenario(BASE + "obstacles:\n  - {name: box, center: [1.1, 0.0], size: [0.3, 0.3, 0.3]}\n")
    assert sc.obstacles[0].name == "box"
    free = BaseFreeSpace(sc)
    assert not free.is_free([[1.1, 0.0, 0.0]])[0] and free.is_free([[1.1, -0.7, 0.0]])[0]
    for bad, msg in [
        ("[{name: b, center: [0.0, 0.0], size: [0.3, 0.3, 0.3]}]", "overlaps the table"),
        ("[{name: b, center: [1.4, 0.0], size: [0.3, 0.3, 0.3]}]", "inside the walls"),
        ("[{name: b, center: [1.1, 0.0], size: [0.3, 0.3]}]", "size"),
        ("[{name: b, center: [-1.0, -1.0], size: [0.3, 0.3, 0.3]}]", "robot.pose"),
        ("[{name: b, center: [1.1, 0.0], size: [0.3, 0.3, 0.3], shape: box}]", "unknown field"),
    ]:
        with pytest.raises(ScenarioError, match=msg):
            parse_scenario(BASE + f"obstacles: {bad}\n")


def test_obstacle_is_in_the_physical_plant():
    from gnosys_drake.diagram import build_diagram

    sc = parse_scenario(BASE + "obstacles:\n  - {name: box, center: [1.1, 0.0], size: [0.3, 0.3, 0.3]}\n")
    gd = build_diagram(sc, "physical")
    assert gd.world.plant.HasModelInstanceNamed("box")
