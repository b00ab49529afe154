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
Messages <-> core types, in one place.

Request defaults (``ComputePlacement``): a zero or empty field takes the node's parameter for
``target_spacing``, ``candidate_spacing``, ``algorithm`` and ``time_limit``.  An empty
``model`` takes the node's whole model configuration: ``model``, and ``max_uncertainty``,
``min_angle`` and ``max_distance`` wherever the request holds 0.  A request that names its
model gets its thresholds as sent (0 = none / unlimited, as the interface says).

Error codes of :mod:`sensor_placement_ros.core.errors` map to each service's ``RESULT_*``
constants through :func:`result_code`; anything unmapped is ``RESULT_INTERNAL_ERROR``.
"""

from dataclasses import dataclass, field
import math
import sys
from typing import Any, Dict, List, Mapping, Optional, Sequence

from builtin_interfaces.msg import Duration, Time
from geometry_msgs.msg import Point, Point32, Polygon, Quaternion, TransformStamped, Vector3
import numpy as np
from sensor_placement_interfaces.action import PlanPlacement
from sensor_placement_interfaces.msg import Sensor, SensorArray
from sensor_placement_interfaces.srv import ComputePlacement, GetAssignment, Localize
from sensor_placement_ros.core.deployment import Deployment, Localization
from sensor_placement_ros.core.errors import (InvalidRequestError, SensorPlacementError,
                                              TooLargeError)
from sensor_placement_ros.core.instance import Instance, make_instance, SizeLimits
from sensor_placement_ros.core.naming import camera_frame_id
from sensor_placement_ros.core.placement import ALGORITHMS, PlacementResult, STATUS_OPTIMAL
from sensor_placement_ros.core.triangulation import covariance_to_pose_covariance
from sensor_placement_ros.core.values import is_real, shown
from std_msgs.msg import ColorRGBA
from tf2_msgs.msg import TFMessage
from visualization_msgs.msg import Marker, MarkerArray
import yaml

__all__ = ['PlacementDefaults', 'request_to_instance', 'request_data',
           'instance_from_request_data', 'request_options',
           'instance_dict_to_request', 'deployment_to_sensor_array', 'deployment_to_tf',
           'fill_placement_response',
           'fill_localize_response', 'result_code', 'result_name', 'result_type',
           'request_to_goal',
           'error_message',
           'stamp_to_time',
           'time_to_seconds', 'deployment_to_markers', 'MAX_MESSAGE_CHARS',
           'message_to_ordered_dict',
           'message_to_yaml']


@dataclass(frozen=True)
class PlacementDefaults:
    """The node's parameters that fill zero / empty fields of a ComputePlacement request."""

    model: str = 'constrained'
    max_uncertainty: float = 0.0
    min_angle_rad: float = math.pi / 6.0
    max_distance_m: float = 8.0
    target_spacing_m: float = 1.0
    candidate_spacing_m: float = 2.0
    algorithm: str = 'auto'
    time_limit_s: float = 30.0
    limits: SizeLimits = field(default_factory=SizeLimits)   # max_vertices too


def _polygon_xy(polygon: Polygon) -> List[List[float]]:
    return [[float(p.x), float(p.y)] for p in polygon.points]


def _points_xy(points: Sequence[Point]) -> Optional[np.ndarray]:
    if len(points) == 0:
        return None
    return np.array([[p.x, p.y] for p in points], dtype=float)


def request_to_instance(request: ComputePlacement.Request,
                        defaults: PlacementDefaults) -> Instance:
    """
    Validate a ComputePlacement request and build its Instance (see the module docstring).

    Raises InvalidRequestError (with the core's message) or TooLargeError (vertices, targets,
    candidates beyond the limits, with the sizes and the limits in the message).
    The same as :func:`instance_from_request_data` of :func:`request_data`.

    """
    return instance_from_request_data(request_data(request, defaults), defaults)


