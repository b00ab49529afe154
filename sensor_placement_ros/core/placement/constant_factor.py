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
The constant-factor camera placement of Tekdas & Isler, Section III.

Problem: targets W ⊂ R² (the discretised workspace), the camera GDOP model
U(s1, s2, w) = d(s1, w)·d(s2, w)/|sin∠s1 w s2| (paper Eq. 1), cameras anywhere in the plane,
no obstacles.  Find few cameras S with U(S, W) = max_w min_{pairs} U ≤ U*.

Algorithm, with R = √U*:

1. :func:`select_centers` (paper ``selectCenters``): repeatedly take a remaining target as a
   center and drop every target closer than 2R to it.  The centers are pairwise ≥ 2R apart and
   every target is closer than 2R to one of them.  **Lemma 1:** the disks D(c, R) are disjoint
   and every feasible placement has a camera in each of them (two cameras farther than R from
   c give U(c) ≥ d1·d2 > R²), so ``lower_bound = |C| ≤ OPT``.  The bound is against cameras
   anywhere in the plane, hence also against any candidate set, visibility, D* or α*.
   "Feasible" is the package's own test, U ≤ U*·(1 + 10⁻¹²) (``models``, the checker), under
   which a camera of OPT need only lie within R·√(1 + 10⁻¹²) of c; so "2R" here is
   2R·√(1 + :data:`CENTER_SEPARATION_SLACK`) with a slack of 2·10⁻¹²: targets are dropped
   when d² < (2R)²·(1 + 2·10⁻¹²), the centers are farther apart than that in exact
   arithmetic too (d² is computed to a few 10⁻¹⁶), and the closed disks of radius
   R·√(1 + 10⁻¹²) around them are disjoint, which is Lemma 1's argument as it stands.  Two
   targets exactly 2R apart are therefore not both centers.  The cost is a target up to
   2R·(1 + 10⁻¹²) from its center, which Lemma 2's slack (U ≤ 1.375·r², against the 1.5·r²
   used for α) absorbs many times over.
2. :func:`place_sensors` (paper ``placeSensors``): each target is served by its nearest center
   (closer than 2R; the paper's W_i is every target closer than 2R, ours is the subset served
   by c_i, which can only shrink r_i).  With r_i the farthest served target, three cameras go
   on circle(c_i, ∛(1/4)·r_i) at angles π/2, 7π/6, 11π/6 (world frame).  **Lemma 2:** every
   point of the disk of radius r_i has a pair among the three with U < 1.5·r_i², hence
   U(S, W) < 1.5·(2R)² = 6·U*, with |S| = 3·|C| ≤ 3·OPT: a (6, 3) approximation.  The true
   maximum over the disk, found numerically (``test/test_constant_factor.py``), is
   (√3/2)·∛4·r² ≈ 1.3747·r², attained on the rim just beyond each camera
   (:data:`LEMMA2_NUMERICAL_MAX`), in line with the paper's "< 1.38 r²" and its Fig. 6.

The (α, β) trade-off (paper, end of Section III): cover the disk of each center by k equal
disks, r(k) the minimal covering radius of the unit disk by k disks, serve each target by its
nearest sub-disk and run ``placeSensors`` on every sub-disk that serves a target.  The disk
is the paper's, of radius 2R, or where the targets' extent E (the diagonal of their bounding
box) is smaller, the disk of radius E, which holds them all: the sub-disks, of radius at
most r(k)·2R, then stay near the targets whatever R.  Then U(S, W) < 1.5·(2R·r(k))² =
6·r(k)²·U* with at most 3k cameras per center:

===  ===========================  ===================  =====  ===========================
k    r(k)                         α = 6·r(k)²          β      configuration (unit disk)
===  ===========================  ===================  =====  ===========================
1    1                            6                    3      the center itself
2    1                            6                    3      both disks coincide, so one
                                                              is used: no gain over k = 1
3    √3/2 ≈ 0.866025              4.5                  9      3 at distance 1/2
4    √2/2 ≈ 0.707107              3                    12     4 at distance √2/2
5    0.609382864081 (Neville)     2.228               15     1 reflection (Bezdek)
6    0.555905211417 (Bezdek)      1.854               18     1 reflection
7    1/2                          1.5                  21     center + 6 at distance √3/2
===  ===========================  ===================  =====  ===========================

Sources for r(k): E. H. Neville (1915) for k = 5; K. Bezdek (1983, 1984) for k = 5, 6;
C. T. Zahn (1962); S. R. Finch, *Mathematical Constants* §2.2 (2003); the summary table of
the "Disk covering problem" (Wikipedia, MathWorld; OEIS A133077 for r(5)).  The k = 5 and
k = 6 configurations were computed here by minimax optimisation (agreeing with the published
r(k) to every published digit); every configuration's exact covering radius is checked by
:func:`unit_disk_covering_radius` in the tests.

