"""Where the mobile base may be: analytic collision of its footprint with the table, the
scenario's static obstacles and the walls.

The base is an oriented rectangle (``scenario.robot.base_size``: length along its x, width
along its y) at a pose (x, y, θ); the obstacles for the base are the table (an axis-aligned
rectangle: ``scenario.table.center``, ``length`` along x, ``width`` along y), the scenario's
optional static ``obstacles`` (boxes with a yaw) and the enclosure, whose inner faces are at
±(size/2 − wall_thickness). Movable objects are not in the scenario's free space; the spatial
map adds the ones it sees on the floor as boxes (``SpatialMap.see``).

The tests are exact (separating-axis theorem for two rectangles, corners against the walls),
compiled loops over many poses (numba; see docs/decisions.md, "The footprint test
compiled"): the spatial-map exploration and navigation check every move with them, which is
far cheaper than SceneGraph queries on the full plant and gives the same answer for these
boxes. A straight translation at a constant heading is tested exactly too (segment against
the Minkowski sum of box and footprint, an octagon whose edge normals are the box's and the
base's axes); a motion that also turns is checked at samples every centimetre and ~3°.

:meth:`BaseFreeSpace.with_boxes` adds boxes that are not in the scenario: the spatial map's
record of places where the base was blocked and the objects it sees
(``skills/spatial_map.py``); :meth:`BaseFreeSpace.only` keeps just some boxes (what they
alone block).
"""

from __future__ import annotations

import copy
import math

import numpy as np

from gnosys_drake._jit import njit


class ObstacleBoxes:
    """What a free space of the base shares, analytic or learnt: the base's half extents
    (``base_half``) and obstacle boxes, each (center (2,), half extents (2,), yaw)."""

    def segment_free(self, p0, p1, step: float = 0.01) -> bool:
        """Is the straight motion p0 → p1 free? Poses (x, y, θ) or positions (x, y, θ = 0).

        Exact for a constant heading; a turning motion is checked at poses every ``step``
        metres and every ~3° of turning (the subclass's ``segments_free``).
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
            n = max(
                int(np.ceil(max(length.max(initial=0.0) / step, np.abs(Bt[:, 2] - At[:, 2]).max(initial=0.0) / 0.05)))
                + 1,
                2,
            )
            t = np.linspace(0.0, 1.0, n)[None, :, None]
            poses = At[:, None, :] + t * (Bt - At)[:, None, :]
            out[turn] = self.is_free(poses.reshape(-1, 3)).reshape(len(At), n).all(axis=1)
        return out

    def grown(self, margin: float):
        """A copy whose base is ``margin`` larger on every side."""
        out = copy.copy(self)
        out.base_half = self.base_half + margin
        return out

    @property
    def boxes(self) -> tuple:
        """The obstacle boxes, each (center (2,), half extents (2,), yaw)."""
        return self._boxes

    @boxes.setter
    def boxes(self, boxes) -> None:
        # A tuple (cannot change behind the kernels' back) and its (n, 6) table, rows cx, cy,
        # half x, half y, cos yaw, sin yaw: what the compiled tests read.
        self._boxes = tuple((np.asarray(c, float), np.asarray(h, float), float(y)) for c, h, y in boxes)
        self._table = np.array(
            [[c[0], c[1], h[0], h[1], np.cos(y), np.sin(y)] for c, h, y in self._boxes], dtype=float
        ).reshape(-1, 6)


class BaseFreeSpace(ObstacleBoxes):
    """Free space of the mobile base in a scenario.

    ``margin`` grows the base by that much on every side (a safety clearance).
    ``boxes`` is the tuple of (center (2,), half extents (2,), yaw) of every static obstacle,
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
        self.boxes = [(self.table_center.copy(), self.table_half.copy(), 0.0)] + [
            (np.array(ob.center[:2], float), 0.5 * np.array(ob.size[:2], float), float(ob.yaw))
            for ob in getattr(scenario, "obstacles", ())
        ]

    def with_boxes(self, boxes) -> "BaseFreeSpace":
        """A copy with more obstacle boxes, each (center (2,), half extents (2,), yaw)."""
        out = copy.copy(self)
        out.boxes = list(self.boxes) + list(boxes)
        return out

    def only(self, boxes) -> "BaseFreeSpace":
        """A copy with just these boxes, each (cx, cy, hx, hy, yaw), and no table, no walls:
        what they alone block."""
        out = copy.copy(self)
        out.boxes = [(np.asarray(b[:2], float), np.asarray(b[2:4], float), float(b[4])) for b in boxes]
        out.inner_half = np.inf
        return out

    def is_free(self, poses) -> np.ndarray:
        """(N,) bool: does the base at each pose (x, y, θ) touch no obstacle and no wall?"""
        P = np.atleast_2d(np.asarray(poses, dtype=float))
        if P.shape[1] != 3:
            raise ValueError(f"poses must be (N, 3) rows of x, y, theta; got {P.shape}")
        out = np.empty(len(P), dtype=np.bool_)
        _poses_free(
            np.ascontiguousarray(P),
            self._table,
            float(self.base_half[0]),
            float(self.base_half[1]),
            float(self.inner_half),
            out,
        )
        return out

    def _translations_free(self, A, B) -> np.ndarray:
        out = np.empty(len(A), dtype=np.bool_)
        _translations_free(
            np.ascontiguousarray(A),
            np.ascontiguousarray(B),
            self._table,
            float(self.base_half[0]),
            float(self.base_half[1]),
            float(self.inner_half),
            out,
        )
        return out


