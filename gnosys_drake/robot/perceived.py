"""What the robot perceives an object to be: its shape, colour and size, and where a stick's ends are.

Perception gives the Mind each object's pose (the world's ``object_poses`` port) and its look:
the shape, colour and dimensions a camera would see (the scenario's ``type``, ``color``,
``length``, ``thickness``, ``radius`` and ``height``). Never what cannot be seen: whether a
stick is magnetic is the physics' business (the world welds magnetic ends that meet), and
nothing here reads that flag. (The rendered dark caps on magnetic ends are for people watching
the recording; the robot's perception has no such feature.)

For comparing objects the sizes are *binned* into named features: a stick's length to 5 cm and
its thickness to 5 mm (finer than any difference the example sticks have, coarser than a
camera's noise would be), a ball's or cylinder's radius and a cylinder's height to 1 cm. The
features of a stick are e.g. ``shape=stick``, ``color=blue``, ``length=0.30``,
``thickness=0.020``; play (learning/play.py) learns which of them predict that two objects join.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from pydrake.math import RigidTransform

LENGTH_BIN = 0.05  # m
THICKNESS_BIN = 0.005  # m
SIZE_BIN = 0.01  # m: radius, height


def _binned(value: float, width: float) -> float:
    """``value`` to the nearest multiple of ``width``, halves up (0.025 m → 0.03 m at 1 cm)."""
    return math.floor(value / width + 0.5 + 1e-9) * width


@dataclass(frozen=True)
class PerceivedObject:
    """One object as the robot sees it. ``size`` (m): (length, thickness) of a stick, (radius,)
    of a ball, (radius, height) of a cylinder. ``ends`` (2×3, world): a stick's −x and +x ends
    at its perceived pose; None for other shapes or when no pose was given."""

    name: str
    shape: str
    color: str
    size: tuple
    ends: np.ndarray | None = None

    @property
    def features(self) -> frozenset[str]:
        """The binned features (module doc): what play compares objects by."""
        found = {f"shape={self.shape}", f"color={self.color}"}
        if self.shape == "stick":
            length, thickness = self.size
            found |= {f"length={_binned(length, LENGTH_BIN):.2f}", f"thickness={_binned(thickness, THICKNESS_BIN):.3f}"}
        else:
            found.add(f"radius={_binned(self.size[0], SIZE_BIN):.2f}")
            if self.shape == "cylinder":
                found.add(f"height={_binned(self.size[1], SIZE_BIN):.2f}")
        return frozenset(found)


def perceive(spec, X_WO: RigidTransform | None = None) -> PerceivedObject:
    """What the robot sees of the object ``spec`` (a scenario ObjectSpec) lying at ``X_WO``
    (its perceived pose, from ``object_poses``; None: its look only, no ends)."""
    if spec.type == "stick":
        size = (float(spec.length), float(spec.thickness))
    elif spec.type == "cylinder":
        size = (float(spec.radius), float(spec.height))
    else:
        size = (float(spec.radius),)
    ends = None
    if spec.type == "stick" and X_WO is not None:
        half = 0.5 * spec.length
        ends = np.array([X_WO @ np.array([-half, 0.0, 0.0]), X_WO @ np.array([half, 0.0, 0.0])])
    return PerceivedObject(spec.name, spec.type, spec.color, size, ends)


def features(spec) -> frozenset[str]:
    """The perceived features of ``spec`` (:attr:`PerceivedObject.features`)."""
    return perceive(spec).features