Disks whose farthest served target is very close (a lone target gives r = 0) get the floor
radius r(k)·R, half the largest sub-disk radius, but at most the targets' extent (the
diagonal of their bounding box) or :data:`FLOOR_CAP_M`, whichever is larger: the cameras
stay a sensible distance away (U at the center is 0.46·floor²) and the guarantee is
unchanged, since any radius up to 2R·r(k) satisfies it.  The cap matters only where all
targets lie within r(k)·R of one another (one center): there the radius is about the paper's
r_i (at most 2√2 times it, the diagonal of a square round the disk of radius r_i, or
1 m), not R, which for a large U* had put the cameras far outside
the workspace (630 m away from a 10 m room at U* = 10⁶ m²) and, beyond U* ≈ 10¹⁵⁴ m², so far
that U overflowed to inf.

``margin_m`` > 0 treats each target as standing for everything within that distance (e.g.
half the diagonal of its sampling cell): radii grow by the margin, the guarantee then holds
on that whole region and becomes α = 6·(r(k) + margin/(2R))².
"""

from dataclasses import dataclass
import itertools
import math
from typing import Tuple

import numpy as np

from ..errors import InvalidRequestError, TooLargeError
from ..models import gdop_uncertainty, LIMIT_TOLERANCE
from ..values import is_real, xy_rows

__all__ = [
    'CAMERA_ANGLES_RAD', 'CAMERA_RADIUS_RATIO', 'CENTER_SEPARATION_SLACK', 'COVERING_CENTERS',
    'COVERING_RADII', 'FLOOR_CAP_M', 'LEMMA2_BOUND', 'LEMMA2_NUMERICAL_MAX',
    'ConstantFactorPlacement', 'constant_factor_placement', 'factors', 'place_sensors',
    'select_centers', 'unit_disk_covering_radius',
]

CAMERA_RADIUS_RATIO = (1.0 / 4.0) ** (1.0 / 3.0)
"""r'_i / r_i: the cameras sit on circle(c_i, ∛(1/4)·r_i) (paper ``placeSensors``)."""

CAMERA_ANGLES_RAD = (math.pi / 2.0, 7.0 * math.pi / 6.0, 11.0 * math.pi / 6.0)
"""Angles of the three cameras around each center [rad], world frame."""

FLOOR_CAP_M = 1.0
"""The floor radius r(k)·R is capped at max(targets' extent, this) [m] (a lone target: 1 m)."""

LEMMA2_BOUND = 1.5
"""Lemma 2: U < 1.5·r² for every point of circle(c, r) (proven)."""

LEMMA2_NUMERICAL_MAX = math.sqrt(3.0) / 2.0 * 4.0 ** (1.0 / 3.0)
"""The actual maximum of U/r² over the disk (≈ 1.37473), on the rim beyond a camera."""

_SQRT3_2 = math.sqrt(3.0) / 2.0
_SQRT2_2 = math.sqrt(2.0) / 2.0

COVERING_RADII = {
    1: 1.0,
    2: 1.0,
    3: _SQRT3_2,
    4: _SQRT2_2,
    5: 0.6093828640808,
    6: 0.5559052114167,
    7: 0.5,
}
"""r(k): k disks of this radius cover the unit disk (minimal known; k = 5, 6 rounded up)."""


def _ring(count: int, distance: float, first_angle_rad: float) -> list:
    angles = first_angle_rad + 2.0 * math.pi * np.arange(count) / count
    return np.column_stack([distance * np.cos(angles), distance * np.sin(angles)]).tolist()


COVERING_CENTERS = {
    1: np.array([[0.0, 0.0]]),
    2: np.array([[0.0, 0.0]]),
    3: np.array(_ring(3, 0.5, math.pi / 2.0)),
    4: np.array(_ring(4, _SQRT2_2, math.pi / 4.0)),
    5: np.array([[-0.7509474100199756, -0.2544221727133521],
                 [-0.3679905579721692, 0.5142733028970512],
                 [0.3679905579721692, 0.5142733028970512],
                 [0.7509474100199756, -0.2544221727133521],
                 [0.0, -0.580836258286606]]),
    6: np.array([[-0.6907585179909668, -0.4624084433084928],
                 [-0.5725482476937, 0.3549535300133],
                 [0.0, 0.5617873362967971],
                 [0.5725482476937, 0.3549535300133],
                 [0.6907585179909668, -0.4624084433084928],
                 [0.0, -0.5200412696644386]]),
    7: np.array([[0.0, 0.0]] + _ring(6, _SQRT3_2, 0.0)),
}
"""Centers of the covering disks of the unit disk, one (k', 2) array per k (k' ≤ k)."""

for _centers in COVERING_CENTERS.values():
    _centers.setflags(write=False)

