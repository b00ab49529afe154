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
Coverage: which pairs are valid for which target, assign(w, S), U(S, W) and the checker.

:class:`Coverage` is the per-target structure the placement algorithms share: the (T, C)
visibility of candidates from targets (already restricted to D*), the directions from each
target to each candidate, and a vectorised :meth:`Coverage.pair_valid`.

:func:`evaluate_placement` computes, for any set of sensor positions (on candidates or not),
the best pair ``assign(w, S) = argmin U(s_i, s_j, w)`` over valid pairs and its uncertainty
at every point; :func:`check_placement` is the independent checker every algorithm's output
is run through: it lists the uncovered planning targets and reports the worst case on a
verification grid several times finer than the planning grid.
"""

from dataclasses import dataclass, field
import math
import sys
from typing import Any, Optional

import numpy as np
import shapely

from .errors import InvalidRequestError
from .instance import Instance
from .models import (angle_window_mask, effective_min_angle, gdop_uncertainty, LIMIT_TOLERANCE,
                     pair_is_valid, range_uncertainty)
from .values import float_array, integer_at_least, NOT_A_NUMBER, shown, xy_rows
from .visibility import visibility_matrix
from .workspace import finest_grid_spacing, unique_rows

__all__ = ['Coverage', 'build_coverage', 'Evaluation', 'evaluate_placement', 'assign',
           'PlacementCheck', 'check_placement', 'VerificationGrid', 'verification_grid',
           'verification_points', 'gdop_left_out_bound']


@dataclass
class Coverage:
    """
    Visibility and valid-pair structure of an instance over its candidate locations.

    ``visible[t, c]``: candidate c sees target t and lies within D* of it.
    ``directions_rad[t, c]``: direction of the ray target→candidate in (−π, π].
    ``window_only``: validity is visibility plus the angle window alone (no distance-
    dependent U*), so the exact solver may use angular windows.
    """

    instance: Instance
    visible: np.ndarray = field(repr=False)
    directions_rad: np.ndarray = field(repr=False)
    min_angle_rad: float
    window_only: bool

    def pair_valid(self, target_index: np.ndarray, candidate_i: np.ndarray,
                   candidate_j: np.ndarray) -> np.ndarray:
        """
        Return a bool array: is the pair (i, j) valid for target t (broadcast indices).

        A user's U need not be symmetric; its pair is evaluated as U(s_min(i, j),
        s_max(i, j)), the order in which the checker tries the sensors of a placement listed
        by candidate index, so that (i, j) and (j, i) always agree.

        """
        target_index, candidate_i, candidate_j = np.broadcast_arrays(
            target_index, candidate_i, candidate_j)
        instance = self.instance
        if instance.model.function not in (gdop_uncertainty, range_uncertainty):
            candidate_i, candidate_j = (np.minimum(candidate_i, candidate_j),
                                        np.maximum(candidate_i, candidate_j))
        valid, _ = pair_is_valid(instance.candidates[candidate_i],
                                 instance.candidates[candidate_j],
                                 instance.targets[target_index], instance.model,
                                 self.threshold, self.min_angle_rad, instance.max_distance_m)
        # (Two headings at one location have no baseline: their cross product is exactly 0,
        # which the angle test refuses, as it does any pair collinear with the target.)
        valid &= (self.visible[target_index, candidate_i]
                  & self.visible[target_index, candidate_j] & (candidate_i != candidate_j))
        return valid

    @property
    def threshold(self) -> float:
        """Return U* as applied to pairs (inf when the model takes none)."""
        return self.instance.max_uncertainty

    def target_pairs(self, target_index: int) -> tuple[np.ndarray, np.ndarray]:
        """Return (visible candidate indices (V,), valid-pair matrix (V, V)) for one target."""
        candidates = np.flatnonzero(self.visible[target_index])
        valid = self.pair_valid(target_index, candidates[:, None], candidates[None, :])
        return candidates, valid

    def coverable_targets(self, probes: int = 8, chunk_elements: int = 2_000_000) -> np.ndarray:
        """
        Return a (T,) mask: targets that some pair of candidates can cover at all.

        Exact.  A vectorised first pass tests, for every target at once, the pairs among
        ``probes`` visible candidates spread evenly in direction (for the targets these leave
        open, with its ``probes`` nearest visible ones too); that settles almost every
        coverable target.  Only the targets it leaves open are tested on all their visible
        pairs, vectorised too, at most ``chunk_elements`` pairs at a time (a per-target loop
        took 3.3 s for the 11,412 uncoverable targets of a 20,000-target corridor).

        """
        integer_at_least(probes, 1, InvalidRequestError, 'probes')
        integer_at_least(chunk_elements, 1, InvalidRequestError, 'chunk_elements')
        visible = self.visible
        coverable = np.zeros(self.instance.num_targets, dtype=bool)
        counts = visible.sum(axis=1)
        rows = np.flatnonzero(counts >= 2)
        if len(rows):
            count = min(probes, visible.shape[1])
            orientation = np.where(visible[rows], np.mod(self.directions_rad[rows], np.pi),
                                   np.inf)
            by_direction = np.argsort(orientation, axis=1, kind='stable')
            ranks = (np.arange(count)[None, :] * counts[rows][:, None]) // count
            spread = np.take_along_axis(by_direction, ranks, axis=1)
            # The pairs among the spread ones settle most targets; only those left open are
            # tried on the pairs with their nearest ones too.
            first, second = np.triu_indices(count, k=1)
            settled = self.pair_valid(rows[:, None], spread[:, first],
                                      spread[:, second]).any(axis=1)
            coverable[rows[settled]] = True
            rows, spread = rows[~settled], spread[~settled]
        if len(rows):
            offset = (self.instance.candidates[None, :, :]
                      - self.instance.targets[rows][:, None, :])
            distance = np.where(visible[rows], np.hypot(offset[..., 0], offset[..., 1]),
                                np.inf)
            nearest = np.argsort(distance, axis=1, kind='stable')[:, :count]
            picks = np.concatenate([spread, nearest], axis=1)
            first, second = np.triu_indices(picks.shape[1], k=1)
            valid = self.pair_valid(rows[:, None], picks[:, first], picks[:, second])
            coverable[rows] = valid.any(axis=1)
        open_ = np.flatnonzero((counts >= 2) & ~coverable)
        coverable[open_] = self._has_valid_pair(open_, chunk_elements)
        return coverable

    def _has_valid_pair(self, targets: np.ndarray, chunk_elements: int) -> np.ndarray:
        """Return, per target of ``targets``, whether any pair it sees is valid for it."""
        found = np.zeros(len(targets), dtype=bool)
        chunk_elements = max(1, int(chunk_elements))
        block = max(1, chunk_elements // max(1, self.visible.shape[1]))
        for low in range(0, len(targets), block):
            rows = targets[low:low + block]
            # Visible entries by target, then candidate; entry k pairs with the later
            # entries of its target (``partners`` of them).
            local_row, candidate = np.nonzero(self.visible[rows])
            counts = np.bincount(local_row, minlength=len(rows))
            first_entry = np.concatenate([[0], np.cumsum(counts)[:-1]])
            partners = counts[local_row] - (np.arange(len(local_row)) - first_entry[local_row]) - 1
            done = np.concatenate([[0], np.cumsum(partners)])
            start = 0
            while start < len(local_row):
                stop = int(np.searchsorted(done, done[start] + chunk_elements, side='right')) - 1
                stop = min(len(local_row), max(start + 1, stop))
                lengths = partners[start:stop]
                first = np.repeat(np.arange(start, stop), lengths)
                offset = np.repeat(done[start:stop] - done[start], lengths)
                second = first + 1 + np.arange(len(first)) - offset
                valid = self.pair_valid(rows[local_row[first]], candidate[first],
                                        candidate[second])
                found[low + local_row[first[valid]]] = True
                start = stop
        return found


def build_coverage(instance: Instance) -> Coverage:
    """Compute visibility (within D*) and directions for every target × candidate pair."""
    visible = visibility_matrix(instance.workspace, instance.targets, instance.candidates,
                                max_range_m=instance.max_distance_m,
                                **_field_of_view(instance, instance.candidate_headings_rad,
                                                 instance.num_candidates))
    offset = instance.candidates[None, :, :] - instance.targets[:, None, :]
    directions = np.arctan2(offset[..., 1], offset[..., 0])
    min_angle = effective_min_angle(instance.model, instance.max_uncertainty,
                                    instance.min_angle_rad)
    window_only = instance.model.angle_only or not math.isfinite(instance.max_uncertainty)
    # A sensor placed on a target cannot triangulate it (its bearing is undefined).
    visible &= np.hypot(offset[..., 0], offset[..., 1]) > 0.0
    return Coverage(instance=instance, visible=visible, directions_rad=directions,
                    min_angle_rad=min_angle, window_only=window_only)


@dataclass
class Evaluation:
    """
    Best pair and its uncertainty at each evaluated point.

    ``best_pair[k]`` holds sensor indices (i, j) of assign(w_k, S), (-1, -1) where no valid
    pair exists; ``uncertainty[k]`` is its U (inf where uncovered).
    """

    points: np.ndarray = field(repr=False)
    uncertainty: np.ndarray = field(repr=False)
    best_pair: np.ndarray = field(repr=False)

    @property
    def covered(self) -> np.ndarray:
        """Return the mask of points that have a valid pair."""
        return self.best_pair[:, 0] >= 0

    @property
    def max_uncertainty(self) -> float:
        """Return U(S, W): the worst best-pair U over the points (inf if any is uncovered)."""
        return float(self.uncertainty.max()) if len(self.uncertainty) else 0.0


def _field_of_view(instance: Instance, headings_rad: Optional[np.ndarray],
                   count: int) -> dict:
    """Return visibility_matrix's heading arguments for ``count`` sensors (none: omni)."""
    if headings_rad is None or not instance.directional:
        return {}
    headings = _headings(headings_rad)
    if len(headings) != count:
        raise InvalidRequestError(f'{len(headings)} headings for {count} sensors')
    return {'headings_rad': headings,
            'field_of_view_rad': np.full(count, instance.field_of_view_rad)}


