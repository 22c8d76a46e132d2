"""The Mind as a Drake Diagram: settable commands and the skills' systems, wired to the World.

It exports the World's command ports (:data:`gnosys_drake.world.ports.INPUTS`: ``base_velocity``,
``arm_position``, ``gripper``, ``grasp``) under the same names, so
``build_diagram(scenario, world, mind=Mind())`` connects it to either world, and it takes the
World's perception ports it needs as inputs of the same names (``arm_position_measured``), which
``build_diagram`` connects by name.

Inside::

    ┌──────────────────────────── Mind ─────────────────────────────┐
    │ commands (discrete state, set from Python between advances)    │
    │   base_velocity, gripper, grasp ─────────────────────────────────▶ world
    │   reach_target, reach_tool, reach_start_time,                  │
    │   reach_orientation, reach_weights,                            │
    │   reach_hand_target ─────────────────▶ pmp (PMPSystem,         │
    │                                         continuous, TBG-timed) │
    │                                           joint_angles ─────────▶ arm_position
    │                                           status, controlled_point, tbg ─▶ reach_*
    │ arm_position_measured ◀──────────────────────────────────────────── world
    └────────────────────────────────────────────────────────────────┘

A reach (:meth:`Mind.start_reach`) sets the PMP's joint angles to the World's *measured* arm
angles, its target / tool / wrist orientation / field weights, and its ``start_time`` to now; the
PMP then relaxes over τ and the World's arm follows its ``joint_angles`` (the mental arm exactly,
the physical PD arm as a servo tracking the trajectory as it unfolds). Reach targets are in the
arm's base frame (``katana_base``), the PMP's frame; :mod:`gnosys_drake.skills.reach` converts
from the world frame.

Adding a skill system (Move, Push): add it in :meth:`Mind._build` (or a subclass's override of
:meth:`Mind._add_systems`), export the perception it needs with :meth:`_perception`, and register
its settable names in ``self._setters`` / ``self._getters``; :meth:`set` and :meth:`get` (what
:meth:`gnosys_drake.diagram.GnosysDiagram.command` calls) dispatch by name.
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import Diagram, DiagramBuilder, LeafSystem

from ..pmp.force_fields import FieldWeights
from ..pmp.katana import katana_chain
from ..pmp.relaxation import PMPParams
from ..pmp.system import PMPSystem
from ..world.plant import HOME_POSTURE

# A ``reach_start_time`` this far in the past puts the PMP's TBG after its end (Γ = 0): still.
STILL = -1e9


class Settable(LeafSystem):
    """Named vectors held as discrete state and set from Python between simulation steps; each
    is an output port of the same name. ``inputs`` declares vector input ports (perception) that
    Python reads when it sets a command; no output depends on them (no direct feedthrough)."""

    def __init__(self, initial: dict, inputs: dict | None = None):
        super().__init__()
        self.indices, self.sizes = {}, {}
        for name, value in initial.items():
            value = np.atleast_1d(np.asarray(value, float))
            self.indices[name] = self.DeclareDiscreteState(value)
            self.sizes[name] = value.size
            self.DeclareStateOutputPort(name, self.indices[name])
        for name, size in (inputs or {}).items():
            self.DeclareVectorInputPort(name, size)

    def set(self, context, name: str, value) -> None:
        value = np.atleast_1d(np.asarray(value, float)).ravel()
        if value.shape != (self.sizes[name],):
            raise ValueError(f"{name} takes {self.sizes[name]} values, got {value.shape}")
        context.get_mutable_discrete_state(self.indices[name]).set_value(value)

    def get(self, context, name: str) -> np.ndarray:
        return context.get_discrete_state(self.indices[name]).get_value().copy()


class Mind(Diagram):
    """Settable base/gripper/grasp commands and the Reach skill's PMP (the arm's command).

    Settable names (:meth:`set` / :meth:`get`, and ``GnosysDiagram.command(**values)``):

    - ``base_velocity`` (3), ``gripper`` (1), ``grasp`` (1): passed to the World as they are;
    - ``arm_position`` (5): hold the arm still at these joint angles (sets the PMP's state, no
      motion in progress);
    - ``reach_target`` (3, arm base frame): start a reach now, from the measured arm, with the
      current ``reach_tool`` / ``reach_orientation`` / ``reach_weights`` (set those first; or use
      :meth:`start_reach`, which sets them all at once);
    - ``reach_tool`` (3: the tip in the TCP frame, zeros = the hand), ``reach_orientation``
      (6: axis in the TCP frame, direction in the arm base frame; zeros = off),
      ``reach_weights`` (5, :class:`~gnosys_drake.pmp.force_fields.FieldWeights`),
      ``reach_hand_target`` (3, arm base frame: the hand field's target, used with a tool when
      its weight is on), ``reach_start_time`` (1): the PMP's inputs, set as they are.

    :meth:`get` also reads ``reach_status`` (code 0 relaxing / 1 reached / 2 out of reach, then
    the residual x_T − x (3) and its length, arm base frame), ``reach_point`` (the PMP's
    controlled point) and ``reach_tbg`` ([ξ, Γ]).
    """

    # World perception ports the Mind reads (build_diagram connects those of the same name).
    PERCEPTION = {"arm_position_measured": 5}

    def __init__(self, arm_home=HOME_POSTURE, pmp_params: PMPParams = PMPParams()):
        super().__init__()
        self.chain = katana_chain()
        self.arm_home = np.asarray(arm_home, float)
        self.pmp_params = pmp_params
        self._setters, self._getters = {}, {}
        builder = DiagramBuilder()
        self._add_systems(builder)
        builder.BuildInto(self)
        self.set_name("mind")

    # ---- construction ------------------------------------------------------------------------
    def _add_systems(self, builder: DiagramBuilder) -> None:
        self._add_commands(builder)
        self._add_reach(builder)

    def _perception(self, builder: DiagramBuilder, name: str, port) -> None:
        """Feed the World's perception port ``name`` to ``port`` (exported once, fanned out)."""
        if name in self._exported_inputs:
            builder.ConnectInput(name, port)
        else:
            builder.ExportInput(port, name)
            self._exported_inputs.add(name)

    def _add_commands(self, builder: DiagramBuilder) -> None:
        self._exported_inputs = set()
        q = self.arm_home
        initial = {
            "base_velocity": np.zeros(3),
            "gripper": np.zeros(1),
            "grasp": np.zeros(1),
            "reach_target": self.chain.point(q[None])[0],
            "reach_tool": np.zeros(3),
            "reach_start_time": np.array([STILL]),
            "reach_orientation": np.zeros(6),
            "reach_weights": FieldWeights().as_array(),
            "reach_hand_target": np.zeros(3),
        }
        self.commands = builder.AddNamedSystem("commands", Settable(initial, self.PERCEPTION))
        for name in ("base_velocity", "gripper", "grasp"):
            builder.ExportOutput(self.commands.GetOutputPort(name), name)
        for name in self.PERCEPTION:
            self._perception(builder, name, self.commands.GetInputPort(name))
        for name in initial:
            self._setters[name] = self._set_command
            self._getters[name] = self._get_command

    def _add_reach(self, builder: DiagramBuilder) -> None:
        self.pmp = builder.AddNamedSystem("pmp", PMPSystem(self.chain, self.pmp_params, q0=self.arm_home))
        for command, port in (
            ("reach_target", "target"),
            ("reach_tool", "tool"),
            ("reach_start_time", "start_time"),
            ("reach_orientation", "orientation"),
            ("reach_weights", "field_weights"),
            ("reach_hand_target", "hand_target"),
        ):
            builder.Connect(self.commands.GetOutputPort(command), self.pmp.GetInputPort(port))
        builder.ExportOutput(self.pmp.GetOutputPort("joint_angles"), "arm_position")
        for port, name in (("status", "reach_status"), ("controlled_point", "reach_point"), ("tbg", "reach_tbg")):
            builder.ExportOutput(self.pmp.GetOutputPort(port), name)
            self._getters[name] = self._get_output
        self._setters["arm_position"] = lambda ctx, _, value: self.hold_arm(ctx, value)
        self._setters["reach_target"] = lambda ctx, _, value: self.start_reach(ctx, value, keep=True)
        self._getters["arm_position"] = lambda ctx, _: (
            self.pmp_context(ctx).get_continuous_state_vector().CopyToVector()
        )

    # ---- set / get (GnosysDiagram.command) ---------------------------------------------------
    def set(self, context, name: str, value) -> None:
        """Set a command by name (see the class docstring); ``context`` is the Mind's."""
        if name not in self._setters:
            raise KeyError(f"the Mind has no command {name!r}; it has {sorted(self._setters)}")
        self._setters[name](context, name, value)

    def get(self, context, name: str) -> np.ndarray:
        if name not in self._getters:
            raise KeyError(f"the Mind has no value {name!r}; it has {sorted(self._getters)}")
        return self._getters[name](context, name)

    def _set_command(self, context, name, value):
        self.commands.set(self.GetMutableSubsystemContext(self.commands, context), name, value)

    def _get_command(self, context, name):
        return self.commands.get(self.GetSubsystemContext(self.commands, context), name)

    def _get_output(self, context, name):
        return self.GetOutputPort(name).Eval(context).copy()

    def pmp_context(self, context):
        return self.GetMutableSubsystemContext(self.pmp, context)

    # ---- reaching ----------------------------------------------------------------------------
    def measured_arm(self, context) -> np.ndarray:
        """The World's measured arm angles (or the PMP's own, when nothing is connected)."""
        sub = self.GetSubsystemContext(self.commands, context)
        port = self.commands.GetInputPort("arm_position_measured")
        if port.HasValue(sub):
            return np.array(port.Eval(sub), float)
        return self.get(context, "arm_position")

    def hold_arm(self, context, q) -> None:
        """Put the PMP (the arm's command) at ``q``, with no motion in progress."""
        q = np.asarray(q, float)
        if q.shape != (self.chain.n,):
            raise ValueError(f"arm_position takes {self.chain.n} values, got {q.shape}")
        self.pmp.set_joint_angles(self.pmp_context(context), q)
        tool = self.get(context, "reach_tool")
        self._set_command(context, "reach_target", self.chain.point(q[None], tool[None])[0])
        self._set_command(context, "reach_start_time", [STILL])

    def start_reach(
        self, context, target, *, tool=None, orientation=None, hand_target=None, weights=None, q0=None, keep=False
    ) -> None:
        """Start a PMP reach now toward ``target`` (arm base frame).

        The PMP starts from ``q0``, by default the World's measured arm angles. ``tool`` is the
        tip in the TCP frame (None: the hand); ``orientation`` (axis_tcp, direction) in the arm
        base frame, or None (off); ``hand_target`` the hand field's target (with a tool: where the
        TCP should end while the tip goes to ``target``), or None (off); ``weights`` the field
        weights (default: target and joint limits, plus orientation / hand when they are given).
        ``keep=True`` keeps the tool, orientation, hand target and weights already set (what
        ``set("reach_target", x)`` does).
        """
        if not keep:
            tip = np.zeros(3) if tool is None else np.asarray(tool, float)
            ori = np.zeros(6) if orientation is None else np.asarray(orientation, float).ravel()
            hand = np.zeros(3) if hand_target is None else np.asarray(hand_target, float)
            if weights is None:
                weights = FieldWeights(
                    orientation=1.0 if orientation is not None else 0.0, hand=1.0 if hand_target is not None else 0.0
                )
            w = weights.as_array() if isinstance(weights, FieldWeights) else np.asarray(weights, float)
            self._set_command(context, "reach_tool", tip)
            self._set_command(context, "reach_orientation", ori)
            self._set_command(context, "reach_weights", w)
            self._set_command(context, "reach_hand_target", hand)
        q = self.measured_arm(context) if q0 is None else np.asarray(q0, float)
        self.pmp.set_joint_angles(self.pmp_context(context), q)
        self._set_command(context, "reach_target", target)
        self._set_command(context, "reach_start_time", [context.get_time()])

    @property
    def tau(self) -> float:
        return self.pmp_params.tbg.tau
