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
The deployed camera network: sensor lookup, assign(w, S), localization, atomic save/load.

A :class:`Deployment` is what the node serves after ``compute_placement`` with ``deploy``:
the sensors with stable ids (``cam_00``, ``cam_01``, ..., see :mod:`.naming`), their
positions [m] and bearing noise [rad], the uncertainty model and thresholds they were planned
for, and the instance (workspace) they were computed on, so that the workspace and the model
can be rebuilt from the file alone.  Cameras have a range of D* (0 = unlimited) and are
omnidirectional (heading NaN, field of view 2π) or directional (a heading [rad] and the
network's one field of view): assign, the uncertainty map and localize count a camera only
within its view, exactly as the placement assumed.

Localization (:meth:`Deployment.localize`)
------------------------------------------
Two bearings give the closed-form pair fix.  With more than two bearings both fixes are
computed: the all-bearing weighted least-squares fix, and the best-pair fix (assign(w, S)
restricted to the measuring sensors, evaluated at the all-bearing estimate, then that pair's
closed-form fix).  ``mode='all'`` (the default) returns the all-bearing fix, with every
measuring sensor in ``used_ids``: it uses all the information and its covariance
(Hᵀ R⁻¹ H)⁻¹ is never larger than the pair's.  ``mode='best_pair'`` returns the pair fix (the
paper's setting, whose U is the one the placement bounds).  Both are in the result.
Before either is returned, the all-bearing fix's residuals must pass a χ² test (N − 2
degrees of freedom, level ``consistency_p``): bearings that disagree beyond their noise (a
wrong id, bearing or calibration) raise InconsistentBearingsError instead of a confident fix
in the wrong place.

``uncertainty`` is the model's U of the used pair at the estimate; for the all-bearing fix it
is the U of the pair assign(w, S) picks among the used sensors at the estimate (an upper bound
on what the fix achieves), or, when no valid pair sees it, the smallest U over their pairs.

The estimate must lie in the free space and be visible from every used camera, within a
tolerance of ``tolerance_sigma`` standard deviations of the fix (its largest axis): a robot
next to a wall otherwise gets a refusal for every other noisy fix.  The returned position is
the estimate itself, never moved.

