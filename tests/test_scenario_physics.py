"""A scenario's ``physics:`` section reaches Drake: MultibodyPlantConfig on the physical plant,
SimulatorConfig on its simulator; the PD gains come per actuator from the models."""

import numpy as np
import pytest

from gnosys_drake.diagram import build_diagram
from gnosys_drake.world.physics import DEFAULT_PLANT
from gnosys_drake.world.plant import ARM_JOINTS, FINGER_JOINTS
from gnosys_drake.world.scenario import parse_scenario

SCENE = """
name: physics
objects:
  - {name: green_ball, type: ball, place: groove, at: 0.5}
robot: {pose: [0.0, -0.93, 1.5707963]}
"""


def test_defaults_are_this_projects_plant():
    gd = build_diagram(parse_scenario(SCENE), "physical")
    plant = gd.plant
    assert plant.time_step() == DEFAULT_PLANT["time_step"] == 0.002
    assert plant.get_contact_model().name == "kPoint"
    assert plant.get_discrete_contact_approximation().name == "kSap"
    assert plant.get_sap_near_rigid_threshold() == DEFAULT_PLANT["sap_near_rigid_threshold"] == 0.3


def test_physics_section_sets_the_plant_and_the_simulator():
    from pydrake.systems.analysis import ExtractSimulatorConfig

    text = SCENE + (
        "physics:\n"
        "  plant: {time_step: 0.001, contact_model: hydroelastic_with_fallback, sap_near_rigid_threshold: 0.5}\n"
        "  simulator: {integration_scheme: implicit_euler, accuracy: 0.001, target_realtime_rate: 0.0}\n"
    )
    scenario = parse_scenario(text)
    gd = build_diagram(scenario, "physical")
    plant = gd.plant
    assert plant.time_step() == 0.001
    assert plant.get_contact_model().name == "kHydroelasticWithFallback"
    assert plant.get_discrete_contact_approximation().name == "kSap"  # the default kept
    sim = ExtractSimulatorConfig(gd.simulator)
    assert sim.integration_scheme == "implicit_euler" and sim.accuracy == pytest.approx(1e-3)
    assert plant.get_sap_near_rigid_threshold() == 0.5  # a field read back from the plant itself
    # It runs: the ball rests in the groove with the finer step.
    gd.advance(0.2)
    assert np.all(np.isfinite(gd.output("object_poses")))


def test_pd_gains_come_from_the_models():
    gd = build_diagram(parse_scenario(SCENE), "physical")
    plant = gd.plant
    gains = {}
    for index in plant.GetJointActuatorIndices():
        actuator = plant.get_joint_actuator(index)
        assert actuator.has_controller(), actuator.name()
        g = actuator.get_controller_gains()
        gains[actuator.joint().name()] = (g.p, g.d)
    assert all(gains[j] == (2000.0, 40.0) for j in ARM_JOINTS)
    assert all(gains[j] == (20.0, 0.5) for j in FINGER_JOINTS)
    assert all(gains[j] == (0.0, 300.0) for j in ("base_x", "base_y", "base_theta"))  # velocity servos
