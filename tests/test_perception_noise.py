"""Perception with noise (issue 13 item 5): the physical world's camera reports object poses and
trap positions with seeded Gaussian noise (σ 3 mm and 1° per axis, world/perception.py); the
Mind's perception filter averages the frames (robot/perception_filter.py); the truth stays on
``object_poses_true``; the imagination starts from the scene as perceived.

Every check runs the Drake simulation of the physical world."""

from dataclasses import replace

import numpy as np
import pytest
from arm_helpers import true_pose

from gnosys_drake.diagram import build_diagram
from gnosys_drake.mind.solve import LOOK_SECONDS, first_look
from gnosys_drake.robot.mind import Mind
from gnosys_drake.skills.reach import object_pose, perceive_held, reach
from gnosys_drake.world.perception import quat_angle, quat_from_rotation_vectors, quat_multiply
from gnosys_drake.world.scenario import Perception, ScenarioError, load_scenario, parse_scenario

FRAMES = 150  # camera frames sampled (6 s at 25 Hz)


@pytest.fixture(scope="module")
def pmr(repo_root):
    return load_scenario(repo_root / "scenarios" / "push_move_reach.yaml")


def _frames(gd, count=FRAMES):
    """(count, n, 7) camera frames (the world's port, before the Mind's filter), (count, k) trap
    frames and (count, n, 7) true poses, one per frame period, the scene lying still."""
    period = 1.0 / gd.world.scenario.perception.rate
    frames, traps, truth = [], [], []
    for _ in range(count):
        gd.advance(period)
        port = gd.world_system.GetOutputPort
        frames.append(np.array(port("object_poses").Eval(gd.world_context), float).reshape(-1, 7))
        traps.append(np.array(port("traps").Eval(gd.world_context), float))
        truth.append(np.array(gd.output("object_poses_true"), float).reshape(-1, 7))
    return np.array(frames), np.array(traps), np.array(truth)


@pytest.fixture(scope="module")
def sampled(pmr):
    gd = build_diagram(pmr, "physical")
    gd.advance(0.5)  # let the objects settle onto their supports (they start 0.5 mm above)
    return (gd, *_frames(gd))


def test_camera_noise_has_the_stated_sigmas(pmr, sampled):
    _, frames, _, truth = sampled
    p = pmr.perception
    assert p.position_sigma == pytest.approx(0.003) and p.orientation_sigma == pytest.approx(np.deg2rad(1.0))
    assert np.ptp(truth[:, :, :3], axis=0).max() < 2e-4, "the objects lie still while the camera looks"
    error = frames[:, :, :3] - truth[:, :, :3]
    # Every axis of every object: σ 3 mm (900 samples per object: the sample σ is within ~5 %).
    sigma = error.std(axis=0)
    print(f"position σ per object and axis (mm): {np.round(1000 * sigma, 2).tolist()}")
    assert np.all((sigma > 0.0025) & (sigma < 0.0035))
    assert np.all(np.abs(error.mean(axis=0)) < 0.001), "unbiased"
    # Orientation: the error rotation's angle is |ω| for ω ~ N(0, σ²I₃): its RMS is σ√3.
    angle = quat_angle(frames[:, :, 3:], truth[:, :, 3:])
    per_axis = np.sqrt(np.mean(angle**2) / 3.0)
    print(f"orientation σ per axis {np.rad2deg(per_axis):.3f}°")
    assert 0.85 < np.rad2deg(per_axis) < 1.15
    # Frames are independent: successive errors do not correlate.
    e = error[:, 0, 0]
    assert abs(np.corrcoef(e[1:], e[:-1])[0, 1]) < 0.25


def test_traps_are_perceived_with_noise_too(pmr, sampled):
    _, _, traps, _ = sampled
    true_x = np.array(pmr.trap_x())
    assert traps.shape == (FRAMES, len(true_x)) and len(true_x) >= 1
    sigma = (traps - true_x).std(axis=0)
    print(f"trap σ (mm): {np.round(1000 * sigma, 2).tolist()}")
    assert np.all((sigma > 0.0025) & (sigma < 0.0035))


