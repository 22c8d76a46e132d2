"""The Neuronics KATANA 6M180 arm as a :class:`~gnosys_drake.pmp.kinematics.SerialChain`.

Numbers from ``reference/katana.md`` (the Katana manual as restated by ROS katana_description):
five revolute joints about local z, joint origins as (xyz, rpy) in the parent frame, the TCP fixed
to the wrist-roll link at xyz (0, 0, −0.1505), rpy (0, π/2, 0). Positions are in ``katana_base``.
At q = 0 the arm lies along +x and the TCP is at (0.6318, 0, 0.2015); the tests prove this chain
equal to the MultibodyPlant of ``models/sdf/katana.sdf``.

The TCP frame's x axis is the hand's approach direction (from the wrist toward the fingertips);
the fingers close along its y axis (their joints turn about its z), so a held stick lies in the
TCP's x–z plane.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from .kinematics import RevoluteJoint, SerialChain, transform

PI = np.pi

JOINT_NAMES = (
    "katana_motor1_pan",
    "katana_motor2_lift",
    "katana_motor3_lift",
    "katana_motor4_lift",
    "katana_motor5_wrist_roll",
)

#: (name, origin xyz, origin rpy, lower, upper, velocity) per joint, from reference/katana.md.
KATANA_TABLE = (
    (JOINT_NAMES[0], (0.0, 0.0, 0.2015), (0.0, 0.0, 0.0), -3.025528, 2.891097, 2.208932),
    (JOINT_NAMES[1], (0.0, 0.0, 0.0), (PI / 2, 0.0, 0.0), -0.135228, 2.168572, 1.190799),
    (JOINT_NAMES[2], (0.19, 0.0, 0.0), (0.0, 0.0, 0.0), -2.221804, 2.054223, 1.190799),
    (JOINT_NAMES[3], (0.139, 0.0, 0.0), (PI, 0.0, 0.0), -2.033309, 1.876133, 2.208932),
    (JOINT_NAMES[4], (0.1523, 0.0, 0.0), (PI / 2, 0.0, -PI / 2), -2.993240, 2.870985, 2.208932),
)

#: TCP in the wrist-roll link frame.
TCP_XYZ = (0.0, 0.0, -0.1505)
TCP_RPY = (0.0, PI / 2, 0.0)

#: Shoulder (motor2 axis) in katana_base, and the straight-arm reach from it to the TCP.
SHOULDER = np.array([0.0, 0.0, 0.2015])
REACH = 0.19 + 0.139 + 0.1523 + 0.1505

#: The common start of reaches: upper arm vertical, forearm horizontal and forward, wrist neutral;
#: far from every joint limit and from the straight-arm singularity of q = 0. Of the starts tried
#: it left the fewest random targets unreached (docs/decisions.md, "PMP").
HOME = np.array([0.0, 1.57, -1.57, 0.0, 0.0])

#: The other elbow class (forearm folded back over the shoulder, wrist curled the other way): the
#: start :func:`~gnosys_drake.pmp.relaxation.reach` retries from when a relaxation from HOME ends
#: short of a target that may lie in a posture class HOME's flow cannot get to.
HOME_FOLDED = np.array([0.0, 0.6, 1.2, -1.5, 0.0])

#: Horizontal distance from the pan axis inside which the hand is over the arm's own base column
#: (and, on the robot, over its own top plate): random "reachable" targets are drawn outside it.
MIN_TARGET_RADIUS = 0.2


def random_reachable_targets(rng: np.random.Generator, count: int, tool=None) -> tuple[np.ndarray, np.ndarray]:
    """``count`` targets that the arm can reach: FK of joint vectors drawn uniformly inside the
    limits, keeping those whose controlled point and hand are both at least
    :data:`MIN_TARGET_RADIUS` from the pan axis. Returns (targets (count,3), the joint vectors
    that reach them (count,5))."""
    chain = katana_chain()
    out_x, out_q, have = [], [], 0
    while have < count:
        q = chain.random_configurations(rng, 2 * (count - have) + 16)
        x = chain.point(q, tool)
        hand = chain.point(q)
        keep = (np.hypot(x[:, 0], x[:, 1]) >= MIN_TARGET_RADIUS) & (
            np.hypot(hand[:, 0], hand[:, 1]) >= MIN_TARGET_RADIUS
        )
        out_x.append(x[keep])
        out_q.append(q[keep])
        have += int(keep.sum())
    return np.vstack(out_x)[:count], np.vstack(out_q)[:count]


@lru_cache(maxsize=1)
def katana_chain() -> SerialChain:
    """The KATANA 6M180 arm chain (cached; chains are immutable)."""
    joints = [RevoluteJoint(n, xyz, rpy, lo, hi, v) for n, xyz, rpy, lo, hi, v in KATANA_TABLE]
    return SerialChain(joints, transform(TCP_XYZ, TCP_RPY), name="katana")
