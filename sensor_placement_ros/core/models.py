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
Uncertainty models U(s_i, s_j, w) for triangulation, vectorised over numpy arrays.

All functions take sensor positions ``sensor_a``, ``sensor_b`` and target positions
``targets`` as arrays of shape (..., 2) [m] that broadcast against each other, and return an
array of the broadcast shape.  A pair that cannot triangulate (the target collinear with both
sensors, or a sensor on the target) has U = inf, never NaN.

- ``gdop``: d(s1, w)·d(s2, w) / |sin∠s1 w s2| [m^2], the camera GDOP (paper Eq. 1).
- ``range``: 1 / |sin∠s1 w s2| [-], range sensors (paper Eq. 2).
- ``constrained``: the paper's Section IV model: a pair is valid when both sensors see w, both
  lie within D* and the angle is in [α*, π − α*]; its U value is the camera GDOP so that the
  achieved value is still reported in m^2, and no U* threshold applies unless one is given.
  A collinear pair (angle 0 or π) has U = inf and is never valid, also with α* = 0, where
  the paper's window [0, π] would admit it: its bearings cannot triangulate.  Nor is a pair
  within :data:`COLLINEAR_RAD` of collinear: a pair collinear in exact arithmetic can round to
  an angle of 1e-16 rad and a finite U of 1e16 m^2.