CENTER_SEPARATION_SLACK = 2.0 * LIMIT_TOLERANCE     # (2e-12)
"""selectCenters drops targets with d² < (2R)²·(1 + this): see the module docstring."""

_MAX_CELLS_PER_AXIS = 2 ** 30
_CELL_MARGIN = 1e-6
_PAIRS = ((0, 1), (0, 2), (1, 2))


@dataclass(frozen=True)
class ConstantFactorPlacement:
    """
    A placement by the Section III algorithm and its guarantees.

    ``sensors[3t:3t + 3]`` are the cameras of disk ``t`` (centre ``disk_centers[t]``, radius
    ``disk_radii_m[t]``, cameras on the circle of radius ``CAMERA_RADIUS_RATIO`` times it);
    with ``cover_disks`` = 1 the disks are the centers themselves.  Guarantees:
    U(S, W) ≤ ``uncertainty_factor``·U* and |S| ≤ ``count_factor``·OPT, with
    ``lower_bound`` = |C| ≤ OPT (Lemma 1).  ``target_uncertainty[i]`` is U of target i with
    the best pair of its own disk's cameras, an upper bound on U(assign(w, S), w).
    """

    centers: np.ndarray
    center_radii_m: np.ndarray
    sensors: np.ndarray
    lower_bound: int
    uncertainty_factor: float
    count_factor: int
    center_indices: np.ndarray
    disk_centers: np.ndarray
    disk_radii_m: np.ndarray
    target_disk: np.ndarray
    target_uncertainty: np.ndarray
    max_uncertainty: float
    cover_disks: int
    margin_m: float

    @property
    def radius_m(self) -> float:
        """Return R = √U* [m]."""
        return math.sqrt(self.max_uncertainty)

    @property
    def guaranteed_uncertainty(self) -> float:
        """Return the proven bound α·U* on U(S, W) [m²]."""
        return self.uncertainty_factor * self.max_uncertainty

    @property
    def achieved_uncertainty(self) -> float:
        """Return max ``target_uncertainty`` [m²], an upper bound on U(S, W)."""
        return float(np.max(self.target_uncertainty))


def factors(cover_disks: int = 1, margin_m: float = 0.0,
            max_uncertainty: float = 1.0) -> Tuple[float, int]:
    """
    Return the guarantee (α, β) for ``cover_disks`` = k.

    α = 6·(r(k) + margin/(2R))² with R = √U* (α = 6·r(k)² without a margin), β = 3·k' where
    k' is the number of disks the configuration actually uses (k' = k except k' = 1 for k = 2).
    Raises InvalidRequestError when α or the guarantee α·U* overflows a double (U* near the
    largest double, or a margin of that order against R).

    """
    k = _check_cover_disks(cover_disks)
    threshold = _positive_finite(max_uncertainty, 'max_uncertainty')
    radius = math.sqrt(threshold)
    margin = _non_negative_finite(margin_m, 'margin_m')
    scaled = COVERING_RADII[k] + margin / (2.0 * radius)
    alpha = 4.0 * LEMMA2_BOUND * scaled * scaled    # (inf on overflow, where ** raises)
    if not math.isfinite(alpha * threshold):
        raise InvalidRequestError(
            f'the guarantee alpha*U* ({alpha:g} x {threshold:g} m^2) overflows a double: '
            f'lower max_uncertainty' + (' or margin_m' if margin > 0.0 else ''))
    return alpha, 3 * len(COVERING_CENTERS[k])


def select_centers(targets: np.ndarray, radius_m: float) -> np.ndarray:
    """
    Return the indices of greedy centers: pairwise ≥ 2R apart, every target < 2R from one.

    The paper's ``selectCenters`` with R = ``radius_m`` [m], "2R" meaning 2R·√(1 + 2·10⁻¹²)
    (:data:`CENTER_SEPARATION_SLACK`; see the module docstring).  The "arbitrary remaining
    point" is taken cell by cell on a grid of cells a little wider than 2R, in 9 batches of
    cells far enough apart to be handled at once (see :func:`_select_centers`); the result
    is deterministic.  Indices index ``targets``, in the order the centers were chosen.

    """
    points = _as_targets(targets)
    return _select_centers(points, _positive_finite(radius_m, 'radius_m'))[0]


def _removal_limit(radius: float) -> float:
    """Return the squared removal distance (2R)²·(1 + slack) [m²] of selectCenters (> 0)."""
    spacing = 2.0 * radius
    limit = spacing * spacing * (1.0 + CENTER_SEPARATION_SLACK)
    if not limit > 0.0:
        raise InvalidRequestError(f'radius_m {radius!r} is too small: (2R)^2 underflows')
    return limit