@njit
def _pose_free(x, y, theta, boxes, bx, by, inner):
    # Separating-axis test of the base rectangle against every box (the box's two axes and
    # the base's two), and its corners' extent against the walls.
    cos, sin = math.cos(theta), math.sin(theta)
    c, s = abs(cos), abs(sin)
    if abs(x) + bx * c + by * s > inner or abs(y) + bx * s + by * c > inner:
        return False
    for k in range(boxes.shape[0]):
        cx, cy, ax, ay, co, so = boxes[k, 0], boxes[k, 1], boxes[k, 2], boxes[k, 3], boxes[k, 4], boxes[k, 5]
        dx, dy = x - cx, y - cy
        rc = abs(cos * co + sin * so)  # |cos(θ − yaw)|
        rs = abs(sin * co - cos * so)  # |sin(θ − yaw)|
        if abs(dx * co + dy * so) > ax + bx * rc + by * rs:
            continue
        if abs(-dx * so + dy * co) > ay + bx * rs + by * rc:
            continue
        if abs(dx * cos + dy * sin) > ax * rc + ay * rs + bx:
            continue
        if abs(-dx * sin + dy * cos) > ax * rs + ay * rc + by:
            continue
        return False
    return True


@njit
def _poses_free(P, boxes, bx, by, inner, out):
    for i in range(P.shape[0]):
        out[i] = _pose_free(P[i, 0], P[i, 1], P[i, 2], boxes, bx, by, inner)


@njit
def _translations_free(A, B, boxes, bx, by, inner, out):
    # A translation at a fixed heading sweeps the Minkowski sum of the footprint and the
    # segment; against a box the separating axes are the box's, the base's and the segment's
    # normal. The walls bound a box of allowed positions for a fixed heading: the ends suffice.
    axes = np.empty((5, 2))
    for i in range(A.shape[0]):
        ok = _pose_free(A[i, 0], A[i, 1], A[i, 2], boxes, bx, by, inner) and _pose_free(
            B[i, 0], B[i, 1], B[i, 2], boxes, bx, by, inner
        )
        if ok:
            cos, sin = math.cos(A[i, 2]), math.sin(A[i, 2])
            ddx, ddy = B[i, 0] - A[i, 0], B[i, 1] - A[i, 1]
            L = math.hypot(ddx, ddy)
            axes[2, 0], axes[2, 1] = cos, sin
            axes[3, 0], axes[3, 1] = -sin, cos
            if L > 1e-12:
                axes[4, 0], axes[4, 1] = -ddy / L, ddx / L
            else:
                axes[4, 0], axes[4, 1] = 0.0, 0.0
            for k in range(boxes.shape[0]):
                cx, cy, ax, ay, co, so = (boxes[k, 0], boxes[k, 1], boxes[k, 2], boxes[k, 3], boxes[k, 4], boxes[k, 5])
                axes[0, 0], axes[0, 1] = co, so
                axes[1, 0], axes[1, 1] = -so, co
                sep = False
                for j in range(5):
                    nx, ny = axes[j, 0], axes[j, 1]
                    r = (
                        ax * abs(nx * co + ny * so)
                        + ay * abs(-nx * so + ny * co)
                        + bx * abs(nx * cos + ny * sin)
                        + by * abs(-nx * sin + ny * cos)
                    )
                    c = nx * cx + ny * cy
                    pa = nx * A[i, 0] + ny * A[i, 1]
                    pb = nx * B[i, 0] + ny * B[i, 1]
                    if min(pa, pb) > c + r or max(pa, pb) < c - r:
                        sep = True
                        break
                if not sep:
                    ok = False
                    break
        out[i] = ok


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
    A = sp.csr_matrix((np.concatenate(w), (np.concatenate(rows), np.concatenate(cols))), shape=(n * n, n * n))

    def cell(p):
        i, j = np.clip(((np.asarray(p) + lim) / h).astype(int), 0, n - 1)
        return idx[i, j]

    return A, cell
