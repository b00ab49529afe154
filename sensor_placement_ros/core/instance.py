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
A placement instance and its file format.

An :class:`Instance` holds exactly what a ``ComputePlacement`` request holds: the workspace,
the targets W and candidates S (explicit, or generated from grid spacings), the model and its
thresholds.  Instance files are JSON or YAML with these keys (SI units, angles in radians)::

    name: office_floor            # optional, free text
    boundary: [[x, y], ...]       # outer polygon [m], at least 3 vertices
    obstacles: [[[x, y], ...], ...]   # occluding polygons [m], optional; with the boundary
                                  # at most SizeLimits.max_vertices (2,000) vertices
    targets: [[x, y], ...]        # optional; overrides the target grid
    candidates: [[x, y], ...]     # optional; overrides the candidate grid
    target_spacing: 0.5           # [m] grid of targets in free space
    candidate_spacing: 1.0        # [m] grid of candidates in free space
    include_boundary_vertices: true   # add the boundary's corners to the generated targets
                                  # and candidates (default true)
    model: gdop                   # gdop | range | constrained (default gdop, also for null;
                                  # a request to the node without one takes the node's
                                  # model set-up)
    max_uncertainty: 4.0          # U*: [m^2] for gdop, [-] >= 1 for range; 0 = none (constrained)
    min_angle: 0.785398           # alpha* [rad], 0 = no angle constraint
    max_distance: 0.4             # D* [m], 0 = unlimited
    field_of_view: 1.5708         # cameras' horizontal field of view [rad]; 0 or 2*pi =
                                  # omnidirectional (default)
    num_headings: 8               # headings tried per candidate location when the field of
                                  # view is below 2*pi; 0 = auto (default)
    candidate_headings: [h, ...]  # optional: one fixed heading [rad] per explicit candidate
                                  # (cameras already mounted, or mounts with one orientation)

Generated targets lie on a grid of ``target_spacing`` in the free space, plus the boundary's
corners (with ``include_boundary_vertices``, the default), because users expect room corners
to be covered.  Generated candidates lie on a grid of ``candidate_spacing`` in the free
space, plus, with the same key, the boundary's corners (cameras are often mounted in
corners); ``include_boundary_vertices: false`` leaves the corners out of both grids.