def test_the_truth_port_is_exact(sampled):
    gd = sampled[0]
    pp, ctx = gd.world.pp, gd.world.plant_context(gd.world_context)
    truth = np.array(gd.output("object_poses_true"), float).reshape(-1, 7)
    for k, spec in enumerate(gd.world.scenario.objects):
        X = pp.object_pose(ctx, spec.name)
        np.testing.assert_allclose(truth[k, :3], X.translation(), atol=1e-12)
        assert np.rad2deg(quat_angle(truth[k, 3:], true_pose(gd, k).rotation().ToQuaternion().wxyz())) < 1e-6


def test_the_filter_averages_the_frames_of_objects_lying_still(sampled):
    gd = sampled[0]
    estimate = np.array(gd.output("object_poses"), float).reshape(-1, 7)
    truth = np.array(gd.output("object_poses_true"), float).reshape(-1, 7)
    error = np.linalg.norm(estimate[:, :3] - truth[:, :3], axis=1)
    print(f"filtered position error (mm): {np.round(1000 * error, 2).tolist()}")
    # 16 frames averaged: 0.75 mm per axis, so the 3-D error is below 3 mm almost surely.
    assert np.all(gd.output("object_frames") == 16)
    assert np.all(error < 0.003)
    assert np.all(np.rad2deg(quat_angle(estimate[:, 3:], truth[:, 3:])) < 1.0)
    traps = np.array(gd.output("traps"))
    assert np.all(np.abs(traps - np.array(gd.world.scenario.trap_x())) < 0.0015), "the traps: all frames' mean"


def test_perception_is_seeded(pmr):
    def look(seed):
        gd = build_diagram(pmr, "physical", perception_seed=seed)
        return _frames(gd, 5)[0]

    a, b, c = look(7), look(7), look(8)
    np.testing.assert_array_equal(a, b)
    assert np.abs(a - c)[:, :, :3].max() > 1e-4, "another seed, other noise"
    # The default seed is the scenario's.
    gd = build_diagram(replace(pmr, seed=7), "physical")
    np.testing.assert_array_equal(a, _frames(gd, 5)[0])
    # A fresh context (a learning episode's reset) sees the same frames: an episode depends on
    # nothing before it.
    gd.reset()
    np.testing.assert_array_equal(a, _frames(gd, 5)[0])


def test_no_noise_is_exact(pmr):
    exact = replace(pmr, perception=Perception(position_sigma=0.0, orientation_sigma=0.0))
    gd = build_diagram(exact, "physical")
    gd.advance(0.5)  # at rest (to a few µm: a frame is up to a frame period old)
    frames, traps, truth = _frames(gd, 3)
    np.testing.assert_allclose(frames[:, :, :3], truth[:, :, :3], atol=1e-5)
    np.testing.assert_allclose(traps, np.tile(exact.trap_x(), (3, 1)), atol=1e-12)
    np.testing.assert_allclose(gd.output("object_poses"), gd.output("object_poses_true"), atol=1e-5)