Visibility and the optional D* / α* constraints apply to every model (see
:func:`pair_is_valid`).  A user can supply their own vectorised function with the same
signature through :func:`make_model`.
"""

from dataclasses import dataclass
import math
from typing import Callable, Dict, Optional, Tuple

import numpy as np

from .errors import InvalidRequestError, SensorPlacementError

__all__ = [
    'UncertaintyModel', 'MODELS', 'get_model', 'make_model', 'pair_geometry',
    'gdop_uncertainty', 'range_uncertainty', 'pair_is_valid', 'effective_min_angle',
    'angle_window_mask', 'angle_edges_mask', 'window_lower_edge', 'ANGLE_TOLERANCE_RAD',
    'COLLINEAR_RAD',
    'LIMIT_TOLERANCE',
]

UncertaintyFunction = Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]


def pair_geometry(sensor_a: np.ndarray, sensor_b: np.ndarray,
                  targets: np.ndarray) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """
    Return (d_a [m], d_b [m], angle [rad]) for each broadcast triple.

    ``angle`` is ∠s_a w s_b in [0, π]; it is 0 when a sensor coincides with the target.

    """
    to_a = np.asarray(sensor_a, dtype=float) - np.asarray(targets, dtype=float)
    to_b = np.asarray(sensor_b, dtype=float) - np.asarray(targets, dtype=float)
    distance_a = np.hypot(to_a[..., 0], to_a[..., 1])
    distance_b = np.hypot(to_b[..., 0], to_b[..., 1])
    with np.errstate(over='ignore', invalid='ignore'):
        cross = to_a[..., 0] * to_b[..., 1] - to_a[..., 1] * to_b[..., 0]
        dot = to_a[..., 0] * to_b[..., 0] + to_a[..., 1] * to_b[..., 1]
    angle = np.arctan2(np.abs(cross), dot)
    return distance_a, distance_b, angle


def gdop_uncertainty(sensor_a: np.ndarray, sensor_b: np.ndarray,
                     targets: np.ndarray) -> np.ndarray:
    """Camera GDOP d_a·d_b/|sin∠| [m^2] (paper Eq. 1); inf where it is undefined."""
    to_a = np.asarray(sensor_a, dtype=float) - np.asarray(targets, dtype=float)
    to_b = np.asarray(sensor_b, dtype=float) - np.asarray(targets, dtype=float)
    # Past 1e308 the products overflow: U is the intended inf (an unusable pair), quietly.
    with np.errstate(divide='ignore', over='ignore', invalid='ignore'):
        cross = np.abs(to_a[..., 0] * to_b[..., 1] - to_a[..., 1] * to_b[..., 0])
        squared = (to_a[..., 0] ** 2 + to_a[..., 1] ** 2) * \
            (to_b[..., 0] ** 2 + to_b[..., 1] ** 2)
        value = squared / cross
    return np.where((cross > 0.0) & ~np.isnan(value), value, np.inf)   # (inf / inf: NaN)


def range_uncertainty(sensor_a: np.ndarray, sensor_b: np.ndarray,
                      targets: np.ndarray) -> np.ndarray:
    """Range-sensor uncertainty 1/|sin∠| [-] (paper Eq. 2); inf where it is undefined."""
    to_a = np.asarray(sensor_a, dtype=float) - np.asarray(targets, dtype=float)
    to_b = np.asarray(sensor_b, dtype=float) - np.asarray(targets, dtype=float)
    with np.errstate(divide='ignore', over='ignore', invalid='ignore'):
        cross = np.abs(to_a[..., 0] * to_b[..., 1] - to_a[..., 1] * to_b[..., 0])
        product = np.hypot(to_a[..., 0], to_a[..., 1]) * np.hypot(to_b[..., 0], to_b[..., 1])
        value = product / cross
    return np.where((cross > 0.0) & ~np.isnan(value), value, np.inf)


@dataclass(frozen=True)
class UncertaintyModel:
    """
    A named uncertainty model.

    ``angle_only`` is true when U depends on the angle alone (U = f(|sin∠|), decreasing), so
    that U ≤ U* is the angle window [asin(1/U*), π − asin(1/U*)]; the exact solver uses it.
    ``uses_threshold`` is false for the constrained model, whose U* is optional.  ``unit`` is
    U's: 'm^2' for gdop and constrained, '' (dimensionless) for range, None (not known) for a
    user's model.
    """

    name: str
    function: UncertaintyFunction
    angle_only: bool = False
    uses_threshold: bool = True
    unit: Optional[str] = None

    def __call__(self, sensor_a: np.ndarray, sensor_b: np.ndarray,
                 targets: np.ndarray) -> np.ndarray:
        """
        Evaluate U for broadcast (..., 2) arrays; inf marks an unusable pair.

        A user's function is held to the contract (see :func:`make_model`): its answer must
        be real numbers >= 0 (NaN counts as unusable), one per broadcast triple; anything
        else, and any exception it raises, is an InvalidRequestError that names the model.

        """
        if self.function is gdop_uncertainty or self.function is range_uncertainty:
            value = np.asarray(self.function(sensor_a, sensor_b, targets), dtype=float)
        else:
            value = _checked_user_value(self.name, self.function, sensor_a, sensor_b, targets)
        return np.where(np.isnan(value), np.inf, value)


def _checked_user_value(name: str, function: UncertaintyFunction, sensor_a: np.ndarray,
                        sensor_b: np.ndarray, targets: np.ndarray) -> np.ndarray:
    """Call a user's model and check its answer (shape, real dtype, no negative U)."""
    expected = np.broadcast_shapes(np.shape(sensor_a)[:-1], np.shape(sensor_b)[:-1],
                                   np.shape(targets)[:-1])
    try:
        raw = function(sensor_a, sensor_b, targets)
    except SensorPlacementError:
        raise
    except Exception as error:  # noqa: B902 - any failure of user code is reported as such
        raise InvalidRequestError(f'uncertainty model {name!r} raised {type(error).__name__}: '
                                  f'{error}') from error
    try:
        value = np.asarray(raw)
    except (TypeError, ValueError) as error:     # ragged sequences, odd objects
        raise InvalidRequestError(f'uncertainty model {name!r} must return an array of real '
                                  f'numbers: {error}') from None
    if value.dtype.kind not in 'iuf':
        got = 'None' if raw is None else f'{value.dtype} values'
        raise InvalidRequestError(f'uncertainty model {name!r} must return real numbers '
                                  f'(float or int, not bool or complex), got {got}')
    if value.shape != expected:
        raise InvalidRequestError(f'uncertainty model {name!r} returned shape {value.shape}, '
                                  f'expected {expected} (one U per sensor pair and target)')
    value = value.astype(float, copy=False)
    negative = value < 0.0
    if negative.any():
        raise InvalidRequestError(f'uncertainty model {name!r} returned a negative U '
                                  f'({float(value[negative].min()):g}); U must be >= 0')
    return value