Directional cameras: with a ``field_of_view`` below 2π, every candidate location becomes
``num_headings`` candidates, one per heading 2πk/K (k = 0..K−1, radians from the x axis,
counter-clockwise), and a candidate sees a target only within ±field_of_view/2 of its
heading.  The default K (:func:`default_num_headings`) is ⌈4π / field_of_view⌉, so that
neighbouring headings overlap by half a field of view (8 for 90°).  ``Instance.candidates``
then holds each location K times in a row, ``candidate_headings_rad`` the headings; two
cameras at one location never form a valid pair (no baseline).  With
``candidate_headings`` (explicit candidates only, one heading each) every candidate keeps
its own heading instead (``fixed_headings``; ``num_headings`` is then 1): a location may
then be listed again with another heading, not with the same one.
"""

from dataclasses import dataclass, field, replace
import json
import math
from pathlib import Path
from typing import Any, Dict, Mapping, Optional, Sequence

import numpy as np
import yaml

from .errors import InvalidRequestError, TooLargeError
from .files import FileTooLargeError, NotRegularFileError, read_regular_file, unique_json_object
from .models import get_model, MODELS, UncertaintyModel
from .values import real_number, shown, xy_rows
from .workspace import estimate_grid_size, Workspace

__all__ = ['Instance', 'make_instance', 'instance_from_dict', 'check_instance_format',
           'read_threshold',
           'instance_to_dict', 'default_num_headings', 'MAX_NUM_HEADINGS',
           'load_instance', 'read_document', 'save_instance',
           'model_settings_problem', 'DEFAULT_LIMITS', 'SizeLimits', 'MAX_FILE_BYTES',
           'MAX_FILE_VALUES']


@dataclass(frozen=True)
class SizeLimits:
    """Upper limits on instance size; larger requests are refused with TooLargeError."""

    max_targets: int = 20_000
    max_candidates: int = 5_000
    max_pairs: int = 40_000_000   # targets x candidates
    max_vertices: int = 2_000     # of the boundary and the obstacles, in all


DEFAULT_LIMITS = SizeLimits()

#: Most headings per candidate location a directional instance may ask for.
MAX_NUM_HEADINGS = 360
#: A full turn [rad]: the field of view of an omnidirectional camera.
FULL_TURN_RAD = 2.0 * math.pi
#: Narrowest field of view [rad] (2 deg): MAX_NUM_HEADINGS headings still overlap by half.
MIN_FIELD_OF_VIEW_RAD = 2.0 * FULL_TURN_RAD / MAX_NUM_HEADINGS
#: Two fixed headings at one candidate location closer than this [rad] are one camera.
HEADING_TOLERANCE_RAD = 1e-9


def default_num_headings(field_of_view_rad: float) -> int:
    """Return ⌈4π / field_of_view⌉ (headings overlapping by half a field of view), 1 for 2π."""
    if field_of_view_rad >= FULL_TURN_RAD:
        return 1
    # (1e-6: a value typed short of pi/2, such as 1.5707963, still gives 8)
    count = 2.0 * FULL_TURN_RAD / max(field_of_view_rad, MIN_FIELD_OF_VIEW_RAD)
    return min(MAX_NUM_HEADINGS, int(math.ceil(count - 1e-6)))


@dataclass(frozen=True)
class Instance:
    """
    Targets, candidates, model and thresholds of one placement problem.

    ``max_uncertainty`` is U* (inf = none), ``min_angle_rad`` is α* (0 = none) and
    ``max_distance_m`` is D* (inf = unlimited).
    """

    workspace: Workspace
    targets: np.ndarray = field(repr=False)
    candidates: np.ndarray = field(repr=False)
    model: UncertaintyModel
    max_uncertainty: float = math.inf
    min_angle_rad: float = 0.0
    max_distance_m: float = math.inf
    target_spacing_m: Optional[float] = None
    candidate_spacing_m: Optional[float] = None
    include_boundary_vertices: bool = True
    name: str = ''
    explicit_targets: bool = False
    explicit_candidates: bool = False
    field_of_view_rad: float = FULL_TURN_RAD
    candidate_headings_rad: Optional[np.ndarray] = field(default=None, repr=False)
    num_headings: int = 1
    fixed_headings: bool = False

    @property
    def directional(self) -> bool:
        """Return True when the cameras have a field of view below 2π (headings matter)."""
        return self.candidate_headings_rad is not None

    @property
    def candidate_locations(self) -> np.ndarray:
        """
        Return the candidate locations (each ``num_headings`` times in candidates).

        With ``fixed_headings`` these are the candidates as given, one per heading.
        """
        return self.candidates[::self.num_headings] if self.directional else self.candidates

    @property
    def coverage_hint(self) -> str:
        """Return what a user can change when targets have no valid pair of candidates."""
        hint = 'add candidates near them or relax min_angle / max_distance / max_uncertainty'
        if self.fixed_headings:
            return hint + ', or give the cameras other candidate_headings'
        if self.directional:
            return hint + ', or widen field_of_view or try more num_headings'
        return hint

    def headings_of(self, candidate_indices: Any) -> Optional[np.ndarray]:
        """Return the headings [rad] of these candidates, None for omnidirectional ones."""
        if not self.directional:
            return None
        return self.candidate_headings_rad[np.asarray(candidate_indices, dtype=np.int64)]

    @property
    def num_targets(self) -> int:
        """Return the number of targets |W|."""
        return len(self.targets)

    @property
    def num_candidates(self) -> int:
        """Return the number of candidates |S| (locations × headings; see candidate_locations)."""
        return len(self.candidates)

    def with_points(self, targets: Optional[np.ndarray] = None,
                    candidates: Optional[np.ndarray] = None) -> 'Instance':
        """
        Return a copy with other targets and/or candidates.

        For a directional instance ``candidates`` are locations: each is tried at the
        instance's ``num_headings`` headings, as :func:`make_instance` does.  An instance of
        ``fixed_headings`` takes no new candidates here (their headings would be unknown).
        """
        if candidates is not None and self.fixed_headings:
            raise InvalidRequestError('an instance of fixed candidate headings needs a heading '
                                      'for each new candidate; build it with make_instance')
        if candidates is not None and self.directional:
            locations = _points(candidates, 'candidates')
            turn = self.candidate_headings_rad[:self.num_headings]
            return replace(self, targets=self.targets if targets is None
                           else _points(targets, 'targets'),
                           candidates=np.repeat(locations, self.num_headings, axis=0),
                           candidate_headings_rad=np.tile(turn, len(locations)))
        return replace(self,
                       targets=self.targets if targets is None else _points(targets, 'targets'),
                       candidates=self.candidates if candidates is None
                       else _points(candidates, 'candidates'))


def _points(points: Any, what: str) -> np.ndarray:
    return xy_rows(points, InvalidRequestError, what)


def read_threshold(value: Any, what: str, zero_means_none: bool) -> float:
    """
    Return a threshold (U*, D*) as make_instance reads it: None (and, if so asked, 0) is inf.

    Anything else must be a real number >= 0 (no booleans); InvalidRequestError naming
    ``what`` otherwise.
    """
    if value is None:
        return math.inf
    number = real_number(value, InvalidRequestError,
                         f'{what} must be a number, got {shown(value)}')
    if math.isnan(number) or number < 0.0:
        raise InvalidRequestError(f'{what} must be a non-negative number, got {shown(value)}')
    if number == 0.0 and zero_means_none:
        return math.inf
    return number


def _spacing(value: Any, what: str) -> float:
    """Return a grid spacing [m]: a positive finite number, else InvalidRequestError."""
    number = real_number(value, InvalidRequestError, f'{what} must be a number, got '
                         f'{shown(value)}')
    if not (math.isfinite(number) and number > 0.0):
        raise InvalidRequestError(f'{what} must be a positive number of metres, got '
                                  f'{shown(value)}')
    return number


def model_settings_problem(model: UncertaintyModel, max_uncertainty: float,
                           min_angle_rad: float, max_distance_m: float) -> Optional[str]:
    """
    Return why these thresholds leave ``model`` unusable, None when they do not.

    ``max_uncertainty`` and ``max_distance_m`` are inf for none, ``min_angle_rad`` 0.  The
    one rule :func:`make_instance` and the node's parameter checks share.
    """
    if model.uses_threshold and not math.isfinite(max_uncertainty):
        return f'model {model.name!r} needs a positive finite max_uncertainty (U*)'
    if model.angle_only and max_uncertainty < 1.0:
        return (f'max_uncertainty must be at least 1 for the {model.name} model '
                f'(U = 1/|sin angle| >= 1; 1 allows right angles only), got '
                f'{max_uncertainty:g}')
    if model.name == 'constrained' and min_angle_rad == 0.0 and \
            not math.isfinite(max_distance_m) and not math.isfinite(max_uncertainty):
        return ('the constrained model needs at least one of min_angle, max_distance or '
                'max_uncertainty')
    return None


def make_instance(boundary: Sequence[Sequence[float]],
                  obstacles: Sequence[Sequence[Sequence[float]]] = (),
                  targets: Optional[Sequence[Sequence[float]]] = None,
                  candidates: Optional[Sequence[Sequence[float]]] = None,
                  target_spacing_m: Optional[float] = None,
                  candidate_spacing_m: Optional[float] = None,
                  model: str | UncertaintyModel = 'gdop',
                  max_uncertainty: Optional[float] = None,
                  min_angle_rad: float = 0.0,
                  max_distance_m: Optional[float] = None,
                  include_boundary_vertices: bool = True,
                  name: str = '',
                  limits: SizeLimits = DEFAULT_LIMITS,
                  field_of_view_rad: Optional[float] = None,
                  num_headings: Optional[int] = None,
                  candidate_headings_rad: Optional[Sequence[float]] = None) -> Instance:
    """
    Validate everything and build an :class:`Instance`.

    Empty or missing ``targets`` / ``candidates`` are generated on grids of the spacings.
    ``max_uncertainty`` 0 or None means no U* (allowed only for the constrained model);
    ``max_distance_m`` 0 or None means unlimited.  ``field_of_view_rad`` 0, None or 2π means
    omnidirectional cameras; below 2π each candidate location is tried at ``num_headings``
    headings (0 or None: :func:`default_num_headings`).  ``candidate_headings_rad`` (None or
    empty: none) instead fixes one heading per explicit candidate (``fixed_headings``).
    Size is checked against ``limits`` before any grid is allocated, the vertices of the
    boundary and obstacles before any polygon is built (TooLargeError); the candidates
    counted are the location × heading ones.

    """
    workspace = Workspace.from_coordinates(boundary, obstacles,
                                           max_vertices=limits.max_vertices)
    return _instance_in(workspace, targets, candidates, target_spacing_m, candidate_spacing_m,
                        model, max_uncertainty, min_angle_rad, max_distance_m,
                        include_boundary_vertices, name, limits, field_of_view_rad,
                        num_headings, candidate_headings_rad)


def _instance_in(workspace: Workspace, targets: Optional[Sequence[Sequence[float]]],
                 candidates: Optional[Sequence[Sequence[float]]],
                 target_spacing_m: Optional[float], candidate_spacing_m: Optional[float],
                 model: str | UncertaintyModel, max_uncertainty: Optional[float],
                 min_angle_rad: float, max_distance_m: Optional[float],
                 include_boundary_vertices: bool, name: str, limits: SizeLimits,
                 field_of_view_rad: Optional[float], num_headings: Optional[int],
                 candidate_headings_rad: Optional[Sequence[float]]) -> Instance:
    """Return :func:`make_instance`'s instance in a workspace already built and validated."""
    uncertainty_model = model if isinstance(model, UncertaintyModel) else get_model(model)
    if uncertainty_model.name in MODELS and uncertainty_model != MODELS[uncertainty_model.name]:
        # UncertaintyModel('gdop', f) built by hand, past make_model's refusal: planners
        # that go by the name (constant_factor, files, deployments) would take it as gdop.
        raise InvalidRequestError(
            f'a custom uncertainty model may not be called {uncertainty_model.name!r}, the '
            f'name of a built-in model (use models.make_model with another name)')
    u_star = read_threshold(max_uncertainty, 'max_uncertainty', zero_means_none=True)
    alpha = real_number(min_angle_rad, InvalidRequestError,
                        f'min_angle must be a number, got {shown(min_angle_rad)}')
    if not (0.0 <= alpha < 0.5 * math.pi):
        raise InvalidRequestError(
            f'min_angle must be in [0, pi/2) rad so that [min_angle, pi - min_angle] is a '
            f'non-empty window, got {shown(min_angle_rad)}')
    d_star = read_threshold(max_distance_m, 'max_distance', zero_means_none=True)
    problem = model_settings_problem(uncertainty_model, u_star, alpha, d_star)
    if problem is not None:
        raise InvalidRequestError(problem)

    def generated(spacing: Optional[float], what: str, limit: int,
                  headings: int = 1) -> np.ndarray:
        if spacing is None:
            raise InvalidRequestError(
                f'{what}_spacing must be a positive number of metres when no {what}s are '
                f'given, got {shown(spacing)}')
        number = _spacing(spacing, f'{what}_spacing')
        estimate = estimate_grid_size(workspace.area_m2, number)
        if estimate > 4 * limit + 100:
            allowed = f'{limit} {what}s' if headings == 1 else \
                f'{limit} {what} locations ({limit * headings} {what}s at {headings} headings)'
            raise TooLargeError(
                f'a {what} grid of {number:g} m over {workspace.area_m2:g} m^2 has about '
                f'{estimate:.3g} points, more than the limit of {allowed}')
        try:
            return workspace.sample_grid(number, include_boundary_vertices,
                                         max_points=16 * limit + 1000)
        except InvalidRequestError as error:    # too fine for floats at these coordinates
            raise InvalidRequestError(f'{what}_spacing: {error}') from None

    field_of_view, headings_per_location = _directions(field_of_view_rad, num_headings)

    for spacing, what in ((target_spacing_m, 'target'), (candidate_spacing_m, 'candidate')):
        if spacing is not None:
            _spacing(spacing, f'{what}_spacing')
    explicit_targets = targets is not None and np.size(_points(targets, 'targets')) > 0
    explicit_candidates = candidates is not None and \
        np.size(_points(candidates, 'candidates')) > 0
    fixed = _fixed_headings(candidate_headings_rad, field_of_view, num_headings,
                            len(_points(candidates, 'candidates')) if explicit_candidates
                            else None)
    if fixed is not None:
        headings_per_location = 1
    if explicit_targets:
        target_points = _points(targets, 'targets')
    else:
        target_points = generated(target_spacing_m, 'target', limits.max_targets)
    if explicit_candidates:
        candidate_points = _points(candidates, 'candidates')
    else:
        candidate_points = generated(candidate_spacing_m, 'candidate',
                                     max(2, limits.max_candidates // headings_per_location),
                                     headings_per_location)
    for points, what in ((target_points, 'targets'), (candidate_points, 'candidates')):
        outside = np.flatnonzero(~workspace.contains(points))
        if len(outside):
            first = points[outside[0]]
            raise InvalidRequestError(
                f'{len(outside)} {what} lie outside the free space, the first at '
                f'({first[0]:g}, {first[1]:g}) (index {outside[0]})')
    if len(target_points) == 0:
        raise InvalidRequestError('no targets: the target grid is empty; use a finer spacing')
    if len(candidate_points) < 2:
        raise InvalidRequestError('at least 2 candidate locations are needed to triangulate')
    check_size(len(target_points), len(candidate_points) * headings_per_location, limits,
               headings_per_location)
    if fixed is not None:
        _refuse_repeated(candidate_points, 'candidates', fixed)
    headings = fixed
    if fixed is None and field_of_view < FULL_TURN_RAD:
        turn = FULL_TURN_RAD * np.arange(headings_per_location) / headings_per_location
        headings = np.tile(turn, len(candidate_points))
        candidate_points = np.repeat(candidate_points, headings_per_location, axis=0)
    return Instance(workspace=workspace, targets=target_points, candidates=candidate_points,
                    model=uncertainty_model, max_uncertainty=u_star, min_angle_rad=alpha,
                    max_distance_m=d_star,
                    target_spacing_m=None if explicit_targets else float(target_spacing_m),
                    candidate_spacing_m=None if explicit_candidates
                    else float(candidate_spacing_m),
                    include_boundary_vertices=bool(include_boundary_vertices), name=str(name),
                    explicit_targets=explicit_targets,
                    explicit_candidates=explicit_candidates,
                    field_of_view_rad=field_of_view, candidate_headings_rad=headings,
                    num_headings=headings_per_location, fixed_headings=fixed is not None)


def _fixed_headings(values: Any, field_of_view_rad: float, num_headings: Optional[int],
                    num_explicit_candidates: Optional[int]) -> Optional[np.ndarray]:
    """
    Return fixed candidate headings [rad] in [0, 2π), or None when none are given.

    They need explicit candidates (one heading each, ``num_explicit_candidates``), cameras
    with a field of view below 2π, and no ``num_headings`` above 1.  Call after
    :func:`_directions` has checked the field of view and ``num_headings``.  The count is
    checked before the values, so a huge list is refused at once.
    """
    if values is None:
        return None
    if not (isinstance(values, (list, tuple)) or
            (isinstance(values, np.ndarray) and values.ndim == 1)):
        raise InvalidRequestError(
            f'candidate_headings must be a list of numbers [rad], got {shown(values)}')
    if len(values) == 0:
        return None
    if field_of_view_rad >= FULL_TURN_RAD:
        raise InvalidRequestError(
            'candidate_headings need a field_of_view below 2*pi (omnidirectional cameras '
            'have no heading)')
    if num_headings is not None and int(num_headings) > 1:
        raise InvalidRequestError(
            f'candidate_headings fix one heading per candidate; num_headings must then be 0 '
            f'or 1, got {shown(num_headings)}')
    if num_explicit_candidates is None:
        raise InvalidRequestError(
            'candidate_headings need explicit candidates, one heading for each (a generated '
            'candidate grid is tried at num_headings headings instead)')
    if len(values) != num_explicit_candidates:
        raise InvalidRequestError(
            f'candidate_headings has {len(values)} headings for {num_explicit_candidates} '
            f'candidates; give one heading [rad] per candidate')
    headings = np.mod(_heading_values(values), FULL_TURN_RAD)
    headings[headings >= FULL_TURN_RAD] = 0.0     # (a tiny negative value rounds to 2 pi)
    return headings


def _heading_values(values: Sequence[Any]) -> np.ndarray:
    """Return a list or 1-D array of finite real numbers [rad] as an array, else refuse it."""
    if isinstance(values, np.ndarray) and values.dtype.kind in 'fiu' and \
            np.isfinite(values).all():
        return values.astype(float)     # (a message's float64[]: checked at once)
    headings = np.empty(len(values))
    for k, value in enumerate(values):
        number = real_number(value, InvalidRequestError,
                             f'candidate_headings[{k}] must be a number [rad], got '
                             f'{shown(value)}')
        if not math.isfinite(number):
            raise InvalidRequestError(
                f'candidate_headings[{k}] must be a finite number [rad], got {shown(value)}')
        headings[k] = number
    return headings


def _directions(field_of_view_rad: Optional[float],
                num_headings: Optional[int]) -> tuple:
    """Return (field of view [rad], headings per candidate location) from user values."""
    if field_of_view_rad is None:
        field_of_view = FULL_TURN_RAD
    else:
        field_of_view = real_number(field_of_view_rad, InvalidRequestError,
                                    f'field_of_view must be a number, got '
                                    f'{shown(field_of_view_rad)}')
        if not 0.0 <= field_of_view <= FULL_TURN_RAD * (1.0 + 1e-12):
            raise InvalidRequestError(
                f'field_of_view must be in (0, 2*pi] rad (0 = omnidirectional), got '
                f'{shown(field_of_view_rad)}')
        if 0.0 < field_of_view < MIN_FIELD_OF_VIEW_RAD:
            raise InvalidRequestError(
                f'field_of_view must be at least {MIN_FIELD_OF_VIEW_RAD:.4g} rad (2 deg), got '
                f'{shown(field_of_view_rad)}')
        if field_of_view == 0.0 or field_of_view >= FULL_TURN_RAD:
            field_of_view = FULL_TURN_RAD
    count = 0
    if num_headings is not None:
        message = f'num_headings must be a whole number, got {shown(num_headings)}'
        number = real_number(num_headings, InvalidRequestError, message)   # (no booleans)
        if not number.is_integer():
            raise InvalidRequestError(message)
        count = int(number)
        if not 0 <= count <= MAX_NUM_HEADINGS:
            raise InvalidRequestError(f'num_headings must be in 0..{MAX_NUM_HEADINGS} (0 = '
                                      f'auto), got {shown(num_headings)}')
    if field_of_view >= FULL_TURN_RAD:
        if count > 1:
            raise InvalidRequestError(
                f'num_headings {count} needs a field_of_view below 2*pi (omnidirectional '
                f'cameras have no heading)')
        return FULL_TURN_RAD, 1
    return field_of_view, count or default_num_headings(field_of_view)


def _refuse_repeated(points: np.ndarray, what: str,
                     headings: Optional[np.ndarray] = None) -> None:
    """
    Raise InvalidRequestError naming the first two equal points of ``points``.

    With ``headings`` (fixed candidate headings, in [0, 2π)) a point may repeat at another
    heading; two headings at one point closer than HEADING_TOLERANCE_RAD (around the
    circle) are the same camera.
    """
    turn = np.zeros(len(points)) if headings is None else headings
    order = np.lexsort((turn, points[:, 1], points[:, 0]))
    same_point = np.all(points[order[1:]] == points[order[:-1]], axis=1)
    same = same_point & (np.diff(turn[order]) < HEADING_TOLERANCE_RAD)
    pairs = [(int(order[k]), int(order[k + 1])) for k in np.flatnonzero(same)]
    # Around the circle: the first and the last heading of one point.
    first_of = np.flatnonzero(np.concatenate([[True], ~same_point]))
    last_of = np.concatenate([first_of[1:], [len(order)]]) - 1
    around = turn[order[first_of]] + FULL_TURN_RAD - turn[order[last_of]]
    pairs += [(int(order[first_of[k]]), int(order[last_of[k]]))
              for k in np.flatnonzero((last_of > first_of) & (around < HEADING_TOLERANCE_RAD))]
    if not pairs:
        return
    first, second = sorted(min(pairs, key=min))
    x, y = points[first]
    if headings is not None:
        raise InvalidRequestError(
            f'{what} {first} and {second} are the same camera ({x:g}, {y:g}) at heading '
            f'{headings[first]:g} rad; list each location and heading once')
    raise InvalidRequestError(f'{what} {first} and {second} are the same point '
                              f'({x:g}, {y:g}); list each location once')


def check_size(num_targets: int, num_candidates: int, limits: SizeLimits,
               headings_per_location: int = 1) -> None:
    """
    Raise TooLargeError with the computed size and the limit when an instance is too big.

    ``num_candidates`` counts every (location, heading) of a directional instance; with
    ``headings_per_location`` > 1 the message says how many locations and headings made it.
    """
    if num_targets > limits.max_targets:
        raise TooLargeError(f'{num_targets} targets exceed the limit of {limits.max_targets}')
    if num_candidates > limits.max_candidates:
        made_of = f' ({num_candidates // headings_per_location} locations x ' \
            f'{headings_per_location} headings)' if headings_per_location > 1 else ''
        raise TooLargeError(
            f'{num_candidates} candidates{made_of} exceed the limit of {limits.max_candidates}')
    if num_targets * num_candidates > limits.max_pairs:
        raise TooLargeError(
            f'{num_targets} targets x {num_candidates} candidates = '
            f'{num_targets * num_candidates} pairs exceed the limit of {limits.max_pairs}')


_KEYS = {'name', 'boundary', 'obstacles', 'targets', 'candidates', 'target_spacing',
         'candidate_spacing', 'include_boundary_vertices', 'model', 'max_uncertainty',
         'min_angle', 'max_distance', 'field_of_view', 'num_headings', 'candidate_headings'}


_NUMBER_KEYS = ('target_spacing', 'candidate_spacing', 'max_uncertainty', 'min_angle',
                'max_distance')


def check_instance_format(data: Any, limits: Optional[SizeLimits] = None) -> None:
    """
    Check an instance mapping's format without building it; InvalidRequestError if bad.

    The documented keys only, a string name (or null), a valid boundary and obstacles (see
    :meth:`Workspace.from_coordinates`; with ``limits``, of at most ``limits.max_vertices``
    vertices, else TooLargeError; without, the limits are the receiver's, such as a
    node's), [x, y] point lists, finite numbers (no booleans)
    > 0 for the spacings and >= 0 for the thresholds, a true/false
    include_boundary_vertices, explicit candidates listed once each (with
    candidate_headings: each location and heading once), and candidate_headings that fit
    them.  What depends on the model set-up (a threshold the model needs) is left to
    :func:`make_instance`, so a client can check a file whose model the node fills in.
    """
    _checked_format(data, limits)


def _checked_format(data: Any, limits: Optional[SizeLimits]) -> Workspace:
    """Check as :func:`check_instance_format` does; return the workspace built on the way."""
    if not isinstance(data, Mapping):
        raise InvalidRequestError('an instance must be a mapping of the documented keys')
    not_names = [key for key in data if not isinstance(key, str)]
    if not_names:
        raise InvalidRequestError(f'instance keys must be names, got {not_names[0]!r}')
    unknown = sorted(set(data) - _KEYS)
    if unknown:
        raise InvalidRequestError(f'unknown instance keys: {", ".join(unknown)}')
    if data.get('name') is not None and not isinstance(data['name'], str):
        raise InvalidRequestError(f'name must be a string, got {shown(data["name"])}')
    if 'boundary' not in data:
        raise InvalidRequestError('an instance needs a boundary: [[x, y], ...]')
    workspace = Workspace.from_coordinates(
        data['boundary'], _given(data, 'obstacles', ()),
        max_vertices=None if limits is None else limits.max_vertices)
    for key in ('targets', 'candidates'):
        if data.get(key) is not None:
            _points(data[key], key)
    for key in _NUMBER_KEYS:
        if key.endswith('_spacing'):
            if data.get(key) is not None:
                _spacing(data[key], key)
        elif math.isinf(read_threshold(data.get(key), key, zero_means_none=False)) and \
                data.get(key) is not None:
            # 1e400 is read as inf, which would mean no limit at all.
            raise InvalidRequestError(f'{key} must be finite (0 or null: none), got '
                                      f'{shown(data[key])}')
    _flag(data.get('include_boundary_vertices', True), 'include_boundary_vertices')
    field_of_view, _ = _directions(data.get('field_of_view'), data.get('num_headings'))
    candidates = None if data.get('candidates') is None else \
        _points(data['candidates'], 'candidates')
    headings = _fixed_headings(data.get('candidate_headings'), field_of_view,
                               data.get('num_headings'),
                               len(candidates) if candidates is not None and len(candidates)
                               else None)
    if candidates is not None and len(candidates) > 1:
        _refuse_repeated(candidates, 'candidates', headings)
    return workspace


def instance_from_dict(data: Mapping[str, Any],
                       limits: SizeLimits = DEFAULT_LIMITS) -> Instance:
    """
    Build an instance from the documented file format (see the module docstring).

    The workspace the format check builds is the instance's (built once: at 2,000 vertices
    that takes milliseconds).
    """
    workspace = _checked_format(data, limits)
    return _instance_in(
        workspace, targets=data.get('targets'), candidates=data.get('candidates'),
        target_spacing_m=data.get('target_spacing'),
        candidate_spacing_m=data.get('candidate_spacing'),
        model=_given(data, 'model', 'gdop'), max_uncertainty=data.get('max_uncertainty'),
        min_angle_rad=_given(data, 'min_angle', 0.0),
        max_distance_m=data.get('max_distance'),
        include_boundary_vertices=_flag(data.get('include_boundary_vertices', True),
                                        'include_boundary_vertices'),
        name=data.get('name') or '', limits=limits,
        field_of_view_rad=data.get('field_of_view'), num_headings=data.get('num_headings'),
        candidate_headings_rad=data.get('candidate_headings'))


def _given(data: Mapping[str, Any], key: str, default: Any) -> Any:
    """Return ``data[key]``, or ``default`` when it is missing or null (not when it is 0)."""
    value = data.get(key)
    return default if value is None else value


def _syntax_error(error: Exception) -> str:
    """
    Return a parser's error in one line, with its line and column where the parser gave them.

    PyYAML's first line is its context alone ('while parsing a flow sequence'); the problem
    and where it is come after it ("expected ',' or ']', but got '<scalar>'", line 2).
    """
    if isinstance(error, yaml.MarkedYAMLError) and error.problem:
        where = '' if error.problem_mark is None else \
            f' at line {error.problem_mark.line + 1}, column {error.problem_mark.column + 1}'
        context = f' ({error.context})' if error.context else ''
        return f'{error.problem}{where}{context}'
    return str(error).splitlines()[0] if str(error) else type(error).__name__


def _yaml_documents(text: str) -> list:
    """
    Return the documents of a YAML (or JSON) text, empty ones dropped.

    A mapping that repeats a key is refused (InvalidRequestError, with its line): PyYAML
    would keep the last value silently.
    """

    class UniqueKeyLoader(yaml.SafeLoader):
        pass

    def mapping(loader: yaml.SafeLoader, node: yaml.MappingNode, deep: bool = False) -> Any:
        seen = set()
        for key_node, _ in node.value:
            key = loader.construct_object(key_node, deep=deep)
            try:
                repeated = key in seen
                seen.add(key)
            except TypeError:       # an unhashable key: construct_mapping reports it
                continue
            if repeated:
                raise InvalidRequestError(f'line {key_node.start_mark.line + 1}: the key '
                                          f'{key!r} appears twice in one mapping')
        return loader.construct_mapping(node, deep=deep)

    UniqueKeyLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, mapping)
    return [document for document in yaml.load_all(text, Loader=UniqueKeyLoader)
            if document is not None]


