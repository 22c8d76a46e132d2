"""Drake systems of the SMS layer: the activation dynamics and the value field, as
periodic discrete-update LeafSystems.

``SMSSystem`` (17.9–17.13, 17.15)
    inputs ``sensation`` (sensory_dim), ``motor`` (motor_dim: the command being executed);
    discrete state: ``activation`` (capacity), ``anticipated_sensation`` (sensory_dim),
    ``beta`` (1) and the previous motor command; outputs ``activation``,
    ``anticipated_sensation``, ``beta``, all state outputs (no direct feedthrough), so the
    loop SMS → action → motor → SMS has no algebraic loop.

    Each update at t: β = 17.12(S_anticip made at t−1, S(t)) (1 on the first update, when
    nothing was anticipated yet); x(t) by 17.15 from x(t−1), S(t) and the command executed
    since t−1; then S_anticip for the command now at the ``motor`` input (17.13).

``ValueFieldSystem`` (17.14, 17.16–17.20)
    input ``reward`` (capacity) — or ``goal`` (sensory_dim) when built with ``sigma_r``,
    turned into the reward 17.19 —, ``activation`` and ``beta``; discrete state: ``value``
    (the fixed point 17.20, solved exactly every update: the chapter's quasi-stationary
    field) and the exploration vector r; outputs ``value`` (state) and ``action`` (17.14,
    computed from the value state and the activation/β inputs).

    r is drawn from ``numpy.random.default_rng([seed, update index])``: reproducible, and a
    function of the context only (a Generator held by the system would make two contexts of
    one diagram draw from a shared stream).

Both read the shared :class:`~gnosys_drake.sms.growing_map.GrowingMap` (the memory both worlds
share) and refresh their snapshot of it when its ``version`` changes: a map that learns
while a diagram runs is seen at the next update. State sizes use the map's fixed capacity.
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from gnosys_drake.sms.dynamics import SMSDynamics, SMSParams
from gnosys_drake.sms.value_field import DEFAULT_GAMMA, ValueGraph, goal_reward


class SMSSystem(LeafSystem):
    """Activation dynamics of a sensorimotor map (see the module doc)."""

    def __init__(self, growing_map, params: SMSParams | None = None, period: float = 0.1):
        LeafSystem.__init__(self)
        if period <= 0:
            raise ValueError("period must be > 0")
        self._map = growing_map
        self._dyn = SMSDynamics(growing_map, params)
        n, ds, dm = growing_map.capacity, growing_map.sensory_dim, growing_map.motor_dim
        if dm < 1:
            raise ValueError("SMSSystem needs a map with motor weights (motor_dim >= 1)")
        self.period = float(period)
        self._sensation = self.DeclareVectorInputPort("sensation", ds)
        self._motor = self.DeclareVectorInputPort("motor", dm)
        self.activation_state = self.DeclareDiscreteState(n)
        self.anticipated_state = self.DeclareDiscreteState(ds)
        self.beta_state = self.DeclareDiscreteState(BasicVector([1.0]))
        self.last_motor_state = self.DeclareDiscreteState(dm)
        self.DeclarePeriodicDiscreteUpdateEvent(self.period, 0.0, self._update)
        self.DeclareStateOutputPort("activation", self.activation_state)
        self.DeclareStateOutputPort("anticipated_sensation", self.anticipated_state)
        self.DeclareStateOutputPort("beta", self.beta_state)

    @property
    def dynamics(self) -> SMSDynamics:
        return self._dyn

    def _update(self, context, discrete_state):
        dyn = self._dyn
        if dyn.version != self._map.version:
            dyn.refresh()
        x = context.get_discrete_state(self.activation_state).get_value()
        ant = context.get_discrete_state(self.anticipated_state).get_value()
        m_prev = context.get_discrete_state(self.last_motor_state).get_value()
        S = self._sensation.Eval(context)
        M = self._motor.Eval(context)
        primed = bool(np.any(x != 0.0))
        beta = dyn.beta(ant, S) if primed else 1.0
        x_new = dyn.step(x, S, m_prev, beta)
        _, ant_new = dyn.anticipate(x_new, M)
        discrete_state.get_mutable_vector(self.activation_state).SetFromVector(x_new)
        discrete_state.get_mutable_vector(self.anticipated_state).SetFromVector(ant_new)
        discrete_state.get_mutable_vector(self.beta_state).SetFromVector([beta])
        discrete_state.get_mutable_vector(self.last_motor_state).SetFromVector(M)


class ValueFieldSystem(LeafSystem):
    """Value field 17.20 and action selection 17.14 (see the module doc)."""

    def __init__(
        self,
        growing_map,
        gamma: float = DEFAULT_GAMMA,
        params: SMSParams | None = None,
        period: float = 0.1,
        sigma_r: float | None = None,
        seed: int = 0,
    ):
        LeafSystem.__init__(self)
        if period <= 0:
            raise ValueError("period must be > 0")
        if not 0.0 <= gamma < 1.0:
            raise ValueError("gamma must be in [0, 1)")
        self._map = growing_map
        self._dyn = SMSDynamics(growing_map, params)
        self._graph = None
        self._graph_version = None
        self.gamma = float(gamma)
        self.sigma_r = sigma_r
        self.seed = int(seed)
        self.period = float(period)
        n, ds, dm = growing_map.capacity, growing_map.sensory_dim, growing_map.motor_dim
        if sigma_r is None:
            self._goal = self.DeclareVectorInputPort("reward", n)
        else:
            self._goal = self.DeclareVectorInputPort("goal", ds)
        self._activation = self.DeclareVectorInputPort("activation", n)
        self._beta = self.DeclareVectorInputPort("beta", 1)
        self.value_state = self.DeclareDiscreteState(n)
        self.noise_state = self.DeclareDiscreteState(dm)
        self.count_state = self.DeclareDiscreteState(1)
        self.DeclarePeriodicDiscreteUpdateEvent(self.period, 0.0, self._update)
        self.DeclareStateOutputPort("value", self.value_state)
        self.DeclareVectorOutputPort(
            "action", dm, self._calc_action, {self.all_state_ticket(), self._activation.ticket(), self._beta.ticket()}
        )

    def graph(self) -> ValueGraph:
        if self._graph_version != self._map.version:
            self._graph = ValueGraph(self._map.neighbors, self._map.weight)
            self._graph_version = self._map.version
            self._dyn.refresh()
        return self._graph

    def reward(self, context) -> np.ndarray:
        g = self._goal.Eval(context)
        if self.sigma_r is None:
            return np.asarray(g, dtype=np.float64)
        return goal_reward(self._map.sensory, self._map.active, g, self.sigma_r)

    def _update(self, context, discrete_state):
        v = self.graph().solve(self.reward(context), self.gamma)
        count = int(context.get_discrete_state(self.count_state).get_value()[0])
        r = np.random.default_rng([self.seed, count]).normal(0.0, self._dyn.params.exploration, self._map.motor_dim)
        discrete_state.get_mutable_vector(self.value_state).SetFromVector(v)
        discrete_state.get_mutable_vector(self.noise_state).SetFromVector(r)
        discrete_state.get_mutable_vector(self.count_state).SetFromVector([count + 1])

    def _calc_action(self, context, output):
        self.graph()
        v = context.get_discrete_state(self.value_state).get_value()
        r = context.get_discrete_state(self.noise_state).get_value()
        x = self._activation.Eval(context)
        beta = float(self._beta.Eval(context)[0])
        output.SetFromVector(self._dyn.action(x, v, beta, noise=r))