MODELS: Dict[str, UncertaintyModel] = {
    'gdop': UncertaintyModel('gdop', gdop_uncertainty, unit='m^2'),
    'range': UncertaintyModel('range', range_uncertainty, angle_only=True, unit=''),
    'constrained': UncertaintyModel('constrained', gdop_uncertainty, uses_threshold=False,
                                    unit='m^2'),
}


def get_model(name: str) -> UncertaintyModel:
    """Return the built-in model called ``name`` (gdop, range, constrained)."""
    try:
        return MODELS[name]
    except (KeyError, TypeError):
        raise InvalidRequestError(
            f'unknown model {name!r}; expected one of {", ".join(sorted(MODELS))}') from None


def make_model(name: str, function: UncertaintyFunction) -> UncertaintyModel:
    """
    Wrap a user's vectorised ``function(sensor_a, sensor_b, targets) -> U`` as a model.

    ``function`` gets (..., 2) arrays [m] that broadcast against each other and must return
    one real U >= 0 per broadcast triple (an array of the broadcast shape; NaN or inf marks
    a pair that cannot be used); another shape, a bool, complex or non-numeric answer, a
    negative U, or an exception it raises is an InvalidRequestError naming the model when it
    is evaluated.  Whatever ``function`` returns, a pair whose sensors are collinear with the
    target (or one of which sits on it) is never valid: bearings cannot triangulate there,
    and the checker and every planner test it the same way.  ``name`` must not be a built-in
    model's: files and deployments store a model by its name, and a custom model stored as
    ``gdop`` would come back as the built-in one.
    """
    if not callable(function):
        raise InvalidRequestError('a custom uncertainty model must be callable')
    if not isinstance(name, str) or not name:
        raise InvalidRequestError(f'a custom uncertainty model needs a name, got {name!r}')
    if name in MODELS:
        raise InvalidRequestError(f'{name!r} is a built-in model (get_model({name!r})); give a '
                                  f'custom model another name')
    return UncertaintyModel(name, function)


def effective_min_angle(model: UncertaintyModel, max_uncertainty: float,
                        min_angle_rad: float) -> float:
    """
    Return the angle window bound implied by α* and, for angle-only models, by U* [rad].

    For the range model U = 1/|sin∠| ≤ U* is the same as ∠ ∈ [asin(1/U*), π − asin(1/U*)].

    """
    if model.angle_only and np.isfinite(max_uncertainty) and max_uncertainty > 0.0:
        return max(min_angle_rad, float(np.arcsin(min(1.0, 1.0 / max_uncertainty))))
    return min_angle_rad


#: Angles within this of the window [α*, π − α*] count as inside it [rad].
ANGLE_TOLERANCE_RAD = 1e-9
#: Relative tolerance of the limits U ≤ U* and d ≤ D* (and of a camera's max_range): a value
#: up to limit·(1 + this) passes, so that a limit set to a value computed exactly (a U* of
#: 25/7) holds through rounding.  The models, the checker, the planners and visibility use it.
LIMIT_TOLERANCE = 1e-12
#: Angles below this (or above π minus it) are collinear, whatever α* [rad]: rounding alone
#: gives a pair collinear in exact arithmetic an angle of about 1e-16 times the coordinates'
#: size over the sensors' distance, and such a pair cannot triangulate.
COLLINEAR_RAD = 1e-9


def window_lower_edge(min_angle_rad: float,
                      tolerance_rad: float = ANGLE_TOLERANCE_RAD) -> float:
    """Return the smallest angle a valid pair may make, max(α* − tol, COLLINEAR_RAD) [rad]."""
    return max(min_angle_rad - tolerance_rad, COLLINEAR_RAD)


