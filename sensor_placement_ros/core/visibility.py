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
Who sees whom: a sensor sees a target when the segment between them lies in free space.

The free space is closed: walls and obstacle edges belong to it.  So a segment that grazes
an obstacle's edge, runs along a wall, or touches an obstacle's corner is seen; a sensor or
target on a wall or on an obstacle's edge sees (and is seen) along every segment that does
not cross into an obstacle or out of the boundary; a segment that passes through the inside
of an obstacle, or across a notch of the boundary, is not; a point outside the free space
sees nothing.  This is: both end points lie in the free space (:meth:`Workspace.contains`)
and ``shapely.covers(free_space, segment)`` (for a sensor on the target: the point's
membership alone), which up to 64 segments decide; beyond, the two can differ only for a
segment that passes within a rounding error (1e-14 m at 1 km from the origin) of a vertex.
(``covers`` alone is not the rule: GEOS 3.11's holds for some segments to a point a rounding
error outside the free space, one way round and not the other.)

:func:`visibility_matrix` evaluates all target × sensor pairs at once.  It is exact: a
segment whose end points lie in the closed free space leaves it only by properly crossing an
edge of the free space, or by touching the boundary (through a vertex, along an edge).  Proper
crossings are found with vectorised orientation tests, one numpy pass per edge over all pairs
(over all edges at once when the pairs are few); a segment that touches an edge only at one of
its end points and leaves it towards the free side (a sensor or target on a wall) is decided
there too; the few other pairs that touch the boundary are decided by shapely's ``covers`` on
just those segments.  Cameras with a heading and field of view, and a maximum range, restrict
it further.
"""

import math
from typing import Optional

import numpy as np
import shapely

from .errors import InvalidRequestError
from .models import LIMIT_TOLERANCE
from .workspace import Workspace

__all__ = ['visibility_matrix', 'segments_in_free_space', 'in_field_of_view',
           'angle_off_heading']

#: Relative tolerance for orientation tests (fraction of the squared workspace size).
_ORIENTATION_TOLERANCE = 1e-12
#: Up to this many segments, shapely's prepared ``covers`` decides directly (less overhead).
_SHAPELY_SEGMENTS = 64
#: Segments tested per pass, to bound the memory of the per-edge arrays.
_PAIRS_PER_PASS = 4_000_000
#: Edges x segments of one box test: edges are taken together up to this many.
_EDGE_BLOCK_ELEMENTS = 65_536


def segments_in_free_space(workspace: Workspace, starts: np.ndarray, ends: np.ndarray,
                           ends_checked: bool = False) -> np.ndarray:
    """
    Return a bool mask: which segments ``starts[k]``–``ends[k]`` lie in the closed free space.

    End points outside the free space make the segment invisible; pass ``ends_checked=True``
    when the caller already knows that all end points lie in free space.

    """
    starts = np.asarray(starts, dtype=float).reshape(-1, 2)
    ends = np.asarray(ends, dtype=float).reshape(-1, 2)
    count = len(starts)
    if count == 0:
        return np.zeros(0, dtype=bool)
    if count <= _SHAPELY_SEGMENTS:
        return _covered_by_free_space(workspace, starts, ends, ends_checked)
    min_x, min_y, max_x, max_y = workspace.boundary.bounds
    scale = max(max_x - min_x, max_y - min_y, 1e-300)
    tolerance = _ORIENTATION_TOLERANCE * scale * scale
    blocked = np.zeros(count, dtype=bool)
    touching = np.zeros(count, dtype=bool)
    direction = ends - starts
    seg_min = np.minimum(starts, ends)
    seg_max = np.maximum(starts, ends)
    # Contiguous copies of the columns: the box test runs over edges x segments.
    low_x, low_y = seg_min[:, 0].copy(), seg_min[:, 1].copy()
    high_x, high_y = seg_max[:, 0].copy(), seg_max[:, 1].copy()
    edges = workspace.edges()
    margin = 1e-12 * scale
    edge_low = np.minimum(edges[:, 0], edges[:, 1]) - margin
    edge_high = np.maximum(edges[:, 0], edges[:, 1]) + margin
    # Edges at a time when there are few segments (the per-edge numpy calls cost more than
    # the arithmetic), one at a time when there are many (later edges skip blocked ones).
    block = max(1, _EDGE_BLOCK_ELEMENTS // count)
    for first in range(0, len(edges), block):
        # Bounding-box rejection first: most pairs are far from most edges.
        if block == 1:      # Python floats: arithmetic with numpy scalars costs more
            (ax, ay), (bx, by) = edges[first].tolist()
            (lx, ly), (hx, hy) = edge_low[first].tolist(), edge_high[first].tolist()
            near = (high_x >= lx) & (low_x <= hx) & (high_y >= ly) & (low_y <= hy)
            index = np.flatnonzero(near & ~blocked)
        else:
            part = slice(first, first + block)
            near = ((high_x >= edge_low[part, 0, None]) & (low_x <= edge_high[part, 0, None])
                    & (high_y >= edge_low[part, 1, None]) & (low_y <= edge_high[part, 1, None]))
            if first:
                near &= ~blocked
            edge, index = np.nonzero(near)
            edge += first
            ax, ay = edges[edge, 0, 0], edges[edge, 0, 1]
            bx, by = edges[edge, 1, 0], edges[edge, 1, 1]
        if len(index) == 0:
            continue
        p = starts[index]
        d = direction[index]
        # Orientation of the edge's end points relative to the segment.
        o_a = d[:, 0] * (ay - p[:, 1]) - d[:, 1] * (ax - p[:, 0])
        o_b = d[:, 0] * (by - p[:, 1]) - d[:, 1] * (bx - p[:, 0])
        # Orientation of the segment's end points relative to the edge.
        ex, ey = bx - ax, by - ay
        o_p = ex * (p[:, 1] - ay) - ey * (p[:, 0] - ax)
        q = ends[index]
        o_q = ex * (q[:, 1] - ay) - ey * (q[:, 0] - ax)
        zero_a, zero_b = np.abs(o_a) <= tolerance, np.abs(o_b) <= tolerance
        zero_p, zero_q = np.abs(o_p) <= tolerance, np.abs(o_q) <= tolerance
        proper = (o_a * o_b < 0) & (o_p * o_q < 0) & ~(zero_a | zero_b | zero_p | zero_q)
        straddle_edge = (o_p * o_q <= 0) | zero_p | zero_q
        straddle_segment = (o_a * o_b <= 0) | zero_a | zero_b
        contact = (zero_a | zero_b | zero_p | zero_q) & straddle_edge & straddle_segment
        # An end point inside the edge (not at its vertices) with the other end strictly on
        # the free side (the left: rings are oriented) only touches where the segment
        # starts: a sensor on a wall looking into the room.
        inside_edge = (o_a * o_b < 0) & ~zero_a & ~zero_b
        from_edge = inside_edge & ((zero_q & ~zero_p & (o_p > 0)) | (zero_p & ~zero_q & (o_q > 0)))
        blocked[index[proper]] = True
        touching[index[contact & ~proper & ~from_edge]] = True
    visible = ~blocked
    if not ends_checked:
        visible &= workspace.contains(starts) & workspace.contains(ends)
    ambiguous = np.flatnonzero(visible & touching)
    if len(ambiguous):
        visible[ambiguous] = _covered_by_free_space(workspace, starts[ambiguous],
                                                    ends[ambiguous], True)
    return visible


def _covered_by_free_space(workspace: Workspace, starts: np.ndarray, ends: np.ndarray,
                           ends_checked: bool) -> np.ndarray:
    """
    Decide segments with shapely's ``covers`` (a zero-length one: its point's membership).

    Unless ``ends_checked``, both end points must lie in the free space first: GEOS 3.11's
    ``covers`` (Ubuntu 24.04's shapely 2.0.3) can hold for a segment whose end point lies a
    rounding error outside, in one direction and not the other.
    """
    result = np.ones(len(starts), dtype=bool) if ends_checked \
        else workspace.contains(np.vstack([starts, ends])).reshape(2, -1).all(axis=0)
    segment = result & np.any(starts != ends, axis=1)
    if segment.any():
        lines = shapely.linestrings(np.stack([starts, ends], axis=1)[segment])
        result[segment] = shapely.covers(workspace.free_space, lines)
    return result


def angle_off_heading(bearing_rad, heading_rad):
    """Return |bearing − heading| wrapped to [0, π] [rad]; floats or arrays alike."""
    return abs((bearing_rad - heading_rad + math.pi) % (2.0 * math.pi) - math.pi)


#: Angles [rad] within this outside half a field of view still count as inside it.
FOV_EDGE_RAD = 1e-12


def in_field_of_view(sensors: np.ndarray, targets: np.ndarray,
                     headings_rad: np.ndarray, field_of_view_rad: np.ndarray) -> np.ndarray:
    """
    Return a (T, S) mask: which targets lie inside each sensor's field of view.

    A NaN heading or a field of view ≥ 2π means omnidirectional.  A target on the sensor
    itself counts as seen.  The view's edges are inclusive, within :data:`FOV_EDGE_RAD`
    (1e-12 rad: a target placed on an edge by the same arithmetic stays seen).

    """
    sensors = np.asarray(sensors, dtype=float).reshape(-1, 2)
    targets = np.asarray(targets, dtype=float).reshape(-1, 2)
    headings = np.broadcast_to(np.asarray(headings_rad, dtype=float), (len(sensors),))
    fields = np.broadcast_to(np.asarray(field_of_view_rad, dtype=float), (len(sensors),))
    offset = targets[:, None, :] - sensors[None, :, :]
    bearing = np.arctan2(offset[..., 1], offset[..., 0])
    deviation = angle_off_heading(bearing, headings[None, :])
    omni = np.isnan(headings) | (fields >= 2.0 * np.pi)
    at_sensor = (offset[..., 0] == 0.0) & (offset[..., 1] == 0.0)
    return omni[None, :] | at_sensor | (deviation <= 0.5 * fields[None, :] + FOV_EDGE_RAD)


def visibility_matrix(workspace: Workspace, targets: np.ndarray, sensors: np.ndarray,
                      max_range_m: float | np.ndarray = np.inf,
                      headings_rad: Optional[np.ndarray] = None,
                      field_of_view_rad: Optional[np.ndarray] = None) -> np.ndarray:
    """
    Return the (T, S) bool matrix: sensor s sees target t.

    ``max_range_m`` (scalar or per sensor, inf = unlimited) and the optional per-sensor
    ``headings_rad`` / ``field_of_view_rad`` restrict the segment-in-free-space test.  Only
    pairs that pass range and field of view are tested for occlusion.

    """
    targets = np.asarray(targets, dtype=float).reshape(-1, 2)
    sensors = np.asarray(sensors, dtype=float).reshape(-1, 2)
    ranges = np.broadcast_to(np.asarray(max_range_m, dtype=float), (len(sensors),))
    if np.any(np.isnan(ranges)) or np.any(ranges <= 0.0):
        raise InvalidRequestError('max_range_m must be positive (inf = unlimited)')
    distance = targets[:, None, 0] - sensors[None, :, 0]
    np.hypot(distance, targets[:, None, 1] - sensors[None, :, 1], out=distance)
    candidate = distance <= ranges[None, :] * (1.0 + LIMIT_TOLERANCE)
    candidate &= workspace.contains(targets)[:, None] & workspace.contains(sensors)[None, :]
    if headings_rad is not None:
        fields = np.full(len(sensors), 2.0 * np.pi) if field_of_view_rad is None \
            else field_of_view_rad
        candidate &= in_field_of_view(sensors, targets, headings_rad, fields)
    if workspace.is_convex:
        # In a convex free space every segment between two of its points lies inside it.
        return candidate
    target_index, sensor_index = np.nonzero(candidate)
    visible = np.zeros(candidate.shape, dtype=bool)
    for start in range(0, len(target_index), _PAIRS_PER_PASS):
        part = slice(start, start + _PAIRS_PER_PASS)
        visible[target_index[part], sensor_index[part]] = segments_in_free_space(
            workspace, targets[target_index[part]], sensors[sensor_index[part]],
            ends_checked=True)
    return visible