def test_a_held_stick_is_tracked_in_the_hand(pmr):
    """Carried in the hand, the held stick's estimate follows it (its last frames, in the hand's
    frame); once the hand is still the robot re-perceives it (perceive_held) to within ~1 mm."""
    gd = build_diagram(pmr, "physical", mind=Mind())
    index = pmr.object_names().index("blue_stick")
    top = pmr.table.height
    at = np.array([0.10, pmr.object("blue_stick").pose[1]])
    across = ((0.0, 0.0, 1.0), (1.0, 0.0, 0.0))
    reach(gd, [*at, top + 0.06], orientation=across, close_gripper=False, grasp=False)
    assert reach(gd, [*at, top + 0.012], orientation=across).held == index
    reach(gd, [*at, top + 0.20], tool=None, orientation=across, close_gripper=False, grasp=False)
    gd.command(base_velocity=[0.1, 0.0, 0.0])
    errors, frames = [], []
    for _ in range(20):
        gd.advance(0.05)
        errors.append(np.linalg.norm(object_pose(gd, index).translation() - true_pose(gd, index).translation()))
        frames.append(gd.output("object_frames")[index])
    gd.command(base_velocity=[0.0, 0.0, 0.0])
    gd.advance(0.3)
    perceive_held(gd)
    still = np.linalg.norm(object_pose(gd, index).translation() - true_pose(gd, index).translation())
    angle = np.rad2deg(
        quat_angle(
            np.array(gd.output("object_poses")).reshape(-1, 7)[index, 3:],
            np.array(gd.output("object_poses_true")).reshape(-1, 7)[index, 3:],
        )
    )
    print(
        f"held stick carried: error up to {1000 * max(errors):.1f} mm ({max(frames):.0f} frames); "
        f"still: {1000 * still:.2f} mm, {angle:.2f}°"
    )
    assert true_pose(gd, index).translation()[2] > top + 0.15, "the stick is up in the hand"
    assert max(frames[4:]) <= 3, "while the hand moves (the base under way), only the last frames count"
    # 3-frame means: σ/√3 = 1.7 mm per axis, 3.0 mm rms in 3-D (20 correlated looks: 4.1 mm seen).
    assert max(errors) < 0.010 and np.sqrt(np.mean(np.square(errors))) < 0.005
    # ≥ 8 frames: 1.06 mm per axis; a 3-D error beyond 4 σ (4.3 mm) once in ~1000 looks.
    assert gd.output("object_frames")[index] >= 8 and still < 0.0045 and angle < 0.8


def test_the_imagination_starts_from_the_scene_as_perceived(pmr):
    seen = first_look(pmr, perception_seed=3)
    again = first_look(pmr, perception_seed=3)
    assert seen == again, "seeded"
    for true, perceived in zip(pmr.objects, seen.objects):
        d = np.hypot(perceived.pose[0] - true.pose[0], perceived.pose[1] - true.pose[1])
        assert 0.0 < d < 0.004, f"the {true.name} perceived {1000 * d:.1f} mm off (after a {LOOK_SECONDS} s look)"
    dx = abs(seen.trap_x()[0] - pmr.trap_x()[0])
    assert 0.0 < dx < 0.003, f"the trap perceived {1000 * dx:.2f} mm off"


@pytest.mark.parametrize(
    "section, problem",
    [
        ("{position_sigma_mm: -1}", "perception.position_sigma_mm: must be at least 0"),
        ("{orientation_sigma_deg: nan}", "perception.orientation_sigma_deg: must be a number"),
        ("{rate_hz: 0}", "perception.rate_hz: must be positive"),
        ("{rate_hz: 1000}", "perception.rate_hz: must be at most 500"),
        ("{sigma: 3}", "perception.sigma: unknown field"),
    ],
)
def test_a_bad_perception_section_is_one_clear_error(repo_root, section, problem):
    text = (repo_root / "scenarios" / "push_move_reach.yaml").read_text() + f"\nperception: {section}\n"
    with pytest.raises(ScenarioError, match=problem.replace(".", r"\.")) as info:
        parse_scenario(text, source="s.yaml")
    assert "\n" not in str(info.value)


def test_a_perception_section_sets_the_camera(repo_root):
    text = (repo_root / "scenarios" / "push_move_reach.yaml").read_text()
    s = parse_scenario(text + "\nperception: {position_sigma_mm: 0, orientation_sigma_deg: 2, rate_hz: 50}\n")
    assert s.perception == Perception(position_sigma=0.0, orientation_sigma=np.deg2rad(2.0), rate=50.0)
    # The noise model itself: a rotation vector's quaternion turns by its length.
    w = np.array([0.01, -0.02, 0.005])
    q = quat_multiply(quat_from_rotation_vectors(w), [1.0, 0.0, 0.0, 0.0])
    assert quat_angle(q, [1.0, 0.0, 0.0, 0.0]) == pytest.approx(np.linalg.norm(w))
