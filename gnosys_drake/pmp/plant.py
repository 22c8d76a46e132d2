"""The KATANA as a Drake MultibodyPlant: the reference the closed form is checked against, and
the plant that Drake's InverseKinematics (the benchmark's anchor and the tests' oracle) works on.

Only the arm's own SDF is loaded, welded at ``katana_base`` to the world, so plant positions are
in the same frame as :mod:`gnosys_drake.pmp.katana`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..models import add_package, ensure_offline_parsing, package_url
from .katana import JOINT_NAMES


def make_parser(plant):
    """A ``Parser`` for ``plant`` that knows the ``gnosys_drake`` package, offline."""
    from pydrake.multibody.parsing import Parser

    ensure_offline_parsing()  # the one offline mechanism (gnosys_drake.models)
    parser = Parser(plant)
    add_package(parser)
    return parser


@dataclass
class KatanaPlant:
    """A finalized continuous MultibodyPlant of the arm, with the arm joints' position indices."""

    plant: object
    context: object
    base: object
    tcp: object
    arm_indices: np.ndarray

    def full_q(self, q) -> np.ndarray:
        """Plant positions (arm joints set, fingers at 0) from the 5 arm angles."""
        full = np.zeros(self.plant.num_positions())
        full[self.arm_indices] = q
        return full


def katana_plant(extra_frames=None) -> KatanaPlant:
    """Build the KATANA plant. ``extra_frames(plant)`` may add frames before Finalize."""
    from pydrake.multibody.plant import MultibodyPlant

    plant = MultibodyPlant(0.0)
    make_parser(plant).AddModelsFromUrl(package_url("katana.sdf"))
    base = plant.GetFrameByName("katana_base")
    plant.WeldFrames(plant.world_frame(), base)
    if extra_frames is not None:
        extra_frames(plant)
    plant.Finalize()
    idx = np.array([plant.GetJointByName(n).position_start() for n in JOINT_NAMES])
    return KatanaPlant(plant, plant.CreateDefaultContext(), base, plant.GetFrameByName("katana_tcp"), idx)
