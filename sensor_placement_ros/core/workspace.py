# Copyright 2026 The sensor_placement_ros authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""
The workspace: an outer boundary polygon and obstacle polygons, in metres.

Obstacles are occluders: they are removed from the free space, they block lines of sight, and
neither targets nor candidates are placed inside them.  An obstacle that overlaps the boundary
is clipped by it; an obstacle that lies entirely outside the boundary is rejected, because it
cannot matter and almost always means coordinates in the wrong frame.

Orientation is normalised (exterior counter-clockwise, holes clockwise).  Every rejection is an
:class:`~sensor_placement_ros.core.errors.InvalidWorkspaceError` whose message names the
polygon and the problem (shapely's own validity explanation for self-intersections).
"""

from dataclasses import dataclass, field
from functools import cached_property
from typing import Any, Iterable, Mapping, Optional, Sequence, Tuple

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon

from .errors import InvalidRequestError, InvalidWorkspaceError, TooLargeError
from .values import float_array, shown

__all__ = ['Workspace', 'polygon_from_coordinates', 'grid_points', 'estimate_grid_size',
           'finest_grid_spacing', 'open_plane_workspace']

#: Relative area below which a polygon counts as degenerate (fraction of its bounding box).
_MIN_RELATIVE_AREA = 1e-9


def _as_vertex_array(coordinates: Sequence[Sequence[float]], what: str) -> np.ndarray:
    """Return an (N, 2) float array of distinct vertices, or raise InvalidWorkspaceError."""
    vertices = float_array(coordinates, InvalidWorkspaceError,
                           f'{what}: vertices are not numbers ({{reason}})')
    if vertices.ndim != 2 or vertices.shape[1] != 2:
        raise InvalidWorkspaceError(
            f'{what}: expected a list of [x, y] vertices, got shape {vertices.shape}')
    if not np.all(np.isfinite(vertices)):
        # Named by index and as given: a null (None) or 1e400 in a file is NaN or inf here.
        index = int(np.flatnonzero(~np.isfinite(vertices).all(axis=1))[0])
        raise InvalidWorkspaceError(
            f'{what}: vertices must be finite, vertex {index} is '
            f'{shown(np.asarray(coordinates[index], dtype=object).tolist())}')
    if len(vertices) > 1 and np.array_equal(vertices[0], vertices[-1]):
        vertices = vertices[:-1]
    # Drop consecutive duplicates; they carry no shape.
    keep = np.ones(len(vertices), dtype=bool)
    if len(vertices) > 1:
        keep[1:] = np.any(vertices[1:] != vertices[:-1], axis=1)
    vertices = vertices[keep]
    distinct = len(unique_rows(vertices))
    if distinct < 3:
        raise InvalidWorkspaceError(f'{what}: needs at least 3 distinct vertices, got {distinct}')
    return vertices


def polygon_from_coordinates(coordinates: Sequence[Sequence[float]], what: str) -> Polygon:
    """
    Build a valid, counter-clockwise polygon from ``[[x, y], ...]`` vertices [m].

    Raises InvalidWorkspaceError for fewer than 3 distinct vertices, non-finite values, zero
    area or a self-intersecting ring (with shapely's explanation).

    """
    vertices = _as_vertex_array(coordinates, what)
    with np.errstate(over='ignore', invalid='ignore'):
        extent = float(np.max(np.ptp(vertices, axis=0)))
    if not np.isfinite(extent * extent):
        raise InvalidWorkspaceError(
            f'{what}: coordinates are too large to compute an area (extent {extent:g} m)')
    polygon = Polygon(vertices)
    centred = vertices - vertices.mean(axis=0)
    span = float(np.max(np.abs(centred)))
    if span == 0.0 or np.linalg.matrix_rank(centred, tol=1e-12 * span) < 2:
        raise InvalidWorkspaceError(f'{what}: polygon has zero area (vertices are collinear)')
    if not polygon.is_valid:
        reason = shapely.is_valid_reason(polygon)
        raise InvalidWorkspaceError(f'{what}: polygon is not simple: {reason}')
    if polygon.area <= _MIN_RELATIVE_AREA * span * span:
        raise InvalidWorkspaceError(f'{what}: polygon has (almost) zero area')
    return shapely.geometry.polygon.orient(polygon, 1.0)


def estimate_grid_size(area_m2: float, spacing_m: float) -> int:
    """Return an upper estimate of the number of grid points of ``spacing_m`` in an area."""
    # Divide twice: spacing_m ** 2 can underflow to 0 for an absurdly small spacing.
    cells = area_m2 / spacing_m / spacing_m
    return int(np.ceil(min(cells, 1e300))) + 1


def unique_rows(points: np.ndarray) -> np.ndarray:
    """
    Return the distinct rows of an (N, 2) array, sorted by x, then y.

    The same as ``np.unique(points, axis=0)``, whose sort of a structured view of the rows
    costs ~0.6 ms for a thousand points; two-key lexsort takes a tenth of that.

    """
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    ordered = points[np.lexsort((points[:, 1], points[:, 0]))]
    keep = np.ones(len(ordered), dtype=bool)
    keep[1:] = np.any(ordered[1:] != ordered[:-1], axis=1)
    return ordered[keep]


#: A grid's spacing is at least this many times the distance between neighbouring floats
#: at its coordinates, so that its points lie on their lattice within 1/1024 of a spacing.
_MIN_SPACING_ULPS = 1024


def finest_grid_spacing(bounds: Sequence[float]) -> float:
    """
    Return the finest grid spacing [m] floats can lay within ``bounds`` (min x, min y, ...).

    Past it the points would round off their lattice: at 1e16 m from the origin floats are
    2 m apart, so a 1 m grid there held half the points asked for, 2 m apart.
    """
    magnitude = float(np.max(np.abs(np.asarray(bounds, dtype=float))))
    return _MIN_SPACING_ULPS * float(np.spacing(magnitude))


#: Rows of a grid over a sparse region tested one line each at most (a guard on time).
_MAX_GRID_ROWS = 20_000_000
#: Rows whose lines are built at once over a sparse region.
_GRID_ROW_BLOCK = 100_000


def grid_points(region: Polygon, spacing_m: float, max_points: int = 10_000_000) -> np.ndarray:
    """
    Return the points of a square grid of ``spacing_m`` [m] that lie in ``region`` (closed).

    The points sit in the centres of the cells of a grid that covers the region's bounding
    box, centred on it; when the box is a whole number of spacings wide, the first point is
    half a spacing from its lower-left corner (a unit square at 0.1 m gives 10 x 10 points).
    Points are ordered by row (y), then by x.  A spacing finer than
    :func:`finest_grid_spacing` (coordinates far from the origin) is an InvalidRequestError:
    the points would not lie on their grid.  Raises TooLargeError when more than
    ``max_points`` points lie in the region, before allocating them: where the bounding box
    holds more cells than that (a corridor round a block, a site mostly covered by
    buildings), only the cells near each row's intersection with the region are tested.

    """
    if not np.isfinite(spacing_m) or spacing_m <= 0.0:
        raise InvalidRequestError(f'grid spacing must be a positive number of metres, '
                                  f'got {spacing_m!r}')
    min_x, min_y, max_x, max_y = region.bounds
    # One point per cell of a grid that covers the bounding box (at least one per axis); the
    # small tolerance keeps a width that is a multiple of the spacing from gaining a cell.
    count_x = max(1, int(np.ceil(min((max_x - min_x) / spacing_m, 1e150) * (1.0 - 1e-12))))
    count_y = max(1, int(np.ceil(min((max_y - min_y) / spacing_m, 1e150) * (1.0 - 1e-12))))
    offset_x = 0.5 * ((max_x - min_x) - (count_x - 1) * spacing_m)
    offset_y = 0.5 * ((max_y - min_y) - (count_y - 1) * spacing_m)
    first_x, first_y = min_x + offset_x, min_y + offset_y

    def too_large(count: float, what: str) -> TooLargeError:
        return TooLargeError(
            f'a grid of {spacing_m:g} m over a {max_x - min_x:g} m x {max_y - min_y:g} m '
            f'region has {what}{count:.3g} points, more than the limit of {max_points}')

    def refuse_if_too_fine() -> None:
        # (after the size checks: a grid too large anyway is a TooLargeError)
        finest = finest_grid_spacing(region.bounds)
        if spacing_m < finest:
            raise InvalidRequestError(
                f'a grid of {spacing_m:g} m cannot be laid {_far_out(region.bounds, finest)}')

    if count_x * count_y <= max_points:
        refuse_if_too_fine()
        xs = first_x + spacing_m * np.arange(count_x)
        ys = first_y + spacing_m * np.arange(count_y)
        grid_x, grid_y = np.meshgrid(xs, ys)
        points = np.column_stack([grid_x.ravel(), grid_y.ravel()])
        return points[_covers_points(region, points)]
    if count_y > min(_MAX_GRID_ROWS, 16 * max_points + 10_000) or \
            count_x * count_y >= 2 ** 62:
        raise TooLargeError(
            f'a grid of {spacing_m:g} m over a {max_x - min_x:g} m x {max_y - min_y:g} m '
            f'region has {count_y:.3g} rows of {count_x:.3g} cells, too many to sample for a '
            f'limit of {max_points} points')
    refuse_if_too_fine()
    # Sparse region: the cells within one of each row's pieces of the region (its
    # intersection with the row's line, exact up to rounding, so one cell of margin), the
    # rows in blocks to bound the memory of their lines.
    ys = first_y + spacing_m * np.arange(count_y)
    bounds, rows = [], []
    for block in range(0, count_y, _GRID_ROW_BLOCK):
        y_block = ys[block:block + _GRID_ROW_BLOCK]
        lines = shapely.linestrings(np.stack([
            np.column_stack([np.full(len(y_block), min_x - spacing_m), y_block]),
            np.column_stack([np.full(len(y_block), max_x + spacing_m), y_block])], axis=1))
        parts, index = shapely.get_parts(shapely.intersection(lines, region),
                                         return_index=True)
        bounds.append(shapely.bounds(parts).reshape(-1, 4))
        rows.append(index + block)
    bounds, rows = np.concatenate(bounds), np.concatenate(rows)
    finite = np.isfinite(bounds).all(axis=1)            # empty parts have NaN bounds
    bounds, rows = bounds[finite], rows[finite]
    if len(rows) == 0:
        return np.zeros((0, 2))
    low = np.clip(np.floor((bounds[:, 0] - first_x) / spacing_m) - 1, 0, count_x - 1)
    high = np.clip(np.ceil((bounds[:, 2] - first_x) / spacing_m) + 1, 0, count_x - 1)
    lengths = np.maximum(high - low + 1, 0).astype(np.int64)
    # A piece of length W holds more than W / spacing - 1 grid points: a lower bound.
    at_least = float(np.sum(bounds[:, 2] - bounds[:, 0])) / spacing_m - len(rows)
    if at_least > max_points:
        raise too_large(at_least, 'more than ')
    start = np.repeat(low.astype(np.int64) - np.cumsum(lengths) + lengths, lengths)
    column = start + np.arange(int(lengths.sum()), dtype=np.int64)
    keys = np.unique(np.repeat(rows.astype(np.int64), lengths) * count_x + column)
    row, column = np.divmod(keys, count_x)
    points = np.column_stack([first_x + spacing_m * column, ys[row]])
    points = points[_covers_points(region, points)]
    if len(points) > max_points:
        raise too_large(len(points), '')
    return points


def _far_out(bounds: Sequence[float], finest: float) -> str:
    """Return why a grid finer than ``finest`` cannot be laid within ``bounds``, and the cure."""
    magnitude = float(np.max(np.abs(np.asarray(bounds, dtype=float))))
    return (f'at coordinates up to {magnitude:g} m from the origin: floats there are '
            f'{finest / _MIN_SPACING_ULPS:g} m apart, so the spacing must be at least '
            f'{finest:g} m (or give the coordinates from an origin near the workspace)')


def _covers_points(region: Polygon | MultiPolygon, points: np.ndarray) -> np.ndarray:
    """
    Return a bool mask: which (N, 2) points lie in the closed ``region``.

    For a point, intersecting a polygon is lying in its closure, i.e. ``covers``; the ``_xy``
    form tests the coordinates without building a shapely Point each (about 4x faster).

    """
    return shapely.intersects_xy(region, points[:, 0], points[:, 1])


@dataclass(frozen=True)
class Workspace:
    """
    A validated workspace: boundary, obstacles and the free space between them [m].

    Build it with :meth:`from_coordinates`; the constructor trusts its arguments.
    """

    boundary: Polygon
    obstacles: Tuple[Polygon, ...]
    free_space: Polygon | MultiPolygon = field(repr=False)

    @classmethod
    def from_coordinates(cls, boundary: Sequence[Sequence[float]],
                         obstacles: Iterable[Sequence[Sequence[float]]] = (),
                         max_vertices: Optional[int] = None) -> 'Workspace':
        """
        Validate ``boundary`` [[x, y], ...] and ``obstacles`` [[[x, y], ...], ...] [m].

        With ``max_vertices``, a boundary and obstacles of more vertices in all are refused
        with TooLargeError before any polygon is built: validating, uniting and, above all,
        testing lines of sight cost time in proportion to the edges.

        """
        try:
            if isinstance(obstacles, (str, bytes, Mapping)):
                raise TypeError
            obstacles = list(obstacles)
        except TypeError:       # (also what is iterable by its type only: a 0-d array)
            raise InvalidWorkspaceError(
                f'obstacles: expected a list of polygons [[[x, y], ...], ...], got '
                f'{shown(obstacles)}') from None
        if max_vertices is not None:
            count = _length(boundary) + sum(_length(obstacle) for obstacle in obstacles)
            if count > max_vertices:
                raise TooLargeError(
                    f'the boundary and {len(obstacles)} obstacles have {count} vertices, more '
                    f'than the limit of {max_vertices}')
        outer = polygon_from_coordinates(boundary, 'boundary')
        occluders = _obstacle_polygons(obstacles, outer)
        free_space = outer
        if occluders:
            free_space = outer.difference(shapely.union_all(occluders))
        free_space = shapely.make_valid(free_space) if not free_space.is_valid else free_space
        free_space = _oriented(_polygonal_part(free_space))
        if free_space.is_empty or free_space.area <= 0.0:
            raise InvalidWorkspaceError('the obstacles cover the whole boundary: no free space')
        shapely.prepare(free_space)
        return cls(boundary=outer, obstacles=tuple(occluders), free_space=free_space)

    @property
    def area_m2(self) -> float:
        """Return the area of the free space [m^2]."""
        return float(self.free_space.area)

    @property
    def bounds(self) -> Tuple[float, float, float, float]:
        """Return (min_x, min_y, max_x, max_y) of the boundary [m]."""
        return tuple(float(v) for v in self.boundary.bounds)

    @cached_property
    def is_convex(self) -> bool:
        """
        Return True when the free space is one convex polygon (no obstacles inside).

        Vertex by vertex: no turn of the (counter-clockwise) exterior is clockwise, so a notch
        of any size counts (an area test had missed notches below 1e-12 of the area; a
        rounding-level false "not convex" only costs the exact occlusion pass).
        """
        free = self.free_space
        if not isinstance(free, Polygon) or free.interiors:
            return False
        ring = np.asarray(free.exterior.coords)[:-1]
        edges = np.roll(ring, -1, axis=0) - ring
        following = np.roll(edges, -1, axis=0)
        turns = edges[:, 0] * following[:, 1] - edges[:, 1] * following[:, 0]
        return bool(np.all(turns >= 0.0))

    def contains(self, points: np.ndarray) -> np.ndarray:
        """Return a bool mask: which (N, 2) points lie in the closed free space."""
        return _covers_points(self.free_space, np.asarray(points, dtype=float).reshape(-1, 2))

    def boundary_vertices(self) -> np.ndarray:
        """Return the outer boundary's vertices that lie in free space, (N, 2) [m]."""
        vertices = np.asarray(self.boundary.exterior.coords)[:-1]
        return vertices[self.contains(vertices)]

    def edges(self) -> np.ndarray:
        """Return every edge of the free space's rings as a read-only (E, 2, 2) array [m]."""
        return self._edges

    @cached_property
    def _edges(self) -> np.ndarray:
        rings = []
        for polygon in getattr(self.free_space, 'geoms', [self.free_space]):
            rings.append(np.asarray(polygon.exterior.coords))
            rings.extend(np.asarray(interior.coords) for interior in polygon.interiors)
        edges = np.concatenate([np.stack([ring[:-1], ring[1:]], axis=1) for ring in rings])
        edges.flags.writeable = False
        return edges

    def sample_grid(self, spacing_m: float, include_boundary_vertices: bool = False,
                    max_points: int = 10_000_000) -> np.ndarray:
        """
        Sample the free space on a grid of ``spacing_m`` [m].

        With ``include_boundary_vertices`` the outer boundary's corners are appended (those not
        inside an obstacle), because a user expects the corners of a room to be covered too.

        """
        points = grid_points(self.free_space, spacing_m, max_points=max_points)
        if include_boundary_vertices:
            points = unique_rows(np.vstack([points, self.boundary_vertices()]))
        return points


def _obstacle_polygons(obstacles: Sequence[Any], outer: Polygon) -> list:
    """
    Return the obstacles as valid counter-clockwise polygons that overlap ``outer``.

    The polygons, and the first error, of :func:`polygon_from_coordinates` and the overlap
    test obstacle by obstacle; but the shapely and area tests run over all obstacles at once
    (one by one they cost 0.65 ms an obstacle: 0.4 s for 650 triangles, minutes for 10^5).
    On any problem the obstacles are gone through one by one for its message.
    """
    try:
        vertices = [_as_vertex_array(obstacle, f'obstacle {index}')
                    for index, obstacle in enumerate(obstacles)]
    except InvalidWorkspaceError:
        vertices = None
    polygons = _all_valid_polygons(vertices, outer) if vertices else None
    if polygons is not None:
        return polygons
    occluders = []
    for index, obstacle in enumerate(obstacles):
        polygon = polygon_from_coordinates(obstacle, f'obstacle {index}')
        if not polygon.intersects(outer) or polygon.intersection(outer).area == 0.0:
            raise InvalidWorkspaceError(
                f'obstacle {index} lies entirely outside the boundary; check its frame')
        occluders.append(polygon)
    return occluders


def _all_valid_polygons(vertices: Sequence[np.ndarray], outer: Polygon) -> Optional[list]:
    """
    Return the counter-clockwise polygons of these vertex arrays, None unless all are fine.

    Fine is what :func:`polygon_from_coordinates` accepts, and overlapping ``outer`` by some
    area.  Its collinearity test needs no test of its own: vertices within 1e-12 x span of a
    line enclose far less than the 1e-9 x span^2 the area test asks for.
    """
    counts = np.array([len(v) for v in vertices])
    coords = np.concatenate(vertices)
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
    with np.errstate(over='ignore', invalid='ignore'):
        extent = np.max(np.maximum.reduceat(coords, starts) -
                        np.minimum.reduceat(coords, starts), axis=1)
        if not np.all(np.isfinite(extent * extent)):
            return None
    owner = np.repeat(np.arange(len(vertices)), counts)
    centred = coords - (np.add.reduceat(coords, starts) / counts[:, None])[owner]
    span = np.maximum.reduceat(np.max(np.abs(centred), axis=1), starts)
    polygons = shapely.polygons(shapely.linearrings(coords, indices=owner))
    area = shapely.area(polygons)
    # (a margin: the span's mean is summed in another order than numpy's mean)
    if not (shapely.is_valid(polygons).all() and
            np.all(area > _MIN_RELATIVE_AREA * span * span * (1.0 + 1e-6))):
        return None
    shapely.prepare(outer)
    inside = shapely.covers(outer, polygons)
    rest = np.flatnonzero(~inside)
    if len(rest) and not np.all(shapely.area(shapely.intersection(polygons[rest], outer)) > 0):
        return None
    # Exteriors counter-clockwise (as polygon_from_coordinates' orient): obstacles have no
    # holes.  (shapely.orient_polygons is shapely >= 2.1; Ubuntu 24.04, Jazzy's, has 2.0.3.)
    clockwise = ~shapely.is_ccw(shapely.get_exterior_ring(polygons))
    polygons[clockwise] = shapely.reverse(polygons[clockwise])
    return list(polygons)


def _length(vertices: Any) -> int:
    """Return how many vertices a polygon's value lists (0 if it is no list: refused later)."""
    if isinstance(vertices, (str, bytes, Mapping)):
        return 0
    try:
        return len(vertices)
    except TypeError:
        return 0


def _oriented(geometry: Polygon | MultiPolygon) -> Polygon | MultiPolygon:
    """Orient every part counter-clockwise with clockwise holes (a difference may not)."""
    if isinstance(geometry, MultiPolygon):
        return MultiPolygon([shapely.geometry.polygon.orient(part, 1.0)
                             for part in geometry.geoms])
    return geometry if geometry.is_empty else shapely.geometry.polygon.orient(geometry, 1.0)


def open_plane_workspace(workspace: Workspace, sensors: np.ndarray) -> Workspace:
    """
    Return an obstacle-free box holding the workspace and every sensor, with a margin [m].

    Models without occlusion (the constant-factor algorithm's open plane) are evaluated in it.

    """
    corners = np.asarray(workspace.boundary.exterior.coords)
    points = np.vstack([corners, np.asarray(sensors, dtype=float).reshape(-1, 2)])
    low, high = points.min(axis=0), points.max(axis=0)
    margin = 0.05 * float(np.max(high - low)) + 1.0
    low, high = low - margin, high + margin
    box = [[low[0], low[1]], [high[0], low[1]], [high[0], high[1]], [low[0], high[1]]]
    return Workspace.from_coordinates(box)


def _polygonal_part(geometry) -> Polygon | MultiPolygon:
    """Keep only the polygons of a geometry (a difference may add stray lines or points)."""
    if isinstance(geometry, (Polygon, MultiPolygon)):
        return geometry
    polygons = [g for g in getattr(geometry, 'geoms', [])
                if isinstance(g, (Polygon, MultiPolygon))]
    parts = []
    for polygon in polygons:
        parts.extend(getattr(polygon, 'geoms', [polygon]))
    return MultiPolygon(parts) if len(parts) > 1 else (parts[0] if parts else Polygon())