def _flag(value: Any, what: str) -> bool:
    """Return a YAML/JSON boolean, refusing strings like "false" that would read as true."""
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    raise InvalidRequestError(f'{what} must be true or false, got {value!r}')


def _finite_or_zero(value: float) -> float:
    return float(value) if math.isfinite(value) else 0.0


def instance_to_dict(instance: Instance, with_points: bool = False) -> Dict[str, Any]:
    """
    Return the file-format mapping; points are written when explicit or ``with_points``.

    Raises InvalidRequestError for an instance with a custom model: a file names its model,
    and only the built-in ones can be rebuilt from a name.

    """
    if MODELS.get(instance.model.name) != instance.model:
        raise InvalidRequestError(
            f'the custom uncertainty model {instance.model.name!r} cannot be written to a file '
            f'or deployed: files and deployments name one of the built-in models '
            f'({", ".join(sorted(MODELS))})')
    data: Dict[str, Any] = {
        'name': instance.name,
        'boundary': np.asarray(instance.workspace.boundary.exterior.coords)[:-1].tolist(),
        'obstacles': [np.asarray(o.exterior.coords)[:-1].tolist()
                      for o in instance.workspace.obstacles],
        'model': instance.model.name,
        'max_uncertainty': _finite_or_zero(instance.max_uncertainty),
        'min_angle': float(instance.min_angle_rad),
        'max_distance': _finite_or_zero(instance.max_distance_m),
        'include_boundary_vertices': instance.include_boundary_vertices,
    }
    if instance.target_spacing_m is not None:
        data['target_spacing'] = instance.target_spacing_m
    if instance.candidate_spacing_m is not None:
        data['candidate_spacing'] = instance.candidate_spacing_m
    if with_points or instance.explicit_targets:
        data['targets'] = instance.targets.tolist()
    if with_points or instance.explicit_candidates:
        data['candidates'] = instance.candidate_locations.tolist()
    if instance.directional:
        data['field_of_view'] = float(instance.field_of_view_rad)
        data['num_headings'] = int(instance.num_headings)
    if instance.fixed_headings:
        data['candidate_headings'] = instance.candidate_headings_rad.tolist()
    return data


