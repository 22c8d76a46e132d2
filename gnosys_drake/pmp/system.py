"""The PMP as a continuous Drake LeafSystem: q̇ = Γ(t − t₀) A_int Σ wₖ Tₖ (17.6).

State: the joint angles q (continuous). What the TBG needs is the time since the motion started;
a motion starts at the simulation time given on the ``start_time`` input, so the TBG phase is
``context.get_time() − start_time`` and no extra state is needed (the clock is Drake's own).

Idiom for starting a new motion: set the new ``target`` (and whatever else changes) and set
``start_time`` to the current time; the arm relaxes from wherever it is, over τ seconds, and is
still (Γ = 0) before ``start_time`` and after ``start_time + τ``. With the port left
unconnected the motion starts at t = 0.

Input ports (vector-valued, all but ``target`` optional):

- ``target`` (3): the controlled point's target, arm base frame;
- ``field_weights`` (5): weights of (target, orientation, joint_limits, posture, hand); default
  :class:`~gnosys_drake.pmp.force_fields.FieldWeights` (target and joint limits on);
- ``tool`` (3): the held tool's tip in the TCP frame (zero = no tool; see ``Tool.tip_in_tcp``);
- ``start_time`` (1): simulation time at which the current motion began;
- ``orientation`` (6): (axis in the TCP frame, desired direction) of the wrist field;
- ``hand_target`` (3): target of the hand field (used with a tool).

Output ports: ``joint_angles`` (n, the state), ``controlled_point`` (3), ``status`` (5):
[code, residual x, y, z, distance] with code 0 relaxing, 1 reached, 2 out of reach, the
residual being x_T − x (case b: direction and distance from the closest reachable point),
and ``tbg`` (2): [ξ, Γ] of the current motion.
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from .force_fields import FieldWeights, composite_field, make_task
from .katana import HOME, katana_chain
from .kinematics import SerialChain
from .relaxation import OUT_OF_REACH, REACHED, RELAXING, PMPParams, admitted_motion, damping


class PMPSystem(LeafSystem):
    """Passive Motion Paradigm arm model (continuous state: joint angles)."""

    def __init__(self, chain: SerialChain | None = None, params: PMPParams = PMPParams(), q0=None):
        super().__init__()
        self.chain = katana_chain() if chain is None else chain
        self.params = params
        n = self.chain.n
        q0 = HOME if q0 is None else np.asarray(q0, dtype=float)
        if q0.shape != (n,):
            raise ValueError(f"q0 needs {n} joint angles, got shape {q0.shape}")
        # Plain (first-order) state z = q: the PMP is a kinematic flow, it has no velocity state.
        self._state_index = self.DeclareContinuousState(BasicVector(q0))
        self._target = self.DeclareVectorInputPort("target", 3)
        self._weights = self.DeclareVectorInputPort("field_weights", 5)
        self._tool = self.DeclareVectorInputPort("tool", 3)
        self._start = self.DeclareVectorInputPort("start_time", 1)
        self._orientation = self.DeclareVectorInputPort("orientation", 6)
        self._hand = self.DeclareVectorInputPort("hand_target", 3)
        self.DeclareStateOutputPort("joint_angles", self._state_index)
        self.DeclareVectorOutputPort("controlled_point", 3, self._calc_point)
        self.DeclareVectorOutputPort("status", 5, self._calc_status)
        self.DeclareVectorOutputPort("tbg", 2, self._calc_tbg)
        self._default_weights = FieldWeights().as_array()

    # ---- inputs ------------------------------------------------------------------------------
    def _optional(self, port, context, default):
        return port.Eval(context) if port.HasValue(context) else default

    def _phase(self, context) -> float:
        t0 = self._optional(self._start, context, np.zeros(1))[0]
        return context.get_time() - t0

    def _task(self, context):
        ori = self._optional(self._orientation, context, None)
        hand = self._optional(self._hand, context, None)
        if ori is not None and not np.any(ori):
            ori = None
        return make_task(
            self.chain,
            self._target.Eval(context),
            tool=self._optional(self._tool, context, np.zeros(3)),
            weights=self._optional(self._weights, context, self._default_weights),
            orientation=ori,
            hand_target=hand,
        )

    def _q(self, context) -> np.ndarray:
        return context.get_continuous_state_vector().CopyToVector()

    def set_joint_angles(self, context, q) -> None:
        """Set the arm posture in this system's context."""
        context.get_mutable_continuous_state_vector().SetFromVector(np.asarray(q, dtype=float))

    # ---- dynamics ----------------------------------------------------------------------------
    def DoCalcTimeDerivatives(self, context, derivatives):
        # (17.6) q̇ = Γ(t) A_int T, with Γ = 0 before the start and after τ (the motion is over).
        g = float(self.params.tbg.gamma(self._phase(context)))
        n = self.chain.n
        if g == 0.0:
            derivatives.get_mutable_vector().SetFromVector(np.zeros(n))
            return
        q = self._q(context)[None, :]
        task = self._task(context)
        gains = self.params.gains
        ev = composite_field(self.chain, q, task, gains)
        if gains.normalized:
            v = admitted_motion(q, ev, task, gains, 1.0, damping(ev, gains))
        else:
            v = admitted_motion(q, ev, task, gains, 0.0, 1.0)
        derivatives.get_mutable_vector().SetFromVector(g * v[0])

    # ---- outputs -----------------------------------------------------------------------------
    def _calc_point(self, context, output):
        tip = self._optional(self._tool, context, np.zeros(3))
        output.SetFromVector(self.chain.point(self._q(context), tip))

    def _calc_status(self, context, output):
        tip = self._optional(self._tool, context, np.zeros(3))
        x = self.chain.point(self._q(context), tip)
        r = self._target.Eval(context) - x
        d = float(np.linalg.norm(r))
        if self._phase(context) < self.params.tbg.tau:
            code = RELAXING
        else:
            code = REACHED if d <= self.params.tolerance else OUT_OF_REACH
        output.SetFromVector(np.concatenate([[code], r, [d]]))

    def _calc_tbg(self, context, output):
        t = self._phase(context)
        output.SetFromVector([float(self.params.tbg.xi(t)), float(self.params.tbg.gamma(t))])
