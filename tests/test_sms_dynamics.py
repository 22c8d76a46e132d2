"""SMS activation dynamics 17.9–17.15 and their Drake systems."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import BasicVector, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import ConstantVectorSource

from gnosys_drake.sms.dynamics import SMSDynamics, SMSParams, bifurcation
from gnosys_drake.sms.growing_map import GNGParams, GrowingMap
from gnosys_drake.sms.systems import SMSSystem, ValueFieldSystem
from gnosys_drake.sms.value_field import bellman_residual

STEP = 0.05


@pytest.fixture(scope="module")
def square_map():
    """A traversal map of a random walk (moves ≤ 5 cm) in the unit square."""
    rng = np.random.default_rng(11)
    T = 40_000
    M = rng.uniform(-STEP, STEP, (T, 2))
    S = np.empty((T, 2))
    p = np.array([0.5, 0.5])
    for t in range(T):
        S[t] = p
        p = np.clip(p + M[t], 0.0, 1.0)
        M[t] = p - S[t]  # the command actually executed (clipped at the walls)
    g = GrowingMap(2, 2, 512, GNGParams(max_nodes=300, lam=50, max_age=50, edge_rule="traversal"))
    return g.fit(S, M)


def test_bottom_up_anticipation_and_beta(square_map):
    g = square_map
    dyn = SMSDynamics(g, SMSParams.for_scales(0.06, STEP))
    i = g.winner([0.5, 0.5])
    x = dyn.bottom_up(g.sensory[i])
    assert np.argmax(x) == i
    assert x[i] == pytest.approx(1 / (np.sqrt(2 * np.pi) * dyn.params.sigma_s))
    # Anticipation 17.13: under no command the activity stays; under the learnt command of
    # a connection it moves to that connection's end (for most connections).
    assert dyn.anticipate(x, [0.0, 0.0])[0] == i
    src, dst, _, m = g.directed()
    hits = [dyn.anticipate(dyn.bottom_up(g.sensory[a]), mm)[0] == b for a, b, mm in zip(src[::7], dst[::7], m[::7])]
    assert np.mean(hits) > 0.8
    assert bifurcation([0.1, 0.2], [0.1, 0.2], 0.03) == 1.0
    assert bifurcation([0.1, 0.2], [0.2, 0.2], 0.03) < 0.01
    # 17.9/17.15 with τ_x = 1: activity = sensation + β·(previous activity moved by M).
    x1 = dyn.step(x, g.sensory[i], [0.0, 0.0], beta=0.0)
    np.testing.assert_allclose(x1, dyn.bottom_up(g.sensory[i]))


def test_action_climbs_the_value_field(square_map):
    from gnosys_drake.sms.value_field import goal_reward, solve_value_field

    g = square_map
    dyn = SMSDynamics(g, SMSParams.for_scales(0.06, STEP))
    goal = np.array([0.9, 0.1])
    v = solve_value_field(goal_reward(g.sensory, g.active, goal, 0.05), g.neighbors, g.weight)
    for start in ([0.1, 0.9], [0.2, 0.2], [0.8, 0.8]):
        x = dyn.bottom_up(start)
        a = dyn.action(x, v, beta=1.0)
        to_goal = goal - np.asarray(start)
        assert a @ to_goal / (np.linalg.norm(a) * np.linalg.norm(to_goal)) > 0.7
    # β = 0: only the exploration vector r is left (17.14).
    np.testing.assert_allclose(dyn.action(x, v, 0.0, noise=[0.3, -0.1]), [0.3, -0.1])


class _KinematicBody(LeafSystem):
    """Test double of a world: moves by the commanded translation each period."""

    def __init__(self, start, period):
        LeafSystem.__init__(self)
        self._cmd = self.DeclareVectorInputPort("motor", 2)
        self._p = self.DeclareDiscreteState(BasicVector(list(start)))
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        self.DeclareStateOutputPort("sensation", self._p)

    def _update(self, context, state):
        p = context.get_discrete_state(self._p).get_value()
        a = np.asarray(self._cmd.Eval(context))
        n = np.linalg.norm(a)
        a = a if n <= STEP else a * STEP / n
        state.get_mutable_vector(self._p).SetFromVector(np.clip(p + a, 0.0, 1.0))


def test_systems_in_a_diagram_drive_a_body_to_the_goal(square_map):
    g = square_map
    params = SMSParams.for_scales(0.06, STEP)
    period = 0.1
    b = DiagramBuilder()
    body = b.AddSystem(_KinematicBody([0.1, 0.9], period))
    sms = b.AddSystem(SMSSystem(g, params, period))
    vf = b.AddSystem(ValueFieldSystem(g, 0.9, params, period, sigma_r=0.05, seed=3))
    goal = b.AddSystem(ConstantVectorSource([0.85, 0.15]))
    b.Connect(body.GetOutputPort("sensation"), sms.GetInputPort("sensation"))
    b.Connect(vf.GetOutputPort("action"), sms.GetInputPort("motor"))
    b.Connect(vf.GetOutputPort("action"), body.GetInputPort("motor"))
    b.Connect(goal.get_output_port(), vf.GetInputPort("goal"))
    b.Connect(sms.GetOutputPort("activation"), vf.GetInputPort("activation"))
    b.Connect(sms.GetOutputPort("beta"), vf.GetInputPort("beta"))
    for name in ("activation", "anticipated_sensation", "beta"):
        b.ExportOutput(sms.GetOutputPort(name), name)
    b.ExportOutput(body.GetOutputPort("sensation"), "position")
    b.ExportOutput(vf.GetOutputPort("value"), "value")
    diagram = b.Build()
    sim = Simulator(diagram)
    ctx = sim.get_mutable_context()
    betas = []
    for k in range(1, 81):
        sim.AdvanceTo(k * period)
        betas.append(diagram.GetOutputPort("beta").Eval(ctx)[0])
    p = diagram.GetOutputPort("position").Eval(ctx)
    # From 1.06 away to within two neuron spacings (~0.12): the loop 17.14 → 17.9 settles
    # where no active neuron has a neighbour of higher value; the last centimetres are the
    # skill's straight-line final approach, not the map's.
    assert np.linalg.norm(p - [0.85, 0.15]) < 0.12
    assert np.median(betas) > 0.5  # the map anticipates its normal moves
    v = diagram.GetOutputPort("value").Eval(ctx)
    from gnosys_drake.sms.value_field import goal_reward

    R = goal_reward(g.sensory, g.active, [0.85, 0.15], 0.05)
    assert bellman_residual(v, R, g.neighbors, g.weight, 0.9) < 1e-12
    # Same seed, fresh context: the same run.
    ctx2 = diagram.CreateDefaultContext()
    sim2 = Simulator(diagram, ctx2)
    sim2.AdvanceTo(80 * period)
    np.testing.assert_array_equal(diagram.GetOutputPort("position").Eval(ctx2), p)