def load_instance(path: str | Path, limits: SizeLimits = DEFAULT_LIMITS) -> Instance:
    """Read a JSON or YAML instance file (by extension; YAML also reads JSON)."""
    data = read_document(path, 'instance file', '; an instance file holds one mapping')
    if data is None:
        raise InvalidRequestError(f'instance file {path} is empty: it holds one mapping of '
                                  f'the documented keys')
    if not isinstance(data, Mapping):
        raise InvalidRequestError(f'instance file {path} holds {shown(data)}, not a mapping '
                                  f'of the documented keys')
    return instance_from_dict(data, limits=limits)


def read_document(path: str | Path, what: str, several: str) -> Any:
    """
    Return the one document of a JSON or YAML file (by extension), None when it is empty.

    Every failure is an InvalidRequestError naming ``what`` (such as 'instance file') or the
    path: an empty path, unreadable, not a regular file (a FIFO would block, /dev/zero never
    ends), not UTF-8, not JSON/YAML, nested too deeply, a key repeated in one mapping, or
    more than one YAML document (the message then ends with ``several``).  A file of more
    than MAX_FILE_BYTES, or a document of more than MAX_FILE_VALUES values (YAML aliases
    count each time they are used), is a TooLargeError.
    """
    if not str(path):
        raise InvalidRequestError(f'{what}: the path is empty')
    path = Path(path)
    data = _read_regular_file(path, what)
    try:
        text = data.decode('utf-8')
    except UnicodeDecodeError as error:
        raise InvalidRequestError(f'cannot read {what} {path}: not UTF-8 text '
                                  f'({error.reason} at byte {error.start})') from None
    try:
        if path.suffix == '.json':     # (an empty one is empty, as an empty YAML file is)
            documents = [json.loads(text, object_pairs_hook=unique_json_object)] if text.strip() \
                else []
        else:
            documents = _yaml_documents(text)
    except InvalidRequestError as error:
        raise InvalidRequestError(f'{path}: {error}') from None
    except RecursionError:
        raise InvalidRequestError(f'{path} is nested too deeply to read') from None
    except (ValueError, yaml.YAMLError) as error:
        raise InvalidRequestError(f'{path} is not valid JSON/YAML: {_syntax_error(error)}') \
            from None
    if len(documents) > 1:
        raise InvalidRequestError(f'{path} holds {len(documents)} YAML documents{several}')
    if documents and _more_values_than(documents[0], MAX_FILE_VALUES):
        raise TooLargeError(f'{what} {path} holds more than the limit of {MAX_FILE_VALUES} '
                            f'values (a YAML alias counts each time it is used)')
    return documents[0] if documents else None