def _headings(value: Any) -> np.ndarray:
    """
    Return ``value`` as a flat float array of headings [rad], or raise InvalidRequestError.

    Booleans, complex numbers, strings and ±inf are refused; NaN stays the documented
    "omnidirectional".
    """
    try:
        raw = np.asarray(value)
    except NOT_A_NUMBER:
        raw = None
    if raw is None or raw.dtype.kind in 'USV' or (raw.dtype == object and any(
            isinstance(leaf, (str, bytes)) for leaf in raw.flat)):
        raise InvalidRequestError(f'headings_rad: expected numbers [rad], got {shown(value)}')
    headings = float_array(value, InvalidRequestError,
                           'headings_rad: expected numbers [rad] ({reason})').reshape(-1)
    if np.any(np.isinf(headings)):
        raise InvalidRequestError('headings_rad: headings must be finite, or NaN for an '
                                  'omnidirectional camera (found inf)')
    return headings


def _xy_rows(value: Any, what: str) -> np.ndarray:
    """Return ``value`` as finite (K, 2) positions [m] (empty: (0, 2)), or raise."""
    return xy_rows(value, InvalidRequestError, what)


def evaluate_placement(instance: Instance, sensors: np.ndarray,
                       points: Optional[np.ndarray] = None,
                       chunk_elements: int = 4_000_000,
                       max_sensors_per_point: int = 16,
                       headings_rad: Optional[np.ndarray] = None) -> Evaluation:
    """
    Compute assign(w, S) and its U at each point (default: the instance's targets).

    ``sensors`` are (S, 2) positions [m], anywhere in the free space.  Pairs must be valid
    (visibility, D*, angle window, U*); points without one get U = inf.  The result is exact:
    the pairs among the nearest ``max_sensors_per_point`` sensors a point sees are tried
    first, and a point that sees more sensors is tried again with twice as many until
    no pair with a farther sensor can do as well (for the camera GDOP, U ≥ d_a·d_b ≥ the
    nearest distance times the nearest left-out one; for the range model, whose U depends on
    directions alone, the sensors tried are those whose best partner is nearest to
    perpendicular, and U ≥ 1/|sin| of a left-out one's best partner; a user model goes on to
    every sensor the point sees) or, for a point still without a valid pair, be
    valid at all under U*.  Equal U resolve to the pair (i, j), i < j, that comes first in
    sensor index order, as in :meth:`~.deployment.Deployment.assign`.  ``headings_rad``
    (one per sensor, NaN = omnidirectional) restricts what each sees to the instance's field
    of view around it; a directional instance needs them (ignored for an omnidirectional
    one).

    """
    return _evaluate(instance, sensors, points, chunk_elements, max_sensors_per_point,
                     headings_rad, False)[0]


