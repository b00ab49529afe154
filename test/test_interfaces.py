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
The generated sensor_placement_interfaces: exact fields, constants and a CDR round-trip.

The expected field lists are the contract of issue 2; a change to an interface must change
this file too.

"""

import math
import os
import re

from geometry_msgs.msg import Point, Point32, Polygon, PoseWithCovarianceStamped
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from sensor_placement_interfaces.action import PlanPlacement
from sensor_placement_interfaces.msg import Sensor, SensorArray
from sensor_placement_interfaces.srv import ComputePlacement, GetAssignment, Localize
from std_msgs.msg import Header

INTERFACE_DIR = os.path.join(
    os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
    'interfaces', 'sensor_placement_interfaces')

EXPECTED_FIELDS = {
    Sensor: [
        ('id', 'string'), ('position', 'geometry_msgs/Point'), ('heading', 'double'),
        ('field_of_view', 'double'), ('max_range', 'double'), ('bearing_stddev', 'double')],
    SensorArray: [
        ('header', 'std_msgs/Header'),
        ('sensors', 'sequence<sensor_placement_interfaces/Sensor>'),
        ('model', 'string'), ('max_uncertainty', 'double'), ('network_id', 'string')],
    ComputePlacement.Request: [
        ('header', 'std_msgs/Header'), ('boundary', 'geometry_msgs/Polygon'),
        ('obstacles', 'sequence<geometry_msgs/Polygon>'),
        ('targets', 'sequence<geometry_msgs/Point>'),
        ('candidates', 'sequence<geometry_msgs/Point>'),
        ('target_spacing', 'double'), ('candidate_spacing', 'double'), ('model', 'string'),
        ('max_uncertainty', 'double'), ('min_angle', 'double'), ('max_distance', 'double'),
        ('field_of_view', 'double'), ('num_headings', 'uint16'),
        ('candidate_headings', 'sequence<double>'),
        ('algorithm', 'string'), ('time_limit', 'double'), ('deploy', 'boolean')],
    ComputePlacement.Response: [
        ('success', 'boolean'), ('result', 'uint8'), ('message', 'string'),
        ('placement', 'sensor_placement_interfaces/SensorArray'),
        ('max_uncertainty', 'double'), ('lower_bound', 'uint32'), ('gap', 'double'),
        ('num_targets', 'uint32'), ('num_candidates', 'uint32'), ('solve_time', 'double'),
        ('verification_worst_uncertainty', 'double'), ('verification_points', 'uint32'),
        ('verification_no_pair', 'uint32'), ('verification_above_threshold', 'uint32'),
        ('verification_spacing', 'double'), ('verification_coarsened', 'boolean')],
    Localize.Request: [
        ('header', 'std_msgs/Header'), ('sensor_ids', 'sequence<string>'),
        ('bearings', 'sequence<double>'), ('bearings_in_camera_frames', 'boolean'),
        ('bearing_stddevs', 'sequence<double>'), ('network_id', 'string')],
    Localize.Response: [
        ('success', 'boolean'), ('result', 'uint8'), ('message', 'string'),
        ('pose', 'geometry_msgs/PoseWithCovarianceStamped'),
        ('used_sensor_ids', 'sequence<string>'), ('uncertainty', 'double'),
        ('network_id', 'string')],
    GetAssignment.Request: [
        ('header', 'std_msgs/Header'), ('position', 'geometry_msgs/Point'),
        ('network_id', 'string')],
    GetAssignment.Response: [
        ('success', 'boolean'), ('result', 'uint8'), ('message', 'string'),
        ('sensor_ids', 'sequence<string>'), ('uncertainty', 'double'),
        ('network_id', 'string')],
}

MODEL_CONSTANTS = {'MODEL_GDOP': 'gdop', 'MODEL_RANGE': 'range',
                   'MODEL_CONSTRAINED': 'constrained'}

EXPECTED_CONSTANTS = {
    Sensor: {'MAX_RANGE_UNLIMITED': 0.0},
    SensorArray: MODEL_CONSTANTS,
    ComputePlacement.Request: {
        **MODEL_CONSTANTS, 'ALGORITHM_AUTO': 'auto', 'ALGORITHM_EXACT': 'exact',
        'ALGORITHM_GREEDY': 'greedy', 'ALGORITHM_CONSTANT_FACTOR': 'constant_factor'},
    ComputePlacement.Response: {
        'RESULT_OPTIMAL': 0, 'RESULT_FEASIBLE': 1, 'RESULT_INFEASIBLE': 2,
        'RESULT_INVALID_REQUEST': 3, 'RESULT_TOO_LARGE': 4, 'RESULT_INTERNAL_ERROR': 5,
        'RESULT_BUSY': 6, 'RESULT_DEPLOY_FAILED': 7},
    Localize.Request: {},
    Localize.Response: {
        'RESULT_SUCCESS': 0, 'RESULT_INVALID_REQUEST': 1, 'RESULT_UNKNOWN_SENSOR': 2,
        'RESULT_DEGENERATE_GEOMETRY': 3, 'RESULT_OUTSIDE_WORKSPACE': 4,
        'RESULT_NO_DEPLOYMENT': 5, 'RESULT_INTERNAL_ERROR': 6, 'RESULT_NETWORK_CHANGED': 7,
        'RESULT_INCONSISTENT_BEARINGS': 8},
    GetAssignment.Request: {},
    GetAssignment.Response: {
        'RESULT_SUCCESS': 0, 'RESULT_INVALID_REQUEST': 1, 'RESULT_NOT_COVERED': 2,
        'RESULT_OUTSIDE_WORKSPACE': 3, 'RESULT_NO_DEPLOYMENT': 4, 'RESULT_INTERNAL_ERROR': 5,
        'RESULT_NETWORK_CHANGED': 6},
}

# The action holds the service's request and response, and its own feedback.
EXPECTED_FIELDS[PlanPlacement.Goal] = EXPECTED_FIELDS[ComputePlacement.Request]
EXPECTED_FIELDS[PlanPlacement.Result] = EXPECTED_FIELDS[ComputePlacement.Response]
EXPECTED_FIELDS[PlanPlacement.Feedback] = [
    ('stage', 'string'), ('elapsed_s', 'double'), ('num_targets', 'uint32'),
    ('num_candidates', 'uint32'), ('message', 'string')]
EXPECTED_CONSTANTS[PlanPlacement.Goal] = EXPECTED_CONSTANTS[ComputePlacement.Request]
EXPECTED_CONSTANTS[PlanPlacement.Result] = dict(
    EXPECTED_CONSTANTS[ComputePlacement.Response], RESULT_CANCELED=8)
EXPECTED_CONSTANTS[PlanPlacement.Feedback] = {
    'STAGE_BUILDING': 'building', 'STAGE_SOLVING': 'solving', 'STAGE_DEPLOYING': 'deploying'}

ALL_TYPES = list(EXPECTED_FIELDS)


def _constants(message_type) -> dict:
    """Return the constants rosidl generated for ``message_type`` (name -> value)."""
    metaclass = type(message_type)
    return dict(getattr(metaclass, f'_{metaclass.__name__}__constants'))


def _header(frame_id: str) -> Header:
    header = Header(frame_id=frame_id)
    header.stamp.sec = 1_700_000_000
    header.stamp.nanosec = 123_456_789
    return header


def _sensor(index: int, heading: float) -> Sensor:
    return Sensor(
        id=f'cam_{index:02d}', position=Point(x=0.5 * index, y=-1.25, z=2.0),
        heading=heading, field_of_view=math.radians(90.0), max_range=12.5,
        bearing_stddev=0.01)


def _sensor_array() -> SensorArray:
    return SensorArray(
        header=_header('map'), sensors=[_sensor(0, 0.25), _sensor(7, -math.pi)],
        model='gdop', max_uncertainty=3.75)


def _square(x0: float, y0: float, side: float) -> Polygon:
    corners = [(x0, y0), (x0 + side, y0), (x0 + side, y0 + side), (x0, y0 + side)]
    return Polygon(points=[Point32(x=x, y=y, z=0.0) for x, y in corners])


def _filled_instances() -> list:
    """One instance of every type, with every field set to a non-default value."""
    pose = PoseWithCovarianceStamped(header=_header('map'))
    pose.pose.pose.position = Point(x=1.0, y=2.0, z=0.0)
    pose.pose.covariance[0] = 0.04
    pose.pose.covariance[1] = pose.pose.covariance[6] = 0.01
    pose.pose.covariance[7] = 0.09
    return [
        _sensor(3, 1.0),
        _sensor_array(),
        ComputePlacement.Request(
            header=_header('map'), boundary=_square(0.0, 0.0, 10.0),
            obstacles=[_square(2.0, 2.0, 1.0), _square(6.0, 5.0, 2.0)],
            targets=[Point(x=1.0, y=1.0), Point(x=9.0, y=9.0)],
            candidates=[Point(x=0.0, y=0.0), Point(x=10.0, y=10.0), Point(x=0.0, y=10.0)],
            target_spacing=0.5, candidate_spacing=1.0, model='constrained',
            max_uncertainty=4.0, min_angle=math.pi / 4.0, max_distance=0.4,
            algorithm='exact', time_limit=30.0, deploy=True),
        ComputePlacement.Response(
            success=True, result=ComputePlacement.Response.RESULT_FEASIBLE, message='gap 10 %',
            placement=_sensor_array(), max_uncertainty=3.75, lower_bound=9, gap=0.1,
            num_targets=1_000, num_candidates=500, solve_time=12.5),
        Localize.Request(
            header=_header('map'), sensor_ids=['cam_00', 'cam_07'],
            bearings=[0.5, -2.0], bearing_stddevs=[0.01, 0.02]),
        Localize.Response(
            success=True, result=Localize.Response.RESULT_SUCCESS, message='ok', pose=pose,
            used_sensor_ids=['cam_00', 'cam_07'], uncertainty=1.5),
        GetAssignment.Request(header=_header('map'), position=Point(x=3.0, y=4.0, z=0.0)),
        GetAssignment.Response(
            success=False, result=GetAssignment.Response.RESULT_NOT_COVERED,
            message='no valid pair', sensor_ids=['cam_01', 'cam_02'], uncertainty=2.0),
    ]


@pytest.mark.parametrize('message_type', ALL_TYPES, ids=lambda t: t.__name__)
def test_fields_are_exactly_the_contract(message_type):
    assert list(message_type.get_fields_and_field_types().items()) == \
        EXPECTED_FIELDS[message_type]


@pytest.mark.parametrize('message_type', ALL_TYPES, ids=lambda t: t.__name__)
def test_constants_have_the_documented_values(message_type):
    constants = _constants(message_type)
    assert constants == EXPECTED_CONSTANTS[message_type]
    for name, value in constants.items():
        assert getattr(message_type, name) == value


@pytest.mark.parametrize('message', _filled_instances(), ids=lambda m: type(m).__name__)
def test_serialization_round_trip(message):
    data = serialize_message(message)
    assert isinstance(data, bytes) and len(data) > 8
    restored = deserialize_message(data, type(message))
    assert restored == message
    assert restored is not message
    # A default instance serializes differently: the values really went over the wire.
    assert serialize_message(type(message)()) != data


def test_omnidirectional_sensor_keeps_nan_heading():
    sensor = Sensor(id='cam_00', heading=math.nan, field_of_view=2.0 * math.pi)
    restored = deserialize_message(serialize_message(sensor), Sensor)
    assert math.isnan(restored.heading)
    assert restored.field_of_view == 2.0 * math.pi


def _interface_files() -> list:
    paths = []
    for kind in ('msg', 'srv', 'action'):
        directory = os.path.join(INTERFACE_DIR, kind)
        paths += [os.path.join(directory, name) for name in sorted(os.listdir(directory))]
    return paths


def test_every_interface_file_is_generated():
    names = sorted(os.path.basename(path) for path in _interface_files())
    assert names == ['ComputePlacement.srv', 'GetAssignment.srv', 'Localize.srv',
                     'PlanPlacement.action', 'Sensor.msg', 'SensorArray.msg']
    with open(os.path.join(INTERFACE_DIR, 'CMakeLists.txt'), encoding='utf-8') as handle:
        cmake = handle.read()
    for path in _interface_files():
        relative = os.path.relpath(path, INTERFACE_DIR)
        assert f'"{relative}"' in cmake


@pytest.mark.parametrize('path', _interface_files(), ids=os.path.basename)
def test_every_field_and_constant_is_documented(path):
    """Each field or constant has a comment on its line or on the line(s) just above."""
    field = re.compile(r'^[A-Za-z][\w/]*(\[\d*\])?\s+[A-Za-z]\w*(\s*=.*)?$')
    with open(path, encoding='utf-8') as handle:
        lines = [line.rstrip() for line in handle]
    previous = ''
    undocumented = []
    for number, line in enumerate(lines, start=1):
        code = line.split('#', 1)[0].strip()
        if code and code != '---':
            assert field.match(code), f'{path}:{number}: unexpected line {line!r}'
            name = code.split()[1].split('=')[0]
            if name.isupper() != ('=' in code):
                undocumented.append(f'{number}: constants UPPERCASE, fields lower case')
            if '#' not in line and not previous.startswith('#'):
                undocumented.append(f'{number}: {line}')
        previous = line.strip()
    assert not undocumented, f'{path}: ' + '; '.join(undocumented)


def test_name_constants_are_the_names_the_core_accepts():
    """MODEL_* and ALGORITHM_* list exactly the core's models and algorithms."""
    from sensor_placement_ros.core.models import MODELS
    from sensor_placement_ros.core.placement import ALGORITHMS
    for message_type in (SensorArray, ComputePlacement.Request):
        models = {value for name, value in _constants(message_type).items()
                  if name.startswith('MODEL_')}
        assert models == set(MODELS)
    algorithms = {value for name, value in _constants(ComputePlacement.Request).items()
                  if name.startswith('ALGORITHM_')}
    assert algorithms == set(ALGORITHMS)


