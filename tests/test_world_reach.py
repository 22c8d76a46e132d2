"""The default sizes make the chapter's puzzles real (issue 2, point 2), checked with an
independent closest-approach IK on the shipped KATANA model."""

import numpy as np
import pytest
from arm_helpers import ArmOracle

from gnosys_drake.world.scenario import BASE_LENGTH, BASE_WIDTH, load_scenario


@pytest.fixture(scope="module")
def oracle():
    return ArmOracle()


@pytest.fixture(scope="module")
def pmr(repo_root):
    return load_scenario(repo_root / "scenarios" / "push_move_reach.yaml")


def _stand_poses(table, gap=0.005, n=24):
    """Base poses facing the table with the chassis touching it, all round: sides, ends, corners."""
    hx, hy = table.half_extents()
    poses = []
    for x in np.linspace(-hx, hx, n):  # long sides, facing ±y
        poses.append((x, -(hy + BASE_LENGTH / 2 + gap), np.pi / 2))
        poses.append((x, hy + BASE_LENGTH / 2 + gap, -np.pi / 2))
    for y in np.linspace(-hy, hy, n // 2):  # ends, facing ±x
        poses.append((-(hx + BASE_LENGTH / 2 + gap), y, 0.0))
        poses.append((hx + BASE_LENGTH / 2 + gap, y, np.pi))
    for sx in (-1, 1):  # corners, facing the corner diagonally
        for sy in (-1, 1):
            r = np.hypot(BASE_LENGTH, BASE_WIDTH) / 2 + gap
            poses.append((sx * (hx + r * 0.7071), sy * (hy + r * 0.7071), np.arctan2(-sy, -sx)))
    return poses


def test_ball_mid_groove_is_out_of_reach_from_every_side(oracle, pmr):
    ball = np.array([pmr.table.groove_x(0.5), 0.0, pmr.table.groove_floor_z + 0.025])
    gaps = [oracle.closest(pose, ball, starts=4)[1] for pose in _stand_poses(pmr.table, n=8)]
    assert min(gaps) > 0.08, f"the hand gets within {min(gaps):.3f} m of the mid-groove ball"


def test_long_stick_in_reach_extends_the_reach_to_the_ball(oracle, pmr):
    stand = pmr.robot.pose
    stick = pmr.object("blue_stick")
    grasp_point = np.array([stick.pose[0], stick.pose[1], pmr.table.height + stick.thickness / 2])
    _, to_stick = oracle.closest(stand, grasp_point)
    assert to_stick < 1e-3, "the stick must lie within the hand's reach"
    ball = np.array([pmr.table.groove_x(0.5), 0.0, pmr.table.groove_floor_z + 0.025])
    _, to_ball = oracle.closest(stand, ball)
    assert to_ball > 0.08  # the hand alone does not reach it ...
    # ... but a stick held 5 cm from its end spans the rest, with 10 cm to spare.
    assert to_ball < stick.length - 0.05 - 0.10


@pytest.mark.parametrize("end", [0, 1])
def test_ball_near_either_end_is_graspable_by_hand_from_that_end(oracle, pmr, end):
    table = pmr.table
    at = 0.02 if end == 0 else 0.98
    ball = np.array([table.groove_x(at), 0.0, table.groove_floor_z + 0.025])
    hx, _ = table.half_extents()
    sign = -1 if end == 0 else 1
    stand = (sign * (hx + BASE_LENGTH / 2 + 0.01), 0.0, 0.0 if end == 0 else np.pi)
    _, gap = oracle.closest(stand, ball)
    assert gap < 1e-3