def angle_window_mask(cross: np.ndarray, dot: np.ndarray, product: np.ndarray,
                      min_angle_rad: float,
                      tolerance_rad: float = ANGLE_TOLERANCE_RAD) -> np.ndarray:
    """
    Return where ∠ s_a w s_b lies in [low, π − low], low = :func:`window_lower_edge`.

    That is the window [α* − tol, π − α* + tol], and never closer than
    :data:`COLLINEAR_RAD` to collinear.  ``cross`` = |a × b|, ``dot`` = a · b and
    ``product`` = |a|·|b| of the vectors a, b from the target to the two sensors [m^2].  The
    one angle test of the package: the checker, the planners and the deployment all call it
    on the same arithmetic, so that they agree to the last bit.  Up to π/4 it tests
    sin∠ ≥ sin(low), beyond it |cos∠| ≤ cos(low): each where the function moves fastest, so
    that the tolerance is resolved (near π/2, sin(α* − 1e-9) rounds to sin α*).

    """
    return angle_edges_mask(cross, dot, product, window_lower_edge(min_angle_rad, tolerance_rad))


def angle_edges_mask(cross: np.ndarray, dot: np.ndarray, product: np.ndarray,
                     low_rad: float) -> np.ndarray:
    """
    Return where ∠ s_a w s_b lies in [``low_rad``, π − ``low_rad``] and not at 0 or π.

    The arithmetic of :func:`angle_window_mask` (``cross``, ``dot``, ``product`` as there)
    for any lower edge, also one below :data:`COLLINEAR_RAD` (the half window of the
    two-stage set cover may lie there); validity always goes through angle_window_mask.

    """
    valid = cross > 0.0
    if low_rad <= math.pi / 4.0:
        return valid & (cross >= math.sin(low_rad) * product)
    return valid & (np.abs(dot) <= math.cos(low_rad) * product)


def pair_is_valid(sensor_a: np.ndarray, sensor_b: np.ndarray, targets: np.ndarray,
                  model: UncertaintyModel, max_uncertainty: float = np.inf,
                  min_angle_rad: float = 0.0, max_distance_m: float = np.inf,
                  angle_tolerance_rad: float = ANGLE_TOLERANCE_RAD
                  ) -> Tuple[np.ndarray, np.ndarray]:
    """
    Return (valid, U) for broadcast triples; visibility is the caller's business.

    A pair is valid when the angle lies at least :data:`COLLINEAR_RAD` inside (0, π) (the
    target is not collinear with both sensors, for every model, user models too), U is
    finite, U ≤ U*·(1 + :data:`LIMIT_TOLERANCE`) (whenever U* is finite; callers pass inf
    for a constrained model without one), both distances are ≤ D*·(1 + LIMIT_TOLERANCE) and
    the angle lies in [α*, π − α*] (:func:`angle_window_mask`).

    """
    to_a = np.asarray(sensor_a, dtype=float) - np.asarray(targets, dtype=float)
    to_b = np.asarray(sensor_b, dtype=float) - np.asarray(targets, dtype=float)
    distance_a = np.hypot(to_a[..., 0], to_a[..., 1])
    distance_b = np.hypot(to_b[..., 0], to_b[..., 1])
    with np.errstate(over='ignore', invalid='ignore'):    # overflow: U is inf, not valid
        cross = np.abs(to_a[..., 0] * to_b[..., 1] - to_a[..., 1] * to_b[..., 0])
        dot = to_a[..., 0] * to_b[..., 0] + to_a[..., 1] * to_b[..., 1]
        product = distance_a * distance_b
    value = model(sensor_a, sensor_b, targets)
    valid = np.isfinite(value) & angle_window_mask(cross, dot, product, min_angle_rad,
                                                   angle_tolerance_rad)
    if np.isfinite(max_uncertainty) and max_uncertainty > 0.0:
        valid &= value <= max_uncertainty * (1.0 + LIMIT_TOLERANCE)
    if np.isfinite(max_distance_m):
        limit = max_distance_m * (1.0 + LIMIT_TOLERANCE)
        valid &= (distance_a <= limit) & (distance_b <= limit)
    return valid, value
