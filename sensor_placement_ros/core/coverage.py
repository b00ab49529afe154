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
from typing import Any, Optional

import numpy as np

from .errors import InvalidRequestError
from .instance import Instance
from .models import effective_min_angle, gdop_uncertainty, pair_is_valid, range_uncertainty
from .values import float_array, xy_rows
from .visibility import visibility_matrix

__all__ = ['Coverage', 'build_coverage', 'Evaluation', 'evaluate_placement', 'assign',
           'PlacementCheck', 'check_placement', 'verification_points']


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
        """Return a bool array: is the pair (i, j) valid for target t (broadcast indices)."""
        target_index, candidate_i, candidate_j = np.broadcast_arrays(
            target_index, candidate_i, candidate_j)
        instance = self.instance
        valid, _ = pair_is_valid(instance.candidates[candidate_i],
                                 instance.candidates[candidate_j],
                                 instance.targets[target_index], instance.model,
                                 self.threshold, self.min_angle_rad, instance.max_distance_m)
        valid &= (self.visible[target_index, candidate_i]
                  & self.visible[target_index, candidate_j] & (candidate_i != candidate_j))
        if instance.directional:    # two headings at one location: no baseline
            valid &= np.any(instance.candidates[candidate_i]
                            != instance.candidates[candidate_j], axis=-1)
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

    def coverable_targets(self, probes: int = 8) -> np.ndarray:
        """
        Return a (T,) mask: targets that some pair of candidates can cover at all.

        Exact.  A vectorised first pass tests, for every target at once, the pairs among
        ``probes`` visible candidates spread evenly in direction and its ``probes`` nearest
        visible ones; that settles almost every coverable target.  Only the targets it
        leaves open are tested on all their visible pairs.

        """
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
            offset = (self.instance.candidates[None, :, :]
                      - self.instance.targets[rows][:, None, :])
            distance = np.where(visible[rows], np.hypot(offset[..., 0], offset[..., 1]),
                                np.inf)
            nearest = np.argsort(distance, axis=1, kind='stable')[:, :count]
            picks = np.concatenate([spread, nearest], axis=1)
            first, second = np.triu_indices(picks.shape[1], k=1)
            valid = self.pair_valid(rows[:, None], picks[:, first], picks[:, second])
            coverable[rows] = valid.any(axis=1)
        for target in np.flatnonzero((counts >= 2) & ~coverable):
            _, valid = self.target_pairs(int(target))
            coverable[target] = bool(valid.any())
        return coverable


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
    headings = np.asarray(headings_rad, dtype=float).reshape(-1)
    if len(headings) != count:
        raise InvalidRequestError(f'{len(headings)} headings for {count} sensors')
    return {'headings_rad': headings,
            'field_of_view_rad': np.full(count, instance.field_of_view_rad)}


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
    no pair with a farther sensor can do better (for the camera GDOP, U ≥ d_a·d_b ≥ the
    nearest distance times the nearest left-out one; for the range model U ≥ 1; a user model
    goes on to every sensor the point sees) or, for a point still without a valid pair, be
    valid at all under U*.  ``headings_rad`` (one per sensor, NaN = omnidirectional)
    restricts what each sees to the instance's field of view around it; a directional
    instance needs them (ignored for an omnidirectional one).

    """
    sensors = _xy_rows(sensors, 'sensors')
    if instance.directional and headings_rad is None:
        raise InvalidRequestError('a placement of directional cameras needs their headings')
    points = instance.targets if points is None else _xy_rows(points, 'points')
    if isinstance(max_sensors_per_point, bool) \
            or not isinstance(max_sensors_per_point, (int, np.integer)) \
            or max_sensors_per_point < 2:
        raise InvalidRequestError(f'max_sensors_per_point must be an integer >= 2, got '
                                  f'{max_sensors_per_point!r}')
    count = len(points)
    best_value = np.full(count, np.inf)
    best_pair = np.full((count, 2), -1, dtype=np.int64)
    if len(sensors) < 2 or count == 0:
        return Evaluation(points, best_value, best_pair)
    visible = visibility_matrix(instance.workspace, points, sensors,
                                max_range_m=instance.max_distance_m,
                                **_field_of_view(instance, headings_rad, len(sensors)))
    pairs = _PairRule(instance)
    seen_count = visible.sum(axis=1)
    pending = np.arange(count)
    # No point needs more columns than the most any point sees (then every seen sensor is
    # among them and the result is exact).
    width = min(len(sensors), int(max_sensors_per_point), max(2, int(seen_count.max())))
    while len(pending):
        step = max(1, chunk_elements // (width * (width - 1) * 2))
        bound = np.full(len(pending), np.inf)
        for start in range(0, len(pending), step):
            rows = pending[start:start + step]
            value, pair, bound[start:start + step] = pairs.best(
                sensors, points[rows], visible[rows], width)
            better = value < best_value[rows]
            best_value[rows[better]] = value[better]
            best_pair[rows[better]] = pair[better]
        # Points that see more sensors than were tried, and whose best could still be
        # beaten (or, uncovered, be covered) by a pair with a left-out sensor.
        open_ = (seen_count[pending] > width) & (best_value[pending] > bound) & \
            (bound <= pairs.limit)
        pending = pending[open_]
        if len(pending):
            width = min(2 * width, int(seen_count[pending].max()))
    return Evaluation(points, best_value, best_pair)


class _PairRule:
    """The valid-pair test and U of :func:`evaluate_placement`, over a point × column block."""

    def __init__(self, instance: Instance) -> None:
        self.instance = instance
        min_angle = effective_min_angle(instance.model, instance.max_uncertainty,
                                        instance.min_angle_rad)
        # The same 1e-9 rad angle tolerance as models.pair_is_valid, and at least the
        # relative 1e-12 of Coverage.pair_valid (near a right angle 1e-9 rad moves sin∠ by
        # less than the rounding of |cross| / (d_a d_b)).
        self.sin_min = min(math.sin(min_angle - 1e-9), math.sin(min_angle) * (1.0 - 1e-12)) \
            if min_angle > 1e-9 else 0.0
        self.limit = instance.max_uncertainty * (1.0 + 1e-12)
        self.d_limit = instance.max_distance_m * (1.0 + 1e-12)
        function = instance.model.function
        self.gdop = function is gdop_uncertainty
        self.builtin = self.gdop or function is range_uncertainty

    def best(self, sensors: np.ndarray, chunk: np.ndarray, seen: np.ndarray,
             width: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """
        Return (best U, its pair, a lower bound on U of pairs left out) per point of ``chunk``.

        Only pairs among the ``width`` nearest sensors each point sees are tried; the bound
        is inf where no seen sensor was left out.

        """
        instance = self.instance
        count = len(chunk)
        if width < len(sensors):
            offset = sensors[None, :, :] - chunk[:, None, :]
            distance = np.where(seen, np.hypot(offset[..., 0], offset[..., 1]), np.inf)
            order = np.argpartition(distance, width, axis=1)
            nearest = order[:, :width]
            left_out = np.take_along_axis(distance, order[:, width:width + 1], axis=1)[:, 0]
            left = np.isfinite(left_out)  # a seen sensor was left out
            if self.gdop:
                bound = np.full(count, np.inf)  # U = d_a d_b / sin ≥ d_a d_b
                bound[left] = distance[left].min(axis=1) * left_out[left]
            else:
                bound = np.where(left, 1.0 if self.builtin else -np.inf, np.inf)  # 1/sin ≥ 1
        else:
            nearest = np.broadcast_to(np.arange(width), (count, width))
            bound = np.full(count, np.inf)
        local_i, local_j = np.triu_indices(width, k=1)
        vectors = sensors[nearest] - chunk[:, None, :]
        length = np.hypot(vectors[..., 0], vectors[..., 1])
        usable = np.take_along_axis(seen, nearest, axis=1) & (length > 0.0) & \
            (length <= self.d_limit)
        a, b = vectors[:, local_i], vectors[:, local_j]
        cross = np.abs(a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0])
        product = length[:, local_i] * length[:, local_j]
        valid = usable[:, local_i] & usable[:, local_j] & (cross > 0.0)
        # sin∠ = |cross| / (d_a d_b); the window [α, π − α] is sin∠ ≥ sin α.
        valid &= cross >= self.sin_min * product
        if self.builtin:
            with np.errstate(divide='ignore', over='ignore', invalid='ignore'):
                value = product * product / cross if self.gdop else product / cross
        else:
            value = instance.model(sensors[nearest[:, local_i]], sensors[nearest[:, local_j]],
                                   chunk[:, None, :])
        valid &= np.isfinite(value)
        if math.isfinite(instance.max_uncertainty):
            valid &= value <= self.limit
        value = np.where(valid, value, np.inf)
        best = np.argmin(value, axis=1)
        index = np.arange(count)
        chosen = value[index, best]
        pair = np.sort(np.column_stack([nearest[index, local_i[best]],
                                        nearest[index, local_j[best]]]), axis=1)
        pair = np.where(np.isfinite(chosen)[:, None], pair, -1)
        return chosen, pair, bound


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


def verification_points(instance: Instance, factor: int = 4,
                        max_points: int = 200_000) -> np.ndarray:
    """
    Return a grid ``factor`` times finer than the planning grid, over the free space.

    With explicit targets the planning spacing is estimated as sqrt(area / |W|).

    """
    if isinstance(factor, bool) or not isinstance(factor, (int, np.integer)) or factor < 1:
        raise InvalidRequestError(f'the verification factor must be an integer >= 1, got '
                                  f'{factor!r}')
    spacing = instance.target_spacing_m
    if spacing is None:
        spacing = math.sqrt(instance.workspace.area_m2 / max(1, instance.num_targets))
    spacing = max(spacing / factor, math.sqrt(instance.workspace.area_m2 / max_points))
    return instance.workspace.sample_grid(spacing, instance.include_boundary_vertices,
                                          max_points=4 * max_points)


@dataclass
class PlacementCheck:
    """
    The independent checker's verdict on a placement.

    ``valid`` is true when every planning target has a valid pair.  The verification grid is
    finer than the planning grid; points between planning samples may be uncovered there, and
    that is reported, not hidden.
    """

    valid: bool
    num_sensors: int
    uncovered_targets: np.ndarray = field(repr=False)
    max_uncertainty: float
    verification_points: int
    verification_uncovered: int
    verification_max_uncertainty: float
    min_angle_achieved_rad: float

    @property
    def message(self) -> str:
        """Return one line that summarises the verdict."""
        if self.valid:
            text = (f'{self.num_sensors} sensors cover every target; worst U = '
                    f'{self.max_uncertainty:.4g}')
        else:
            text = (f'{len(self.uncovered_targets)} targets have no valid pair '
                    f'(first indices: {self.uncovered_targets[:10].tolist()})')
        return (f'{text}; verification grid: {self.verification_uncovered} of '
                f'{self.verification_points} points uncovered, worst covered U = '
                f'{self.verification_max_uncertainty:.4g}')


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
                    fine_points: Optional[np.ndarray] = None,
                    headings_rad: Optional[np.ndarray] = None) -> PlacementCheck:
    """
    Check a placement on the planning targets and on a finer verification grid.

    ``fine_points`` overrides the verification grid (default: :func:`verification_points`);
    ``headings_rad``: the sensors' headings for a directional instance (see
    :func:`evaluate_placement`; a directional instance needs them).

    """
    sensors = _xy_rows(sensors, 'sensors')
    on_targets = evaluate_placement(instance, sensors, headings_rad=headings_rad)
    uncovered = np.flatnonzero(~on_targets.covered)
    if fine_points is None:
        fine_points = verification_points(instance, verification_factor)
    fine = evaluate_placement(instance, sensors, fine_points, headings_rad=headings_rad)
    fine_covered = fine.uncertainty[fine.covered]
    return PlacementCheck(
        valid=len(uncovered) == 0, num_sensors=len(sensors), uncovered_targets=uncovered,
        max_uncertainty=on_targets.max_uncertainty,
        verification_points=len(fine_points),
        verification_uncovered=int((~fine.covered).sum()),
        verification_max_uncertainty=float(fine_covered.max()) if len(fine_covered) else math.inf,
        min_angle_achieved_rad=_min_angle_of_pairs(instance, sensors, on_targets))