def request_data(request: ComputePlacement.Request,
                 defaults: PlacementDefaults) -> Dict[str, Any]:
    """
    Return the instance fields of a request as plain data (lists, arrays, numbers).

    Only the size limits are checked here (TooLargeError, before anything is copied); the
    rest, building and validating the Instance, is :func:`instance_from_request_data`, which
    needs no ROS types (the node runs it in its solver process).

    """
    limits = defaults.limits
    vertices = len(request.boundary.points) + sum(len(o.points) for o in request.obstacles)
    if vertices > limits.max_vertices:
        raise TooLargeError(
            f'the boundary and {len(request.obstacles)} obstacles have {vertices} vertices, '
            f'more than the limit of {limits.max_vertices} (parameter max_vertices)')
    for points, what, limit in ((request.targets, 'targets', limits.max_targets),
                                (request.candidates, 'candidates', limits.max_candidates)):
        if len(points) > limit:
            raise TooLargeError(f'{len(points)} {what} exceed the limit of {limit} '
                                f'(parameter max_{what})')
    if len(request.candidate_headings) > limits.max_candidates:
        raise TooLargeError(f'{len(request.candidate_headings)} candidate_headings exceed the '
                            f'limit of {limits.max_candidates} (parameter max_candidates)')
    return {'boundary': _polygon_xy(request.boundary),
            'obstacles': [_polygon_xy(o) for o in request.obstacles],
            'targets': _points_xy(request.targets),
            'candidates': _points_xy(request.candidates),
            'target_spacing': request.target_spacing,
            'candidate_spacing': request.candidate_spacing,
            'model': request.model, 'max_uncertainty': request.max_uncertainty,
            'min_angle': request.min_angle, 'max_distance': request.max_distance,
            'field_of_view': request.field_of_view, 'num_headings': request.num_headings,
            'candidate_headings': np.asarray(request.candidate_headings, dtype=float)}


def instance_from_request_data(data: Mapping[str, Any],
                               defaults: PlacementDefaults) -> Instance:
    """Build and validate the Instance of :func:`request_data`'s output, with the defaults."""
    for name in ('max_uncertainty', 'min_angle', 'max_distance', 'target_spacing',
                 'candidate_spacing'):
        if math.isinf(data[name]):      # inf would read as no limit at all
            raise InvalidRequestError(f"{name} must be finite (0: none or the node's), got "
                                      f'{data[name]!r}')
    model = data['model'].strip()
    max_uncertainty = data['max_uncertainty']
    min_angle = data['min_angle']
    max_distance = data['max_distance']
    if not model:
        model = defaults.model
        max_uncertainty = max_uncertainty or defaults.max_uncertainty
        min_angle = min_angle or defaults.min_angle_rad
        max_distance = max_distance or defaults.max_distance_m
    return make_instance(
        boundary=data['boundary'], obstacles=data['obstacles'], targets=data['targets'],
        candidates=data['candidates'],
        target_spacing_m=data['target_spacing'] or defaults.target_spacing_m,
        candidate_spacing_m=data['candidate_spacing'] or defaults.candidate_spacing_m,
        model=model, max_uncertainty=max_uncertainty, min_angle_rad=min_angle,
        max_distance_m=max_distance, limits=defaults.limits,
        field_of_view_rad=data.get('field_of_view'), num_headings=data.get('num_headings'),
        candidate_headings_rad=data.get('candidate_headings'))


#: The longest time limit a request (and the node's time_limit parameter) may set [s]: a
#: day.  /compute_placement cannot be cancelled, so a longer one would hold the planner.
MAX_TIME_LIMIT_S = 86400.0


def request_options(request: ComputePlacement.Request,
                    defaults: PlacementDefaults) -> tuple:
    """Return (algorithm, time_limit [s]) of a request, validated, with the node's defaults."""
    algorithm = request.algorithm.strip() or defaults.algorithm
    if algorithm not in ALGORITHMS:
        raise InvalidRequestError(
            f'unknown algorithm {algorithm!r}; expected one of {", ".join(ALGORITHMS)}')
    time_limit = request.time_limit if request.time_limit != 0.0 else defaults.time_limit_s
    if not (math.isfinite(time_limit) and 0.0 < time_limit <= MAX_TIME_LIMIT_S):
        raise InvalidRequestError(
            f'time_limit must be a positive number of seconds up to {MAX_TIME_LIMIT_S:g} '
            f'(0 = the node parameter), got {request.time_limit!r}')
    return algorithm, float(time_limit)


