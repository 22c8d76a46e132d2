"""Free space as the robot learnt it: an occupancy grid of where its base has been.

During the spatial map's exploration (:mod:`gnosys_drake.learning.spatial_map`) the base drives
in the physical base world; every cell whose centre its footprint covered at a sensed pose
(without a bump felt) is *swept*, known free; every cell where the bumper felt contact is
*felt*, known blocked. The rest is unknown. :class:`LearntFreeSpace` answers the navigation's
questions (``is_free``, ``segment_free(s)``, ``with_boxes``, ``only``, ``grown``,
``base_half``) from that grid, and from boxes on top of it (places learnt blocked later,
``SpatialMap.learn_blocked``, and the movable objects seen, ``SpatialMap.see``), which it tests
exactly as before (the separating-axis kernels of :mod:`gnosys_drake.world.free_space`).

What is free (docs/decisions.md, "Exploration by bumping"): a footprint at a pose is free when
every cell centre inside it, grown by ``margin`` (half a cell) on every side, is swept and none
was felt blocked. A swept centre was inside a footprint the base was sensed at, but the rest of
its cell need not have been: testing centres alone let a footprint reach up to half a cell past
where the base ever was (measured: 5 mm into the table), so the margin keeps that quantization
on the safe side. The cells were swept at whatever heading the base had, so a footprint at a
heading never driven there is free if the places it covers were all covered by some footprint
(the union of the sweeps): the base's own shape is self-knowledge, the places are learnt.
A straight translation is tested on the convex hull of its two end footprints (the region it
sweeps); a turn at poses every centimetre and ~3°.

The grid is fixed-capacity (``GRID_CELLS``² cells of ``GRID_CELL`` m centred on the world
origin, the odometry frame), saved in the memory as two uint8 arrays.
"""

from __future__ import annotations

import copy
import math

import numpy as np

from .._jit import njit
from ..world.free_space import ObstacleBoxes, _poses_free, _translations_free

GRID_CELL = 0.01  # m
GRID_CELLS = 500  # per side: 5 m × 5 m round the origin
SWEPT, FELT = 1, 2


