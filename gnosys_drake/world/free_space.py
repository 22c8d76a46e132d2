"""Where the mobile base may be: analytic collision of its footprint with the table, the
scenario's static obstacles and the walls.

The base is an oriented rectangle (``scenario.robot.base_size``: length along its x, width
along its y) at a pose (x, y, θ); the obstacles for the base are the table (an axis-aligned
rectangle: ``scenario.table.center``, ``length`` along x, ``width`` along y), the scenario's
optional static ``obstacles`` (boxes with a yaw) and the enclosure, whose inner faces are at
±(size/2 − wall_thickness). Objects on the floor are not obstacles here (they are pushed or
picked up, not walked round).

The tests are exact (separating-axis theorem for two rectangles, corners against the walls)
and vectorized over many poses: the spatial-map exploration checks every move with it, which
is far cheaper than SceneGraph queries on the full plant and gives the same answer for these
boxes. A straight translation at a constant heading is tested exactly too (segment against
the Minkowski sum of box and footprint, an octagon whose edge normals are the box's and the
base's axes); a motion that also turns is checked at samples every centimetre and ~3°.

:meth:`BaseFreeSpace.with_boxes` adds boxes that are not in the scenario: the spatial map's
record of places where the base was blocked (``learning/spatial_map.py``).
"""

from __future__ import annotations

import copy

import numpy as np


class BaseFreeSpace:
    """Free space of the mobile base in a scenario.

    ``margin`` grows the base by that much on every side (a safety clearance).
    ``boxes`` is the list of (center (2,), half extents (2,), yaw) of every static obstacle,
    the table first.
    """

    def __init__(self, scenario, margin: float = 0.0):
        t = scenario.table
        self.table_center = np.array(t.center, dtype=float)
        self.table_half = np.array([0.5 * t.length, 0.5 * t.width])
        pg = scenario.playground
        self.inner_half = 0.5 * pg.size - getattr(pg, "wall_thickness", 0.0)
        size = scenario.robot.base_size
        self.base_half = np.array([0.5 * size[0] + margin, 0.5 * size[1] + margin])
        self.boxes = [(self.table_center.copy(), self.table_half.copy(), 0.0)]
        for ob in getattr(scenario, "obstacles", ()):
            self.boxes.append((np.array(ob.center[:2], float),
                               0.5 * np.array(ob.size[:2], float), float(ob.yaw)))

    def with_boxes(self, boxes) -> "BaseFreeSpace":
        """A copy with more obstacle boxes, each (center (2,), half extents (2,), yaw)."""
        out = copy.copy(self)
        out.boxes = list(self.boxes) + [(np.asarray(c, float), np.asarray(h, float), float(y))
                                        for c, h, y in boxes]
        return out

    def grown(self, margin: float) -> "BaseFreeSpace":
        """A copy whose base is ``margin`` larger on every side."""
        out = copy.copy(self)
        out.base_half = self.base_half + margin
        return out

    def is_free(self, poses) -> np.ndarray:
        """(N,) bool: does the base at each pose (x, y, θ) touch no obstacle and no wall?"""
        P = np.atleast_2d(np.asarray(poses, dtype=float))
        if P.shape[1] != 3:
            raise ValueError(f"poses must be (N, 3) rows of x, y, theta; got {P.shape}")
        c, s = np.abs(np.cos(P[:, 2])), np.abs(np.sin(P[:, 2]))
        bx, by = self.base_half
        # Extent of the rotated base along the world axes.
        ex = bx * c + by * s
        ey = bx * s + by * c
        free = ((np.abs(P[:, 0]) + ex <= self.inner_half)
                & (np.abs(P[:, 1]) + ey <= self.inner_half))
        cos, sin = np.cos(P[:, 2]), np.sin(P[:, 2])
        for center, (ax, ay), yaw in self.boxes:
            # Separating axes: the box's two axes and the base's two.
            d = P[:, :2] - center
            co, so = np.cos(yaw), np.sin(yaw)
            du_o = d[:, 0] * co + d[:, 1] * so
            dv_o = -d[:, 0] * so + d[:, 1] * co
            rc = np.abs(cos * co + sin * so)  # |cos(θ − yaw)|
            rs = np.abs(sin * co - cos * so)  # |sin(θ − yaw)|
            sep = np.abs(du_o) > ax + bx * rc + by * rs
            sep |= np.abs(dv_o) > ay + bx * rs + by * rc
            du = d[:, 0] * cos + d[:, 1] * sin
            dv = -d[:, 0] * sin + d[:, 1] * cos
            sep |= np.abs(du) > ax * rc + ay * rs + bx
            sep |= np.abs(dv) > ax * rs + ay * rc + by
            free &= sep
        return free

    def segment_free(self, p0, p1, step: float = 0.01) -> bool:
        """Is the straight motion p0 → p1 free? Poses (x, y, θ) or positions (x, y, θ = 0).

        Exact for a constant heading; a turning motion is checked at poses every ``step``
        metres and every ~3° of turning.
        """
        a = np.asarray(p0, dtype=float)
        b = np.asarray(p1, dtype=float)
        if a.shape == (2,):
            a = np.r_[a, 0.0]
        if b.shape == (2,):
            b = np.r_[b, 0.0]
        return bool(self.segments_free(a[None], b[None], step)[0])

    def segments_free(self, p0, p1, step: float = 0.01) -> np.ndarray:
        """Vectorized :meth:`segment_free` for (N, 3) start and end poses."""
        A = np.atleast_2d(np.asarray(p0, dtype=float))
        B = np.atleast_2d(np.asarray(p1, dtype=float))
        A, B = np.broadcast_arrays(A, B)
        out = np.zeros(len(A), dtype=bool)
        same = np.abs(B[:, 2] - A[:, 2]) < 1e-12
        if same.any():
            out[same] = self._translations_free(A[same], B[same])
        turn = ~same
        if turn.any():
            At, Bt = A[turn], B[turn]
            length = np.linalg.norm(Bt[:, :2] - At[:, :2], axis=1)
            n = max(int(np.ceil(max(length.max(initial=0.0) / step,
                                    np.abs(Bt[:, 2] - At[:, 2]).max(initial=0.0) / 0.05))) + 1, 2)
            t = np.linspace(0.0, 1.0, n)[None, :, None]
            poses = At[:, None, :] + t * (Bt - At)[:, None, :]
            out[turn] = self.is_free(poses.reshape(-1, 3)).reshape(len(At), n).all(axis=1)
        return out

    def _translations_free(self, A, B) -> np.ndarray:
        # Walls: for a fixed heading the allowed positions form a box, so the ends suffice.
        free = self.is_free(A) & self.is_free(B)
        theta = A[:, 2]
        cos, sin = np.cos(theta), np.sin(theta)
        bx, by = self.base_half
        a, b = A[:, :2], B[:, :2]
        d = b - a
        L = np.linalg.norm(d, axis=1)
        ns = np.where(L[:, None] > 1e-12, np.c_[-d[:, 1], d[:, 0]] / np.maximum(L, 1e-12)[:, None], 0.0)
        for center, (ax, ay), yaw in self.boxes:
            co, so = np.cos(yaw), np.sin(yaw)
            uo, vo = np.array([co, so]), np.array([-so, co])
            ub, vb = np.c_[cos, sin], np.c_[-sin, cos]
            sep = np.zeros(len(A), dtype=bool)
            axes = [np.broadcast_to(uo, a.shape), np.broadcast_to(vo, a.shape), ub, vb, ns]
            for n in axes:
                r = (ax * np.abs(n @ uo) + ay * np.abs(n @ vo)
                     + bx * np.abs(np.sum(n * ub, axis=1)) + by * np.abs(np.sum(n * vb, axis=1)))
                c = n @ center
                pa, pb = np.sum(n * a, axis=1), np.sum(n * b, axis=1)
                lo, hi = np.minimum(pa, pb), np.maximum(pa, pb)
                sep |= (lo > c + r) | (hi < c - r)
            free &= sep
        return free