#: How far [m] a boundary or obstacle vertex may move as a float32 of geometry_msgs/Point32.
POLYGON_ROUNDING_M = 1e-3


def _point32(xy: Sequence[float]) -> Point32:
    """Return the Point32 of a vertex; InvalidRequestError when float32 moves it > 1 mm."""
    x, y = float(xy[0]), float(xy[1])
    if not (math.isfinite(x) and math.isfinite(y)):
        return Point32(x=x, y=y, z=0.0)         # (the node refuses it with its reason)
    with np.errstate(over='ignore'):
        moved = max(abs(float(np.float32(x)) - x), abs(float(np.float32(y)) - y))
    if not moved <= POLYGON_ROUNDING_M:
        raise InvalidRequestError(
            f'the vertex ({x:.10g}, {y:.10g}) does not fit the float32 of a '
            f'geometry_msgs/Polygon within {POLYGON_ROUNDING_M * 1e3:g} mm (about 7 '
            f'significant digits); give the workspace in a frame whose origin is near it')
    return Point32(x=x, y=y, z=0.0)


def _listed(data: Mapping[str, Any], key: str) -> Any:
    """Return ``data[key]``, () when it is missing or None (a list or a numpy array)."""
    value = data.get(key)
    return () if value is None else value


#: The largest value of ComputePlacement's ``num_headings`` (a uint16).
_MAX_UINT16 = 65535


def instance_dict_to_request(data: Mapping[str, Any], algorithm: str = '',
                             time_limit_s: float = 0.0, deploy: bool = True,
                             frame_id: str = '') -> ComputePlacement.Request:
    """
    Build a ComputePlacement request from an instance file's mapping (core/instance.py).

    Points and headings may be lists or numpy arrays (:func:`request_data`'s output goes
    back to the same request).  Raises InvalidRequestError when the mapping has no boundary
    or holds non-numbers, or when a boundary or obstacle vertex would move by more than
    :data:`POLYGON_ROUNDING_M` as the float32 of a geometry_msgs/Point32 (UTM-sized
    coordinates: 0.5 m apart at 5e6 m); everything else is validated by the node.

    """
    if not isinstance(data, Mapping) or 'boundary' not in data:
        raise InvalidRequestError('an instance needs a boundary: [[x, y], ...]')
    request = ComputePlacement.Request()
    request.header.frame_id = frame_id
    try:
        request.boundary = Polygon(points=[_point32(p) for p in data['boundary']])
        request.obstacles = [Polygon(points=[_point32(p) for p in obstacle])
                             for obstacle in _listed(data, 'obstacles')]
        request.targets = [Point(x=float(p[0]), y=float(p[1])) for p in
                           _listed(data, 'targets')]
        request.candidates = [Point(x=float(p[0]), y=float(p[1])) for p in
                              _listed(data, 'candidates')]
        request.target_spacing = float(data.get('target_spacing') or 0.0)
        request.candidate_spacing = float(data.get('candidate_spacing') or 0.0)
        request.model = str(data.get('model') or '')
        request.max_uncertainty = float(data.get('max_uncertainty') or 0.0)
        request.min_angle = float(data.get('min_angle') or 0.0)
        request.max_distance = float(data.get('max_distance') or 0.0)
        request.field_of_view = float(data.get('field_of_view') or 0.0)
        count = data.get('num_headings') or 0
        if not is_real(count) or not float(count).is_integer() or \
                not 0 <= count <= _MAX_UINT16:
            # int() had cut 2.7 to 2 headings and read true as 1; the uint16 field is not
            # checked when set, and 65,896 went out as 360, -1 failed the call.
            raise ValueError(f'num_headings must be a whole number in 0..{_MAX_UINT16}, got '
                             f'{shown(count)}')
        request.num_headings = int(count)
        headings = data.get('candidate_headings')
        if headings is not None and not isinstance(headings, (list, tuple, np.ndarray)):
            raise TypeError(f'candidate_headings must be a list, got {type(headings).__name__}')
        request.candidate_headings = [] if headings is None else [float(h) for h in headings]
    except InvalidRequestError:
        raise
    except (TypeError, ValueError, IndexError, KeyError, OverflowError, AssertionError) as error:
        raise InvalidRequestError(f'the instance holds a value that is not a number or a '
                                  f'[x, y] point: {error}') from None
    request.algorithm = algorithm
    request.time_limit = float(time_limit_s)
    request.deploy = bool(deploy)
    return request