class OccupancyGrid:
    """Cells ``cell`` m wide, ``n`` × ``n`` centred on the origin: ``swept`` and ``felt`` (uint8)."""

    def __init__(self, n: int = GRID_CELLS, cell: float = GRID_CELL, swept=None, felt=None):
        self.n, self.cell = int(n), float(cell)
        self.origin = -0.5 * self.n * self.cell
        self.swept = np.zeros((self.n, self.n), np.uint8) if swept is None else np.ascontiguousarray(swept, np.uint8)
        self.felt = np.zeros((self.n, self.n), np.uint8) if felt is None else np.ascontiguousarray(felt, np.uint8)
        if self.swept.shape != (self.n, self.n) or self.felt.shape != (self.n, self.n):
            shapes = f"{self.swept.shape}/{self.felt.shape}"
            raise ValueError(f"occupancy grid: arrays of shape {shapes}, expected ({n}, {n})")
        self._free = None

    @property
    def free(self) -> np.ndarray:
        """(n, n) bool: swept and never felt blocked."""
        if self._free is None:
            self._free = np.ascontiguousarray((self.swept > 0) & (self.felt == 0))
        return self._free

    def sweep(self, poses, half) -> None:
        """Mark the cells under the footprint (half extents ``half``) at each pose (x, y, θ) swept."""
        P = np.ascontiguousarray(np.atleast_2d(np.asarray(poses, float)))
        _mark_footprints(self.swept, P, float(half[0]), float(half[1]), self.origin, self.cell)
        self._free = None

    def feel(self, points) -> None:
        """Mark the cells holding each contact point (x, y) felt blocked."""
        for x, y in np.atleast_2d(np.asarray(points, float)).reshape(-1, 2):
            i, j = int((x - self.origin) // self.cell), int((y - self.origin) // self.cell)
            if 0 <= i < self.n and 0 <= j < self.n:
                self.felt[i, j] = 1
        self._free = None

    def extent(self) -> float:
        """The half size of the square round the origin that holds every swept cell."""
        i, j = np.nonzero(self.swept)
        if not len(i):
            return 0.0
        c = self.origin + (np.r_[i, j] + 0.5) * self.cell
        return float(np.abs(c).max() + 0.5 * self.cell)

    def to_arrays(self) -> dict:
        return {
            "grid_swept": self.swept.copy(),
            "grid_felt": self.felt.copy(),
            "grid_cell": np.array([self.cell]),
        }

    @classmethod
    def from_arrays(cls, arrays) -> "OccupancyGrid":
        swept, felt = np.asarray(arrays["grid_swept"]), np.asarray(arrays["grid_felt"])
        if swept.ndim != 2 or swept.shape[0] != swept.shape[1]:
            raise ValueError(f"saved occupancy grid: grid_swept has shape {swept.shape}, expected (n, n)")
        return cls(swept.shape[0], float(np.asarray(arrays["grid_cell"]).ravel()[0]), swept, felt)


class LearntFreeSpace(ObstacleBoxes):
    """The base's free space as learnt: an :class:`OccupancyGrid` plus exact boxes.

    ``base_half``: the base's half extents (its own size, self-knowledge); ``margin``: the
    footprint is grown by this much for the grid's test (default half a cell, see the module
    doc); ``boxes``: (center (2,), half extents (2,), yaw) of the places learnt blocked and the
    objects seen. ``grid`` None: the boxes alone (``only``).
    """

    def __init__(self, grid: OccupancyGrid | None, base_half, margin: float | None = None, boxes=()):
        self.grid = grid
        self.base_half = np.asarray(base_half, float).copy()
        self.margin = 0.5 * (grid.cell if grid is not None else GRID_CELL) if margin is None else float(margin)
        self.boxes = boxes
        self.inner_half = grid.extent() if grid is not None else np.inf

    # -- copies, with the interface of world/free_space.py's BaseFreeSpace ----------------------
    def with_boxes(self, boxes) -> "LearntFreeSpace":
        out = copy.copy(self)
        out.boxes = list(self.boxes) + list(boxes)
        return out

    def only(self, boxes) -> "LearntFreeSpace":
        """Just these boxes, each (cx, cy, hx, hy, yaw): no grid (what they alone block)."""
        out = copy.copy(self)
        out.grid = None
        out.inner_half = np.inf
        out.boxes = [(np.asarray(b[:2], float), np.asarray(b[2:4], float), float(b[4])) for b in boxes]
        return out

    # -- queries ----------------------------------------------------------------------------
    def is_free(self, poses) -> np.ndarray:
        """(N,) bool for poses (x, y, θ): the footprint on known-free cells and clear of the boxes."""
        P = np.ascontiguousarray(np.atleast_2d(np.asarray(poses, dtype=float)))
        if P.shape[1] != 3:
            raise ValueError(f"poses must be (N, 3) rows of x, y, theta; got {P.shape}")
        out = np.empty(len(P), dtype=np.bool_)
        bx, by = float(self.base_half[0]), float(self.base_half[1])
        _poses_free(P, self._table, bx, by, np.inf, out)
        if self.grid is not None:
            g = self.grid
            _grid_poses_free(g.free, P, bx + self.margin, by + self.margin, g.origin, g.cell, out)
        return out

    def _translations_free(self, A, B) -> np.ndarray:
        """(N,) bool: the straight translations A → B (N, 3), at A's heading, clear of the boxes
        and on known-free cells all the way (the hull of the two end footprints)."""
        As, Bs = np.ascontiguousarray(A), np.ascontiguousarray(B)
        ok = np.empty(len(As), dtype=np.bool_)
        bx, by = float(self.base_half[0]), float(self.base_half[1])
        _translations_free(As, Bs, self._table, bx, by, np.inf, ok)
        if self.grid is not None:
            g = self.grid
            _grid_translations_free(g.free, As, Bs, bx + self.margin, by + self.margin, g.origin, g.cell, ok)
        return ok


# -- kernels: convex polygons rasterised over cell centres -------------------------------------


@njit
def _corners(x, y, theta, bx, by, out, k0):
    c, s = math.cos(theta), math.sin(theta)
    sx = (1.0, -1.0, -1.0, 1.0)
    sy = (1.0, 1.0, -1.0, -1.0)
    for k in range(4):
        out[k0 + k, 0] = x + c * sx[k] * bx - s * sy[k] * by
        out[k0 + k, 1] = y + s * sx[k] * bx + c * sy[k] * by


@njit
def _clockwise(hull, m, pts, i) -> bool:
    """Do the hull's last two points and ``pts[i]`` turn clockwise (or lie on a line)?"""
    return (hull[m - 1, 0] - hull[m - 2, 0]) * (pts[i, 1] - hull[m - 2, 1]) - (hull[m - 1, 1] - hull[m - 2, 1]) * (
        pts[i, 0] - hull[m - 2, 0]
    ) <= 0.0


@njit
def _hull(pts, n, hull):
    # Andrew's monotone chain on pts[:n] (sorted here by x, then y); returns the hull's size
    # (counter-clockwise in hull).
    for i in range(1, n):  # insertion sort: n ≤ 8
        px, py = pts[i, 0], pts[i, 1]
        j = i - 1
        while j >= 0 and (pts[j, 0] > px or (pts[j, 0] == px and pts[j, 1] > py)):
            pts[j + 1, 0], pts[j + 1, 1] = pts[j, 0], pts[j, 1]
            j -= 1
        pts[j + 1, 0], pts[j + 1, 1] = px, py
    m = 0
    for i in range(n):
        while m >= 2 and _clockwise(hull, m, pts, i):
            m -= 1
        hull[m, 0], hull[m, 1] = pts[i, 0], pts[i, 1]
        m += 1
    lower = m + 1
    for i in range(n - 2, -1, -1):
        while m >= lower and _clockwise(hull, m, pts, i):
            m -= 1
        hull[m, 0], hull[m, 1] = pts[i, 0], pts[i, 1]
        m += 1
    return m - 1  # the last point repeats the first


@njit
def _row_span(poly, m, yc):
    """Where the row at height ``yc`` crosses the convex polygon ``poly[:m]``: (x left, x right),
    (inf, −inf) if it misses it."""
    xl, xr = np.inf, -np.inf
    for k in range(m):
        x0, y0 = poly[k, 0], poly[k, 1]
        x1, y1 = poly[(k + 1) % m, 0], poly[(k + 1) % m, 1]
        if (y0 <= yc <= y1) or (y1 <= yc <= y0):
            if y1 == y0:
                xl = min(xl, min(x0, x1))
                xr = max(xr, max(x0, x1))
            else:
                x = x0 + (yc - y0) * (x1 - x0) / (y1 - y0)
                xl = min(xl, x)
                xr = max(xr, x)
    return xl, xr


@njit
def _polygon_all(cells, poly, m, origin, h, want):
    # Is cells[i, j] == want for every cell whose centre lies inside the convex polygon
    # poly[:m]? Cells outside the grid count as not ``want``. (Scanline over the rows.)
    n = cells.shape[0]
    ymin, ymax = poly[0, 1], poly[0, 1]
    for k in range(1, m):
        ymin = min(ymin, poly[k, 1])
        ymax = max(ymax, poly[k, 1])
    j0 = int(math.ceil((ymin - origin) / h - 0.5))
    j1 = int(math.floor((ymax - origin) / h - 0.5))
    for j in range(j0, j1 + 1):
        yc = origin + (j + 0.5) * h
        xl, xr = _row_span(poly, m, yc)
        if xl > xr:
            continue
        i0 = int(math.ceil((xl - origin) / h - 0.5))
        i1 = int(math.floor((xr - origin) / h - 0.5))
        if i0 > i1:
            continue
        if j < 0 or j >= n or i0 < 0 or i1 >= n:
            return False
        for i in range(i0, i1 + 1):
            if cells[i, j] != want:
                return False
    return True


@njit
def _polygon_set(cells, poly, m, origin, h):
    n = cells.shape[0]
    ymin, ymax = poly[0, 1], poly[0, 1]
    for k in range(1, m):
        ymin = min(ymin, poly[k, 1])
        ymax = max(ymax, poly[k, 1])
    j0 = max(int(math.ceil((ymin - origin) / h - 0.5)), 0)
    j1 = min(int(math.floor((ymax - origin) / h - 0.5)), n - 1)
    for j in range(j0, j1 + 1):
        yc = origin + (j + 0.5) * h
        xl, xr = _row_span(poly, m, yc)
        i0 = max(int(math.ceil((xl - origin) / h - 0.5)), 0)
        i1 = min(int(math.floor((xr - origin) / h - 0.5)), n - 1)
        for i in range(i0, i1 + 1):
            cells[i, j] = 1


@njit
def _mark_footprints(cells, P, bx, by, origin, h):
    poly = np.empty((4, 2))
    for k in range(P.shape[0]):
        _corners(P[k, 0], P[k, 1], P[k, 2], bx, by, poly, 0)
        _polygon_set(cells, poly, 4, origin, h)


@njit
def _grid_poses_free(free, P, bx, by, origin, h, out):
    poly = np.empty((4, 2))
    for k in range(P.shape[0]):
        if out[k]:
            _corners(P[k, 0], P[k, 1], P[k, 2], bx, by, poly, 0)
            out[k] = _polygon_all(free, poly, 4, origin, h, True)


@njit
def _grid_translations_free(free, A, B, bx, by, origin, h, out):
    pts = np.empty((8, 2))
    hull = np.empty((9, 2))
    for k in range(A.shape[0]):
        if out[k]:
            _corners(A[k, 0], A[k, 1], A[k, 2], bx, by, pts, 0)
            _corners(B[k, 0], B[k, 1], B[k, 2], bx, by, pts, 4)
            m = _hull(pts, 8, hull)
            out[k] = _polygon_all(free, hull, m, origin, h, True)