def grid_graph(free: "BaseFreeSpace", h: float = 0.02):
    """A reference graph of the base's free space (θ = 0): a grid of cells ``h`` apart,
    16-neighbourhood, for shortest paths with ``scipy.sparse.csgraph`` — the oracle the
    spatial map's navigation is measured against (it knows only the free space, nothing the
    robot learnt). Returns (sparse adjacency with lengths, ``cell(point) -> index``).

    An edge joins two free cells whose midpoint is free too; the 16-neighbourhood's paths
    overestimate a straight line by at most 2.7 %, so the oracle is slightly generous.
    """
    import scipy.sparse as sp

    lim = free.inner_half
    xs = np.arange(-lim + h / 2, lim, h)
    n = len(xs)
    X, Y = np.meshgrid(xs, xs, indexing="ij")
    cells = np.c_[X.ravel(), Y.ravel()]
    ok_cell = free.is_free(np.c_[cells, np.zeros(len(cells))])
    idx = np.arange(n * n).reshape(n, n)
    rows, cols, w = [], [], []
    for dx, dy in ((1, 0), (0, 1), (1, 1), (1, -1), (2, 1), (1, 2), (2, -1), (1, -2)):
        ia, ja = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
        ib, jb = ia + dx, ja + dy
        m = (ib < n) & (jb >= 0) & (jb < n)
        a, b = idx[ia[m], ja[m]], idx[ib[m], jb[m]]
        mid = 0.5 * (cells[a] + cells[b])
        keep = ok_cell[a] & ok_cell[b] & free.is_free(np.c_[mid, np.zeros(len(mid))])
        rows.append(a[keep]), cols.append(b[keep])
        w.append(np.full(keep.sum(), h * np.hypot(dx, dy)))
    A = sp.csr_matrix((np.concatenate(w), (np.concatenate(rows), np.concatenate(cols))),
                      shape=(n * n, n * n))

    def cell(p):
        i, j = np.clip(((np.asarray(p) + lim) / h).astype(int), 0, n - 1)
        return idx[i, j]

    return A, cell