#: The whole seconds past which a builtin_interfaces/Time cannot go: its ``sec`` is an
#: int32 (2038-01-19T03:14:08Z).
_STAMP_LIMIT_S = 2 ** 31


def stamp_to_time(seconds: float) -> Time:
    """
    Return a builtin_interfaces/Time for a time in seconds.

    A time before 0, NaN or infinite gives 0; one from 2**31 s on gives the last time a Time
    holds, 2**31 - 1 s and 999,999,999 ns.  (A larger ``sec`` is not refused by the message
    but wraps around when it is serialised: 1e10 s was sent as 1410065408 s, 2**31 s as
    -2**31 s, and 1e300 s made the publish fail with a SystemError.)

    """
    seconds = max(0.0, float(seconds)) if math.isfinite(seconds) else 0.0
    if seconds >= _STAMP_LIMIT_S:
        return Time(sec=_STAMP_LIMIT_S - 1, nanosec=999_999_999)
    whole = int(math.floor(seconds))
    nanoseconds = min(999_999_999, int(round((seconds - whole) * 1e9)))
    return Time(sec=whole, nanosec=nanoseconds)


def time_to_seconds(stamp: Time) -> float:
    """Return a builtin_interfaces/Time as seconds."""
    return stamp.sec + stamp.nanosec * 1e-9


def deployment_to_sensor_array(deployment: Deployment) -> SensorArray:
    """Return the SensorArray of a deployment (header: its frame and computation time)."""
    message = SensorArray()
    message.header.frame_id = deployment.frame_id
    message.header.stamp = stamp_to_time(deployment.stamp_s)
    message.sensors = [
        Sensor(id=s.sensor_id, position=Point(x=s.x_m, y=s.y_m, z=0.0), heading=s.heading_rad,
               field_of_view=s.field_of_view_rad, max_range=s.max_range_m,
               bearing_stddev=s.bearing_stddev_rad)
        for s in deployment.sensors]
    message.model = deployment.model
    message.max_uncertainty = float(deployment.max_uncertainty)
    message.network_id = deployment.network_id
    return message


def deployment_to_tf(deployment: Deployment, frame_prefix: str = '') -> TFMessage:
    """
    Return the static transforms of a deployment's cameras, for ``/tf_static``.

    One TransformStamped per camera: parent the network's frame, child
    :func:`~sensor_placement_ros.core.naming.camera_frame_id` (``frame_prefix`` + sensor id),
    translation (x, y, 0) [m], rotation the yaw ``heading`` (identity for an omnidirectional
    camera, heading NaN), stamped with the deployment's computation time.  A camera whose
    frame would be the network's own frame is left out (tf2 refuses a frame as its own child).
    """
    stamp = stamp_to_time(deployment.stamp_s)
    transforms = []
    for sensor in deployment.sensors:
        child = camera_frame_id(frame_prefix, sensor.sensor_id)
        if not child or child == deployment.frame_id:
            continue
        yaw = 0.0 if math.isnan(sensor.heading_rad) else float(sensor.heading_rad)
        transform = TransformStamped()
        transform.header.frame_id = deployment.frame_id
        transform.header.stamp = stamp
        transform.child_frame_id = child
        transform.transform.translation = Vector3(x=float(sensor.x_m), y=float(sensor.y_m),
                                                  z=0.0)
        transform.transform.rotation = Quaternion(x=0.0, y=0.0, z=math.sin(yaw / 2.0),
                                                  w=math.cos(yaw / 2.0))
        transforms.append(transform)
    return TFMessage(transforms=transforms)


