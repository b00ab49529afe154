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
Triangulation: bearings from calibrated cameras -> robot position with an honest covariance.

Bearing convention
------------------
A bearing ``theta`` [rad] is the direction of the ray from the sensor to the robot, measured
counter-clockwise from the frame's x axis::

    robot = sensor + t * (cos(theta), sin(theta)),  t > 0.

This is the paper's ``tan(theta_k) = (y_k - y) / (x_k - x)`` with the ray's orientation fixed
(the tangent alone cannot tell a ray from its opposite; ``t > 0`` does).  Bearings are compared
modulo 2*pi; residuals are wrapped to (-pi, pi].

Measurement model and covariance
--------------------------------
``theta_k = atan2(y - y_k, x - x_k) + v_k`` with independent ``v_k ~ N(0, sigma_k^2)``.  The
Jacobian row of sensor k at the position ``p = (x, y)`` is::

    h_k = d(theta_k)/d(x, y) = (-(y - y_k), x - x_k) / d_k^2 = perp(u_k) / d_k,

with ``d_k = |p - s_k|``, ``u_k = (p - s_k) / d_k`` and ``perp(u) = (-u_y, u_x)``.  The
reported covariance is the first-order (Cramer-Rao) one, ``Sigma = (H^T R^-1 H)^-1`` with
``R = diag(sigma_k^2)``, evaluated at the estimate.  It is trustworthy while ``sigma_k`` is small
against the angle between the rays (the Monte Carlo test checks NEES ~ chi2(2) at
sigma = 1e-3 rad).

For two rays this has the closed form (used by the scalar and the batch paths)::

    Sigma = (sigma_a^2 d_a^2 u_b u_b^T + sigma_b^2 d_b^2 u_a u_a^T) / sin^2(phi),

``phi`` the angle ``s_a x s_b`` at the robot: noise on bearing a slides the fix along ray b.

Relation to the paper's GDOP (Tekdas & Isler, Eq. 1)
----------------------------------------------------
With two sensors (rows h_a, h_b)
``det H = cross(h_a, h_b) = cross(u_a, u_b) / (d_a d_b) = +-sin(phi) / (d_a d_b)``, so
``|det H| = 1 / U(s_a, s_b, x)`` with ``U = d_a d_b / |sin phi|``, and::

    det Sigma = sigma_a^2 sigma_b^2 / det(H)^2 = sigma_a^2 sigma_b^2 U^2,
    sqrt(det Sigma) = sigma_a sigma_b U          (= sigma^2 U for equal noise).

The constant is exactly 1: the paper's U is the square root of the determinant of the
covariance per unit bearing variance, i.e. proportional to the area of the error ellipse
(``pi * sqrt(det Sigma)`` per unit chi-square).  :attr:`Fix.gdop` reports the noise-free
geometric factor ``sqrt(det (H^T H)^-1)`` [m^2], which for two rays equals U; for N rays it is
its natural generalisation (Cauchy-Binet: ``det H^T H = sum_{i<j} sin^2(phi_ij)/(d_i d_j)^2``).

Degenerate input
----------------
* Non-finite coordinates or bearings, bearings beyond +-:data:`MAX_BEARING_ABS_RAD` = 1e6 rad
  (no angle of useful precision: see there), standard deviations outside
  [:data:`MIN_BEARING_STDDEV_RAD`, :data:`MAX_BEARING_STDDEV_RAD`] = [1e-9, pi] rad, fewer
  than two bearings or mismatched lengths -> :class:`InvalidRequestError`.
* Rays whose directions differ from 0 or pi (parallel or anti-parallel) by less than the
  larger of ``min_angle_rad`` and :data:`PARALLEL_SIGMAS` = 3 times the sum of the two
  bearings' standard deviations (:func:`parallel_limit_rad`) -> :class:`TriangulationError`.
  The default ``min_angle_rad``, :data:`DEFAULT_MIN_ANGLE_RAD` = 1e-2 rad (0.57 deg), is where
  the GDOP is already 100 times that of perpendicular rays.  The noise term keeps the
  first-order covariance honest: closer to parallel than a few sigma, noise of the size of
  sigma moves the intersection far more than the linearisation predicts (at sigma = 0.01 rad,
  0.025 rad from parallel, 11-16 % of the fixes fell outside their 3-sigma ellipse, by the
  geometry, instead of 1.1 %), so with sigma = 0.01 rad the rays must be at least 0.06 rad
  (3.4 deg) from parallel, and cameras with sigma above pi/12 (15 deg) together never
  triangulate.
