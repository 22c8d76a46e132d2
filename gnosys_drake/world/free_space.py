"""Where the mobile base may be: analytic collision of its footprint with the table and walls.

The base is an oriented rectangle (``scenario.robot.base_size``: length along its x, width
along its y) at a pose (x, y, θ); the obstacles for the base are the table (an axis-aligned
rectangle: ``scenario.table.center``, ``length`` along x, ``width`` along y) and the
enclosure, whose inner faces are at ±(size/2 − wall_thickness). Objects on the floor are not
obstacles here (they are pushed or picked up, not walked round).

The tests are exact (separating-axis theorem for two rectangles, corners against the walls)
and vectorized over many poses: the spatial-map exploration checks every move with it, which
is far cheaper than SceneGraph queries on the full plant and gives the same answer for these
boxes.
"""

from __future__ import annotations

import numpy as np


class BaseFreeSpace:
    """Free space of the mobile base in a scenario.

    ``margin`` grows the base by that much on every side (a safety clearance).
    """

    def __init__(self, scenario, margin: float = 0.0):
        t = scenario.table
        self.table_center = np.array(t.center, dtype=float)
        self.table_half = np.array([0.5 * t.length, 0.5 * t.width])
        pg = scenario.playground
        self.inner_half = 0.5 * pg.size - getattr(pg, "wall_thickness", 0.0)
        size = scenario.robot.base_size
        self.base_half = np.array([0.5 * size[0] + margin, 0.5 * size[1] + margin])

    def is_free(self, poses) -> np.ndarray:
        """(N,) bool: does the base at each pose (x, y, θ) touch neither table nor walls?"""
        P = np.atleast_2d(np.asarray(poses, dtype=float))
        if P.shape[1] != 3:
            raise ValueError(f"poses must be (N, 3) rows of x, y, theta; got {P.shape}")
        c, s = np.abs(np.cos(P[:, 2])), np.abs(np.sin(P[:, 2]))
        bx, by = self.base_half
        # Extent of the rotated base along the world axes.
        ex = bx * c + by * s
        ey = bx * s + by * c
        inside = ((np.abs(P[:, 0]) + ex <= self.inner_half)
                  & (np.abs(P[:, 1]) + ey <= self.inner_half))
        # Separating axes: world x, world y, the base's own x and y.
        d = P[:, :2] - self.table_center
        ax, ay = self.table_half
        sep = (np.abs(d[:, 0]) > ax + ex) | (np.abs(d[:, 1]) > ay + ey)
        cos, sin = np.cos(P[:, 2]), np.sin(P[:, 2])
        du = d[:, 0] * cos + d[:, 1] * sin
        dv = -d[:, 0] * sin + d[:, 1] * cos
        sep |= np.abs(du) > ax * c + ay * s + bx
        sep |= np.abs(dv) > ax * s + ay * c + by
        return inside & sep

    def segment_free(self, p0, p1, step: float = 0.01) -> bool:
        """Is the straight motion p0 → p1 free? Poses (x, y, θ) or positions (x, y, θ = 0).

        Checked at poses every ``step`` metres (and every ~3° of turning) along the motion;
        with a 1 cm step the base can not pass through the ≥ 1.2 m table between two checks.
        """
        a = np.asarray(p0, dtype=float)
        b = np.asarray(p1, dtype=float)
        if a.shape == (2,):
            a = np.r_[a, 0.0]
        if b.shape == (2,):
            b = np.r_[b, 0.0]
        n = int(np.ceil(max(np.linalg.norm(b[:2] - a[:2]) / step, abs(b[2] - a[2]) / 0.05))) + 1
        t = np.linspace(0.0, 1.0, max(n, 2))[:, None]
        return bool(np.all(self.is_free(a + t * (b - a))))

    def segments_free(self, p0, p1, step: float = 0.01) -> np.ndarray:
        """Vectorized :meth:`segment_free` for (N, 3) start and end poses."""
        A = np.atleast_2d(np.asarray(p0, dtype=float))
        B = np.atleast_2d(np.asarray(p1, dtype=float))
        length = np.linalg.norm(B[:, :2] - A[:, :2], axis=1)
        n = max(int(np.ceil(max(length.max(initial=0.0) / step,
                                np.abs(B[:, 2] - A[:, 2]).max(initial=0.0) / 0.05))) + 1, 2)
        t = np.linspace(0.0, 1.0, n)[None, :, None]
        poses = A[:, None, :] + t * (B - A)[:, None, :]
        return self.is_free(poses.reshape(-1, 3)).reshape(len(A), n).all(axis=1)