def fill_placement_response(response: ComputePlacement.Response, result: PlacementResult,
                            deployment: Deployment) -> ComputePlacement.Response:
    """
    Fill a successful placement answer from a result and its deployment.

    ``response``: a ComputePlacement.Response or a PlanPlacement.Result (the same fields).
    """
    response.success = True
    response.result = (type(response).RESULT_OPTIMAL if result.status == STATUS_OPTIMAL
                       else type(response).RESULT_FEASIBLE)
    response.placement = deployment_to_sensor_array(deployment)
    value = float(result.max_uncertainty)
    response.max_uncertainty = value if not math.isnan(value) else math.inf
    response.lower_bound = int(max(0, result.lower_bound))
    response.gap = float(result.gap)
    response.num_targets = int(deployment.num_targets)
    response.num_candidates = int(deployment.num_candidates)
    response.solve_time = float(result.solve_time_s)
    check = result.check
    if check is not None:
        response.verification_worst_uncertainty = float(check.verification_worst_uncertainty)
        response.verification_points = int(check.verification_points)
        response.verification_no_pair = int(check.verification_no_pair)
        response.verification_above_threshold = int(check.verification_above_threshold)
        response.verification_spacing = float(check.verification_spacing_m or 0.0)
        response.verification_coarsened = bool(check.verification_coarsened)
    parts = [f'{result.num_sensors} sensors ({result.status}, {result.algorithm}'
             + (f', {result.solver}' if result.solver else '')
             + f', lower bound {response.lower_bound}, gap {100.0 * response.gap:.1f}%)']
    if result.message:
        parts.append(result.message)
    if check is not None:
        parts.append(check.message)
    response.message = '; '.join(parts)
    return response


def fill_localize_response(response: Localize.Response, localization: Localization,
                           deployment: Deployment, stamp: Time) -> Localize.Response:
    """
    Fill a successful Localize response: the pose, its covariance, the used ids and U.

    The x/y block of the covariance is written into the response's own array (zero-filled in
    a new response); a covariance that is not finite, symmetric and positive semi-definite
    raises InvalidRequestError instead of being sent.

    """
    fix = localization.fix
    pose = response.pose            # filled in place: building new messages costs more
    pose.header.frame_id = deployment.frame_id
    pose.header.stamp = stamp
    position = pose.pose.pose.position
    x, y = fix.position.tolist()
    position.x = x
    position.y = y
    pose.pose.pose.orientation.w = 1.0
    (sxx, sxy_upper), (sxy_lower, syy) = fix.covariance.tolist()
    sxy = 0.5 * (sxy_upper + sxy_lower)
    if (math.isfinite(sxx) and math.isfinite(syy) and math.isfinite(sxy) and sxx >= 0.0
            and syy >= 0.0 and abs(sxy_upper - sxy_lower) <= 1e-9 * max(abs(sxy), sxx, syy)
            and sxy * sxy <= sxx * syy * (1.0 + 1e-9)):
        # The x/y block written into the message's zero-filled array (no new array).
        covariance = pose.pose.covariance
        covariance[0], covariance[1], covariance[6], covariance[7] = sxx, sxy, sxy, syy
    else:   # refused with the reason (InvalidRequestError), never sent as NaN
        pose.pose.covariance = np.asarray(covariance_to_pose_covariance(fix.covariance))
    top = 0.5 * (sxx + syy) + math.hypot(0.5 * (sxx - syy), sxy)
    response.success = True
    response.result = Localize.Response.RESULT_SUCCESS
    response.used_sensor_ids = localization.used_ids
    response.uncertainty = float(localization.uncertainty)
    response.network_id = deployment.network_id
    response.message = (f'fix from {len(localization.used_ids)} bearings '
                        f'({localization.mode}); 1-sigma major axis '
                        f'{math.sqrt(max(0.0, top)):.3g} m')
    return response