def _select_centers(points: np.ndarray,
                    radius: float) -> Tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """
    Return (center indices, nearest center per point, distance to it [m], passes).

    The points are binned into square cells of side D·(1 + 10⁻⁶), D the removal distance
    (the margin absorbs the rounding of the binning), so every point within D of a center
    lies in the center's 3 × 3 neighbourhood.  Cells whose column and row agree mod 3 form
    one of 9 batches: two cells of a batch are 3 or more columns or rows apart, so their
    neighbourhoods are disjoint.  A batch is processed in rounds: each of its cells that
    still holds a remaining point takes the first one (in input order) as a center, and all
    points within D of the new centers are removed, the nearest center of every point in
    their neighbourhoods updated on the way.  The centers of one round cannot see each other
    (more than D apart, disjoint neighbourhoods), so this is the sequential greedy in the
    order of the returned indices, and every point ends up a center or within D of an
    earlier one.  A cell holds at most 4 points pairwise ≥ D apart (5 would need a side of
    √2·D), so a batch takes at most 5 rounds, the last one finding it empty: ``passes``, the
    Python-level loop count, is at most 45 whatever the number of centers.

    """
    limit = _removal_limit(radius)
    cell = math.sqrt(limit) * (1.0 + _CELL_MARGIN)
    keys, row = _grid_keys(points, *_bounds(points), cell)
    order = np.argsort(keys, kind='stable')
    sorted_keys = keys[order]
    xs = points[order, 0]
    ys = points[order, 1]
    count = len(points)
    # A point is removed once some center is closer than D: nearest_squared < limit.
    nearest = np.full(count, -1, dtype=np.int64)
    nearest_squared = np.full(count, np.inf)
    # The batch of each sorted point, (column mod 3)·3 + (row mod 3), and the sorted
    # positions grouped by batch (ascending, so in cell order and, within a cell, input
    # order; a stable sort of small integers is a radix sort).
    batch = ((sorted_keys % row % 3) * 3 + sorted_keys // row % 3).astype(np.uint8)
    by_batch = np.argsort(batch, kind='stable')
    bounds = np.searchsorted(batch[by_batch], np.arange(10)).tolist()
    # The three rows of a cell's 3 × 3 neighbourhood, each contiguous in the sorted order.
    rows = np.array([-row, 0, row])[:, None]
    chosen = []
    number = 0
    passes = 0
    for first, last in zip(bounds[:-1], bounds[1:]):
        live = by_batch[first:last]
        while True:
            passes += 1
            live = live[~(nearest_squared[live] < limit)]
            if live.size == 0:
                break
            live_keys = sorted_keys[live]
            leads = np.ones(live.size, dtype=bool)
            np.not_equal(live_keys[1:], live_keys[:-1], out=leads[1:])
            picks = live[leads]
            chosen.append(picks)
            # Every sorted position in the new centers' neighbourhoods (disjoint, so no
            # position repeats), row by row (ascending keys: fast searches), with its center.
            row_keys = (live_keys[leads] + rows).ravel()
            low = np.searchsorted(sorted_keys, row_keys - 1, side='left')
            length = np.searchsorted(sorted_keys, row_keys + 1, side='right') - low
            total = int(length.sum())
            start = np.cumsum(length) - length
            index = np.repeat(low - start, length)
            index += np.arange(total)
            owner = np.repeat(np.tile(np.arange(number, number + picks.size), 3), length)
            dx = xs[index]
            dx -= np.repeat(np.tile(xs[picks], 3), length)
            dy = ys[index]
            dy -= np.repeat(np.tile(ys[picks], 3), length)
            dx *= dx
            dy *= dy
            squared = dx
            squared += dy
            closer = squared < nearest_squared[index]
            hit = index[closer]
            nearest_squared[hit] = squared[closer]
            nearest[hit] = owner[closer]
            number += picks.size
    centers = order[np.concatenate(chosen)]
    # Back from the grid order to the input order.
    by_point = np.empty(count, dtype=np.int64)
    by_point[order] = nearest
    distance = np.empty(count)
    distance[order] = np.sqrt(nearest_squared)
    return centers, by_point, distance, passes


def place_sensors(targets: np.ndarray, centers: np.ndarray, radius_m: float, *,
                  margin_m: float = 0.0) -> Tuple[np.ndarray, np.ndarray]:
    """
    Return (sensors (3K, 2) [m], radii (K,) [m]) of the paper's ``placeSensors``.

    Every target is served by its nearest center, which must be closer than 2R (2R as in
    :func:`select_centers`, so that its centers always serve every target); r_i is the
    farthest target served by c_i plus ``margin_m``, at least the floor (R, but at most
    max(the targets' extent, :data:`FLOOR_CAP_M`); see the module docstring), and cameras
    3i..3i+2 sit on circle(c_i, ∛(1/4)·r_i) at angles π/2, 7π/6, 11π/6.

    """
    points = _as_targets(targets)
    center_points = _as_points(centers, 'centers')
    radius = _positive_finite(radius_m, 'radius_m')
    margin = _non_negative_finite(margin_m, 'margin_m')
    nearest, distance = _nearest_center(points, center_points, _removal_limit(radius))
    raw = _group_max(distance, nearest, len(center_points))
    radii = np.maximum(raw + margin, _floor_radius(points, radius))
    return _cameras(center_points, radii).reshape(-1, 2), radii


def constant_factor_placement(targets: np.ndarray, max_uncertainty: float,
                              cover_disks: int = 1, *,
                              margin_m: float = 0.0) -> ConstantFactorPlacement:
    """
    Place cameras for the gdop model with the (α, β) guarantee of ``cover_disks`` = k.

    ``targets`` (N, 2) [m], ``max_uncertainty`` U* [m²].  k = 1 is the paper's (6, 3)
    algorithm; see the module docstring for k = 2..7 and ``margin_m``.

    """
    points = _as_targets(targets)
    threshold = _positive_finite(max_uncertainty, 'max_uncertainty')
    k = _check_cover_disks(cover_disks)
    margin = _non_negative_finite(margin_m, 'margin_m')
    radius = math.sqrt(threshold)
    alpha, beta = factors(k, margin, threshold)
    center_indices, nearest, distance, _ = _select_centers(points, radius)
    centers = points[center_indices]
    center_radii = _group_max(distance, nearest, len(centers))

    unit = COVERING_CENTERS[k]
    if len(unit) == 1:
        disk_of_target = nearest
        disk_centers = centers
        raw = center_radii
    else:
        # The configuration scaled to the 2R disk, or to the disk of radius E (the targets'
        # extent, which holds them all) where that is smaller: sub-disks of radius at most
        # r(k)·2R, so the same guarantee, and near the targets also when R is far larger
        # than the workspace.
        scale = min(2.0 * radius, _extent(points))
        subs = centers[:, None, :] + scale * unit[None, :, :]    # (C, k', 2)
        mine = subs[nearest]
        to_sub = np.hypot(points[:, None, 0] - mine[..., 0], points[:, None, 1] - mine[..., 1])
        sub = np.argmin(to_sub, axis=1)
        used, disk_of_target = np.unique(nearest * len(unit) + sub, return_inverse=True)
        disk_centers = subs.reshape(-1, 2)[used]
        raw = _group_max(to_sub[np.arange(len(points)), sub], disk_of_target, len(used))
    disk_radii = np.maximum(raw + margin, _floor_radius(points, COVERING_RADII[k] * radius))
    cameras = _cameras(disk_centers, disk_radii)
    _check_representable(cameras, disk_centers, disk_radii, threshold)
    own = cameras[disk_of_target]
    relative = points
    scale = np.ones(len(points))
    if not np.all((disk_radii > 1e-60) & (disk_radii < 1e60)):
        # U in units of the disk radius, times r²: d_a²·d_b² in metres under- or overflows
        # for disks below about 1e-77 m or beyond 1e77 m (U* = 1e-300 m² had given U = 0).
        scale = disk_radii[disk_of_target]
        origin = disk_centers[disk_of_target]
        own = (own - origin[:, None, :]) / scale[:, None, None]
        relative = (points - origin) / scale[:, None]
    uncertainty = scale ** 2 * np.min(np.stack([gdop_uncertainty(own[:, a], own[:, b], relative)
                                                for a, b in _PAIRS]), axis=0)
    return ConstantFactorPlacement(
        centers=centers, center_radii_m=center_radii, sensors=cameras.reshape(-1, 2),
        lower_bound=int(len(centers)), uncertainty_factor=alpha, count_factor=beta,
        center_indices=center_indices, disk_centers=disk_centers, disk_radii_m=disk_radii,
        target_disk=disk_of_target.astype(np.int64), target_uncertainty=uncertainty,
        max_uncertainty=threshold, cover_disks=k, margin_m=margin)


def unit_disk_covering_radius(centers: np.ndarray) -> float:
    """
    Return max over the closed unit disk of the distance to the nearest of ``centers``.

    Exact up to rounding: inside each Voronoi cell the distance to its site is convex, so the
    maximum sits at a Voronoi vertex inside the disk, where a bisector meets the unit circle,
    or at the rim point opposite a site; all of these are evaluated.

    """
    sites = _as_points(centers, 'centers')
    opposite = np.arctan2(sites[:, 1], sites[:, 0]) + math.pi
    candidates = [np.column_stack([np.cos(opposite), np.sin(opposite)])]
    for i, j in itertools.combinations(range(len(sites)), 2):
        middle = 0.5 * (sites[i] + sites[j])
        step = sites[j] - sites[i]
        scale = float(np.max(np.abs(step)))
        if scale == 0.0:
            continue
        step = step / scale  # no subnormal components left to normalise
        direction = np.array([-step[1], step[0]]) / math.hypot(step[0], step[1])
        b = float(middle @ direction)
        discriminant = b * b - float(middle @ middle - 1.0)
        if discriminant >= 0.0:
            roots = -b + np.array([-1.0, 1.0]) * math.sqrt(discriminant)
            candidates.append(middle + roots[:, None] * direction)
    for i, j, m in itertools.combinations(range(len(sites)), 3):
        vertex = _circumcenter(sites[i], sites[j], sites[m])
        if vertex is not None and math.hypot(vertex[0], vertex[1]) <= 1.0:
            candidates.append(vertex[None, :])
    points = np.vstack(candidates)
    distance = np.hypot(points[:, None, 0] - sites[None, :, 0],
                        points[:, None, 1] - sites[None, :, 1])
    return float(np.max(np.min(distance, axis=1)))


def _circumcenter(a: np.ndarray, b: np.ndarray, c: np.ndarray):
    denominator = 2.0 * (a[0] * (b[1] - c[1]) + b[0] * (c[1] - a[1]) + c[0] * (a[1] - b[1]))
    if denominator == 0.0:
        return None
    aa, bb, cc = a @ a, b @ b, c @ c
    with np.errstate(over='ignore', invalid='ignore'):
        x = (aa * (b[1] - c[1]) + bb * (c[1] - a[1]) + cc * (a[1] - b[1])) / denominator
        y = (aa * (c[0] - b[0]) + bb * (a[0] - c[0]) + cc * (b[0] - a[0])) / denominator
    if not (math.isfinite(x) and math.isfinite(y)):
        return None  # (nearly) collinear sites: the vertex is far outside the unit disk
    return np.array([x, y])


def _cameras(disk_centers: np.ndarray, disk_radii: np.ndarray) -> np.ndarray:
    """Return (T, 3, 2): three cameras per disk on circle(c, ∛(1/4)·r)."""
    angles = np.asarray(CAMERA_ANGLES_RAD)
    unit = np.column_stack([np.cos(angles), np.sin(angles)])
    return (disk_centers[:, None, :]
            + (CAMERA_RADIUS_RATIO * disk_radii)[:, None, None] * unit[None, :, :])


#: Largest rounding error of a camera's offset from its disk center, relative to the offset.
_OFFSET_TOLERANCE = 1e-6


def _check_representable(cameras: np.ndarray, disk_centers: np.ndarray,
                         disk_radii: np.ndarray, threshold: float) -> None:
    """
    Raise InvalidRequestError where rounding moves a camera off its circle.

    A disk far smaller than its coordinates (U* = 1e-40 m² at a target 0.5 m from the
    origin) puts its cameras, in double precision, on the target itself.

    """
    offset = CAMERA_RADIUS_RATIO * disk_radii
    angles = np.asarray(CAMERA_ANGLES_RAD)
    unit = np.column_stack([np.cos(angles), np.sin(angles)])
    error = np.hypot(*((cameras - disk_centers[:, None, :])
                       - offset[:, None, None] * unit[None, :, :]).transpose(2, 0, 1))
    bad = np.flatnonzero(np.any(error > _OFFSET_TOLERANCE * offset[:, None], axis=1))
    if bad.size:
        x, y = disk_centers[bad[0]]
        raise InvalidRequestError(
            f'max_uncertainty {threshold:g} m^2 is too small for targets at these coordinates: '
            f'cameras {offset[bad[0]]:g} m from ({x:g}, {y:g}) cannot be placed in double '
            f'precision; shift the coordinates nearer the origin or raise max_uncertainty')


def _bounds(points: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """Return (low, high) corners of the points' bounding box [m], column by column."""
    # A column's reduction is some 30 times faster than ``min(axis=0)`` of an (N, 2) array.
    return (np.array([points[:, 0].min(), points[:, 1].min()]),
            np.array([points[:, 0].max(), points[:, 1].max()]))


def _extent(points: np.ndarray) -> float:
    """Return the diagonal of the points' bounding box [m] (inf if it overflows)."""
    low, high = _bounds(points)
    with np.errstate(over='ignore'):
        return float(np.hypot(*(high - low)))


def _floor_radius(points: np.ndarray, base_m: float) -> float:
    """Return the floor disk radius [m]: ``base_m``, at most max(targets' extent, 1 m)."""
    return min(base_m, max(_extent(points), FLOOR_CAP_M))


def _group_max(values: np.ndarray, groups: np.ndarray, count: int) -> np.ndarray:
    """Return the per-group maximum of ``values`` (0 for an empty group)."""
    result = np.zeros(count)
    np.maximum.at(result, groups, values)
    return result


def _grid_keys(points: np.ndarray, low: np.ndarray, high: np.ndarray,
               spacing: float) -> Tuple[np.ndarray, int]:
    """
    Return (cell key per point, keys per grid row) for square cells of ``spacing``.

    Cells are padded by one on every side, so the 3 × 3 neighbours of any cell are
    ``key + dy·row + dx`` with no wrap-around.

    """
    extent = (high - low) / spacing
    if not np.all(extent < _MAX_CELLS_PER_AXIS):
        raise TooLargeError(
            f'the targets span {float(np.max(high - low)):g} m, more than '
            f'{_MAX_CELLS_PER_AXIS} cells of 2R = {spacing:g} m: U* is too small for this '
            f'workspace')
    cells = np.floor((points - low) / spacing).astype(np.int64)
    row = int(np.floor(extent[0])) + 3
    return (cells[:, 1] + 1) * row + cells[:, 0] + 1, row


def _nearest_center(points: np.ndarray, centers: np.ndarray, limit: float,
                    chunk_pairs: int = 1_000_000) -> Tuple[np.ndarray, np.ndarray]:
    """
    Return (index, distance [m]) of the nearest center with d² < ``limit`` to each point.

    Uses grids of square cells a little wider than s (as :func:`_select_centers`, the margin
    absorbs the rounding of the binning), so that every center within s of a point lies in
    the 3 × 3 cells around it, for s = √limit·2⁻ʲ, j = J, ..., 0.  J = 0 (one grid) unless
    the centers share the cells of the last grid with more than 3 others on average (any
    centers are allowed; select_centers' never do), J then putting about one center in a
    cell of the finest grid.  Each point is compared with the centers around it on the
    finest grid first; a point whose nearest one there is closer than s (less a 10⁻⁹
    relative slack for the rounding of d²) is settled, since every farther center lies
    outside those cells, and the others go on to the next grid, the last one (s = √limit)
    deciding the rest.  On each grid the centers are sorted by cell, so the three cells of
    each row of a neighbourhood are one contiguous run, and the comparisons go in chunks of
    at most ``chunk_pairs`` (or one point).  Ties go to the center first in the cell order
    of the last grid (then in input order).  Raises InvalidRequestError when some point has
    no center that close.

    """
    reach = math.sqrt(limit)
    low, high = _bounds(np.vstack([points, centers]))
    # The last grid first: its refusal of a too large workspace, and its order for ties.
    last = reach * (1.0 + _CELL_MARGIN)
    center_keys, _ = _grid_keys(centers, low, high, last)
    order = np.argsort(center_keys, kind='stable')
    rank = np.empty(len(centers), dtype=np.int64)
    rank[order] = np.arange(len(centers))
    last_grid = center_keys[order], order
    # Centers per cell, as seen from a center; each finer grid divides it by about 4.
    sorted_keys = last_grid[0]
    ends = np.flatnonzero(np.concatenate([sorted_keys[1:] != sorted_keys[:-1], [True]]))
    counts = np.diff(ends, prepend=-1).astype(np.float64)
    crowding = float(counts @ counts) / len(centers)
    span = float(np.max(high - low)) / reach
    depth = 0 if crowding <= _CROWDING else max(0, min(
        int(math.ceil(0.5 * math.log2(crowding))),
        int(math.floor(math.log2(_MAX_FINE_CELLS / max(span, 1.0))))))
    # Contiguous columns: gathers from them are several times faster than from (N, 2) rows.
    xs, ys = points[:, 0].copy(), points[:, 1].copy()
    center_xs, center_ys = centers[:, 0].copy(), centers[:, 1].copy()
    best = np.full(len(points), -1, dtype=np.int64)
    best_squared = np.full(len(points), np.inf)
    pending = slice(None)
    for level in range(depth, -1, -1):
        side = reach * 2.0 ** -level
        if level:
            cell = side * (1.0 + _CELL_MARGIN)
            center_keys, _ = _grid_keys(centers, low, high, cell)
            order = np.lexsort((rank, center_keys))
            sorted_keys = center_keys[order]
        else:
            cell = last
            sorted_keys, order = last_grid
        keys, row = _grid_keys(points[pending], low, high, cell)
        found, squared = _nearest_in_cells(xs[pending], ys[pending], keys, row, center_xs,
                                           center_ys, sorted_keys, order, rank, chunk_pairs)
        best[pending] = found
        best_squared[pending] = squared
        if level:
            pending = np.flatnonzero(~(best_squared < side * side * (1.0 - _SETTLE_SLACK)))
            if pending.size == 0:
                break
    far = np.flatnonzero(~(best_squared < limit))
    if far.size:
        raise InvalidRequestError(
            f'{far.size} targets are not closer than 2R = {reach:g} m to any center '
            f'(first index {int(far[0])})')
    return best, np.sqrt(best_squared)


#: _nearest_center uses finer grids where a center shares its cell with more centers than
#: this on average (centers 2R apart, as select_centers', share it with at most 3).
_CROWDING = 4.0
#: Cells per axis of the finest grid of _nearest_center at most (the last one: 2^30).
_MAX_FINE_CELLS = 2.0 ** 26
#: _nearest_center settles a point on a grid of cells s when its nearest d² < s²·(1 − this).
_SETTLE_SLACK = 1e-9


def _nearest_in_cells(xs: np.ndarray, ys: np.ndarray, keys: np.ndarray, row: int,
                      center_xs: np.ndarray, center_ys: np.ndarray, sorted_keys: np.ndarray,
                      order: np.ndarray, rank: np.ndarray,
                      chunk_pairs: int) -> Tuple[np.ndarray, np.ndarray]:
    """
    Return (center, d² [m²]) of the nearest center in the 3 × 3 cells around each point.

    ``keys`` and ``row`` are the points' cells (:func:`_grid_keys`), ``sorted_keys`` the
    centers' on the same grid in the ``order`` of the centers, ascending.  Ties go to the
    lowest ``rank``; a point with no center around gets (−1, inf).

    """
    # Per occupied cell, then per point: the first sorted center and the length of each run.
    cells, cell_of = np.unique(keys, return_inverse=True)
    row_keys = cells[:, None] + np.array([-row, 0, row])[None, :]
    first = np.searchsorted(sorted_keys, row_keys - 1, side='left')
    length = (np.searchsorted(sorted_keys, row_keys + 1, side='right') - first)[cell_of]
    first = first[cell_of]
    per_point = length.sum(axis=1)
    best = np.full(len(xs), -1, dtype=np.int64)
    best_squared = np.full(len(xs), np.inf)
    totals = np.cumsum(per_point)
    start = 0
    while start < len(xs):
        done = totals[start - 1] if start else 0
        stop = max(start + 1, int(np.searchsorted(totals, done + chunk_pairs, side='right')))
        runs = length[start:stop].ravel()
        count = int(runs.sum())
        if count:
            # Sorted positions of every (point, center) comparison, grouped by point.
            position = np.repeat(first[start:stop].ravel() - (np.cumsum(runs) - runs), runs)
            position += np.arange(count)
            center = order[position]
            some = per_point[start:stop]
            owner = np.repeat(np.arange(start, stop), some)
            dx = xs[owner]
            dx -= center_xs[center]
            dy = ys[owner]
            dy -= center_ys[center]
            squared = dx * dx
            squared += dy * dy
            lowest = np.minimum.reduceat(squared, (np.cumsum(some) - some)[some > 0])
            hit = np.flatnonzero(squared == np.repeat(lowest, some[some > 0]))
            # The hit of lowest rank of each point (hits are grouped by point; ties are rare).
            tied = owner[hit[1:]] == owner[hit[:-1]]
            if tied.any():
                hit = hit[np.lexsort((rank[center[hit]], owner[hit]))]
                tied = owner[hit[1:]] == owner[hit[:-1]]
            hit = hit[np.concatenate([[True], ~tied])]
            best[owner[hit]] = center[hit]
            best_squared[owner[hit]] = squared[hit]
        start = stop
    return best, best_squared


def _as_points(array, what: str) -> np.ndarray:
    """Return ``array`` as finite (N, 2) rows, N > 0 (values.xy_rows: no complex, no bool)."""
    points = xy_rows(array, InvalidRequestError, what)
    if len(points) == 0:
        raise InvalidRequestError(f'{what} is empty')
    return points


def _as_targets(targets) -> np.ndarray:
    return _as_points(targets, 'targets')


def _number(value, name: str) -> float:
    if not is_real(value):      # (no booleans, no complex numbers)
        raise InvalidRequestError(f'{name} must be a number, got {value!r}')
    return float(value)


def _positive_finite(value, name: str) -> float:
    number = _number(value, name)
    if not (math.isfinite(number) and number > 0.0):
        raise InvalidRequestError(f'{name} must be a positive finite number, got {value!r}')
    return number


def _non_negative_finite(value, name: str) -> float:
    number = _number(value, name)
    if not (math.isfinite(number) and number >= 0.0):
        raise InvalidRequestError(f'{name} must be a finite number >= 0, got {value!r}')
    return number


def _check_cover_disks(cover_disks) -> int:
    if isinstance(cover_disks, (bool, np.bool_)) or not isinstance(cover_disks,
                                                                   (int, np.integer)):
        raise InvalidRequestError(f'cover_disks must be an integer 1..7, got {cover_disks!r}')
    if int(cover_disks) not in COVERING_CENTERS:
        raise InvalidRequestError(f'cover_disks must be 1..7, got {cover_disks!r}')
    return int(cover_disks)