def _comment_above(path: str, declaration: str) -> str:
    """Return the comment lines just above ``declaration`` in ``path``, joined."""
    with open(path, encoding='utf-8') as handle:
        lines = [line.strip() for line in handle]
    comment = []
    for line in reversed(lines[:lines.index(declaration)]):
        if not line.startswith('#'):
            break
        comment.insert(0, line.lstrip('#').strip())
    return ' '.join(comment)


PLACEMENT_RESULTS = [os.path.join(INTERFACE_DIR, 'srv', 'ComputePlacement.srv'),
                     os.path.join(INTERFACE_DIR, 'action', 'PlanPlacement.action')]


@pytest.mark.parametrize('path', PLACEMENT_RESULTS, ids=os.path.basename)
def test_result_too_large_names_every_size_limit(path):
    # It said '(targets x candidates)' while max_targets, max_candidates and max_vertices
    # refuse requests with it too.
    from sensor_placement_ros.node import _PARAMETERS
    limits = {name for name, _, description, *_ in _PARAMETERS
              if 'RESULT_TOO_LARGE' in description}
    assert limits == {'max_targets', 'max_candidates', 'max_pairs', 'max_vertices'}
    comment = _comment_above(path, 'uint8 RESULT_TOO_LARGE=4')
    assert {name for name in limits if re.search(rf'\b{name}\b', comment)} == limits, comment


@pytest.mark.parametrize('path', PLACEMENT_RESULTS, ids=os.path.basename)
def test_result_feasible_names_every_algorithm_that_returns_it(path):
    # It said 'the time limit was hit', but greedy and constant_factor return it whenever
    # their lower bound falls short, whatever the time.
    from sensor_placement_ros.core.placement import ALGORITHMS
    comment = _comment_above(path, 'uint8 RESULT_FEASIBLE=1')
    assert {name for name in ALGORITHMS if re.search(rf'\b{name}\b', comment)} == \
        set(ALGORITHMS), comment