_RESULTS: Dict[Any, Dict[str, int]] = {
    ComputePlacement: {
        'invalid_request': ComputePlacement.Response.RESULT_INVALID_REQUEST,
        'infeasible': ComputePlacement.Response.RESULT_INFEASIBLE,
        'too_large': ComputePlacement.Response.RESULT_TOO_LARGE,
        'deploy_failed': ComputePlacement.Response.RESULT_DEPLOY_FAILED,
        'busy': ComputePlacement.Response.RESULT_BUSY,
    },
    Localize: {
        'invalid_request': Localize.Response.RESULT_INVALID_REQUEST,
        'unknown_sensor': Localize.Response.RESULT_UNKNOWN_SENSOR,
        'degenerate_geometry': Localize.Response.RESULT_DEGENERATE_GEOMETRY,
        'outside_workspace': Localize.Response.RESULT_OUTSIDE_WORKSPACE,
        'no_deployment': Localize.Response.RESULT_NO_DEPLOYMENT,
        'network_changed': Localize.Response.RESULT_NETWORK_CHANGED,
        'inconsistent_bearings': Localize.Response.RESULT_INCONSISTENT_BEARINGS,
    },
    PlanPlacement: {
        'invalid_request': PlanPlacement.Result.RESULT_INVALID_REQUEST,
        'infeasible': PlanPlacement.Result.RESULT_INFEASIBLE,
        'too_large': PlanPlacement.Result.RESULT_TOO_LARGE,
        'deploy_failed': PlanPlacement.Result.RESULT_DEPLOY_FAILED,
        'busy': PlanPlacement.Result.RESULT_BUSY,
        'canceled': PlanPlacement.Result.RESULT_CANCELED,
    },
    GetAssignment: {
        'invalid_request': GetAssignment.Response.RESULT_INVALID_REQUEST,
        'not_covered': GetAssignment.Response.RESULT_NOT_COVERED,
        'outside_workspace': GetAssignment.Response.RESULT_OUTSIDE_WORKSPACE,
        'no_deployment': GetAssignment.Response.RESULT_NO_DEPLOYMENT,
        'network_changed': GetAssignment.Response.RESULT_NETWORK_CHANGED,
    },
}


def request_to_goal(request: ComputePlacement.Request) -> PlanPlacement.Goal:
    """Return the PlanPlacement goal that holds ``request``'s fields (the same names)."""
    goal = PlanPlacement.Goal()
    for name in ComputePlacement.Request.get_fields_and_field_types():
        setattr(goal, name, getattr(request, name))
    return goal


def result_type(interface: Any) -> Any:
    """Return the class holding ``interface``'s RESULT_* (a Response, or an action's Result)."""
    return getattr(interface, 'Response', None) or interface.Result


def result_name(service_type: Any, code: int) -> str:
    """Return the name of a service's (or action's) RESULT_* constant (``RESULT_<code>``)."""
    holder = result_type(service_type)
    for name in dir(holder):
        if name.startswith('RESULT_') and getattr(holder, name) == code:
            return name
    return f'RESULT_{code}'


def result_code(service_type: Any, error: BaseException) -> int:
    """Return the service's RESULT_* constant for an error (RESULT_INTERNAL_ERROR if unmapped)."""
    code = getattr(error, 'code', 'internal_error') \
        if isinstance(error, SensorPlacementError) else 'internal_error'
    return _RESULTS[service_type].get(code, result_type(service_type).RESULT_INTERNAL_ERROR)


#: Longest message a response carries [characters]; longer ones are cut (a request with a
#: megabyte-long name must not get it echoed back).
MAX_MESSAGE_CHARS = 2000


def error_message(error: BaseException) -> str:
    """Return the message for a failed response: the core's text, or the exception's type."""
    if isinstance(error, SensorPlacementError):
        text = str(error) or type(error).__name__
    else:
        text = f'internal error: {type(error).__name__}: {error}'
    if len(text) > MAX_MESSAGE_CHARS:
        text = text[:MAX_MESSAGE_CHARS - 20] + f'... ({len(text)} chars)'
    return text