File format (:meth:`Deployment.save`, :func:`load_deployment`)
--------------------------------------------------------------
JSON: ``{"format": "sensor_placement_ros.deployment", "version": 1, "sha256": ...,
"deployment": {...}}``, the checksum taken over the canonical JSON of ``deployment`` (sorted
keys, no spaces), so a truncated or edited file is detected (and a key given twice in one
object, which the checksum of the parsed values would not show, is refused).  ``save``
writes a temporary file in the same directory, fsyncs it, renames it over the target
(``os.replace``) and fsyncs the directory; then it writes the same content to ``<path>.bak``
the same way.  A reader therefore always sees either the old or the new complete file.
``load_deployment`` falls back to ``<path>.bak`` when the main file is present but unreadable
or corrupt; a missing main file means no deployment (the ``.bak`` copy is not used then, so
deleting the file resets).  A file of more than MAX_FILE_BYTES is refused before it is read,
one whose instance has more than MAX_VERTICES vertices before its workspace is built, and
``file_bytes`` writes neither.
"""

from dataclasses import dataclass, field
import functools
import glob
import hashlib
import json
import math
import os
from pathlib import Path
import threading
import time
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple, TypeVar

import numpy as np
import shapely
from shapely.geometry import Point
from shapely.ops import nearest_points

from .coverage import _widest_columns, evaluate_placement, gdop_left_out_bound
from .errors import (DeploymentFileError, InconsistentBearingsError, InvalidRequestError,
                     NotCoveredError, OutsideWorkspaceError, SensorPlacementError,
                     TooLargeError, TriangulationError, UnknownSensorError)
from .files import (FileTooLargeError, NotRegularFileError, read_regular_file,
                    unique_json_object, write_atomically)
from .instance import (FULL_TURN_RAD, Instance, instance_to_dict,
                       MIN_FIELD_OF_VIEW_RAD, model_settings_problem, read_threshold)
from .models import (effective_min_angle, gdop_uncertainty, get_model, LIMIT_TOLERANCE,
                     pair_is_valid, range_uncertainty, UncertaintyModel)
from .naming import frame_id_problem, sensor_id_problem, sensor_ids
from .triangulation import (bearing_stddev_problem, chi2_p_value, far_off_bearings, Fix,
                            MAX_BEARING_ABS_RAD, MAX_BEARING_STDDEV_RAD,
                            MIN_BEARING_STDDEV_RAD, standardised_residuals, triangulate,
                            triangulate_pair)
from .values import (float_array, integer_at_least, is_real, NOT_A_NUMBER, real_number,
                     shown, xy_rows)
from .visibility import angle_off_heading, in_field_of_view, segments_in_free_space
from .workspace import open_plane_workspace, Workspace

__all__ = ['DeployedSensor', 'Deployment', 'Localization', 'load_deployment', 'major_axis_m',
           'remove_stale_temporaries',
           'FORMAT_NAME', 'FORMAT_VERSION', 'MAX_FILE_BYTES', 'MAX_SENSORS', 'MAX_VERTICES',
           'MAX_STAMP_S', 'MAX_BEARINGS', 'LOCALIZE_MODES', 'DEFAULT_CONSISTENCY_P']

FORMAT_NAME = 'sensor_placement_ros.deployment'
FORMAT_VERSION = 1
#: A deployment file larger than this is refused before it is read [bytes].
MAX_FILE_BYTES = 64 * 1024 * 1024
#: A deployment with more sensors than this is refused (a placement never needs so many).
MAX_SENSORS = 10_000
#: A deployment file whose instance's boundary and obstacles have more vertices than this in
#: all is refused before any polygon is built, and :meth:`Deployment.file_bytes` writes none:
#: 50 times the node's default ``max_vertices`` (2,000).  The workspace of 33,000 triangle
#: obstacles (100,000 vertices) takes about 11 s to build at start-up (650,000 triangles,
#: which fit in MAX_FILE_BYTES, had taken 150 s).
MAX_VERTICES = 100_000
#: A deployment's stamp is at least 0 and below this [s since the epoch]: a builtin_interfaces
#: Time's ``sec`` is an int32.
MAX_STAMP_S = 2.0 ** 31
#: Most bearings one localize request may carry (the N-ray fix seeds from all pairs).
MAX_BEARINGS = 64
#: Which fix :meth:`Deployment.localize` returns with more than two bearings.
LOCALIZE_MODES = ('all', 'best_pair')
#: Level of the χ² test of :meth:`Deployment.localize` with more than two bearings: a fix
#: whose residuals are less likely than this under the bearings' noise is refused.
DEFAULT_CONSISTENCY_P = 1e-3


@dataclass(frozen=True)
class DeployedSensor:
    """
    One deployed camera.

    ``heading_rad`` NaN and ``field_of_view_rad`` 2π mean omnidirectional; ``max_range_m`` 0
    means unlimited; ``bearing_stddev_rad`` is the 1-sigma noise of one bearing.
    """

    sensor_id: str
    x_m: float
    y_m: float
    bearing_stddev_rad: float
    max_range_m: float = 0.0
    heading_rad: float = math.nan
    field_of_view_rad: float = 2.0 * math.pi

    @property
    def directional(self) -> bool:
        """Return True when the camera sees only within its field of view (heading set)."""
        return not math.isnan(self.heading_rad) and self.field_of_view_rad < 2.0 * math.pi


@dataclass
class Localization:
    """
    The answer of :meth:`Deployment.localize`.

    ``fix`` is the returned fix, ``used_ids`` the sensors whose bearings produced it and
    ``uncertainty`` the model's U of the used pair at the estimate.  ``all_fix`` (N ≥ 3 only)
    and ``pair_fix`` / ``pair_ids`` hold both fixes whichever one was returned.
    """

    fix: Fix
    used_ids: List[str]
    uncertainty: float
    mode: str
    pair_fix: Optional[Fix] = None
    pair_ids: Optional[List[str]] = None
    all_fix: Optional[Fix] = None


def _canonical(payload: Mapping[str, Any]) -> bytes:
    return json.dumps(payload, sort_keys=True, separators=(',', ':'), allow_nan=False,
                      ensure_ascii=True).encode('ascii')


def _finite_or_zero(value: float) -> float:
    return float(value) if math.isfinite(value) else 0.0


def _check_num_sensors(count: int) -> None:
    """Raise InvalidRequestError when ``count`` sensors exceed MAX_SENSORS."""
    if count > MAX_SENSORS:
        raise InvalidRequestError(f'{count} sensors exceed the limit of {MAX_SENSORS}')


def _vertex_count(instance: Mapping[str, Any]) -> int:
    """
    Return how many vertices an instance's boundary and obstacles list in all (no shapely).

    A value that is no list counts 0: :meth:`Workspace.from_coordinates` refuses it.
    """
    def length(value: Any) -> int:
        return len(value) if isinstance(value, (list, tuple)) else 0

    obstacles = instance.get('obstacles')
    return length(instance.get('boundary')) + (
        sum(length(obstacle) for obstacle in obstacles)
        if isinstance(obstacles, (list, tuple)) else 0)


def _model_settings(data: Mapping[str, Any],
                    model: UncertaintyModel) -> Tuple[float, float, float]:
    """
    Return (U*, α* [rad], D* [m]) of a deployment's instance, held to make_instance's rules.

    A file holds them as the instance was planned with (0: none); one edited or written by
    other code is refused where make_instance would refuse it, instead of being served with
    other settings (a negative U* or D* had been read as none, α* ≥ π/2 as a window no pair
    meets, ``true`` as 1 rad).
    """
    u_star = read_threshold(data.get('max_uncertainty'), 'the instance max_uncertainty',
                            zero_means_none=True)
    d_star = read_threshold(data.get('max_distance'), 'the instance max_distance',
                            zero_means_none=True)
    value = data.get('min_angle')
    alpha = 0.0 if value is None else real_number(
        value, InvalidRequestError, f'the instance min_angle must be a number, got '
                                    f'{shown(value)}')
    if not 0.0 <= alpha < 0.5 * math.pi:
        raise InvalidRequestError(f'the instance min_angle must be in [0, pi/2) rad, got '
                                  f'{shown(value)}')
    problem = model_settings_problem(model, u_star, alpha, d_star)
    if problem is not None:
        raise InvalidRequestError(f'the deployment instance: {problem}')
    return u_star, alpha, d_star


_Method = TypeVar('_Method', bound=Callable[..., Any])


def _serialised(method: _Method) -> _Method:
    """
    Run a query method under the deployment's lock.

    The queries use the workspace's prepared shapely geometry, and shapely releases the GIL
    in its predicates; GEOS prepared geometries are not thread-safe (libgeos/geos#825), so
    two threads querying one deployment at once (the node's executor threads) can crash the
    process with a segmentation fault.

    """
    @functools.wraps(method)
    def wrapper(self: 'Deployment', *args: Any, **kwargs: Any) -> Any:
        with self._geometry_lock:
            return method(self, *args, **kwargs)
    return wrapper  # type: ignore[return-value]


@dataclass
class Deployment:
    """
    A deployed camera network and everything needed to serve it (see the module docstring).

    Build one with :meth:`from_placement` or :func:`load_deployment`; the constructor checks
    the data (ids unique, positions finite, the instance a valid workspace).
    """

    sensors: Tuple[DeployedSensor, ...]
    instance_data: Dict[str, Any] = field(repr=False)
    model: str
    max_uncertainty: float
    frame_id: str = 'map'
    stamp_s: float = 0.0
    algorithm: str = ''
    status: str = ''
    lower_bound: int = 0
    num_targets: int = 0
    num_candidates: int = 0
    open_plane: bool = False
    uncertainty_factor: float = 1.0
    source: str = field(default='', compare=False)
    load_warning: str = field(default='', compare=False)

    def __post_init__(self) -> None:
        """Validate the data and rebuild the workspace and the evaluation instance."""
        self.sensors = tuple(self.sensors)
        self._geometry_lock = threading.RLock()
        if len(self.sensors) < 2:
            raise InvalidRequestError(
                f'a deployment needs at least 2 sensors, got {len(self.sensors)}')
        _check_num_sensors(len(self.sensors))
        self.ids = [sensor.sensor_id for sensor in self.sensors]
        for name in self.ids:
            # Also for a file written before these rules (or edited): get_assignment would
            # hand out an id that localize refuses.
            if sensor_id_problem(name):
                raise InvalidRequestError(f'sensor id {sensor_id_problem(name)}')
        self._index = {sensor_id: k for k, sensor_id in enumerate(self.ids)}
        if len(self._index) != len(self.ids):
            raise InvalidRequestError('sensor ids of a deployment must be unique')
        frame_problem = (frame_id_problem(self.frame_id) if isinstance(self.frame_id, str)
                         else f'{self.frame_id!r} is not a string')
        if frame_problem:
            raise InvalidRequestError(f'frame_id {frame_problem} (tf2 cannot use it)')
        if not (is_real(self.stamp_s) and 0.0 <= self.stamp_s < MAX_STAMP_S):
            # A stamp in ms or ns (1.7e12, 1.7e18) would go out as the last time a ROS Time
            # holds (2038) and /diagnostics would say it was computed in the year 55,000.
            raise InvalidRequestError(
                f'stamp {shown(self.stamp_s)} is not a time in seconds from 0 to 2**31 (a ROS '
                f'Time); milliseconds or nanoseconds?')
        self.positions = np.array([[s.x_m, s.y_m] for s in self.sensors], dtype=float)
        #: Headings [rad] (NaN: omnidirectional) and fields of view [rad] of the sensors.
        self.headings = np.array([s.heading_rad for s in self.sensors], dtype=float)
        self.fields_of_view = np.array([s.field_of_view_rad for s in self.sensors],
                                       dtype=float)
        if not (np.all(np.isfinite(self.fields_of_view)) and np.all(self.fields_of_view > 0.0)
                and np.all(np.isnan(self.headings) | np.isfinite(self.headings))):
            raise InvalidRequestError('sensor headings must be finite or null (omnidirectional) '
                                      'and fields of view finite and > 0 rad')
        self._check_views()
        directional = np.array([s.directional for s in self.sensors], dtype=bool)
        #: The headings that limit a view [rad] (NaN: the camera sees all around).
        self.view_headings = np.where(directional, self.headings, np.nan)
        # Python floats for the scalar path of localize.
        self._heading_list = self.view_headings.tolist()
        self._field_list = self.fields_of_view.tolist()
        #: True when some sensor sees only within its field of view around its heading.
        self.directional = bool(directional.any())
        if self.directional and len(np.unique(self.fields_of_view[directional])) > 1:
            raise InvalidRequestError('the directional cameras of a network must share one '
                                      'field_of_view')
        self.stddevs = np.array([s.bearing_stddev_rad for s in self.sensors], dtype=float)
        # Python floats for the scalar two-bearing path of localize (no numpy per call).
        self._xy = [(float(x), float(y)) for x, y in self.positions]
        self._stddev_list = [float(value) for value in self.stddevs]
        #: triu_indices(k, 1) by k: every assign needs the pairs of the sensors that see it.
        self._pairs: Dict[int, Tuple[np.ndarray, np.ndarray]] = {}
        self._segments = np.empty((2, 2, 2))      # the two sight lines of _pair_in_view
        if not np.all(np.isfinite(self.positions)):
            raise InvalidRequestError('sensor positions must be finite')
        for sensor in self.sensors:
            problem = bearing_stddev_problem(sensor.bearing_stddev_rad,
                                             f'the bearing_stddev of {sensor.sensor_id}')
            if problem is not None:
                raise InvalidRequestError(problem)
        data = self.instance_data
        if not isinstance(data, Mapping) or 'boundary' not in data:
            raise InvalidRequestError('the deployment instance needs a boundary')
        self.workspace = Workspace.from_coordinates(data['boundary'],
                                                    data.get('obstacles') or ())
        model = get_model(self.model)
        evaluation_workspace = self.workspace
        if self.open_plane:
            evaluation_workspace = open_plane_workspace(self.workspace, self.positions)
        factor = float(self.uncertainty_factor)
        if not (math.isfinite(factor) and factor >= 1.0):
            raise InvalidRequestError(f'uncertainty_factor must be >= 1, got {factor!r}')
        planned_u_star, alpha, d_star = _model_settings(data, model)
        u_star = factor * planned_u_star
        self._check_ranges(d_star)
        #: The instance used to evaluate pairs: no targets, the sensors as candidates.
        self.instance = Instance(workspace=evaluation_workspace, targets=np.zeros((0, 2)),
                                 candidates=self.positions, model=model,
                                 max_uncertainty=u_star, min_angle_rad=alpha,
                                 max_distance_m=d_star, name=str(data.get('name', '')),
                                 field_of_view_rad=float(self.fields_of_view[directional][0])
                                 if self.directional else 2.0 * math.pi,
                                 candidate_headings_rad=self.view_headings
                                 if self.directional else None)
        #: uncertainty_map's last result and the max_points it was computed for.
        self._uncertainty_map: Optional[Tuple[int, Tuple[float, np.ndarray, np.ndarray]]] = \
            None
        self._sensor_inside = evaluation_workspace.contains(self.positions)
        #: Free-space edges for the scalar sight-line test (small workspaces only).
        self._edges = _FreeSpaceEdges.of(self.workspace)
        self._min_angle = effective_min_angle(model, u_star, alpha)
        #: Identifies what robots rely on (sensor ids, poses, noise, frame): 16 hex digits of
        #: their SHA-256, the same for the same network whenever it is deployed or loaded.
        self.network_id = hashlib.sha256(_canonical(
            {'sensors': self.to_dict()['sensors'], 'frame_id': self.frame_id})).hexdigest()[:16]

    def _check_views(self) -> None:
        """
        Refuse a field of view that make_instance would not give a camera.

        A view is [MIN_FIELD_OF_VIEW_RAD, 2π) around a heading, or 2π (omnidirectional); a
        camera without a heading (NaN) is omnidirectional.  A file edited to hold a wider
        view or a view without a heading had been served as an omnidirectional camera and
        published with that field of view.

        """
        for sensor in self.sensors:
            view = sensor.field_of_view_rad
            if not MIN_FIELD_OF_VIEW_RAD <= view <= FULL_TURN_RAD:
                raise InvalidRequestError(
                    f'the field_of_view of {sensor.sensor_id} must be in '
                    f'[{MIN_FIELD_OF_VIEW_RAD:.4g}, 2*pi] rad (2*pi: omnidirectional), got '
                    f'{view!r}')
            if math.isnan(sensor.heading_rad) and view != FULL_TURN_RAD:
                raise InvalidRequestError(
                    f'{sensor.sensor_id} has no heading (null: omnidirectional) but a '
                    f'field_of_view of {view:.4g} rad; a directional camera needs its heading')

    def _check_ranges(self, max_distance_m: float) -> None:
        """
        Refuse sensor ranges other than the network's D* (``max_range`` 0: unlimited).

        Pairs are valid within the instance's D* (``max_distance``), which is what every
        camera's ``max_range`` says; a file edited to give one camera another range would be
        published with it while assign ignored it, so it is refused instead.

        """
        network = _finite_or_zero(max_distance_m)
        for sensor in self.sensors:
            value = sensor.max_range_m
            if not is_real(value) or not math.isfinite(value) or value < 0.0:
                raise InvalidRequestError(f'the max_range of {sensor.sensor_id} must be a '
                                          f'finite number >= 0 m (0: unlimited), got {value!r}')
            if abs(value - network) > 1e-9 * max(1.0, network):
                raise InvalidRequestError(
                    f"{sensor.sensor_id} has max_range {value:g} m but the network's "
                    f'max_distance is {network:g} m (0: unlimited): every camera of a '
                    f'deployment has the range the network was planned with; per-camera '
                    f'ranges are not supported')

    def __getstate__(self) -> Dict[str, Any]:
        """Return the state to pickle (the solver process sends deployments): all but the lock."""
        state = dict(self.__dict__)
        del state['_geometry_lock']
        return state

    def __setstate__(self, state: Dict[str, Any]) -> None:
        """Restore a pickled deployment: a new lock, the free spaces prepared again."""
        self.__dict__.update(state)
        self._geometry_lock = threading.RLock()
        # Pickled shapely geometries come back unprepared; the queries rely on preparation.
        shapely.prepare(self.workspace.free_space)
        shapely.prepare(self.instance.workspace.free_space)

    # ------------------------------------------------------------------ construction

    @classmethod
    def from_placement(cls, instance: Instance, sensors: np.ndarray, max_uncertainty: float,
                       bearing_stddev_rad: float, frame_id: str = 'map',
                       stamp_s: Optional[float] = None, algorithm: str = '',
                       status: str = '', lower_bound: int = 0,
                       open_plane: bool = False,
                       uncertainty_factor: float = 1.0,
                       ids: Optional[Sequence[str]] = None,
                       headings_rad: Optional[Sequence[float]] = None) -> 'Deployment':
        """
        Deploy ``sensors`` (K, 2) [m] computed for ``instance``.

        ``open_plane`` marks placements whose model ignores walls and may put cameras outside
        the boundary (the constant-factor algorithm); pairs are then evaluated in an
        obstacle-free plane, while robot positions are still checked against the workspace.
        ``uncertainty_factor`` scales U* for the validity of pairs: an approximation that
        guarantees U(S, W) <= 6 U* is served with pairs valid up to 6 U*.  ``ids`` names the
        sensors (a surveyed network keeps its own; default ``cam_00``, ...).  ``headings_rad``
        (one per sensor, a directional instance's placement needs them) are the cameras'
        headings; their field of view is the instance's.

        """
        positions = xy_rows(sensors, InvalidRequestError, 'sensors')
        if instance.directional and headings_rad is None:
            raise InvalidRequestError('a placement of directional cameras needs their headings')
        if instance.directional:
            headings = [float(value) for value in np.asarray(headings_rad, dtype=float)]
            if len(headings) != len(positions):
                raise InvalidRequestError(f'{len(headings)} headings for {len(positions)} '
                                          f'sensors')
        else:
            headings = [math.nan] * len(positions)
        problem = bearing_stddev_problem(bearing_stddev_rad, 'bearing_stddev')
        if problem is not None:
            raise InvalidRequestError(problem)
        stddev = float(bearing_stddev_rad)
        max_range = _finite_or_zero(instance.max_distance_m)
        names = sensor_ids(len(positions)) if ids is None else list(ids)
        if len(names) != len(positions):
            raise InvalidRequestError(f'{len(names)} ids for {len(positions)} sensors')
        deployed = tuple(
            DeployedSensor(sensor_id=sensor_id, x_m=float(x), y_m=float(y),
                           bearing_stddev_rad=stddev, max_range_m=max_range,
                           heading_rad=heading, field_of_view_rad=instance.field_of_view_rad)
            for sensor_id, (x, y), heading in zip(names, positions, headings))
        return cls(sensors=deployed, instance_data=instance_to_dict(instance),
                   model=instance.model.name, max_uncertainty=float(max_uncertainty),
                   frame_id=str(frame_id),
                   stamp_s=time.time() if stamp_s is None else float(stamp_s),
                   algorithm=str(algorithm), status=str(status), lower_bound=int(lower_bound),
                   num_targets=instance.num_targets, num_candidates=instance.num_candidates,
                   open_plane=bool(open_plane), uncertainty_factor=float(uncertainty_factor))

    def to_dict(self) -> Dict[str, Any]:
        """Return the JSON payload (NaN heading as null, unlimited range as 0)."""
        return {
            'sensors': [{'id': s.sensor_id, 'x': s.x_m, 'y': s.y_m,
                         'heading': None if math.isnan(s.heading_rad) else s.heading_rad,
                         'field_of_view': s.field_of_view_rad, 'max_range': s.max_range_m,
                         'bearing_stddev': s.bearing_stddev_rad} for s in self.sensors],
            'instance': self.instance_data,
            'model': self.model,
            'max_uncertainty': self.max_uncertainty if math.isfinite(self.max_uncertainty)
            else None,
            'frame_id': self.frame_id,
            'stamp': self.stamp_s,
            'algorithm': self.algorithm,
            'status': self.status,
            'lower_bound': self.lower_bound,
            'num_targets': self.num_targets,
            'num_candidates': self.num_candidates,
            'open_plane': self.open_plane,
            'uncertainty_factor': self.uncertainty_factor,
        }

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], source: str = '') -> 'Deployment':
        """
        Rebuild a deployment from :meth:`to_dict`; InvalidRequestError on bad content.

        Every field must have the type :meth:`to_dict` writes (numbers, no booleans or
        strings for them; ``open_plane`` a boolean; counts integers >= 0); the message names
        the field that does not.  An instance whose boundary and obstacles have more than
        MAX_VERTICES vertices is a TooLargeError, raised before its workspace is built.

        """
        if not isinstance(data, Mapping):
            raise InvalidRequestError(f'malformed deployment data: expected a mapping, got '
                                      f'{shown(data)}')
        try:
            instance = data['instance']
            if not isinstance(instance, Mapping):
                raise InvalidRequestError(f'instance must be a mapping, got {shown(instance)}')
            vertices = _vertex_count(instance)
            if vertices > MAX_VERTICES:
                # Counted before any polygon is built: no file of the package has so many.
                raise TooLargeError(
                    f'the instance boundary and obstacles have {vertices} vertices, more than '
                    f'the limit of {MAX_VERTICES} of a deployment (deployment.MAX_VERTICES)')
            rows = data['sensors']
            if isinstance(rows, list):
                _check_num_sensors(len(rows))     # before a million rows are read (18 s)
            if not isinstance(rows, list) or not all(isinstance(s, Mapping) for s in rows):
                raise InvalidRequestError(f'sensors must be a list of {{id, x, y, ...}} '
                                          f'mappings, got {shown(rows)}')
            sensors = tuple(_sensor_from_dict(row) for row in rows)
            max_u = data.get('max_uncertainty')
            max_u = math.inf if max_u is None else _number(max_u, 'max_uncertainty')
            if math.isnan(max_u) or max_u < 0.0:
                raise InvalidRequestError(f'max_uncertainty must be a number >= 0 or null, '
                                          f'got {shown(data.get("max_uncertainty"))}')
            return cls(sensors=sensors, instance_data=dict(instance),
                       model=_text(data['model'], 'model'),
                       max_uncertainty=max_u,
                       frame_id=_text(data.get('frame_id', 'map'), 'frame_id'),
                       stamp_s=_number(data.get('stamp', 0.0), 'stamp'),
                       algorithm=_text(data.get('algorithm', ''), 'algorithm'),
                       status=_text(data.get('status', ''), 'status'),
                       lower_bound=_count(data.get('lower_bound', 0), 'lower_bound'),
                       num_targets=_count(data.get('num_targets', 0), 'num_targets'),
                       num_candidates=_count(data.get('num_candidates', 0), 'num_candidates'),
                       open_plane=_flag(data.get('open_plane', False), 'open_plane'),
                       uncertainty_factor=_number(data.get('uncertainty_factor', 1.0),
                                                  'uncertainty_factor'),
                       source=source)
        except KeyError as error:
            raise InvalidRequestError(f'malformed deployment data: no {error}') from None
        except (TypeError, ValueError, AttributeError, OverflowError) as error:
            if isinstance(error, SensorPlacementError):
                raise
            raise InvalidRequestError(f'malformed deployment data: {error!r}') from None

    # ------------------------------------------------------------------ persistence

    def file_bytes(self) -> bytes:
        """
        Return the content of the deployment file (the module docstring's format).

        Raises DeploymentFileError when the deployment cannot be serialised, or when
        :func:`load_deployment` would refuse the file: an instance of more than MAX_VERTICES
        vertices, or a file of more than MAX_FILE_BYTES (a node whose ``max_vertices`` or
        ``max_targets`` is raised can compute such a network, but not deploy it to a file).

        """
        vertices = _vertex_count(self.instance_data)
        if vertices > MAX_VERTICES:
            raise DeploymentFileError(
                f'the deployment is not written: its boundary and obstacles have {vertices} '
                f'vertices, more than the limit of {MAX_VERTICES} of a deployment file '
                f'(deployment.MAX_VERTICES), which would not load again')
        payload = self.to_dict()
        try:
            body = _canonical(payload)
        except ValueError as error:
            raise DeploymentFileError(f'deployment cannot be serialised: {error}') from None
        document = {'format': FORMAT_NAME, 'version': FORMAT_VERSION,
                    'sha256': hashlib.sha256(body).hexdigest(), 'deployment': payload}
        data = (json.dumps(document, indent=1, sort_keys=True, allow_nan=False) + '\n').encode(
            'utf-8')
        if len(data) > MAX_FILE_BYTES:
            # Explicit targets or candidates are written too: 2 million of them are more.
            raise DeploymentFileError(
                f'the deployment is not written: its file would be {len(data)} bytes, more '
                f'than the limit of {MAX_FILE_BYTES} of a deployment file '
                f'(deployment.MAX_FILE_BYTES), which would not load again')
        return data

    def save(self, path: str | os.PathLike, data: Optional[bytes] = None,
             before_commit: Optional[Callable[[], None]] = None) -> Optional[str]:
        """
        Write the deployment atomically to ``path`` and then to ``path + '.bak'``.

        ``data`` is :meth:`file_bytes` when the caller has it already (the node gets it from
        its solver process); None computes it.  The main file is the commit point: raises
        DeploymentFileError (with the OS reason) when it cannot be written, and the file is
        then still the old complete content.  ``before_commit`` is called just before that
        rename, after the slow writes and fsyncs; a DeploymentFileError it raises leaves the
        old file (the node's shutdown uses it).  A failure to write the ``.bak`` copy
        afterwards only returns a warning message (the deployment is persisted); None when
        both were written.

        """
        path = Path(path)
        if data is None:
            data = self.file_bytes()
        _atomic_write(path, data, before_commit)
        try:
            _atomic_write(Path(str(path) + '.bak'), data)
        except DeploymentFileError as error:
            return f'{error}; the deployment is saved in {path} without a backup copy'
        return None

    # ------------------------------------------------------------------ queries

    @property
    def num_sensors(self) -> int:
        """Return the number of deployed sensors."""
        return len(self.sensors)

    def lookup(self, ids: Sequence[str]) -> np.ndarray:
        """
        Return the indices of ``ids`` in the deployment.

        Raises InvalidRequestError for an empty id or a duplicate, UnknownSensorError naming
        every unknown id.

        """
        seen = set()
        for sensor_id in ids:
            if not isinstance(sensor_id, str) or not sensor_id:
                raise InvalidRequestError(f'sensor ids must be non-empty strings, got '
                                          f'{_short(sensor_id)}')
            if sensor_id in seen:
                raise InvalidRequestError(f'sensor id {_short(sensor_id)} is given twice')
            seen.add(sensor_id)
        unknown = [sensor_id for sensor_id in ids if sensor_id not in self._index]
        if unknown:
            shown = ', '.join(self.ids[:8]) + (', ...' if len(self.ids) > 8 else '')
            raise UnknownSensorError(
                f'unknown sensor id(s) {", ".join(_short(u) for u in unknown[:10])}; the '
                f'deployed network has {len(self.ids)} sensors: {shown}')
        return np.array([self._index[sensor_id] for sensor_id in ids], dtype=np.int64)

    def _position(self, position: Sequence[float]) -> np.ndarray:
        point = float_array(position, InvalidRequestError,
                            'position must be (x, y) numbers [m] ({reason})').reshape(-1)
        if point.shape != (2,):
            raise InvalidRequestError(f'position must be (x, y) [m], got {point.shape}')
        if not np.all(np.isfinite(point)):
            raise InvalidRequestError(
                f'position must be finite, got ({float(point[0])!r}, {float(point[1])!r})')
        return point

    @_serialised
    def assign(self, position: Sequence[float]) -> Tuple[List[str], float]:
        """
        Return the ids (ascending) of the best pair at ``position`` and its U.

        Raises InvalidRequestError for a non-finite position, OutsideWorkspaceError when it
        is outside the free space, NotCoveredError when no pair of sensors is valid there.

        """
        point = self._position(position)
        if not bool(self.workspace.contains(point)[0]):
            raise OutsideWorkspaceError(
                f'({point[0]:g}, {point[1]:g}) is outside the workspace free space')
        i, j, value = self._assign_at(point)
        if i < 0:
            raise NotCoveredError(
                f'no pair of the {self.num_sensors} deployed sensors is valid at '
                f'({point[0]:g}, {point[1]:g}) for the {self.model} model')
        return sorted([self.ids[i], self.ids[j]]), value

    def _assign_at(self, point: np.ndarray) -> Tuple[int, int, float]:
        """
        Return (i, j, U) of assign(w, S) at one point in free space, (-1, -1, inf) if none.

        The same rule as :func:`~.coverage.evaluate_placement` (visibility within D*, then
        the model's valid pairs, ties to the first pair in ``triu_indices`` order), with the
        visibility of a single point decided by prepared shapely predicates, which is two
        orders of magnitude faster than the batch test for a handful of segments.  For the
        camera GDOP only the pairs of the nearest sensors that see the point are tried, for
        the range model those of the sensors whose best partner is most nearly
        perpendicular, as there, while a pair with a sensor left out could still do as well.

        """
        instance = self.instance
        sensors = self.positions
        visible = self._sensor_inside.copy()
        distance = np.hypot(sensors[:, 0] - point[0], sensors[:, 1] - point[1])
        if math.isfinite(instance.max_distance_m):
            visible &= distance <= instance.max_distance_m * (1.0 + LIMIT_TOLERANCE)
        if self.directional:
            visible &= in_field_of_view(sensors, point[None, :], self.view_headings,
                                        self.fields_of_view)[0]
        candidates = np.flatnonzero(visible)
        seen = candidates[_segments_visible(instance.workspace, point, sensors[candidates])]
        function = instance.model.function
        if len(seen) <= _NEAREST_SENSORS or \
                (function is not gdop_uncertainty and function is not range_uncertainty):
            return self._best_pair_of(point, seen)
        # A sensor on the point is in no valid pair (its bearing is undefined).
        seen = seen[distance[seen] > 0.0]
        order = np.argsort(distance[seen], kind='stable')
        nearest = distance[seen[order[0]]] if len(seen) else 0.0
        offsets = sensors[seen] - point
        limit = instance.max_uncertainty * (1.0 + LIMIT_TOLERANCE)
        width = _NEAREST_SENSORS
        while True:
            if width >= len(seen):
                return self._best_pair_of(point, seen)
            if function is gdop_uncertainty:
                tried = np.sort(seen[order[:width]])
                # Every pair with a left-out sensor has U >= d_1 d_(width+1) (the checker's
                # bound, none where U's squares may underflow).
                bound = float(gdop_left_out_bound(nearest, float(distance[seen[order[width]]])))
            else:
                # The range model's U = 1/|sin| does not grow with distance: the sensors
                # whose best partner is most nearly perpendicular, bounded by the best
                # partner of one left out (the checker's rule, coverage._widest_columns).
                columns, bounds = _widest_columns(offsets[None, :, 0], offsets[None, :, 1],
                                                  np.ones((1, len(seen)), dtype=bool), width)
                tried, bound = seen[columns[0]], float(bounds[0])
            i, j, value = self._best_pair_of(point, tried)
            # The tried pairs' best is the best, and no left-out pair ties it, once it lies
            # below the bound; none is valid beyond U*.
            if value < bound or bound > limit:
                return i, j, value
            width = min(2 * width, len(seen))

    def _best_pair_of(self, point: np.ndarray, seen: np.ndarray) -> Tuple[int, int, float]:
        """Return (i, j, U) of the best valid pair of ``seen`` (ascending) at ``point``."""
        if len(seen) < 2:
            return -1, -1, math.inf
        instance = self.instance
        sensors = self.positions
        # Pairs among the sensors that see the point, in the same (i, j) order as the
        # full triu_indices, so that ties resolve like evaluate_placement.
        pairs = self._pairs.get(len(seen))
        if pairs is None:
            pairs = self._pairs[len(seen)] = np.triu_indices(len(seen), k=1)
        pair_i, pair_j = seen[pairs[0]], seen[pairs[1]]
        valid, value = pair_is_valid(sensors[pair_i], sensors[pair_j], point[None, :],
                                     instance.model, instance.max_uncertainty,
                                     self._min_angle, instance.max_distance_m)
        value = np.where(valid, value, np.inf)
        best = int(np.argmin(value))
        if not math.isfinite(value[best]):
            return -1, -1, math.inf
        return int(pair_i[best]), int(pair_j[best]), float(value[best])

    def _pair_fix_uncertainty(self, fix: Fix, indices: Sequence[int]) -> float:
        """
        Return the model's U of a two-ray fix's pair at its estimate.

        For the camera GDOP (the gdop and constrained models) this is the fix's own ``gdop``
        (d_a d_b / |sin|, triangulation.py), for the range model ``gdop / (d_a d_b)``;
        other models are evaluated.  Saves the numpy overhead of a 2-element evaluation.

        """
        function = self.instance.model.function
        if function is gdop_uncertainty:
            return float(fix.gdop)
        if function is range_uncertainty:
            a, b = self.positions[indices[0]], self.positions[indices[1]]
            x, y = float(fix.position[0]), float(fix.position[1])
            return float(fix.gdop) / (math.hypot(x - a[0], y - a[1])
                                      * math.hypot(x - b[0], y - b[1]))
        return self.pair_uncertainty(indices, fix.position)

    @_serialised
    def pair_uncertainty(self, indices: np.ndarray, position: np.ndarray) -> float:
        """Return the smallest model U over the pairs of ``indices`` at ``position``."""
        if len(indices) == 2:
            return float(self.instance.model(self.positions[indices[0]],
                                             self.positions[indices[1]],
                                             np.asarray(position, dtype=float)))
        i, j = np.triu_indices(len(indices), k=1)
        values = self.instance.model(self.positions[indices[i]], self.positions[indices[j]],
                                     np.asarray(position, dtype=float)[None, :])
        return float(np.min(values))

    @_serialised
    def localize(self, ids: Sequence[str], bearings_rad: Sequence[float],
                 stddevs_rad: Optional[Sequence[float]] = None, mode: str = 'all',
                 tolerance_sigma: float = 3.0, camera_frames: bool = False,
                 consistency_p: float = DEFAULT_CONSISTENCY_P) -> Localization:
        """
        Triangulate from ``bearings_rad`` measured by sensors ``ids`` (see the module notes).

        ``stddevs_rad`` empty or None = each sensor's own ``bearing_stddev``.  Raises
        InvalidRequestError (lengths, fewer than 2, non-numbers, non-finite, a bearing beyond
        +-1e6 rad, duplicates, bad mode, a stddev outside [1e-9, pi] rad, a
        ``tolerance_sigma`` that is no finite number >= 0, a ``consistency_p`` outside
        [0, 1)), UnknownSensorError, TriangulationError (parallel rays, behind a camera),
        OutsideWorkspaceError (estimate outside the free space or hidden from a used camera;
        in ``best_pair`` mode also no pair that sees it) and, with more than two bearings,
        InconsistentBearingsError when the χ² of the all-bearing fix's residuals (N − 2
        degrees of freedom) has a p-value below ``consistency_p`` (0 = no test), in either
        mode, or when that fix fails and the fix of the others contradicts one bearing at
        that level (:func:`~.triangulation.far_off_bearings`).  ``camera_frames``: each
        bearing is measured from its camera's heading (the x axis of its tf2 frame; an
        omnidirectional camera's is the network's), not from the network frame's x axis.

        """
        try:
            if isinstance(ids, (str, bytes)):
                raise TypeError('one string is no list of ids')     # list() would split it
            ids = list(ids)
        except TypeError:
            raise InvalidRequestError(f'sensor ids must be a list of strings, got '
                                      f'{_short(ids)}') from None
        if not (is_real(tolerance_sigma) and 0.0 <= tolerance_sigma < math.inf):
            raise InvalidRequestError(f'tolerance_sigma must be a finite number >= 0 [sigma], '
                                      f'got {_short(tolerance_sigma)}')
        if not (is_real(consistency_p) and 0.0 <= consistency_p < 1.0):
            raise InvalidRequestError(f'consistency_p must be a number in [0, 1) (0 = no '
                                      f'test), got {_short(consistency_p)}')
        if camera_frames:
            bearings_rad = self._in_network_frame(ids, bearings_rad)
        quick = self._localize_two(ids, bearings_rad, stddevs_rad, mode, tolerance_sigma)
        if quick is not None:
            return quick
        if mode not in LOCALIZE_MODES:
            raise InvalidRequestError(f'unknown localize mode {mode!r}; expected one of '
                                      f'{", ".join(LOCALIZE_MODES)}')
        try:
            bearings = np.asarray(bearings_rad, dtype=float).reshape(-1)
        except NOT_A_NUMBER:
            raise InvalidRequestError(f'bearings must be numbers [rad], got '
                                      f'{_short(bearings_rad)}') from None
        if len(ids) != len(bearings):
            raise InvalidRequestError(
                f'{len(ids)} sensor ids but {len(bearings)} bearings; give one bearing per id')
        if len(ids) < 2:
            raise InvalidRequestError(f'need at least 2 bearings to triangulate, got {len(ids)}')
        if len(ids) > MAX_BEARINGS:
            raise InvalidRequestError(
                f'{len(ids)} bearings are more than the {MAX_BEARINGS} one request may carry')
        indices = self.lookup(ids)
        try:
            stddevs = None if stddevs_rad is None else \
                np.asarray(stddevs_rad, dtype=float).reshape(-1)
        except NOT_A_NUMBER:
            raise InvalidRequestError(f'bearing stddevs must be numbers [rad], got '
                                      f'{_short(stddevs_rad)}') from None
        if stddevs is None or len(stddevs) == 0:
            stddevs = self.stddevs[indices]
        else:
            if len(stddevs) != len(ids):
                raise InvalidRequestError(
                    f'{len(stddevs)} bearing stddevs for {len(ids)} bearings; give one per '
                    f'bearing or none')
        if not all(map(math.isfinite, bearings.tolist())):
            raise InvalidRequestError('bearings must be finite (found NaN or inf)')
        far = np.flatnonzero(~(np.abs(bearings) <= MAX_BEARING_ABS_RAD))
        if len(far):
            raise InvalidRequestError(
                f'bearing {float(bearings[far[0]]):.7g} rad of {ids[int(far[0])]} is beyond '
                f'+-{MAX_BEARING_ABS_RAD:g} rad, no angle of useful precision; send bearings '
                f'modulo 2*pi')
        for name, value in zip(ids, stddevs.tolist()):
            problem = bearing_stddev_problem(value, f'the bearing stddev of {name}')
            if problem is not None:
                raise InvalidRequestError(problem)
        if self.directional:
            self._check_bearings_in_view(indices, bearings, stddevs, tolerance_sigma,
                                         camera_frames)
        sensors = self.positions[indices]
        if len(ids) == 2:
            fix = triangulate_pair(sensors[0], bearings[0], sensors[1], bearings[1],
                                   stddevs[0], stddevs[1], names=ids)
            self._check_fix(fix, indices, tolerance_sigma)
            return Localization(fix=fix, used_ids=ids,
                                uncertainty=self._pair_fix_uncertainty(fix, indices),
                                mode=mode, pair_fix=fix, pair_ids=ids)
        try:
            all_fix = triangulate(sensors, bearings, stddevs, names=ids)
        except TriangulationError as error:
            _blame_far_off_bearing(error, sensors, bearings, stddevs, ids, consistency_p)
            raise
        self._check_consistency(all_fix, indices, ids, stddevs, consistency_p)
        pair = self._best_pair(indices, all_fix.position)
        if pair is None and mode == 'best_pair':
            # No pair sees the estimate itself: look within the fix's tolerance, as the
            # check of the all-bearing fix would.
            pair = self._best_pair(indices, all_fix.position, max(0.0, float(tolerance_sigma))
                                   * major_axis_m(all_fix.covariance))
            if pair is None:
                point = all_fix.position
                raise OutsideWorkspaceError(
                    f'no pair of {", ".join(ids)} sees the all-bearing estimate '
                    f'({point[0]:.3f}, {point[1]:.3f}), so there is no best-pair fix; check '
                    f'the bearings and the sensor ids')
        pair_fix = pair_ids = None
        if pair is not None:
            a, b = pair
            try:
                pair_fix = triangulate_pair(sensors[a], bearings[a], sensors[b], bearings[b],
                                            stddevs[a], stddevs[b], names=(ids[a], ids[b]))
                pair_ids = [ids[a], ids[b]]
            except SensorPlacementError:
                if mode == 'best_pair':
                    raise
        if mode == 'best_pair':
            used = indices[list(pair)]
            self._check_fix(pair_fix, used, tolerance_sigma)
            return Localization(fix=pair_fix, used_ids=pair_ids,
                                uncertainty=self.pair_uncertainty(used, pair_fix.position),
                                mode=mode, pair_fix=pair_fix, pair_ids=pair_ids,
                                all_fix=all_fix)
        self._check_fix(all_fix, indices, tolerance_sigma)
        # U of the pair assign(w, S) would pick among the used sensors (a valid pair that sees
        # the estimate), not the smallest model value over all pairs, invalid ones included.
        rated = indices[list(pair)] if pair is not None else indices
        return Localization(fix=all_fix, used_ids=ids,
                            uncertainty=self.pair_uncertainty(rated, all_fix.position),
                            mode='all', pair_fix=pair_fix, pair_ids=pair_ids, all_fix=all_fix)

    def _check_consistency(self, fix: Fix, indices: np.ndarray, ids: List[str],
                           stddevs: np.ndarray, consistency_p: float) -> None:
        """
        Raise InconsistentBearingsError when the fix's χ² test fails at ``consistency_p``.

        From four bearings on the message names the bearing with the largest
        :func:`~.triangulation.standardised_residuals`; with three, one degree of freedom,
        all three are equally suspect.
        """
        dof = len(ids) - 2
        if dof < 1 or not float(consistency_p) > 0.0:
            return
        p_value = chi2_p_value(fix.chi2, dof)
        if p_value >= float(consistency_p):
            return
        text = (f'the {len(ids)} bearings disagree beyond their stddevs: chi2 {fix.chi2:.4g} '
                f'for {dof} degree(s) of freedom (p = {p_value:.3g} < '
                f'{float(consistency_p):g})')
        if dof == 1:
            raise InconsistentBearingsError(
                f'{text}; three bearings cannot tell which one is wrong: check the bearings, '
                f'ids and calibration of {", ".join(ids)}, or add a fourth camera')
        standardised = standardised_residuals(self.positions[indices], fix, stddevs)
        worst = int(np.argmax(standardised))
        raise InconsistentBearingsError(
            f'{text}; the most suspect is {ids[worst]} (residual '
            f'{float(fix.residuals_rad[worst]):.4g} rad, {float(standardised[worst]):.3g} '
            f'sigma standardised): check its bearing, id and calibration, or send the '
            f'bearings without it')

    def _in_network_frame(self, ids: List[str], bearings_rad: Sequence[float]) -> Any:
        """
        Return camera-frame bearings turned into the network frame (+ each camera's heading).

        A malformed request (lengths, unknown ids, non-numbers) is returned as it is, for
        :meth:`localize` to refuse with its own words.
        """
        try:
            if len(ids) != len(bearings_rad):
                return bearings_rad
            indices = [self._index.get(name) if isinstance(name, str) else None
                       for name in ids]
            if any(index is None for index in indices):
                return bearings_rad
            headings = [float(self.headings[index]) for index in indices]
            return [float(bearing) + (0.0 if math.isnan(heading) else heading)
                    for bearing, heading in zip(bearings_rad, headings)]
        except NOT_A_NUMBER:
            return bearings_rad

    def _in_view(self, index: int, bearing: float, slack: float) -> bool:
        """Return whether ``bearing`` lies in sensor ``index``'s view (± ``slack``) [rad]."""
        heading = self._heading_list[index]
        return math.isnan(heading) or \
            angle_off_heading(bearing, heading) <= 0.5 * self._field_list[index] + slack

    def _check_bearings_in_view(self, indices: np.ndarray, bearings: np.ndarray,
                                stddevs: np.ndarray, tolerance_sigma: float,
                                camera_frames: bool = False) -> None:
        """
        Raise InvalidRequestError for a bearing outside its camera's field of view.

        A camera cannot measure a robot outside ±field_of_view/2 of its heading; such a
        bearing is one of another camera or in another frame.  ``tolerance_sigma`` bearing
        standard deviations of slack are allowed at the edges.  ``camera_frames``: the
        request gave the bearings from each camera's heading (``bearings`` are already in the
        network frame; the message quotes them as given).
        """
        headings = self.view_headings[indices]
        limit = 0.5 * self.fields_of_view[indices] + float(tolerance_sigma) * stddevs
        outside = np.flatnonzero(~np.isnan(headings)
                                 & (angle_off_heading(bearings, headings) > limit))
        if len(outside):
            k = int(outside[0])
            name, view = self.ids[int(indices[k])], float(self.fields_of_view[indices[k]])
            if camera_frames:
                raise InvalidRequestError(
                    f'bearing {float(bearings[k] - headings[k]):.4g} rad of {name} (in its '
                    f'camera frame) lies outside its field of view (+-{0.5 * view:.4g} rad '
                    f'around its x axis)')
            raise InvalidRequestError(
                f'bearing {float(bearings[k]):.4g} rad of {name} lies outside its field of '
                f'view ({view:.4g} rad around heading {float(headings[k]):.4g} rad); bearings '
                f'are in the network frame {self.frame_id!r}')

    def _localize_two(self, ids: List[str], bearings_rad: Sequence[float],
                      stddevs_rad: Optional[Sequence[float]], mode: str,
                      tolerance_sigma: float) -> Optional[Localization]:
        """
        Return the fix of a well-formed two-bearing request, None for anything else.

        The common robot request, on Python floats: the same checks, fix and answer as the
        general path of :meth:`localize`, which handles (and words the error of) every
        request this one declines.

        """
        try:
            if mode not in LOCALIZE_MODES or len(ids) != 2 or len(bearings_rad) != 2:
                return None
            id_a, id_b = ids
            if not (isinstance(id_a, str) and isinstance(id_b, str) and id_a and id_b
                    and id_a != id_b):
                return None
            a, b = self._index.get(id_a), self._index.get(id_b)
            if a is None or b is None:
                return None
            bearing_a, bearing_b = float(bearings_rad[0]), float(bearings_rad[1])
            if stddevs_rad is None or len(stddevs_rad) == 0:
                stddev_a, stddev_b = self._stddev_list[a], self._stddev_list[b]
            elif len(stddevs_rad) == 2:
                stddev_a, stddev_b = float(stddevs_rad[0]), float(stddevs_rad[1])
            else:
                return None
        except NOT_A_NUMBER:
            return None
        if not (abs(bearing_a) <= MAX_BEARING_ABS_RAD and abs(bearing_b) <= MAX_BEARING_ABS_RAD
                and MIN_BEARING_STDDEV_RAD <= stddev_a <= MAX_BEARING_STDDEV_RAD
                and MIN_BEARING_STDDEV_RAD <= stddev_b <= MAX_BEARING_STDDEV_RAD):
            return None
        if self.directional and not (
                self._in_view(a, bearing_a, stddev_a * tolerance_sigma)
                and self._in_view(b, bearing_b, stddev_b * tolerance_sigma)):
            return None         # the general path refuses it, naming the camera
        fix = triangulate_pair(self._xy[a], bearing_a, self._xy[b], bearing_b,
                               stddev_a, stddev_b, names=(id_a, id_b))
        if not self._pair_in_view(fix.position, a, b):
            self._check_fix(fix, np.array([a, b], dtype=np.int64), tolerance_sigma)
        return Localization(fix=fix, used_ids=ids,
                            uncertainty=self._pair_fix_uncertainty(fix, (a, b)),
                            mode=mode, pair_fix=fix, pair_ids=ids)

    def _pair_in_view(self, position: np.ndarray, a: int, b: int) -> bool:
        """
        Return True when sensors ``a`` and ``b`` both see ``position`` through free space.

        The fast accept of :meth:`_check_fix` for a pair: both segments in the closed free
        space, so their common end, the estimate, is in it too.  False means "let
        :meth:`_check_fix` decide" (hidden, outside, within tolerance, a zero-length segment,
        a network served in the open plane).  Uses the deployment's segment buffer, so it
        must run under the deployment's lock (as :meth:`localize` does).

        """
        if self.open_plane or not (self._sensor_inside[a] and self._sensor_inside[b]):
            return False
        x, y = position.tolist()
        (ax, ay), (bx, by) = self._xy[a], self._xy[b]
        if (ax == x and ay == y) or (bx == x and by == y):
            return False
        edges = self._edges
        if edges is not None and edges.clearly_seen(x, y, ((ax, ay), (bx, by))):
            return True
        buffer = self._segments
        buffer[0] = ((x, y), (ax, ay))
        buffer[1] = ((x, y), (bx, by))
        covered = shapely.covers(self.workspace.free_space, shapely.linestrings(buffer))
        return bool(covered[0] and covered[1])

    def _best_pair(self, indices: np.ndarray, position: np.ndarray,
                   tolerance_m: float = 0.0) -> Optional[Tuple[int, int]]:
        """
        Return local indices (a, b) of the best pair among ``indices`` at ``position``.

        The best valid pair whose sensors both see ``position`` (or, with ``tolerance_m``, a
        point within it), else the best pair that sees it, else None.
        """
        a, b = np.triu_indices(len(indices), k=1)
        sensors = self.positions[indices]
        valid, value = pair_is_valid(sensors[a], sensors[b], position[None, :],
                                     self.instance.model, self.instance.max_uncertainty,
                                     self.instance.min_angle_rad, self.instance.max_distance_m)
        visible = self._visible_from(indices, position, tolerance_m)
        valid &= visible[a] & visible[b]
        score = np.where(valid, value, np.inf)
        if not np.isfinite(score).any():
            score = np.where(visible[a] & visible[b], value, np.inf)
            if not np.isfinite(score).any():
                return None
        best = int(np.argmin(score))
        return int(a[best]), int(b[best])

    def _visible_from(self, indices: np.ndarray, position: np.ndarray,
                      tolerance_m: float, inside: Optional[bool] = None) -> np.ndarray:
        """
        Return which sensors of ``indices`` see ``position`` or a point within tolerance.

        The exact point is tried first (the common case); a sensor that does not see it is
        tried again from 16 points on the circles of radius ``tolerance_m`` and half of it,
        so that a fix grazing a wall corner is not refused for noise far below its sigma.
        ``inside``: whether ``position`` lies in the evaluation free space, when known.

        """
        workspace = self.instance.workspace
        point = np.asarray(position, dtype=float)
        sensors = self.positions[indices]
        visible = np.zeros(len(indices), dtype=bool)
        if inside is None:
            inside = bool(workspace.contains(point)[0])
        if inside:
            visible = _segments_visible(workspace, point, sensors)
        if visible.all() or not tolerance_m > 0.0:
            return visible
        angles = np.linspace(0.0, 2.0 * math.pi, 8, endpoint=False)
        ring = np.column_stack([np.cos(angles), np.sin(angles)])
        samples = point + np.vstack([tolerance_m * ring, 0.5 * tolerance_m * ring])
        nearest = _nearest_free_point(workspace, point)
        if nearest is not None and math.dist(nearest, point) <= tolerance_m:
            samples = np.vstack([nearest, samples])
        samples = samples[workspace.contains(samples)]
        for k in np.flatnonzero(~visible):
            for sample in samples:
                if _segments_visible(workspace, sample, sensors[k:k + 1])[0]:
                    visible[k] = True
                    break
        return visible

    def _check_fix(self, fix: Fix, indices: np.ndarray, tolerance_sigma: float) -> None:
        """Raise OutsideWorkspaceError unless the estimate is in free space and visible."""
        point = fix.position
        if not self.open_plane and \
                _segments_visible(self.workspace, point, self.positions[indices]).all():
            # Every segment to a used camera lies in the closed free space, so its end, the
            # estimate, does too: the common case, decided by one predicate call.
            return
        tolerance = max(0.0, float(tolerance_sigma)) * major_axis_m(fix.covariance)
        inside = bool(self.workspace.contains(point)[0])
        if not inside:
            nearest = _nearest_free_point(self.workspace, point)
            distance = math.inf if nearest is None else math.dist(nearest, point)
            if distance > tolerance:
                raise OutsideWorkspaceError(
                    f'the estimate ({point[0]:.3f}, {point[1]:.3f}) lies {distance:.3g} m '
                    f'outside the workspace free space (tolerance {tolerance:.3g} m = '
                    f'{tolerance_sigma:g} sigma); check the bearings and the sensor ids')
        # The evaluation free space is the workspace's, or for a network served in the open
        # plane a box that contains the whole workspace.
        known = inside if not self.open_plane else (True if inside else None)
        visible = self._visible_from(indices, point, tolerance, inside=known)
        if not visible.all():
            hidden = [self.ids[k] for k in indices[~visible]]
            raise OutsideWorkspaceError(
                f'the estimate ({point[0]:.3f}, {point[1]:.3f}) is not visible from '
                f'{", ".join(hidden)}; check the bearings and the sensor ids')

    @_serialised
    def uncertainty_map(self, max_points: int = 2500) -> Tuple[float, np.ndarray, np.ndarray]:
        """
        Return (spacing [m], points (P, 2), U at each point, inf = uncovered) over free space.

        The grid spacing is chosen so that about ``max_points`` points cover the workspace;
        the result for the last ``max_points`` asked is cached.

        """
        max_points = max(1, int(max_points))
        if self._uncertainty_map is None or self._uncertainty_map[0] != max_points:
            spacing = math.sqrt(self.workspace.area_m2 / max_points)
            points = self.workspace.sample_grid(spacing, max_points=16 * max_points + 100)
            evaluation = evaluate_placement(self.instance, self.positions, points,
                                            headings_rad=self.instance.candidate_headings_rad)
            self._uncertainty_map = (max_points, (spacing, points, evaluation.uncertainty))
        return self._uncertainty_map[1]


def _text(value: Any, what: str) -> str:
    """Return ``value`` if it is a string; InvalidRequestError naming ``what`` otherwise."""
    if not isinstance(value, str):
        raise InvalidRequestError(f'{what} must be a string, got {shown(value)}')
    return value


def _number(value: Any, what: str) -> float:
    """Return a real number (no boolean, no string) as a float; InvalidRequestError otherwise."""
    if not is_real(value):
        raise InvalidRequestError(f'{what} must be a number, got {shown(value)}')
    try:
        return float(value)
    except OverflowError:
        raise InvalidRequestError(f'{what} {shown(value)} is too large for a double') from None


def _count(value: Any, what: str) -> int:
    """Return an integer >= 0 (no boolean); InvalidRequestError naming ``what`` otherwise."""
    integer_at_least(value, 0, InvalidRequestError, what)
    return int(value)


def _flag(value: Any, what: str) -> bool:
    """Return a boolean; InvalidRequestError naming ``what`` otherwise ('no' is no False)."""
    if not isinstance(value, (bool, np.bool_)):
        raise InvalidRequestError(f'{what} must be true or false, got {shown(value)}')
    return bool(value)


def _sensor_from_dict(row: Mapping[str, Any]) -> DeployedSensor:
    """Return one sensor of a deployment payload; InvalidRequestError names the field."""
    sensor_id = _text(row['id'], 'sensor id')
    heading = row.get('heading')
    return DeployedSensor(
        sensor_id=sensor_id,
        x_m=_number(row['x'], f'the x of {sensor_id}'),
        y_m=_number(row['y'], f'the y of {sensor_id}'),
        heading_rad=math.nan if heading is None else _number(heading,
                                                             f'the heading of {sensor_id}'),
        field_of_view_rad=_number(row.get('field_of_view', 2.0 * math.pi),
                                  f'the field_of_view of {sensor_id}'),
        max_range_m=_number(row.get('max_range', 0.0), f'the max_range of {sensor_id}'),
        bearing_stddev_rad=_number(row['bearing_stddev'],
                                   f'the bearing_stddev of {sensor_id}'))


class _FreeSpaceEdges:
    """
    The free space's ring edges as floats, for a scalar test of one sight line.

    :meth:`clearly_covered` accepts a segment only when plain float geometry shows it in
    the closed free space with a margin far above rounding error (10^-9 of the workspace's
    size, 10^7 times the error of the products involved); anything near an edge, a vertex
    or collinear with a wall is left to shapely.  An accepted segment is therefore one that
    shapely's exact ``covers`` accepts too.  For a handful of sight lines in a small
    workspace this is about three times faster than the shapely call (most of whose cost is
    per call, not per edge); larger workspaces keep shapely (``of`` returns None).

    """

    #: Workspaces with more edges than this use shapely only.
    MAX_EDGES = 48

    def __init__(self, edges: List[Tuple[float, float, float, float, float]],
                 margin_m: float) -> None:
        """Keep ``(x1, y1, dx, dy, 1 / length)`` per edge, interior on the left."""
        self.edges = edges
        self.margin_m = margin_m

    @classmethod
    def of(cls, workspace: Workspace) -> Optional['_FreeSpaceEdges']:
        """Return the edges of ``workspace``'s free space, None when it has too many."""
        rings = []
        for polygon in getattr(workspace.free_space, 'geoms', [workspace.free_space]):
            rings.append((True, polygon.exterior.coords))
            rings.extend((False, interior.coords) for interior in polygon.interiors)
        edges = []
        for is_shell, coordinates in rings:
            ring = [(float(x), float(y)) for x, y in coordinates]
            twice_area = sum(x1 * y2 - x2 * y1
                             for (x1, y1), (x2, y2) in zip(ring[:-1], ring[1:]))
            if is_shell != (twice_area > 0.0):    # shells counter-clockwise, holes clockwise
                ring.reverse()
            for (x1, y1), (x2, y2) in zip(ring[:-1], ring[1:]):
                length = math.hypot(x2 - x1, y2 - y1)
                if length > 0.0:
                    edges.append((x1, y1, x2 - x1, y2 - y1, 1.0 / length))
        if not edges or len(edges) > cls.MAX_EDGES:
            return None
        x_min, y_min, x_max, y_max = workspace.free_space.bounds
        size = math.hypot(x_max - x_min, y_max - y_min) + abs(x_min) + abs(y_min)
        return cls(edges, 1e-9 * size)

    def clearly_covered(self, px: float, py: float, sx: float, sy: float) -> bool:
        """Return :meth:`clearly_seen` for the one camera (sx, sy)."""
        return self.clearly_seen(px, py, ((sx, sy),))

    def clearly_seen(self, px: float, py: float,
                     cameras: Sequence[Tuple[float, float]]) -> bool:
        """
        Return True when every segment p-camera lies in the closed free space by a margin.

        The cameras must lie in the closed free space (cameras the workspace covers).
        True requires: p in the interior (even-odd ray cast, p not near any edge), and for
        each camera s the half-open segment [p, s) meeting no edge: both ends strictly on
        one side of the edge's line, or the edge strictly on one side of the segment's line.
        An edge that s lies on (a camera on a wall or a corner) is allowed when p lies
        strictly on its interior side.  Then [p, s) is in the interior and s, its limit, in
        the closed free space.  False means "not shown", not "hidden".

        """
        segments = []
        for sx, sy in cameras:
            dx, dy = sx - px, sy - py
            length = math.hypot(dx, dy)
            if length == 0.0:
                return False
            segments.append((sx, sy, dx, dy, 1.0 / length))
        margin = self.margin_m
        inside = False
        for x1, y1, ex, ey, inverse_e in self.edges:
            d_p = (ex * (py - y1) - ey * (px - x1)) * inverse_e    # > 0: interior side
            for sx, sy, dx, dy, inverse in segments:
                d_s = (ex * (sy - y1) - ey * (sx - x1)) * inverse_e
                if (d_p > margin and d_s > margin) or (d_p < -margin and d_s < -margin):
                    continue                           # both ends on one side of the line
                if -margin <= d_s <= margin and d_p > margin and \
                        -margin <= ((sx - x1) * ex + (sy - y1) * ey) * inverse_e \
                        <= 1.0 / inverse_e + margin:
                    continue                           # s on this edge, p on its inner side
                d_1 = (dx * (y1 - py) - dy * (x1 - px)) * inverse    # the edge beside the
                d_2 = (dx * (y1 + ey - py) - dy * (x1 + ex - px)) * inverse  # segment line?
                if not ((d_1 > margin and d_2 > margin) or (d_1 < -margin and d_2 < -margin)):
                    return False
            if (y1 > py) != (y1 + ey > py):
                crossing = x1 + (py - y1) * ex / ey
                if abs(px - crossing) <= margin:
                    return False
                if px < crossing:
                    inside = not inside
        return inside


#: Up to this many segments, visibility is decided by shapely's prepared ``covers``.
_SHAPELY_SEGMENTS = 64
#: assign tries the pairs of this many sensors first (nearest for the GDOP; range: widest).
_NEAREST_SENSORS = 16


def _segments_visible(workspace: Workspace, point: np.ndarray,
                      sensors: np.ndarray) -> np.ndarray:
    """Return which ``sensors`` (K, 2) see ``point`` (in free space) through free space."""
    sensors = np.asarray(sensors, dtype=float).reshape(-1, 2)
    count = len(sensors)
    if count > _SHAPELY_SEGMENTS:
        starts = np.broadcast_to(point, sensors.shape)
        return segments_in_free_space(workspace, starts, sensors)
    coordinates = np.empty((count, 2, 2))
    coordinates[:, 0, :] = point
    coordinates[:, 1, :] = sensors
    same = (sensors[:, 0] == point[0]) & (sensors[:, 1] == point[1])
    if not same.any():
        return shapely.covers(workspace.free_space, shapely.linestrings(coordinates))
    # A sensor on the point sees it when the point is in free space (a zero-length segment).
    result = np.full(count, bool(workspace.contains(point)[0]))
    if not same.all():
        result[~same] = shapely.covers(workspace.free_space,
                                       shapely.linestrings(coordinates[~same]))
    return result


def _blame_far_off_bearing(error: TriangulationError, sensors: np.ndarray,
                           bearings: np.ndarray, stddevs: np.ndarray, ids: List[str],
                           consistency_p: float) -> None:
    """
    Raise InconsistentBearingsError when the all-bearing fix failed for a far-off bearing.

    ``error`` is the all-bearing fix's failure.  With three or more bearings and the test on,
    a bearing that the fix of the others contradicts at ``consistency_p``
    (:func:`~.triangulation.far_off_bearings`) is what the χ² test would have named, had
    the fix not been drawn onto a camera or failed otherwise; return when there is none.
    From four bearings on, one such bearing is named.  When several are, all are named as
    suspects, the likeliest first (far_off_bearings' order: the one without which the others
    agree best, the smallest χ², N − 3 degrees of freedom for all).
    """
    if len(ids) < 3 or not float(consistency_p) > 0.0:
        return
    ranked = far_off_bearings(sensors, bearings, stddevs, float(consistency_p))
    if not ranked:
        return
    likeliest = ranked[0]
    x, y = (float(v) for v in likeliest.fix_without.position)
    text = (f'the {len(ids)} bearings disagree beyond their stddevs: their least-squares fix '
            f'failed ({error}), and without {ids[likeliest.index]} the others fix ({x:.3f}, '
            f'{y:.3f}), from where its bearing is {likeliest.residual_rad:.4g} rad off '
            f'({likeliest.sigmas:.3g} sigma, p = {likeliest.p_value:.3g} < '
            f'{float(consistency_p):g})')
    if len(ids) == 3:
        raise InconsistentBearingsError(
            f'{text}; three bearings cannot tell which one is wrong: check the bearings, '
            f'ids and calibration of {", ".join(ids)}, or add a fourth camera')
    if len(ranked) == 1:
        raise InconsistentBearingsError(
            f'{text}: check its bearing, id and calibration, or send the bearings without it')
    also = ', '.join(ids[bearing.index] for bearing in ranked[1:])
    raise InconsistentBearingsError(
        f'{text}; but the fix of the others contradicts {also} too, so which bearing is '
        f'wrong is not certain (the others agree best without {ids[likeliest.index]}: chi2 '
        f'{likeliest.fix_without.chi2:.3g} for {len(ids) - 3} degree(s) of freedom): check '
        f'the bearings, ids and calibration of '
        f'{", ".join(ids[bearing.index] for bearing in ranked)}')


def _short(value: Any, limit: int = 40) -> str:
    """Return ``repr(value)`` cut to ``limit`` characters (ids in messages stay readable)."""
    text = repr(value)
    return text if len(text) <= limit else text[:limit - 3] + '...'


def major_axis_m(covariance: np.ndarray) -> float:
    """Return the 1-sigma major semi-axis [m] of a 2x2 covariance (sqrt of its top eigenvalue)."""
    a, b, c = float(covariance[0][0]), float(covariance[0][1]), float(covariance[1][1])
    top = 0.5 * (a + c) + math.hypot(0.5 * (a - c), b)
    return math.sqrt(max(0.0, top))


def _nearest_free_point(workspace: Workspace, point: np.ndarray) -> Optional[np.ndarray]:
    """Return the point of the closed free space nearest to ``point``."""
    nearest, _ = nearest_points(workspace.free_space, Point(point[0], point[1]))
    if nearest.is_empty:
        return None
    return np.array([nearest.x, nearest.y])


def remove_stale_temporaries(path: str | os.PathLike, min_age_s: float = 60.0) -> List[Path]:
    """
    Delete the temporary files a save of ``path`` left behind; return their paths.

    :meth:`Deployment.save` writes ``.<name>.*.tmp`` (and ``.<name>.bak.*.tmp``) next to
    ``path`` and renames them; a process killed in between leaves them for good.  Only files
    older than ``min_age_s`` are removed (not those of a save that is running now).
    """
    path = Path(path)
    directory = path.parent if str(path.parent) else Path('.')
    removed = []
    now = time.time()
    name = glob.escape(path.name)       # 'dep[1].json' is no pattern for 'dep1.json'
    for pattern in (f'.{name}.*.tmp', f'.{name}.bak.*.tmp'):
        for candidate in directory.glob(pattern):
            try:
                if candidate.is_file() and not candidate.is_symlink() and \
                        now - candidate.stat().st_mtime >= min_age_s:
                    candidate.unlink()
                    removed.append(candidate)
            except OSError:
                pass
    return sorted(set(removed))


def _atomic_write(path: Path, data: bytes,
                  before_commit: Optional[Callable[[], None]] = None) -> None:
    """Write ``data`` to ``path`` with :func:`.files.write_atomically` (DeploymentFileError)."""
    try:
        write_atomically(path, data, before_commit)
    except OSError as error:
        raise DeploymentFileError(
            f'cannot write deployment file {path}: {error.strerror or error}') from None


def _read_regular_file(path: Path) -> bytes:
    """
    Return the bytes of ``path``, a regular file of at most MAX_FILE_BYTES.

    Refused unless it is a regular file (:func:`.files.read_regular_file`): a FIFO would
    block the node's start-up forever, and a device such as /dev/zero never ends.
    """
    try:
        return read_regular_file(path, MAX_FILE_BYTES)
    except NotRegularFileError:
        raise DeploymentFileError(f'{path} is not a regular file') from None
    except FileTooLargeError as error:
        if error.size is not None:
            raise DeploymentFileError(f'{path} is {error.size} bytes, more than the limit of '
                                      f'{MAX_FILE_BYTES}') from None
        raise DeploymentFileError(f'{path} holds more than the limit of {MAX_FILE_BYTES} '
                                  f'bytes') from None
    except OSError as error:
        raise DeploymentFileError(
            f'cannot read deployment file {path}: {error.strerror or error}') from None


def _exists(path: Path) -> bool:
    """
    Return whether a file named ``path`` exists, be it readable or not.

    A dangling symlink or a symlink loop is a name that exists (and a file to report as
    unusable), where Path.exists() says no.
    """
    try:
        os.lstat(path)
    except (FileNotFoundError, NotADirectoryError):    # no such name (or no such directory)
        return False
    except OSError:
        return True
    return True


def _read_one(path: Path) -> Deployment:
    """Read and verify one deployment file; DeploymentFileError names the problem."""
    data = _read_regular_file(path)
    try:
        # A key given twice is refused, as in an instance file: json keeps the last value, and
        # the checksum covers what was parsed, so an edited copy would pass it.
        document = json.loads(data.decode('utf-8'), object_pairs_hook=unique_json_object)
    except InvalidRequestError as error:
        raise DeploymentFileError(f'{path} is no deployment file the package wrote: {error}') \
            from None
    except (UnicodeDecodeError, ValueError) as error:
        raise DeploymentFileError(
            f'{path} is not valid JSON (truncated or corrupt?): {error}') from None
    except RecursionError:
        # Arrays or objects nested thousands deep: json's decoder runs out of stack.
        raise DeploymentFileError(f'{path} nests JSON arrays or objects too deeply to be a '
                                  f'deployment file') from None
    if not isinstance(document, dict) or document.get('format') != FORMAT_NAME:
        raise DeploymentFileError(f'{path} is not a sensor_placement_ros deployment file')
    version = document.get('version')
    if isinstance(version, bool) or version != FORMAT_VERSION:     # (true == 1 in Python)
        raise DeploymentFileError(
            f'{path} has format version {document.get("version")!r}; this node reads '
            f'version {FORMAT_VERSION}')
    payload = document.get('deployment')
    if not isinstance(payload, dict):
        raise DeploymentFileError(f'{path} has no deployment section')
    try:
        digest = hashlib.sha256(_canonical(payload)).hexdigest()
    except (ValueError, RecursionError) as error:
        raise DeploymentFileError(f'{path}: deployment section is malformed: {error}') from None
    if digest != document.get('sha256'):
        raise DeploymentFileError(
            f'{path} fails its checksum (sha256 {digest[:12]}... != recorded '
            f'{str(document.get("sha256"))[:12]}...): the file was corrupted or edited')
    try:
        return Deployment.from_dict(payload, source=str(path))
    except SensorPlacementError as error:
        raise DeploymentFileError(f'{path}: {error}') from None


def load_deployment(path: str | os.PathLike, fallback: bool = True) -> Optional[Deployment]:
    """
    Read a deployment written by :meth:`Deployment.save`.

    Returns None when ``path`` does not exist.  When it exists but is unreadable or corrupt
    and ``fallback`` is set, ``path + '.bak'`` is tried; the returned deployment then carries
    the main file's problem in ``load_warning``.  Raises DeploymentFileError when no good
    copy can be read (the message names every problem).

    """
    path = Path(path)
    if not _exists(path):
        return None
    try:
        return _read_one(path)
    except DeploymentFileError as error:
        backup = Path(str(path) + '.bak')
        if not fallback or not _exists(backup):
            raise
        try:
            deployment = _read_one(backup)
        except DeploymentFileError as backup_error:
            raise DeploymentFileError(f'{error}; the backup copy is unusable too: '
                                      f'{backup_error}') from None
        deployment.load_warning = f'{error}; using the last good copy {backup}'
        return deployment