#: Largest instance or placement file read [bytes]; the largest instance the size limits
#: allow is about 2 MB of YAML.
MAX_FILE_BYTES = 16 * 1024 * 1024
#: Most values (numbers, strings, lists, mappings) one such file may hold.
MAX_FILE_VALUES = 4_000_000


def _read_regular_file(path: Path, what: str) -> bytes:
    """Return the bytes of ``path``, a regular file of at most MAX_FILE_BYTES."""
    try:
        return read_regular_file(path, MAX_FILE_BYTES)
    except NotRegularFileError as error:
        problem = 'Is a directory' if error.is_directory else 'not a regular file'
        raise InvalidRequestError(f'cannot read {what} {path}: {problem}') from None
    except FileTooLargeError:
        raise TooLargeError(f'{what} {path} is larger than the limit of {MAX_FILE_BYTES} '
                            f'bytes') from None
    except OSError as error:
        raise InvalidRequestError(f'cannot read {what} {path}: {error.strerror}') from None


def _more_values_than(document: Any, limit: int) -> bool:
    """Return whether ``document`` holds more than ``limit`` values, shared ones each time."""
    pending, count = [document], 0
    while pending:
        value = pending.pop()
        count += 1
        if count > limit:
            return True
        if isinstance(value, dict):
            pending.extend(value.keys())
            pending.extend(value.values())
        elif isinstance(value, list):
            pending.extend(value)
    return False


def save_instance(instance: Instance, path: str | Path, with_points: bool = False) -> None:
    """Write an instance file; JSON for ``.json``, YAML otherwise."""
    path = Path(path)
    data = instance_to_dict(instance, with_points=with_points)
    text = json.dumps(data, indent=2) if path.suffix == '.json' \
        else yaml.safe_dump(data, sort_keys=False)
    path.write_text(text, encoding='utf-8')