# --------------------------------------------------------------------------- markers

def _color(r: float, g: float, b: float, a: float = 1.0) -> ColorRGBA:
    return ColorRGBA(r=float(r), g=float(g), b=float(b), a=float(a))


def _uncertainty_colors(values: np.ndarray, scale: float) -> List[ColorRGBA]:
    """Green (U small) -> yellow -> red (U = scale); uncovered points are magenta."""
    finite = np.isfinite(values)
    level = np.zeros(len(values))
    if scale > 0.0 and math.isfinite(scale):
        level[finite] = np.clip(values[finite] / scale, 0.0, 1.0)
    red = np.clip(2.0 * level, 0.0, 1.0)
    green = np.clip(2.0 * (1.0 - level), 0.0, 1.0)
    colors = []
    for covered, r, g in zip(finite, red, green):
        colors.append(_color(r, g, 0.0, 0.6) if covered else _color(1.0, 0.0, 1.0, 0.8))
    return colors


def _ring_points(coordinates: Sequence[Sequence[float]], z: float) -> List[Point]:
    points = [Point(x=float(x), y=float(y), z=z) for x, y in coordinates]
    return points + points[:1]


def deployment_to_markers(deployment: Optional[Deployment],
                          max_points: int = 2500) -> MarkerArray:
    """
    Return the RViz picture of a deployment; the first marker deletes all previous ones.

    Every marker is stamped 0 ("the latest transform") and frame-locked: they are static in
    the network's frame, a viewer that joins the latched topic later, with another fixed frame
    (odom), could not transform them at the time of the deployment, and RViz transforms a
    marker that is not frame-locked once, when it arrives: one that came before the viewer had
    the network frame's transform stayed hidden, and one drawn in odom stayed where map was
    then as the localization moved map -> odom.

    Namespaces: ``boundary`` (LINE_STRIP), ``obstacles`` (LINE_LIST), ``sensors``
    (SPHERE_LIST), ``sensor_ids`` (TEXT_VIEW_FACING, one per sensor), ``fields_of_view``
    (LINE_LIST, directional cameras only: the two edges and the heading of each camera's
    view, D* long or a fifth of the workspace's size) and ``uncertainty`` (CUBE_LIST over
    the free space: green = low U, red = the network's worst U, magenta = no valid pair).

    """
    markers = [Marker(action=Marker.DELETEALL)]
    if deployment is None:
        return MarkerArray(markers=markers)
    frame = deployment.frame_id

    def marker(namespace: str, kind: int, identifier: int = 0) -> Marker:
        item = Marker()
        item.header.frame_id = frame
        item.ns = namespace
        item.id = identifier
        item.type = kind
        item.action = Marker.ADD
        item.pose.orientation.w = 1.0
        item.lifetime = Duration(sec=0, nanosec=0)
        item.frame_locked = True        # re-transformed every frame (see the docstring)
        return item

    data = deployment.instance_data
    boundary = marker('boundary', Marker.LINE_STRIP)
    boundary.scale.x = 0.05
    boundary.color = _color(0.9, 0.9, 0.9)
    boundary.points = _ring_points(data['boundary'], 0.0)
    markers.append(boundary)
    obstacles = marker('obstacles', Marker.LINE_LIST)
    obstacles.scale.x = 0.04
    obstacles.color = _color(0.6, 0.6, 0.6)
    for obstacle in data.get('obstacles') or ():
        ring = _ring_points(obstacle, 0.0)
        for start, end in zip(ring[:-1], ring[1:]):
            obstacles.points.extend([start, end])
    if obstacles.points:
        markers.append(obstacles)
    size = max(0.1, 0.02 * math.sqrt(deployment.workspace.area_m2))
    sensors = marker('sensors', Marker.SPHERE_LIST)
    sensors.scale.x = sensors.scale.y = sensors.scale.z = size
    sensors.color = _color(0.1, 0.4, 1.0)
    sensors.points = [Point(x=s.x_m, y=s.y_m, z=0.0) for s in deployment.sensors]
    markers.append(sensors)
    for index, sensor in enumerate(deployment.sensors):
        text = marker('sensor_ids', Marker.TEXT_VIEW_FACING, index)
        text.pose.position = Point(x=sensor.x_m, y=sensor.y_m, z=size)
        text.scale.z = size
        text.color = _color(1.0, 1.0, 1.0)
        text.text = sensor.sensor_id
        markers.append(text)
    if deployment.directional:
        markers.append(_field_of_view_lines(marker('fields_of_view', Marker.LINE_LIST),
                                            deployment, size))
    spacing, points, values = deployment.uncertainty_map(max_points)
    cloud = marker('uncertainty', Marker.CUBE_LIST)
    cloud.scale.x = cloud.scale.y = float(spacing)
    cloud.scale.z = 0.02
    cloud.pose.position.z = -0.02
    cloud.points = [Point(x=float(x), y=float(y), z=0.0) for x, y in points]
    finite = values[np.isfinite(values)]
    scale = float(finite.max()) if len(finite) else 1.0
    cloud.colors = _uncertainty_colors(values, scale)
    markers.append(cloud)
    return MarkerArray(markers=markers)