def _evaluate(instance: Instance, sensors: np.ndarray, points: Optional[np.ndarray],
              chunk_elements: int, max_sensors_per_point: int,
              headings_rad: Optional[np.ndarray],
              uncapped: bool) -> tuple[Evaluation, Optional[Evaluation]]:
    """
    Return :func:`evaluate_placement`'s result and, with ``uncapped``, the same without U*.

    The second evaluation applies every test but U* (visibility, D*, α*, field of view, a
    finite U) and comes from the same pass over the pairs as the first.

    """
    sensors = _xy_rows(sensors, 'sensors')
    if instance.directional and headings_rad is None:
        raise InvalidRequestError('a placement of directional cameras needs their headings')
    points = instance.targets if points is None else _xy_rows(points, 'points')
    integer_at_least(max_sensors_per_point, 2, InvalidRequestError, 'max_sensors_per_point')
    integer_at_least(chunk_elements, 1, InvalidRequestError, 'chunk_elements')
    view = _field_of_view(instance, headings_rad, len(sensors))
    count = len(points)
    results = [_Best(count) for _ in range(2 if uncapped else 1)]
    if len(sensors) < 2 or count == 0:
        return _evaluations(points, results, uncapped)
    visible = _visibility_in_blocks(instance, points, sensors, view, _VISIBILITY_ELEMENTS)
    pairs = _PairRule(instance)
    seen_count = visible.sum(axis=1)
    pending = np.arange(count)
    # No point needs more columns than the most any point sees (then every seen sensor is
    # among them and the result is exact).
    width = pairs.width(min(len(sensors), int(max_sensors_per_point),
                            max(2, int(seen_count.max()))), len(sensors))
    while len(pending):
        # Each pair array holds a quarter of chunk_elements, and so does the points x
        # sensors distance array of the nearest-sensor search.
        step = max(1, chunk_elements // max(width * (width - 1) * 2, 4 * len(sensors)))
        bound = np.full(len(pending), np.inf)
        for start in range(0, len(pending), step):
            rows = pending[start:start + step]
            found, bound[start:start + step] = pairs.best(
                sensors, points[rows], visible[rows], width, uncapped)
            for result, (value, pair) in zip(results, found):
                result.merge(rows, value, pair)
        # Points that see more sensors than were tried, and whose best could still be
        # beaten or tied (or, uncovered, be covered) by a pair with a left-out sensor.
        more = seen_count[pending] > width
        open_ = more & (results[0].value[pending] >= bound) & (bound <= pairs.limit)
        if uncapped:
            open_ |= more & (results[1].value[pending] >= bound)
        pending = pending[open_]
        if len(pending):
            width = pairs.width(min(2 * width, int(seen_count[pending].max())), len(sensors))
    return _evaluations(points, results, uncapped)


#: Points x sensors whose visibility :func:`evaluate_placement` decides at a time: the
#: (points, sensors) distances and the segment tests of a block are held at once (the whole
#: verification grid at once had taken 1.5 GB for 36,000 points and 800 sensors).
_VISIBILITY_ELEMENTS = 1_000_000


def _visibility_in_blocks(instance: Instance, points: np.ndarray, sensors: np.ndarray,
                          view: dict, elements: int) -> np.ndarray:
    """Return visibility_matrix of ``points`` x ``sensors``, at most ``elements`` at a time."""
    block = max(1, elements // max(1, len(sensors)))
    visible = np.empty((len(points), len(sensors)), dtype=bool)
    for start in range(0, len(points), block):
        visible[start:start + block] = visibility_matrix(
            instance.workspace, points[start:start + block], sensors,
            max_range_m=instance.max_distance_m, **view)
    return visible


class _Best:
    """The best U and pair found so far at each point; ties go to the smaller (i, j)."""

    def __init__(self, count: int) -> None:
        self.value = np.full(count, np.inf)
        self.pair = np.full((count, 2), -1, dtype=np.int64)
        self.fresh = True

    def merge(self, rows: np.ndarray, value: np.ndarray, pair: np.ndarray) -> None:
        """Keep, at ``rows``, the pair with the smaller U, on a tie the smaller (i, j)."""
        if self.fresh:      # nothing held: every finite U is kept, inf leaves (-1, -1)
            self.fresh = False
            self.value[rows], self.pair[rows] = value, pair
            return
        held, held_pair = self.value[rows], self.pair[rows]
        smaller = (pair[:, 0] < held_pair[:, 0]) | \
            ((pair[:, 0] == held_pair[:, 0]) & (pair[:, 1] < held_pair[:, 1]))
        better = (value < held) | ((value == held) & np.isfinite(value) & smaller)
        self.value[rows[better]] = value[better]
        self.pair[rows[better]] = pair[better]


def _evaluations(points: np.ndarray, results: list, uncapped: bool
                 ) -> tuple[Evaluation, Optional[Evaluation]]:
    found = [Evaluation(points, result.value, result.pair) for result in results]
    return found[0], (found[1] if uncapped else None)


def gdop_left_out_bound(nearest_m: np.ndarray, left_out_m: np.ndarray) -> np.ndarray:
    """
    Return a lower bound on the gdop U of every pair with a sensor left out, -inf for none.

    U = d_a d_b / |sin| >= d_a d_b >= ``nearest_m`` x ``left_out_m`` (the nearest sensor's
    distance and the nearest left out's), less 1e-12 relative: the rounded U of a right
    angle may fall just below.  Where that is below 1e-150 m^2 U's squared distances can
    underflow (a sensor 1e-308 m from the point: the U of two pairs rounds to 0, a tie the
    bound cannot rule out), so there is no bound (-inf) and every pair must be tried.  The
    rule of :func:`evaluate_placement` and of ``Deployment.assign``.
    """
    with np.errstate(over='ignore'):
        bound = np.asarray(nearest_m, dtype=float) * left_out_m * (1.0 - 1e-12)
    return np.where(bound < 1e-150, -np.inf, bound)


class _PairRule:
    """The valid-pair test and U of :func:`evaluate_placement`, over a point × column block."""

    def __init__(self, instance: Instance) -> None:
        self.instance = instance
        # The angle test is models.angle_window_mask, as in pair_is_valid.  Without U*
        # (``uncapped``) the window is α*'s alone: for the range model U* is an angle window
        # too.
        self.min_angle = effective_min_angle(instance.model, instance.max_uncertainty,
                                             instance.min_angle_rad)
        self.limit = instance.max_uncertainty * (1.0 + LIMIT_TOLERANCE)
        self.d_limit = instance.max_distance_m * (1.0 + LIMIT_TOLERANCE)
        function = instance.model.function
        self.gdop = function is gdop_uncertainty
        self.builtin = self.gdop or function is range_uncertainty
        self.widest = function is range_uncertainty     # columns by direction, not distance

    def width(self, width: int, sensors: int) -> int:
        """Return the columns to try: ``width``, or all sensors where that costs as much."""
        # (The range model's first pass rarely settles a point: a pair with a sensor left out
        # can be as near to perpendicular.  Up to twice as many sensors, all pairs at once
        # cost less than a pass and the next.)
        return sensors if self.widest and sensors <= 2 * width else width

    def best(self, sensors: np.ndarray, chunk: np.ndarray, seen: np.ndarray, width: int,
             uncapped: bool = False) -> tuple[list, np.ndarray]:
        """
        Return ([(best U, its pair)], a lower bound on U of pairs left out) per point.

        The list holds the result under every threshold and, with ``uncapped``, a second
        one without U*.  Only pairs among the ``width`` nearest sensors each point sees (for
        the range model: see :func:`_widest_columns`) are tried, in sensor index order (so
        that the first of equal U is the smallest (i, j)); the bound is inf where no seen
        sensor was left out.

        """
        instance = self.instance
        count = len(chunk)
        # The x and y components apart (contiguous), the same arithmetic as on (.., 2) rows.
        sensor_x, sensor_y = sensors[:, 0].copy(), sensors[:, 1].copy()
        point_x, point_y = chunk[:, 0, None], chunk[:, 1, None]
        if width < len(sensors) and self.widest:
            nearest, bound = _widest_columns(sensor_x - point_x, sensor_y - point_y, seen, width)
        elif width < len(sensors):
            distance = sensor_x - point_x
            np.hypot(distance, sensor_y - point_y, out=distance)
            distance[~seen] = np.inf
            order = np.argpartition(distance, width, axis=1)
            nearest = np.sort(order[:, :width], axis=1)
            left_out = np.take_along_axis(distance, order[:, width:width + 1], axis=1)[:, 0]
            left = np.isfinite(left_out)  # a seen sensor was left out
            if self.gdop:
                bound = np.full(count, np.inf)
                bound[left] = gdop_left_out_bound(distance[left].min(axis=1), left_out[left])
            else:       # a user's U: no bound
                bound = np.where(left, -np.inf, np.inf)
        else:
            nearest = np.broadcast_to(np.arange(width), (count, width))
            bound = np.full(count, np.inf)
        local_i, local_j = np.triu_indices(width, k=1)
        vector_x, vector_y = sensor_x[nearest], sensor_y[nearest]
        vector_x -= point_x
        vector_y -= point_y
        length = np.hypot(vector_x, vector_y)
        usable = np.take_along_axis(seen, nearest, axis=1) & (length > 0.0) & \
            (length <= self.d_limit)
        a_x, a_y, b_x, b_y = (vector_x[:, local_i], vector_y[:, local_i], vector_x[:, local_j],
                              vector_y[:, local_j])
        # Products past 1e308 (sensors 1e154 m away) overflow: U is the intended inf, the pair
        # unusable, quietly (as in models).
        quiet = {'divide': 'ignore', 'over': 'ignore', 'invalid': 'ignore'}
        with np.errstate(**quiet):
            cross = a_x * b_y
            cross -= a_y * b_x
            np.abs(cross, out=cross)
            product = length[:, local_i]
            product *= length[:, local_j]
        valid = usable[:, local_i] & usable[:, local_j] & (cross > 0.0)
        if self.builtin:
            # The formulas of models.gdop_uncertainty / range_uncertainty to the last bit, so
            # that equal U tie here as in Deployment.assign.
            with np.errstate(**quiet):
                if self.gdop:
                    squared = vector_x ** 2 + vector_y ** 2
                    product_u = squared[:, local_i]
                    product_u *= squared[:, local_j]
                value = np.divide(product_u, cross, out=product_u) if self.gdop \
                    else product / cross
        else:
            value = instance.model(sensors[nearest[:, local_i]], sensors[nearest[:, local_j]],
                                   chunk[:, None, :])
        valid &= np.isfinite(value)
        with np.errstate(**quiet):
            dot = np.multiply(a_x, b_x, out=a_x)      # a and b are not needed beyond
            dot += np.multiply(a_y, b_y, out=a_y)
        masks = []
        # Without a U* (the constrained model's usual case) the two results are one.
        same = not math.isfinite(instance.max_uncertainty) and \
            self.min_angle == instance.min_angle_rad
        if uncapped and not same:
            masks.append(valid & angle_window_mask(cross, dot, product,
                                                   self.instance.min_angle_rad))
        valid &= angle_window_mask(cross, dot, product, self.min_angle)
        if math.isfinite(instance.max_uncertainty):
            valid &= value <= self.limit
        masks.insert(0, valid)
        index = np.arange(count)
        found = []
        for mask in masks:
            masked = np.where(mask, value, np.inf)
            best = np.argmin(masked, axis=1)
            chosen = masked[index, best]
            pair = np.column_stack([nearest[index, local_i[best]],
                                    nearest[index, local_j[best]]])
            found.append((chosen, np.where(np.isfinite(chosen)[:, None], pair, -1)))
        if uncapped and same:
            found.append(found[0])
        return found, bound


def _widest_columns(offset_x: np.ndarray, offset_y: np.ndarray, seen: np.ndarray,
                    width: int) -> tuple[np.ndarray, np.ndarray]:
    """
    Return the range model's (columns, bound) for points x sensors offsets [m].

    U = 1/|sin| depends on the rays' directions alone, so the nearest sensors say nothing
    about it: the columns are the ``width`` sensors (by index) whose best partner among the
    seen ones is nearest to perpendicular, and the bound is 1/|sin| of the best pair of a
    sensor left out, less 1e-12 in |sin| and relative (far beyond the rounding of the
    directions and of U), inf where no seen sensor was left out.

    """
    usable = seen & ((offset_x != 0.0) | (offset_y != 0.0))
    direction = np.mod(np.arctan2(offset_y, offset_x), np.pi)    # [0, π]
    sine = _widest_sines(direction, usable)
    order = np.argpartition(-sine, width, axis=1)
    columns = np.sort(order[:, :width], axis=1)
    left = np.take_along_axis(sine, order[:, width:width + 1], axis=1)[:, 0]
    bound = np.full(len(left), np.inf)
    out = np.isfinite(left)     # a seen sensor was left out
    bound[out] = (1.0 - 1e-12) / np.minimum(1.0, np.maximum(left[out], 0.0) + 1e-12)
    return columns, bound


def _widest_sines(direction: np.ndarray, usable: np.ndarray) -> np.ndarray:
    """
    Return, per point and sensor, max |sin| with another usable sensor (-inf: unusable).

    ``direction`` holds the rays' directions mod π [rad].  Every direction d sits on the
    line [0, 2π] twice (d, d + π), so the one nearest to d_k + π/2 mod π is the nearer of
    the two that enclose d_k + π/2 there (d_k below it and d_k + π above it are among
    them): one sort of each point's directions and queries, O(S log S) per point instead
    of the S^2 pairs.

    """
    count, sensors = direction.shape
    keys = np.where(usable, direction, np.inf)
    line = np.sort(np.concatenate([keys, keys + np.pi], axis=1), axis=1)
    order = np.argsort(np.concatenate([line, keys + 0.5 * np.pi], axis=1), axis=1,
                       kind='stable')
    # A query's place in ``line``: how many directions are sorted before it (equal ones too).
    before = np.cumsum(order < 2 * sensors, axis=1)
    row, position = np.nonzero(order >= 2 * sensors)
    sensor = order[row, position] - 2 * sensors
    keep = usable[row, sensor]
    row, sensor, above = row[keep], sensor[keep], before[row[keep], position[keep]]
    own = direction[row, sensor]
    sine = np.full((count, sensors), -np.inf)
    sine[row, sensor] = np.maximum(np.abs(np.sin(line[row, above] - own)),
                                   np.abs(np.sin(line[row, above - 1] - own)))
    return sine


def assign(instance: Instance, sensors: np.ndarray, point: np.ndarray,
           headings_rad: Optional[np.ndarray] = None
           ) -> tuple[Optional[tuple[int, int]], float]:
    """Return the best valid pair (i, j) at ``point`` and its U, or (None, inf)."""
    where = float_array(point, InvalidRequestError, 'point: expected [x, y] ({reason})')
    if where.shape != (2,) and where.shape != (1, 2):
        raise InvalidRequestError(f'point: expected [x, y], got shape {where.shape}')
    evaluation = evaluate_placement(instance, sensors, where.reshape(1, 2),
                                    headings_rad=headings_rad)
    i, j = evaluation.best_pair[0]
    if i < 0:
        return None, math.inf
    return (int(i), int(j)), float(evaluation.uncertainty[0])


@dataclass
class VerificationGrid:
    """
    The checker's verification grid and how fine it is.

    ``spacing_m`` is the grid's spacing, ``planning_spacing_m`` the planning grid's (for
    explicit targets the spacing :func:`verification_grid` derives from them) and
    ``factor`` the requested refinement; ``effective_factor`` falls below ``factor`` when
    the grid had to be coarsened to stay within its point limit.
    """

    points: np.ndarray = field(repr=False)
    spacing_m: float
    planning_spacing_m: float
    factor: int

    @property
    def effective_factor(self) -> float:
        """Return how many times finer than the planning grid the grid is."""
        return self.planning_spacing_m / self.spacing_m

    @property
    def coarsened(self) -> bool:
        """Return whether the point limit made the grid coarser than the requested factor."""
        return self.effective_factor < self.factor * (1.0 - 1e-9)


#: The verification grid of explicit targets covers the free space within this many times
#: max(planning spacing, the target's own nearest-neighbour distance) of each target (within
#: one median nearest distance, it had left out half of a room of uniformly random targets:
#: the gaps between them, where the worst case lies).
NEAR_TARGET_SPACINGS = 2.0


#: A target whose own nearest-neighbour distance r is at least 2 ** (SPARSE_LEVEL_OFFSET + 1)
#: times the planning spacing h is a sparse one: its neighbourhood is sampled at
#: h / factor x 2 ** k, k = floor(log2(r / h)) - SPARSE_LEVEL_OFFSET, still at least
#: 2 x factor times finer than its own spacing, so that a lone far target does not make the
#: point limit coarsen the grid of a dense cluster too (it had: 0.022 m where 0.005 m was
#: asked round 200 targets in a 0.2 m patch, beside 20 spread over a 10 m room).
SPARSE_LEVEL_OFFSET = 1


def verification_grid(instance: Instance, factor: int = 4,
                      max_points: int = 200_000) -> VerificationGrid:
    """
    Return a grid ``factor`` times finer than the planning grid, over the free space.

    With explicit targets the planning spacing h is the spacing at which they sample the
    free space of their bounding box grown by half their median nearest-neighbour distance
    d, sqrt(area / |W|) (a lattice of spacing s gives s, a line of targets along an axis
    their spacing; a diagonal line or scattered clusters fill little of their box: at most
    2d); the grid keeps only the cells within :data:`NEAR_TARGET_SPACINGS` x max(h, its
    own nearest-neighbour distance) of some target, enumerated round each target: the
    region between the targets and a margin round them (a sparse target among dense ones
    keeps the gaps round it), not parts of the workspace nobody asked about, and clusters
    far apart cost only their own neighbourhoods.  The neighbourhood of a sparse target
    (its own nearest-neighbour distance r at least 4h) is sampled at h / ``factor`` x 2^k,
    k = floor(log2(r / h)) - 1 (:data:`SPARSE_LEVEL_OFFSET`): at least 2 x ``factor`` times
    finer than its own spacing, so that it costs the point limit little.  The point count
    so estimated (the area kept at each spacing, at most the sum of those discs) is at most
    ``max_points``: when that makes the grid coarser than h / ``factor`` (``spacing_m``,
    the spacing round the dense targets) the result says so (``coarsened``), as it does
    when that spacing would be below 2^-50 of the extent of the region sampled (targets
    1e-12 m apart and one 10,000 km away), where the lattice's cell indices would no
    longer be exact.  A planning grid's refinement is likewise coarsened to
    :func:`~.workspace.finest_grid_spacing` where floats cannot lay it (a room 1e13 m from
    the origin: 2 m), instead of refusing a grid the caller never asked for.

    """
    integer_at_least(factor, 1, InvalidRequestError, 'the verification factor')
    integer_at_least(max_points, 1, InvalidRequestError, 'max_points')
    workspace = instance.workspace
    planning = instance.target_spacing_m
    if planning is not None:
        # Never finer than floats can lay at the workspace's coordinates: a planning grid
        # laid there need not be laid again factor times finer (coarsened, and so reported).
        spacing = max(planning / factor, math.sqrt(workspace.area_m2 / max_points),
                      finest_grid_spacing(workspace.free_space.bounds))
        points = workspace.sample_grid(spacing, instance.include_boundary_vertices,
                                       max_points=4 * max_points)
        return VerificationGrid(points, spacing, float(planning), int(factor))
    targets = unique_rows(instance.targets)
    if len(targets) == 0:       # an Instance built without targets (a deployment's)
        planning = math.sqrt(workspace.area_m2)
        return VerificationGrid(np.zeros((0, 2)), planning / factor, planning, int(factor))
    nearest = _nearest_distances(targets)
    if len(targets) < 2:
        planning = math.sqrt(workspace.area_m2 / max(1, len(targets)))
    else:
        # Half a spacing round the targets: a lattice of spacing s gives exactly s, a line of
        # them their spacing along it.
        median = _lower_median(nearest)
        low, high = targets.min(axis=0) - median / 2, targets.max(axis=0) + median / 2
        box = workspace.free_space.intersection(shapely.box(low[0], low[1], high[0], high[1]))
        planning = min(2.0 * median, math.sqrt(box.area / len(targets))) if box.area > 0.0 \
            else 2.0 * median
    # Each target's neighbourhood: a sparse target among dense ones keeps the gaps round it,
    # sampled at a spacing of its own scale (see SPARSE_LEVEL_OFFSET).
    own = np.where(np.isfinite(nearest), nearest, planning)
    scale = np.maximum(planning, own)
    reach = NEAR_TARGET_SPACINGS * scale
    with np.errstate(over='ignore'):   # (a ratio past 1e308: capped at 2^1000)
        level = np.maximum(0, np.floor(np.log2(scale / planning)) - SPARSE_LEVEL_OFFSET)
    level = np.minimum(level, 1000).astype(np.int64)
    low = (targets - reach[:, None]).min(axis=0)
    levels, kept_areas = [], []
    for k in np.unique(level).tolist():
        mine = level == k
        near_low = (targets[mine] - reach[mine, None]).min(axis=0)
        near_high = (targets[mine] + reach[mine, None]).max(axis=0)
        box = workspace.free_space.intersection(
            shapely.box(near_low[0], near_low[1], near_high[0], near_high[1]))
        levels.append((k, mine))
        kept_areas.append(min(box.area, float(np.sum(np.pi * reach[mine] ** 2))))
    fine = planning / factor
    needed = 0.0
    for (k, mine), area in zip(levels, kept_areas):
        unit = fine * 2.0 ** k
        if unit * unit >= sys.float_info.min:
            needed += area / unit ** 2
        else:   # a spacing whose square underflows (targets 1e-154 m apart): the discs' cells
            needed += float(np.sum(np.pi * (reach[mine] / unit) ** 2))
    spacing = fine * max(1.0, math.sqrt(needed / max_points))
    # The cells are numbered from one origin: at most 2^50 across, so that the indices (and
    # the points, origin + index x spacing) stay exact.
    finest = float(np.max((targets + reach[:, None]).max(axis=0) - low)) * 2.0 ** -50
    points = np.vstack([_lattice_near(targets[mine], reach[mine],
                                      max(spacing * 2.0 ** k, finest), low)
                        for k, mine in levels])
    spacing = max(spacing, finest)
    if len(levels) > 1:
        points = unique_rows(points)
    points = points[workspace.contains(points)]
    if instance.include_boundary_vertices:
        vertices = workspace.boundary_vertices()
        points = unique_rows(np.vstack([points, vertices[_within_reach(vertices, targets,
                                                                       reach)]]))
    return VerificationGrid(points, spacing, float(planning), int(factor))


def _lattice_near(targets: np.ndarray, reach: np.ndarray, spacing: float, origin: np.ndarray,
                  chunk_rows: int = 4_000_000) -> np.ndarray:
    """
    Return the cell centres of a lattice of ``spacing`` [m] within ``reach[i]`` of target i.

    Only the cells round each target are enumerated (vectorised, in chunks of targets), so
    clusters far apart cost their own neighbourhoods, not the box round all of them.
    """
    first = np.floor((targets - reach[:, None] - origin) / spacing).astype(np.int64)
    last = np.floor((targets + reach[:, None] - origin) / spacing).astype(np.int64)
    sides = last - first + 1
    cells = sides[:, 0] * sides[:, 1]
    limit = reach * (1.0 + 1e-9)
    # Squared bounds clear of the limit (where their squares neither underflow nor overflow).
    fast = (limit > 1e-140) & (limit < 1e140)
    inner = np.where(fast, (limit * (1.0 - 1e-9)) ** 2, -np.inf)
    outer = np.where(fast, (limit * (1.0 + 1e-9)) ** 2, np.inf)
    keys = []
    start = 0
    while start < len(targets):
        totals = np.cumsum(cells[start:])
        stop = start + max(1, int(np.searchsorted(totals, chunk_rows, 'right')))
        rows = np.arange(start, stop)
        # The columns and the rows of each target's box, then its cells row by row: a cell's
        # squared offset is its column's plus its row's, the same sum of the same terms as
        # from its own coordinates.
        span, height = sides[rows, 0], sides[rows, 1]
        column_ix, column_dx = _lattice_axis(rows, span, first[:, 0], targets[:, 0],
                                             origin[0], spacing)
        row_iy, row_dy = _lattice_axis(rows, height, first[:, 1], targets[:, 1], origin[1],
                                       spacing)
        row_owner = np.repeat(np.arange(len(rows)), height)
        width = span[row_owner]
        row_index = np.repeat(np.arange(len(row_owner)), width)
        column_index = np.arange(int(width.sum()), dtype=np.int64) - np.repeat(
            np.cumsum(width) - width - (np.cumsum(span) - span)[row_owner], width)
        squared = (column_dx * column_dx)[column_index] + (row_dy * row_dy)[row_index]
        owner = rows[row_owner]
        # The test is hypot <= limit; the squared distance settles every cell but those
        # within 1e-9 of the limit, far beyond its rounding (hypot costs 10x more).
        close = squared <= np.repeat(inner[owner], width)
        near = np.flatnonzero(~close & (squared <= np.repeat(outer[owner], width)))
        close[near] = np.hypot(column_dx[column_index[near]], row_dy[row_index[near]]) \
            <= limit[owner[row_index[near]]]
        ix, iy = column_ix[column_index[close]], row_iy[row_index[close]]
        keys.append(_unique_cells(ix, iy))
        start = stop
    if not keys:
        return np.zeros((0, 2))
    cell = keys[0] if len(keys) == 1 else _unique_cells(*np.concatenate(keys).T)
    return origin + (cell + 0.5) * spacing


def _lattice_axis(rows: np.ndarray, sides: np.ndarray, first: np.ndarray, target: np.ndarray,
                  origin: float, spacing: float) -> tuple[np.ndarray, np.ndarray]:
    """Return the cell indices along one axis of the boxes of ``rows`` and their offsets."""
    owner = np.repeat(rows, sides)
    index = first[owner] + np.arange(len(owner), dtype=np.int64) \
        - np.repeat(np.cumsum(sides) - sides, sides)
    return index, origin + (index + 0.5) * spacing - target[owner]


def _unique_cells(ix: np.ndarray, iy: np.ndarray) -> np.ndarray:
    """
    Return the distinct (ix, iy) >= 0 as (N, 2) int64, sorted by ix, then iy.

    Marked on a bitmap of their bounding box when it is small (at most 8 cells per given
    one), else sorted by one 62-bit key when they fit.
    """
    if len(ix):
        low_x, low_y = int(ix.min()), int(iy.min())
        rows, columns = int(ix.max()) - low_x + 1, int(iy.max()) - low_y + 1
        if rows * columns <= max(1 << 16, 8 * len(ix)):
            mark = np.zeros(rows * columns, dtype=bool)
            mark[(ix - low_x) * columns + (iy - low_y)] = True
            flat = np.flatnonzero(mark)
            return np.column_stack([flat // columns + low_x, flat % columns + low_y])
        if low_x + rows <= 2 ** 31 and low_y + columns <= 2 ** 31:
            key = np.sort(ix * (2 ** 31) + iy)   # np.unique's hashing took 8x the sort
            key = key[np.concatenate([[True], key[1:] != key[:-1]])]
            return np.column_stack([key // (2 ** 31), key % (2 ** 31)])
    return np.unique(np.column_stack([ix, iy]), axis=0).reshape(-1, 2)


#: Vertices x targets :func:`_within_reach` compares at a time (the whole (vertices, targets)
#: offsets at once had taken 720 MB for a 1,500-vertex round room and 20,000 targets).
_REACH_ELEMENTS = 1_000_000


def _within_reach(vertices: np.ndarray, targets: np.ndarray, reach: np.ndarray,
                  elements: int = _REACH_ELEMENTS) -> np.ndarray:
    """Return which vertices lie within ``reach[t]`` of some target t, in vertex blocks."""
    close = np.zeros(len(vertices), dtype=bool)
    limit = reach * (1.0 + 1e-9)
    block = max(1, elements // max(1, len(targets)))
    for start in range(0, len(vertices), block):
        part = vertices[start:start + block]
        distance = part[:, None, 0] - targets[None, :, 0]
        np.hypot(distance, part[:, None, 1] - targets[None, :, 1], out=distance)
        close[start:start + block] = (distance <= limit).any(axis=1)
    return close


def verification_points(instance: Instance, factor: int = 4,
                        max_points: int = 200_000) -> np.ndarray:
    """Return the points of :func:`verification_grid`."""
    return verification_grid(instance, factor, max_points).points


def _nearest_distances(points: np.ndarray) -> np.ndarray:
    """
    Return each of distinct points' distance to its nearest other one [m] (inf if alone).

    The distance is numpy's hypot: GEOS's underflows to 0 for points less than about 1e-162 m
    apart (it squares the offsets), and the nearest ones it finds then are every point at
    that 0, all of which it returns (a little above it, nearest within its rounding).

    """
    nearest = np.full(len(points), np.inf)
    if len(points) >= 2:
        geometries = shapely.points(points)
        pairs = shapely.STRtree(geometries).query_nearest(geometries, exclusive=True)
        offset = points[pairs[1]] - points[pairs[0]]
        np.minimum.at(nearest, pairs[0], np.hypot(offset[:, 0], offset[:, 1]))
    return nearest


def _lower_median(values: np.ndarray) -> float:
    """Return the lower median of a non-empty array (the middle one of an odd count)."""
    middle = (len(values) - 1) // 2
    return float(np.partition(values, middle)[middle])


def _median_nearest_distance(points: np.ndarray) -> Optional[float]:
    """Return the lower median of :func:`_nearest_distances`; None for fewer than 2 points."""
    return _lower_median(_nearest_distances(points)) if len(points) >= 2 else None


@dataclass
class PlacementCheck:
    """
    The independent checker's verdict on a placement.

    ``valid`` is true when every planning target has a valid pair.  The verification grid is
    finer than the planning grid; points between planning samples may be uncovered there, and
    that is reported, not hidden:

    - ``verification_uncovered``: fine points without a valid pair under the instance's
      thresholds, i.e. ``verification_no_pair + verification_above_threshold``;
    - ``verification_no_pair``: fine points where no pair is valid even without U*
      (visibility, D*, angle window, field of view);
    - ``verification_above_threshold``: fine points whose best pair exceeds U*;
    - ``verification_worst_uncertainty``: the worst best-pair U over the fine points that
      have a valid pair apart from U* (it exceeds U* when some point is above it; inf when
      no point has a pair);
    - ``verification_max_uncertainty``: the same over the points covered under U* only
      (never above U*);
    - ``verification_spacing_m`` / ``verification_planning_spacing_m``: the grid's spacing
      and the planning grid's it refines (None when the caller gave the points), and
      ``verification_coarsened``: the point limit, or the resolution of floats at the
      coordinates (see :func:`verification_grid`), made the grid coarser than requested.
    """

    valid: bool
    num_sensors: int
    uncovered_targets: np.ndarray = field(repr=False)
    max_uncertainty: float
    verification_points: int
    verification_uncovered: int
    verification_max_uncertainty: float
    min_angle_achieved_rad: float
    verification_no_pair: int = 0
    verification_above_threshold: int = 0
    verification_worst_uncertainty: float = math.inf
    verification_spacing_m: Optional[float] = None
    verification_planning_spacing_m: Optional[float] = None
    verification_coarsened: bool = False

    @property
    def message(self) -> str:
        """Return one line that summarises the verdict."""
        if self.valid:
            text = (f'{self.num_sensors} sensors cover every target; worst U = '
                    f'{self.max_uncertainty:.4g}')
        else:
            text = (f'{len(self.uncovered_targets)} targets have no valid pair '
                    f'(first indices: {self.uncovered_targets[:10].tolist()})')
        worst = (f'{self.verification_worst_uncertainty:.4g}'
                 if math.isfinite(self.verification_worst_uncertainty) else 'n/a')
        grid = ''
        if self.verification_spacing_m is not None:
            grid = f' ({self.verification_spacing_m:.4g} m'
            if self.verification_coarsened:
                factor = self.verification_planning_spacing_m / self.verification_spacing_m
                grid += (f', only {factor:.3g}x finer than the planning grid: capped by its '
                         f'point limit or by the float resolution of the coordinates')
            grid += ')'
        return (f'{text}; verification grid{grid}: {self.verification_uncovered} of '
                f'{self.verification_points} points uncovered ({self.verification_no_pair} '
                f'without a valid pair, {self.verification_above_threshold} above U*), worst '
                f'U where a pair exists = {worst}')


def _min_angle_of_pairs(instance: Instance, sensors: np.ndarray, evaluation: Evaluation) -> float:
    covered = evaluation.covered
    if not covered.any():
        return 0.0
    pairs = evaluation.best_pair[covered]
    to_a = sensors[pairs[:, 0]] - evaluation.points[covered]
    to_b = sensors[pairs[:, 1]] - evaluation.points[covered]
    cross = np.abs(to_a[:, 0] * to_b[:, 1] - to_a[:, 1] * to_b[:, 0])
    dot = np.einsum('ij,ij->i', to_a, to_b)
    angle = np.arctan2(cross, dot)
    return float(np.min(np.minimum(angle, np.pi - angle)))


def check_placement(instance: Instance, sensors: np.ndarray, verification_factor: int = 4,
                    fine_points: Optional[np.ndarray | VerificationGrid] = None,
                    headings_rad: Optional[np.ndarray] = None) -> PlacementCheck:
    """
    Check a placement on the planning targets and on a finer verification grid.

    ``fine_points`` overrides the verification grid (default: :func:`verification_grid`;
    a :class:`VerificationGrid` keeps its spacing in the report, plain points do not);
    ``headings_rad``: the sensors' headings for a directional instance (see
    :func:`evaluate_placement`; a directional instance needs them).  The fine grid is
    evaluated once, without U*: the worst U there is stated even where it exceeds U*.

    """
    sensors = _xy_rows(sensors, 'sensors')
    # A built-in U: the targets and the fine points in one pass (the result at each point
    # is exact, whatever the points beside it); a user's U, which may refuse a pair, as
    # before: the targets first.
    together = instance.model.function in (gdop_uncertainty, range_uncertainty)
    if together:    # the targets' evaluation's checks, which raise first
        _evaluate(instance, sensors, np.zeros((0, 2)), 4_000_000, 16, headings_rad, False)
    else:
        on_targets = evaluate_placement(instance, sensors, headings_rad=headings_rad)
    grid = verification_grid(instance, verification_factor) if fine_points is None \
        else fine_points
    points = grid.points if isinstance(grid, VerificationGrid) else grid
    if together:
        targets, points = instance.targets, _xy_rows(points, 'points')
        capped, loose = _evaluate(instance, sensors, np.concatenate([targets, points]),
                                  4_000_000, 16, headings_rad, True)
        count = len(targets)
        on_targets = Evaluation(targets, capped.uncertainty[:count], capped.best_pair[:count])
        fine = Evaluation(points, capped.uncertainty[count:], capped.best_pair[count:])
        loose = Evaluation(points, loose.uncertainty[count:], loose.best_pair[count:])
    else:
        fine, loose = _evaluate(instance, sensors, points, 4_000_000, 16, headings_rad, True)
    uncovered = np.flatnonzero(~on_targets.covered)
    fine_covered = fine.uncertainty[fine.covered]
    with_pair = loose.uncertainty[loose.covered]
    no_pair = int((~loose.covered).sum())
    spaced = isinstance(grid, VerificationGrid)
    return PlacementCheck(
        valid=len(uncovered) == 0, num_sensors=len(sensors), uncovered_targets=uncovered,
        max_uncertainty=on_targets.max_uncertainty,
        verification_points=len(fine.points),
        verification_uncovered=int((~fine.covered).sum()),
        verification_max_uncertainty=float(fine_covered.max()) if len(fine_covered) else math.inf,
        min_angle_achieved_rad=_min_angle_of_pairs(instance, sensors, on_targets),
        verification_no_pair=no_pair,
        verification_above_threshold=int((~fine.covered).sum()) - no_pair,
        verification_worst_uncertainty=float(with_pair.max()) if len(with_pair) else math.inf,
        verification_spacing_m=float(grid.spacing_m) if spaced else None,
        verification_planning_spacing_m=float(grid.planning_spacing_m) if spaced else None,
        verification_coarsened=bool(grid.coarsened) if spaced else False)