* An intersection behind a camera or within ``min_range_m`` of it (``t <= min_range_m``) ->
  :class:`TriangulationError`.  For N rays: a seed intersection or final estimate whose
  bearing from some camera is more than pi/2 away from that camera's measurement (it lies
  behind that camera) or that is within ``min_range_m`` of a camera (named in the message),
  or no convergence within ``max_iterations``, from each of up to :data:`MAX_SEEDS` seed
  pairs (best-conditioned first) -> :class:`TriangulationError` (the first seed's).
  :func:`far_off_bearings` then tells which bearing the others contradict.

Visibility and workspace checks are not made here (they need the shapely workspace); the
deployment / node layer applies them to the returned fix.  So is the lookup of sensor ids.
"""

from dataclasses import dataclass, field
import math
from typing import List, Optional, Sequence, Tuple, Union

import numpy as np

from sensor_placement_ros.core.errors import InvalidRequestError, TriangulationError
from sensor_placement_ros.core.values import is_real, NOT_A_NUMBER, shown

__all__ = [
    'DEFAULT_MIN_ANGLE_RAD',
    'DEFAULT_MIN_RANGE_M',
    'DEFAULT_TOLERANCE_M',
    'DEFAULT_MAX_ITERATIONS',
    'MIN_BEARING_STDDEV_RAD',
    'MAX_BEARING_STDDEV_RAD',
    'MAX_BEARING_ABS_RAD',
    'PARALLEL_SIGMAS',
    'PAIR_OK',
    'PAIR_INVALID_INPUT',
    'PAIR_PARALLEL',
    'PAIR_BEHIND',
    'Fix',
    'wrap_angle_rad',
    'bearing_stddev_problem',
    'parallel_limit_rad',
    'chi2_p_value',
    'standardised_residuals',
    'FarOffBearing',
    'far_off_bearings',
    'bearing_rad',
    'triangulate_pair',
    'triangulate',
    'batch_triangulate_pairs',
    'pair_covariance',
    'covariance_to_pose_covariance',
]

DEFAULT_MIN_ANGLE_RAD = 1e-2
"""Smallest accepted angle [rad] between two rays, measured from parallel and anti-parallel."""

DEFAULT_MIN_RANGE_M = 1e-6
"""Smallest accepted distance [m] along a ray from its camera to the intersection."""

DEFAULT_TOLERANCE_M = 1e-9
"""Gauss-Newton stops when a step is shorter than this [m] (or a few ulps of the coordinates)."""

DEFAULT_MAX_ITERATIONS = 50
"""Gauss-Newton gives up (TriangulationError) after this many steps."""

MIN_BEARING_STDDEV_RAD = 1e-9
"""Smallest accepted bearing standard deviation [rad] (also the node parameter's)."""

MAX_BEARING_STDDEV_RAD = math.pi
"""Largest accepted bearing standard deviation [rad] (also the node parameter's)."""

MAX_BEARING_ABS_RAD = 1e6
"""
Largest accepted bearing magnitude [rad]; bearings are compared modulo 2*pi below it.

Up to 1e6 rad (159,155 turns) a double and its reduction modulo 2*pi are exact to 1.5e-10 rad,
below :data:`MIN_BEARING_STDDEV_RAD`.  Beyond it precision fades (doubles are 16 apart at
1e17 rad).  1e300 rad, exactly -2.18 rad modulo 2*pi as a double, had been taken so by the
pair path and lost in the N-ray path's residuals: the same rays were a fix with two cameras
and "behind a camera" with three.
"""

PARALLEL_SIGMAS = 3.0
"""Rays closer to parallel than this many times sigma_a + sigma_b [rad] are refused."""

PAIR_OK = 0
"""Row status of :func:`batch_triangulate_pairs`: valid fix."""
PAIR_INVALID_INPUT = 1
"""Row status: a coordinate or bearing is not finite, a bearing is beyond +-1e6 rad, or a
stddev is outside [1e-9, pi]."""
PAIR_PARALLEL = 2
"""Row status: the rays are (anti-)parallel within :func:`parallel_limit_rad`."""
PAIR_BEHIND = 3
"""Row status: the intersection is behind a camera or within ``min_range_m`` of it."""

_TWO_PI = 2.0 * math.pi
_EPS = float(np.finfo(float).eps)

ArrayLike = Union[np.ndarray, List[float], Tuple[float, ...], float]


@dataclass(frozen=True)
class Fix:
    """
    One position fix.

    Attributes
    ----------
    position : (2,) [m], the estimate in the sensors' frame.
    covariance : (2, 2) [m^2], ``(H^T R^-1 H)^-1`` at the estimate (first order).
    residuals_rad : (N,) [rad], measured minus predicted bearing, wrapped to (-pi, pi].
    iterations : Gauss-Newton steps taken (0 for the closed-form pair fix).
    gdop : [m^2], ``sqrt(det (H^T H)^-1)``: noise-free geometric dilution; for two rays
        exactly the paper's ``U = d1 d2 / |sin angle|``.
    chi2 : sum of squared normalised residuals; ~chi2(N - 2) under the model, so callers can
        gate outliers (0 for a pair).
    seed_pair : indices of the two bearings whose intersection started the iteration.

    """

    position: np.ndarray
    covariance: np.ndarray
    residuals_rad: np.ndarray
    iterations: int
    gdop: float
    chi2: float = 0.0
    seed_pair: Tuple[int, int] = field(default=(0, 1))

    def pose_covariance(self) -> List[float]:
        """Return the 36-entry row-major pose covariance; see covariance_to_pose_covariance."""
        return covariance_to_pose_covariance(self.covariance)


def wrap_angle_rad(angle_rad: ArrayLike) -> np.ndarray:
    """Wrap angles [rad] to (-pi, pi] (vectorised)."""
    a = np.asarray(angle_rad, dtype=float)
    return np.pi - np.mod(np.pi - a, _TWO_PI)


def bearing_rad(sensor_xy: ArrayLike, position_xy: ArrayLike) -> np.ndarray:
    """
    Return the bearing [rad] of ``position_xy`` seen from ``sensor_xy`` (broadcasts over rows).

    Both arguments are ``(..., 2)`` arrays [m]; the result is ``atan2(y - y_s, x - x_s)``.

    """
    s = np.asarray(sensor_xy, dtype=float)
    p = np.asarray(position_xy, dtype=float)
    d = p - s
    return np.arctan2(d[..., 1], d[..., 0])


# --------------------------------------------------------------------------- validation


def _xy(value: ArrayLike, name: str) -> Tuple[float, float]:
    try:
        if len(value) != 2:
            raise InvalidRequestError(f'{name} must have 2 coordinates, got {len(value)}')
        x = float(value[0])
        y = float(value[1])
    except NOT_A_NUMBER + (KeyError, IndexError) as exc:
        if isinstance(exc, InvalidRequestError):
            raise
        raise InvalidRequestError(f'{name} must be a pair of numbers [m]: {exc!r}') from exc
    if not (math.isfinite(x) and math.isfinite(y)):
        raise InvalidRequestError(f'{name} is not finite: ({x}, {y})')
    return x, y


def _finite(value: float, name: str) -> float:
    try:
        v = float(value)
    except NOT_A_NUMBER as exc:
        raise InvalidRequestError(f'{name} must be a number: {exc}') from exc
    if not math.isfinite(v):
        raise InvalidRequestError(f'{name} is not finite: {v}')
    return v


def _bearing(value: float, name: str) -> float:
    v = _finite(value, name)
    if not abs(v) <= MAX_BEARING_ABS_RAD:
        raise InvalidRequestError(
            f'{name} {v:.7g} rad is beyond +-{MAX_BEARING_ABS_RAD:g} rad (no angle of useful '
            f'precision; send bearings modulo 2*pi)')
    return v


def bearing_stddev_problem(value: float, name: str = 'bearing stddev') -> Optional[str]:
    """Return why ``value`` is no usable bearing standard deviation [rad] (None: it is)."""
    try:
        v = float(value)
    except NOT_A_NUMBER:
        return f'{name} must be a number, got {shown(value)}'
    if not MIN_BEARING_STDDEV_RAD <= v <= MAX_BEARING_STDDEV_RAD:
        return (f'{name} must be in [{MIN_BEARING_STDDEV_RAD:g}, pi] rad, got {v:g}')
    return None


def _stddev(value: float, name: str) -> float:
    try:
        v = float(value)
    except NOT_A_NUMBER:
        v = math.nan
    if not MIN_BEARING_STDDEV_RAD <= v <= MAX_BEARING_STDDEV_RAD:
        raise InvalidRequestError(bearing_stddev_problem(value, name))
    return v


def _stddevs_in_range(sig: np.ndarray) -> np.ndarray:
    """Return the mask of the standard deviations [rad] in the accepted range (vectorised)."""
    return (sig >= MIN_BEARING_STDDEV_RAD) & (sig <= MAX_BEARING_STDDEV_RAD)


def parallel_limit_rad(min_angle_rad: float, stddev_a_rad: ArrayLike,
                       stddev_b_rad: ArrayLike) -> np.ndarray:
    """
    Return the smallest accepted angle [rad] between two rays, from (anti-)parallel.

    The larger of ``min_angle_rad`` and :data:`PARALLEL_SIGMAS` · (σ_a + σ_b), at most π/2
    (vectorised over the standard deviations).
    """
    noise = PARALLEL_SIGMAS * (np.asarray(stddev_a_rad, dtype=float)
                               + np.asarray(stddev_b_rad, dtype=float))
    return np.minimum(np.maximum(float(min_angle_rad), noise), math.pi / 2.0)


def chi2_p_value(chi2: float, dof: int) -> float:
    """
    Return P(X ≥ ``chi2``) for X ~ χ²(``dof``), ``dof`` ≥ 1 (the test of a fix's residuals).

    Closed forms of the regularised upper incomplete gamma function Q(dof/2, chi2/2): a
    finite sum for even ``dof``, erfc plus a finite sum for odd ``dof``.  ``chi2`` = inf
    gives 0; a ``chi2`` that is NaN or no number, or a ``dof`` that is no whole number
    >= 1, raises InvalidRequestError (a test that cannot be made must not pass).
    """
    try:
        whole = int(dof) == dof and dof >= 1
    except (TypeError, ValueError, OverflowError):      # None, NaN, inf
        whole = False
    if not whole:
        raise InvalidRequestError(f'dof must be an integer >= 1, got {dof!r}')
    dof = int(dof)
    try:
        half = 0.5 * float(chi2)
    except (TypeError, ValueError, OverflowError) as exc:
        raise InvalidRequestError(f'chi2 must be a number, got {chi2!r}') from exc
    if math.isnan(half):
        raise InvalidRequestError('chi2 is NaN: no test can be made')
    if not half > 0.0:
        return 1.0
    if half == math.inf:
        return 0.0
    log_half = math.log(half)
    if dof % 2 == 0:
        total = sum(math.exp(i * log_half - math.lgamma(i + 1.0) - half)
                    for i in range(dof // 2))
    else:
        total = math.erfc(math.sqrt(half)) + sum(
            math.exp((j - 0.5) * log_half - math.lgamma(j + 0.5) - half)
            for j in range(1, (dof + 1) // 2))
    return min(1.0, total)


def _check_limits(min_angle_rad: float, min_range_m: float) -> Tuple[float, float]:
    a = _finite(min_angle_rad, 'min_angle_rad')
    if not 0.0 < a <= math.pi / 2.0:
        raise InvalidRequestError(f'min_angle_rad must be in (0, pi/2], got {a}')
    r = _finite(min_range_m, 'min_range_m')
    if r < 0.0:
        raise InvalidRequestError(f'min_range_m must be >= 0, got {r}')
    return a, r


# --------------------------------------------------------------------------- two rays


def triangulate_pair(sensor_a_xy: ArrayLike, bearing_a_rad: float,
                     sensor_b_xy: ArrayLike, bearing_b_rad: float,
                     stddev_a_rad: float, stddev_b_rad: float,
                     min_angle_rad: float = DEFAULT_MIN_ANGLE_RAD,
                     min_range_m: float = DEFAULT_MIN_RANGE_M,
                     names: Optional[Sequence[str]] = ('a', 'b')) -> Fix:
    """
    Intersect two bearing rays in closed form (scalar ``math`` path, a few microseconds).

    Raises InvalidRequestError for non-finite input, a bearing beyond +-1e6 rad
    (:data:`MAX_BEARING_ABS_RAD`) or a stddev outside [1e-9, pi] rad, TriangulationError when
    the rays are (anti-)parallel within :func:`parallel_limit_rad`
    or meet behind a camera (or within ``min_range_m`` of it); ``names`` label the two
    cameras in its messages (None: ``a`` and ``b``; not two names: InvalidRequestError).
    The fix's covariance is the first-order one at the intersection.

    """
    if names is None:
        names = ('a', 'b')
    elif isinstance(names, str) or not hasattr(names, '__len__'):
        raise InvalidRequestError(f'names must be a pair of camera names, got {shown(names)}')
    elif len(names) != 2:
        raise InvalidRequestError(f'names must name the 2 cameras, got {len(names)}')
    ax, ay = _xy(sensor_a_xy, 'sensor_a_xy')
    bx, by = _xy(sensor_b_xy, 'sensor_b_xy')
    ta = _bearing(bearing_a_rad, 'bearing_a_rad')
    tb = _bearing(bearing_b_rad, 'bearing_b_rad')
    sig_a = _stddev(stddev_a_rad, 'stddev_a_rad')
    sig_b = _stddev(stddev_b_rad, 'stddev_b_rad')
    min_angle, min_range = _check_limits(min_angle_rad, min_range_m)

    ca, sa = math.cos(ta), math.sin(ta)
    cb, sb = math.cos(tb), math.sin(tb)
    cross = ca * sb - sa * cb  # sin(tb - ta)
    # parallel_limit_rad on Python floats (numpy would double the cost of this path).
    limit = min(max(min_angle, PARALLEL_SIGMAS * (sig_a + sig_b)), 0.5 * math.pi)
    if abs(cross) < math.sin(limit):
        angle = math.asin(min(1.0, abs(cross)))
        raise TriangulationError(
            f'the rays of {names[0]} and {names[1]} are (anti-)parallel: {angle:.3g} rad from '
            f'parallel < {limit:.3g} rad (the larger of min_angle_rad {min_angle:.3g} and '
            f'{PARALLEL_SIGMAS:g} x the bearing stddevs {sig_a:.3g} + {sig_b:.3g})')
    wx, wy = bx - ax, by - ay
    t_a = (wx * sb - wy * cb) / cross
    t_b = (wx * sa - wy * ca) / cross
    for name, t in ((names[0], t_a), (names[1], t_b)):
        if not t > min_range:
            where = 'behind' if t < 0.0 else 'too close to'
            raise TriangulationError(
                f'the rays intersect {where} camera {name} (range {t:.3g} m along its ray)')
    x = 0.5 * (ax + t_a * ca + bx + t_b * cb)
    y = 0.5 * (ay + t_a * sa + by + t_b * sb)

    # Sigma = (sig_a^2 t_a^2 u_b u_b^T + sig_b^2 t_b^2 u_a u_a^T) / cross^2
    inv = 1.0 / (cross * cross)
    ka = (sig_a * t_a) * (sig_a * t_a) * inv
    kb = (sig_b * t_b) * (sig_b * t_b) * inv
    sxx = ka * cb * cb + kb * ca * ca
    sxy = ka * cb * sb + kb * ca * sa
    syy = ka * sb * sb + kb * sa * sa
    return Fix(position=np.array([x, y]),
               covariance=np.array([[sxx, sxy], [sxy, syy]]),
               residuals_rad=np.zeros(2),
               iterations=0,
               gdop=abs(t_a * t_b / cross),
               chi2=0.0,
               seed_pair=(0, 1))


def _as_rows(value: ArrayLike, name: str, shape: Tuple[int, ...]) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float)
    except NOT_A_NUMBER as exc:
        raise InvalidRequestError(f'{name} must be numeric: {exc}') from exc
    try:
        return np.broadcast_to(arr, shape)
    except ValueError as exc:
        raise InvalidRequestError(
            f'{name} has shape {arr.shape}, expected one broadcastable to {shape}') from exc


def _pair_solve(a: np.ndarray, ta: np.ndarray, b: np.ndarray, tb: np.ndarray,
                sig_a: np.ndarray, sig_b: np.ndarray, min_angle: float, min_range: float
                ) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Vectorised closed form; returns positions, covariances, status (raw, unfilled)."""
    with np.errstate(all='ignore'):
        finite = (np.isfinite(a).all(axis=-1) & np.isfinite(b).all(axis=-1)
                  & (np.abs(ta) <= MAX_BEARING_ABS_RAD) & (np.abs(tb) <= MAX_BEARING_ABS_RAD)
                  & _stddevs_in_range(sig_a) & _stddevs_in_range(sig_b))
        ca, sa = np.cos(ta), np.sin(ta)
        cb, sb = np.cos(tb), np.sin(tb)
        cross = ca * sb - sa * cb
        wx = b[..., 0] - a[..., 0]
        wy = b[..., 1] - a[..., 1]
        t_a = (wx * sb - wy * cb) / cross
        t_b = (wx * sa - wy * ca) / cross
        parallel = ~(np.abs(cross) >= np.sin(parallel_limit_rad(min_angle, sig_a, sig_b)))
        behind = ~((t_a > min_range) & (t_b > min_range))
        status = np.full(cross.shape, PAIR_OK, dtype=np.int8)
        status[behind] = PAIR_BEHIND
        status[parallel] = PAIR_PARALLEL
        status[~finite] = PAIR_INVALID_INPUT

        pos = np.empty(cross.shape + (2,))
        pos[..., 0] = 0.5 * (a[..., 0] + t_a * ca + b[..., 0] + t_b * cb)
        pos[..., 1] = 0.5 * (a[..., 1] + t_a * sa + b[..., 1] + t_b * sb)
        inv = 1.0 / (cross * cross)
        ka = (sig_a * t_a) * (sig_a * t_a) * inv
        kb = (sig_b * t_b) * (sig_b * t_b) * inv
        cov = np.empty(cross.shape + (2, 2))
        cov[..., 0, 0] = ka * cb * cb + kb * ca * ca
        cov[..., 0, 1] = cov[..., 1, 0] = ka * cb * sb + kb * ca * sa
        cov[..., 1, 1] = ka * sb * sb + kb * sa * sa
    return pos, cov, status


def batch_triangulate_pairs(sensor_a: ArrayLike, bearing_a: ArrayLike,
                            sensor_b: ArrayLike, bearing_b: ArrayLike,
                            stddev_a: ArrayLike, stddev_b: ArrayLike,
                            min_angle_rad: float = DEFAULT_MIN_ANGLE_RAD,
                            min_range_m: float = DEFAULT_MIN_RANGE_M,
                            return_status: bool = False):
    """
    Intersect M pairs of rays at once (no Python loop).

    ``sensor_a``, ``sensor_b``: (M, 2) [m]; ``bearing_a``, ``bearing_b``: (M,) [rad];
    ``stddev_a``, ``stddev_b``: scalars or (M,) [rad].  Returns ``(positions (M, 2) [m],
    covariances (M, 2, 2) [m^2], valid (M,) bool)``, plus ``status (M,) int8`` (one of the
    ``PAIR_*`` codes) when ``return_status`` is set.  A row is valid exactly when
    :func:`triangulate_pair` would succeed on it; bad *rows* (NaN, parallel, behind a camera)
    are flagged, never raised.  Invalid rows hold NaN in positions and covariances, so a
    caller that ignores ``valid`` cannot mistake them for a fix; valid rows are always
    finite.  Inconsistent *shapes* or bad limits raise InvalidRequestError.

    """
    min_angle, min_range = _check_limits(min_angle_rad, min_range_m)
    try:
        a = np.asarray(sensor_a, dtype=float)
        b = np.asarray(sensor_b, dtype=float)
    except NOT_A_NUMBER as exc:
        raise InvalidRequestError(f'sensor coordinates must be numeric: {exc}') from exc
    if a.ndim != 2 or a.shape[1] != 2 or b.shape != a.shape:
        raise InvalidRequestError(
            f'sensor_a and sensor_b must both have shape (M, 2), got {a.shape} and {b.shape}')
    m = a.shape[0]
    ta = _as_rows(bearing_a, 'bearing_a', (m,))
    tb = _as_rows(bearing_b, 'bearing_b', (m,))
    if np.ndim(bearing_a) != 1 or np.ndim(bearing_b) != 1:
        raise InvalidRequestError('bearing_a and bearing_b must have shape (M,)')
    sig_a = _as_rows(stddev_a, 'stddev_a', (m,))
    sig_b = _as_rows(stddev_b, 'stddev_b', (m,))
    pos, cov, status = _pair_solve(a, ta, b, tb, sig_a, sig_b, min_angle, min_range)
    valid = status == PAIR_OK
    bad = ~valid
    pos[bad] = np.nan
    cov[bad] = np.nan
    if return_status:
        return pos, cov, valid, status
    return pos, cov, valid


def pair_covariance(sensor_a: ArrayLike, sensor_b: ArrayLike, position: ArrayLike,
                    stddev_a: ArrayLike, stddev_b: ArrayLike) -> np.ndarray:
    """
    First-order covariance [m^2] of a two-bearing fix at ``position`` (vectorised).

    ``sensor_a``, ``sensor_b``, ``position``: broadcastable ``(..., 2)`` [m]; ``stddev_a``,
    ``stddev_b``: broadcastable ``(...)`` [rad].  Returns ``(..., 2, 2)`` equal to
    ``(H^T R^-1 H)^-1``.  Raises InvalidRequestError for non-finite input or a stddev
    outside [1e-9, pi] rad and TriangulationError where the position coincides with a
    sensor or is collinear with both (the covariance would be infinite).

    """
    try:
        a = np.asarray(sensor_a, dtype=float)
        b = np.asarray(sensor_b, dtype=float)
        p = np.asarray(position, dtype=float)
        sig_a = np.asarray(stddev_a, dtype=float)
        sig_b = np.asarray(stddev_b, dtype=float)
    except NOT_A_NUMBER as exc:
        raise InvalidRequestError(f'inputs must be numeric: {exc}') from exc
    if a.shape[-1:] != (2,) or b.shape[-1:] != (2,) or p.shape[-1:] != (2,):
        raise InvalidRequestError('sensor_a, sensor_b and position must end in a 2-axis')
    for name, arr in (('sensor_a', a), ('sensor_b', b), ('position', p),
                      ('stddev_a', sig_a), ('stddev_b', sig_b)):
        if not np.isfinite(arr).all():
            raise InvalidRequestError(f'{name} contains non-finite values')
    if not (_stddevs_in_range(sig_a).all() and _stddevs_in_range(sig_b).all()):
        raise InvalidRequestError(f'stddevs must be in [{MIN_BEARING_STDDEV_RAD:g}, pi] rad')
    try:
        shape = np.broadcast_shapes(a.shape[:-1], b.shape[:-1], p.shape[:-1],
                                    sig_a.shape, sig_b.shape)
    except ValueError as exc:
        raise InvalidRequestError(f'inputs do not broadcast: {exc}') from exc
    da = p - a
    db = p - b
    ra = np.hypot(da[..., 0], da[..., 1])
    rb = np.hypot(db[..., 0], db[..., 1])
    # sin(phi) * d_a * d_b, computed without dividing by the ranges.
    cross_d = da[..., 0] * db[..., 1] - da[..., 1] * db[..., 0]
    degenerate = (ra == 0.0) | (rb == 0.0) | (cross_d == 0.0)
    if np.any(degenerate):
        raise TriangulationError(
            f'{int(np.count_nonzero(degenerate))} position(s) coincide with a sensor or are '
            'collinear with both sensors: the covariance is unbounded')
    # Sigma = (sig_a^2 d_a^2 u_b u_b^T + sig_b^2 d_b^2 u_a u_a^T) / sin^2 phi, and
    # d_a^2 u_b u_b^T / sin^2 = d_a^2 (db db^T / d_b^2) / (cross_d^2 / (d_a^2 d_b^2)).
    inv = 1.0 / (cross_d * cross_d)
    ka = np.broadcast_to(sig_a ** 2 * ra ** 4 * inv, shape)
    kb = np.broadcast_to(sig_b ** 2 * rb ** 4 * inv, shape)
    da = np.broadcast_to(da, shape + (2,))
    db = np.broadcast_to(db, shape + (2,))
    cov = (ka[..., None, None] * db[..., :, None] * db[..., None, :]
           + kb[..., None, None] * da[..., :, None] * da[..., None, :])
    return cov


# --------------------------------------------------------------------------- N rays


def _residuals(p: np.ndarray, sensors: np.ndarray, bearings: np.ndarray
               ) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    d = p - sensors
    r2 = d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1]
    res = wrap_angle_rad(bearings - np.arctan2(d[:, 1], d[:, 0]))
    return res, d, r2


def _information(d: np.ndarray, r2: np.ndarray, weights: np.ndarray) -> Tuple[np.ndarray, ...]:
    with np.errstate(divide='ignore', invalid='ignore'):   # at a camera: NaN, caught by det
        hx = -d[:, 1] / r2
        hy = d[:, 0] / r2
    jxx = float(np.dot(weights * hx, hx))
    jxy = float(np.dot(weights * hx, hy))
    jyy = float(np.dot(weights * hy, hy))
    return hx, hy, jxx, jxy, jyy


def _labels(names: Optional[Sequence[str]], indices: np.ndarray) -> str:
    """Return the cameras at ``indices`` as text: their names, else their indices."""
    if names is None:
        return str(indices.tolist())
    return ', '.join(str(names[int(k)]) for k in indices)


def _check_in_front(res: np.ndarray, what: str, names: Optional[Sequence[str]]) -> None:
    behind = np.flatnonzero(np.abs(res) > math.pi / 2.0)
    if behind.size:
        raise TriangulationError(
            f'the {what} lies behind camera(s) {_labels(names, behind)} '
            f'(bearing residuals {np.round(res[behind], 3).tolist()} rad)')


def _check_clear(r2: np.ndarray, min_range: float, what: str,
                 names: Optional[Sequence[str]]) -> None:
    """Raise TriangulationError when the point is within ``min_range`` [m] of a camera."""
    close = np.flatnonzero(~(np.sqrt(r2) > min_range))
    if close.size:
        raise TriangulationError(
            f'the {what} is within min_range_m={min_range} of camera(s) '
            f'{_labels(names, close)}')


#: Pairs evaluated at once when :func:`triangulate` looks for its seed pairs.
SEED_PAIRS_PER_SLICE = 100_000
#: Seed pairs :func:`triangulate` starts Gauss-Newton from, one after the other, until one
#: leads to an admissible estimate.  A far-off bearing can put the best-conditioned pair's
#: intersection behind a camera, or pull the iteration onto one; another pair's start then
#: finds the least-squares estimate clear of the cameras (whose chi2 tells the bearings'
#: disagreement).
MAX_SEEDS = 8


def triangulate(sensor_positions: ArrayLike, bearings: ArrayLike, stddevs: ArrayLike,
                min_angle_rad: float = DEFAULT_MIN_ANGLE_RAD,
                min_range_m: float = DEFAULT_MIN_RANGE_M,
                tolerance_m: float = DEFAULT_TOLERANCE_M,
                max_iterations: int = DEFAULT_MAX_ITERATIONS,
                names: Optional[Sequence[str]] = None) -> Fix:
    """
    Weighted least-squares fix from N >= 2 bearings (Gauss-Newton).

    ``sensor_positions``: (N, 2) [m]; ``bearings``: (N,) [rad]; ``stddevs``: (N,) or scalar
    [rad].  Minimises ``sum_k (wrap(theta_k - atan2(y - y_k, x - x_k)) / sigma_k)^2``,
    starting from the valid pair intersection with the smallest ``sqrt(det Sigma_pair)``,
    with step halving when a step would increase the cost.  Stops when a step is shorter
    than ``tolerance_m`` (or a few ulps of the coordinates).  When that start fails (one of
    the errors below), the next best-conditioned pairs' intersections are tried in turn, up
    to :data:`MAX_SEEDS` starts: one far-off bearing can spoil the best pair's start, and
    the estimate of another start then shows it in its ``chi2``.

    Raises InvalidRequestError for fewer than two bearings, mismatched lengths, non-finite
    input, a bearing beyond +-1e6 rad (:data:`MAX_BEARING_ABS_RAD`) or a stddev outside
    [1e-9, pi] rad; TriangulationError when no pair of rays
    intersects validly (:func:`triangulate_pair`'s test), or from every start the iteration
    does not converge within ``max_iterations``, or the start or the final estimate lies
    behind a camera (its bearing residual exceeds pi/2) or within ``min_range_m`` of one
    (the message is the best-conditioned start's).  ``names`` (one per
    bearing) label the cameras in the messages; without them they are named by index.

    """
    min_angle, min_range = _check_limits(min_angle_rad, min_range_m)
    tol = _finite(tolerance_m, 'tolerance_m')
    if tol < 0.0:
        raise InvalidRequestError(f'tolerance_m must be >= 0, got {tol}')
    try:
        whole = int(max_iterations) == max_iterations and max_iterations >= 1
    except (TypeError, ValueError, OverflowError):      # None, NaN, inf
        whole = False
    if not whole:
        raise InvalidRequestError(
            f'max_iterations must be an integer >= 1, got {max_iterations!r}')
    sensors, theta, sig, names = _rays(sensor_positions, bearings, stddevs, names, 2)
    n = len(sensors)

    seeds, parallel, behind = _seed_pairs(sensors, theta, sig, min_angle, min_range)
    if not seeds:
        raise TriangulationError(
            f'no pair of the {n} rays intersects validly ({parallel} pair(s) '
            f'(anti-)parallel, {behind} behind or at a camera)')
    weights = 1.0 / (sig * sig)
    first_error: Optional[TriangulationError] = None
    for seed, start in seeds:
        try:
            return _least_squares(start, seed, sensors, theta, weights, min_range, tol,
                                  max_iterations, names)
        except TriangulationError as error:
            if first_error is None:
                first_error = error
    # Every seed failed: the best-conditioned pair's failure is the one to report.
    raise first_error


def _rays(sensor_positions: ArrayLike, bearings: ArrayLike, stddevs: ArrayLike,
          names: Optional[Sequence[str]], min_count: int
          ) -> Tuple[np.ndarray, np.ndarray, np.ndarray, Optional[List[str]]]:
    """
    Return the checked N-ray input as arrays (sensors (N, 2), bearings (N,), stddevs (N,)).

    Raises InvalidRequestError for fewer than ``min_count`` bearings, mismatched shapes,
    non-numbers, non-finite values, a stddev outside [1e-9, pi] rad, a bearing beyond
    +-1e6 rad or a number of ``names`` other than N.
    """
    try:
        sensors = np.asarray(sensor_positions, dtype=float)
        theta = np.asarray(bearings, dtype=float)
        sig = np.asarray(stddevs, dtype=float)
    except NOT_A_NUMBER as exc:
        raise InvalidRequestError(f'inputs must be numeric: {exc}') from exc
    if sensors.ndim != 2 or sensors.shape[1] != 2:
        raise InvalidRequestError(f'sensor_positions must have shape (N, 2), got {sensors.shape}')
    n = sensors.shape[0]
    if theta.ndim != 1 or theta.shape[0] != n:
        raise InvalidRequestError(
            f'bearings must have shape ({n},) to match sensor_positions, got {theta.shape}')
    if sig.ndim == 0:
        sig = np.full(n, float(sig))
    if sig.shape != (n,):
        raise InvalidRequestError(
            f'stddevs must be a scalar or have shape ({n},), got {sig.shape}')
    if n < min_count:
        raise InvalidRequestError(f'need at least {min_count} bearings, got {n}')
    if not (np.isfinite(sensors).all() and np.isfinite(theta).all() and np.isfinite(sig).all()):
        raise InvalidRequestError('sensor positions, bearings and stddevs must be finite')
    if not _stddevs_in_range(sig).all():
        raise InvalidRequestError(
            f'stddevs must be in [{MIN_BEARING_STDDEV_RAD:g}, pi] rad, got '
            f'{sig[~_stddevs_in_range(sig)].tolist()}')
    if names is not None:
        names = list(names)
        if len(names) != n:
            raise InvalidRequestError(f'{len(names)} names for {n} bearings')
    if not (np.abs(theta) <= MAX_BEARING_ABS_RAD).all():
        far = np.flatnonzero(~(np.abs(theta) <= MAX_BEARING_ABS_RAD))
        raise InvalidRequestError(
            f'bearings of camera(s) {_labels(names, far)} are beyond +-{MAX_BEARING_ABS_RAD:g} '
            f'rad (no angle of useful precision; send bearings modulo 2*pi)')
    return sensors, theta, sig, names


def _seed_pairs(sensors: np.ndarray, theta: np.ndarray, sig: np.ndarray, min_angle: float,
                min_range: float) -> Tuple[List[Tuple[Tuple[int, int], np.ndarray]], int, int]:
    """
    Return up to :data:`MAX_SEEDS` valid pair intersections, best-conditioned first.

    A pair is better conditioned the smaller its ``det Sigma_pair``.  The pairs are solved
    in slices of :data:`SEED_PAIRS_PER_SLICE` (N bearings have N (N - 1) / 2 pairs: memory
    stays bounded for any N).  Also returns the counts of (anti-)parallel pairs and of
    pairs meeting behind or at a camera.
    """
    ii, jj = np.triu_indices(len(sensors), k=1)
    kept_det: List[np.ndarray] = []
    kept_pairs: List[np.ndarray] = []
    kept_positions: List[np.ndarray] = []
    parallel = behind = 0
    for low in range(0, len(ii), SEED_PAIRS_PER_SLICE):
        a, b = ii[low:low + SEED_PAIRS_PER_SLICE], jj[low:low + SEED_PAIRS_PER_SLICE]
        pos, cov, status = _pair_solve(sensors[a], theta[a], sensors[b], theta[b],
                                       sig[a], sig[b], min_angle, min_range)
        parallel += int(np.count_nonzero(status == PAIR_PARALLEL))
        behind += int(np.count_nonzero(status == PAIR_BEHIND))
        with np.errstate(invalid='ignore', over='ignore'):     # invalid pairs: masked
            det = cov[:, 0, 0] * cov[:, 1, 1] - cov[:, 0, 1] ** 2
        valid = np.flatnonzero(status == PAIR_OK)
        if len(valid) > MAX_SEEDS:
            valid = valid[np.argpartition(det[valid], MAX_SEEDS - 1)[:MAX_SEEDS]]
        kept_det.append(det[valid])
        kept_pairs.append(np.stack([a[valid], b[valid]], axis=1))
        kept_positions.append(pos[valid])
    det = np.concatenate(kept_det)
    pairs = np.concatenate(kept_pairs)
    positions = np.concatenate(kept_positions)
    order = np.argsort(det, kind='stable')[:MAX_SEEDS]
    seeds = [((int(pairs[k, 0]), int(pairs[k, 1])), positions[k].copy()) for k in order]
    return seeds, parallel, behind


def _least_squares(p: np.ndarray, seed: Tuple[int, int], sensors: np.ndarray,
                   theta: np.ndarray, weights: np.ndarray, min_range: float, tol: float,
                   max_iterations: int, names: Optional[Sequence[str]]) -> Fix:
    """Return the Gauss-Newton fix started at ``p`` (see :func:`triangulate`)."""
    n = len(sensors)
    scale = float(np.max(np.abs(sensors)))
    res, d, r2 = _residuals(p, sensors, theta)
    _check_clear(r2, min_range, 'seed intersection', names)     # (no bearing at a camera)
    _check_in_front(res, 'seed intersection', names)
    cost = float(np.dot(weights, res * res))
    iterations = 0
    converged = False
    while iterations < max_iterations:
        iterations += 1
        hx, hy, jxx, jxy, jyy = _information(d, r2, weights)
        gx = float(np.dot(weights * hx, res))
        gy = float(np.dot(weights * hy, res))
        det_j = jxx * jyy - jxy * jxy
        if not det_j > 0.0 or not math.isfinite(det_j):
            _check_clear(r2, min_range, 'Gauss-Newton iterate', names)
            raise TriangulationError(
                'Gauss-Newton reached a degenerate geometry (the estimate collinear with '
                'all the cameras)')
        step = np.array([(jyy * gx - jxy * gy) / det_j, (jxx * gy - jxy * gx) / det_j])
        stop = max(tol, 64.0 * _EPS * max(1.0, scale, float(np.max(np.abs(p)))))
        alpha = 1.0
        while True:
            cand = p + alpha * step
            c_res, c_d, c_r2 = _residuals(cand, sensors, theta)
            c_cost = float(np.dot(weights, c_res * c_res))
            length = alpha * math.hypot(step[0], step[1])
            if c_cost <= cost or length <= stop:
                break
            alpha *= 0.5
        p, res, d, r2, cost = cand, c_res, c_d, c_r2, c_cost
        if length <= stop:
            converged = True
            break
    if not converged:
        raise TriangulationError(f'Gauss-Newton did not converge in {max_iterations} steps')

    _check_clear(r2, min_range, 'least-squares estimate', names)     # (no bearing at a camera)
    _check_in_front(res, 'least-squares estimate', names)
    _, _, jxx, jxy, jyy = _information(d, r2, weights)
    det_j = jxx * jyy - jxy * jxy
    _, _, gxx, gxy, gyy = _information(d, r2, np.ones(n))
    det_g = gxx * gyy - gxy * gxy
    if not (det_j > 0.0 and det_g > 0.0 and math.isfinite(det_j) and math.isfinite(det_g)):
        raise TriangulationError('the information matrix is singular at the estimate')
    covariance = np.array([[jyy, -jxy], [-jxy, jxx]]) / det_j
    return Fix(position=p,
               covariance=covariance,
               residuals_rad=res,
               iterations=iterations,
               gdop=1.0 / math.sqrt(det_g),
               chi2=cost,
               seed_pair=seed)


def standardised_residuals(sensor_positions: ArrayLike, fix: Fix,
                           stddevs: ArrayLike) -> np.ndarray:
    """
    Return |r_k| / (σ_k √(1 − h_kk)) for the bearings of an N-ray ``fix`` (N ≥ 3).

    h_kk is bearing k's leverage, σ_k⁻² h_kᵀ Σ h_k with the Jacobian row h_k at the estimate:
    the leave-one-out test of a linear model, so the largest value names the bearing most
    likely wrong.  With N = 3 (one degree of freedom) all three are equal.  Raises
    InvalidRequestError when the sensors, the fix's residuals and ``stddevs`` do not match
    (or :func:`triangulate` would refuse them).
    """
    sensors, _, sig, _ = _rays(sensor_positions, fix.residuals_rad, stddevs, None, 3)
    offset = fix.position - sensors
    squared = offset[:, 0] * offset[:, 0] + offset[:, 1] * offset[:, 1]
    weights = 1.0 / (sig * sig)
    hx, hy, _, _, _ = _information(offset, squared, weights)
    covariance = fix.covariance
    leverage = weights * (hx * hx * covariance[0, 0] + 2.0 * hx * hy * covariance[0, 1]
                          + hy * hy * covariance[1, 1])
    return np.abs(fix.residuals_rad) / (sig * np.sqrt(np.maximum(1.0 - leverage, 1e-12)))


@dataclass
class FarOffBearing:
    """One bearing that the fix of all the others does not explain (:func:`far_off_bearings`)."""

    index: int
    residual_rad: float
    sigmas: float
    p_value: float
    fix_without: Fix


def far_off_bearings(sensor_positions: ArrayLike, bearings: ArrayLike, stddevs: ArrayLike,
                     level: float) -> List[FarOffBearing]:
    """
    Return the bearings (N >= 3) that the fix of the other N - 1 contradicts, likeliest first.

    For each bearing k: the fix of the others (:func:`triangulate`; skipped when it fails, or
    when N - 1 >= 3 and its own chi2 test fails at ``level``) predicts k's bearing with the
    variance h_k^T Sigma h_k (h_k its Jacobian row at that fix); k is far off when
    r_k^2 / (sigma_k^2 + h_k^T Sigma h_k) has a chi2(1) p-value below ``level``.  In the
    linearised model this is the leave-one-out form of the all-bearing chi2 test, for when
    the all-bearing fix itself fails (a far-off bearing can draw it onto a camera).
    ``sigmas`` is the square root of that ratio.  The likeliest wrong bearing is the one
    without which the others agree best (the smallest chi2 of ``fix_without``; to 1e-9, then
    the largest ``sigmas``), not the largest residual: left without a good bearing, the
    others still hold the far-off one and bend to it, so the good one can look the most off.
    Raises InvalidRequestError for input :func:`triangulate` refuses, fewer than three
    bearings or a ``level`` outside (0, 1).
    """
    sensors, theta, sig, _ = _rays(sensor_positions, bearings, stddevs, None, 3)
    if not (is_real(level) and 0.0 < level < 1.0):
        raise InvalidRequestError(f'level must be a number in (0, 1), got {level!r}')
    n = len(sensors)
    found = []
    for k in range(n):
        others = np.flatnonzero(np.arange(n) != k)
        try:
            fix = triangulate(sensors[others], theta[others], sig[others])
        except TriangulationError:
            continue
        if n - 1 >= 3 and chi2_p_value(fix.chi2, n - 3) < level:
            continue
        offset = fix.position - sensors[k]
        squared = float(np.dot(offset, offset))
        row = np.array([-offset[1], offset[0]]) / squared
        variance = float(sig[k]) ** 2 + float(row @ fix.covariance @ row)
        residual = float(wrap_angle_rad(theta[k] - math.atan2(offset[1], offset[0])))
        ratio = residual * residual / variance
        p_value = chi2_p_value(ratio, 1)
        if p_value < level:
            found.append(FarOffBearing(index=k, residual_rad=residual,
                                       sigmas=math.sqrt(ratio), p_value=p_value,
                                       fix_without=fix))
    return sorted(found, key=lambda bearing: (round(bearing.fix_without.chi2, 9),
                                              -bearing.sigmas))


# --------------------------------------------------------------------------- ROS pose helper


def covariance_to_pose_covariance(cov2x2: ArrayLike) -> List[float]:
    """
    Embed a 2x2 position covariance [m^2] in a 6x6 row-major pose covariance (36 floats).

    The order is (x, y, z, rotX, rotY, rotZ) as in geometry_msgs/PoseWithCovariance.  Only
    indices 0, 1, 6, 7 (the x, y block) are meaningful; every other entry is 0.0: rather than
    inflated variances for the unmeasured variables, robot_localization selects what it fuses
    ("Migrating from robot_pose_ekf", Covariances in Source Messages), so configure the filter
    to fuse only x and y from this source (``pose0_config``).  The off-diagonal is
    symmetrised.  Raises InvalidRequestError for a non-(2, 2), non-finite, asymmetric or
    indefinite input, so the result never contains NaN.

    """
    try:
        c = np.asarray(cov2x2, dtype=float)
    except NOT_A_NUMBER as exc:
        raise InvalidRequestError(f'covariance must be numeric: {exc}') from exc
    if c.shape != (2, 2):
        raise InvalidRequestError(f'covariance must have shape (2, 2), got {c.shape}')
    if not np.isfinite(c).all():
        raise InvalidRequestError('covariance contains non-finite values')
    sxx, syy = float(c[0, 0]), float(c[1, 1])
    if sxx < 0.0 or syy < 0.0:
        raise InvalidRequestError(f'covariance has a negative variance: {sxx}, {syy}')
    sxy = 0.5 * (float(c[0, 1]) + float(c[1, 0]))
    if abs(float(c[0, 1]) - float(c[1, 0])) > 1e-9 * max(abs(sxy), sxx, syy, 1e-300):
        raise InvalidRequestError('covariance is not symmetric')
    if sxy * sxy > sxx * syy * (1.0 + 1e-9) + 1e-300:
        raise InvalidRequestError('covariance is not positive semi-definite')
    out = [0.0] * 36
    out[0], out[1], out[6], out[7] = sxx, sxy, sxy, syy
    return out