def _field_of_view_lines(lines: Marker, deployment: Deployment, size: float) -> Marker:
    """Fill a LINE_LIST with each directional camera's view edges and heading."""
    reach = deployment.instance.max_distance_m
    if not math.isfinite(reach):
        reach = 0.2 * math.sqrt(deployment.workspace.area_m2)
    lines.scale.x = 0.3 * size
    lines.color = _color(0.1, 0.4, 1.0, 0.8)
    for sensor in deployment.sensors:
        if not sensor.directional:
            continue
        start = Point(x=sensor.x_m, y=sensor.y_m, z=0.0)
        half = 0.5 * sensor.field_of_view_rad
        for offset, length in ((-half, reach), (half, reach), (0.0, 0.5 * reach)):
            angle = sensor.heading_rad + offset
            lines.points.extend([start, Point(x=sensor.x_m + length * math.cos(angle),
                                              y=sensor.y_m + length * math.sin(angle), z=0.0)])
    return lines


# --------------------------------------------------------------------------- YAML echo

class _EchoDumper(yaml.SafeDumper):
    """Block-style YAML with mappings in insertion order, like ``ros2 topic echo``."""


_EchoDumper.add_representer(
    dict, lambda dumper, data: dumper.represent_mapping('tag:yaml.org,2002:map', data.items()))


def message_to_ordered_dict(message: Any) -> Dict[str, Any]:
    """Return a message as nested dicts and lists of plain values, in field order."""
    result: Dict[str, Any] = {}
    for name in message.get_fields_and_field_types():
        result[name] = _plain(getattr(message, name))
    return result


def _plain(value: Any) -> Any:
    if hasattr(value, 'get_fields_and_field_types'):
        return message_to_ordered_dict(value)
    if isinstance(value, (bytes, bytearray)):      # byte fields: characters, as ros2 prints
        return ''.join(map(chr, value))
    if hasattr(value, 'tolist'):
        return value.tolist()
    if isinstance(value, (list, tuple)) or type(value).__name__ == 'array':
        return [_plain(item) for item in value]
    return value


def message_to_yaml(message: Any) -> str:
    """
    Render a ROS message the way ``ros2 topic echo --full-length`` prints it (no separator).

    Block YAML: field names in declaration order, nested messages indented by two spaces,
    sequences as ``- `` items, NaN as ``.nan``, a ``byte`` as its character (``data: A``),
    every scalar on one line however long (the unlimited width of rosidl_runtime_py's
    message_to_yaml).  Without ``--full-length``, ``ros2 topic echo`` cuts strings and
    sequences after 128 characters or items with ``...``; this prints them whole.

    """
    return yaml.dump(message_to_ordered_dict(message), Dumper=_EchoDumper,
                     default_flow_style=False, allow_unicode=True, sort_keys=False,
                     width=sys.maxsize)
