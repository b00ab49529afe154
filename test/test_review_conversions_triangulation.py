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

"""Review of conversions.py and core/triangulation.py: defects found, and geometry properties."""

import math
import warnings

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from sensor_placement_interfaces.msg import SensorArray
from sensor_placement_interfaces.srv import Localize
from sensor_placement_ros.conversions import (deployment_to_sensor_array, deployment_to_tf,
                                              instance_dict_to_request, message_to_yaml,
                                              PlacementDefaults,
                                              request_data, request_to_instance)
from sensor_placement_ros.core.deployment import Deployment
from sensor_placement_ros.core.errors import InvalidRequestError, TriangulationError
from sensor_placement_ros.core.instance import make_instance
from sensor_placement_ros.core.triangulation import (bearing_rad, covariance_to_pose_covariance,
                                                     pair_covariance, triangulate,
                                                     triangulate_pair)
from std_msgs.msg import Byte, ByteMultiArray
from tf2_msgs.msg import TFMessage
import yaml

ROOM = [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]]
PILLAR = [[4.0, 4.0], [6.0, 4.0], [6.0, 6.0], [4.0, 6.0]]
CAMERAS = np.array([[1.0, 1.0], [9.0, 1.0], [9.0, 9.0], [1.0, 9.0]])


def network(stamp_s: float) -> Deployment:
    """Return a four-camera deployment of the room stamped ``stamp_s``."""
    instance = make_instance(ROOM, [], target_spacing_m=1.0, candidate_spacing_m=1.0,
                             model='gdop', max_uncertainty=200.0)
    return Deployment.from_placement(instance, CAMERAS, 12.5, 0.02, frame_id='floor',
                                     stamp_s=stamp_s)


@pytest.mark.parametrize('stamp_s', [2.0 ** 31, 1e10, 1.7e12, 1.7e18, 1e300])
def test_a_stamp_past_2038_is_sent_as_the_last_time_not_wrapped(stamp_s):
    # Time.sec is an int32: 1e10 s had been sent as 1410065408 s, 2**31 s as -2**31 s (the
    # message does not refuse it, serialising wraps), 1e300 s failed the publish with a
    # SystemError.  A Deployment refuses such a stamp (a file's in ms or ns) since 2026-12-25;
    # the conversion still gives the last time for one set afterwards.
    deployment = network(1.0)
    deployment.stamp_s = stamp_s
    for message, kind in ((deployment_to_sensor_array(deployment), SensorArray),
                          (deployment_to_tf(deployment), TFMessage)):
        sent = deserialize_message(serialize_message(message), kind)
        stamps = [sent.header.stamp] if kind is SensorArray else \
            [t.header.stamp for t in sent.transforms]
        assert len(stamps) >= 1
        assert {(s.sec, s.nanosec) for s in stamps} == {(2 ** 31 - 1, 999_999_999)}


def test_points_given_as_numpy_arrays_make_the_same_request_as_lists():
    # ``data.get('targets') or ()`` had asked a numpy array for its truth value: a mapping
    # with (M, 2) arrays of points was refused as "holds a value that is not a number", and
    # request_data's output (arrays) did not go back to a request.
    lists = {'boundary': ROOM, 'obstacles': [PILLAR], 'model': 'gdop', 'max_uncertainty': 40.0,
             'targets': [[1.0, 1.0], [8.0, 8.0], [2.0, 7.5]],
             'candidates': [[0.5, 0.5], [9.5, 0.5], [9.5, 9.5], [0.5, 9.5]]}
    arrays = {**lists, 'boundary': np.array(ROOM), 'obstacles': [np.array(PILLAR)],
              'targets': np.array(lists['targets']),
              'candidates': np.array(lists['candidates'])}
    request = instance_dict_to_request(lists)
    assert instance_dict_to_request(arrays) == request
    assert len(request.targets) == 3 and len(request.candidates) == 4
    assert (request.targets[2].x, request.targets[2].y) == (2.0, 7.5)
    defaults = PlacementDefaults()
    data = request_data(request, defaults)
    assert isinstance(data['targets'], np.ndarray)
    again = instance_dict_to_request(data)
    assert again == request
    assert np.array_equal(request_to_instance(again, defaults).targets, lists['targets'])


def test_echo_prints_a_long_string_on_one_line_as_ros2_topic_echo_does():
    # rosidl_runtime_py's message_to_yaml dumps with width=sys.maxsize; a width of 10,000 had
    # folded a 15,000-character message over two lines.
    response = Localize.Response()
    response.message = ' '.join(['word'] * 3000)
    lines = message_to_yaml(response).splitlines()
    assert [line for line in lines if 'word' in line] == ['message: ' + response.message]
    assert yaml.safe_load('\n'.join(lines))['message'] == response.message


def test_echo_prints_byte_fields_as_characters_as_ros2_topic_echo_does():
    # rosidl_runtime_py turns a bytes value into ''.join(chr(c)); list(value) had printed a
    # byte as a one-item list of its code ('data:\n- 65') and byte[] as nested lists.
    assert message_to_yaml(Byte(data=b'A')) == 'data: A\n'
    assert message_to_yaml(ByteMultiArray(data=[b'A', b'\x01'])).splitlines()[-3:] == [
        'data:', '- A', '- "\\x01"']


@pytest.mark.parametrize('third_bearing', [0.3, -2.0])
def test_a_camera_at_the_robot_is_named_without_numpy_warnings(third_bearing):
    # Cameras a, b and d see the robot at (5, 5), where camera c stands.  The seed (the
    # best pair's intersection) lies on c: its Jacobian row divided by a zero range, numpy
    # warned 'invalid value encountered in divide' and the error said 'Gauss-Newton reached
    # a degenerate geometry (the estimate at a camera or collinear with all of them)' without
    # naming c.
    sensors = [[0.0, 0.0], [10.0, 0.0], [5.0, 5.0], [5.0, -5.0]]
    bearings = [math.pi / 4, 3 * math.pi / 4, third_bearing, math.pi / 2]
    with warnings.catch_warnings():
        warnings.simplefilter('error')
        with pytest.raises(TriangulationError,
                           match=r'seed intersection is within min_range_m=1e-06 of camera\(s\) '
                                 r'c$'):
            triangulate(sensors, bearings, 1e-3, names=['a', 'b', 'c', 'd'])


def test_a_pair_meeting_exactly_at_a_camera_is_too_close_not_behind():
    # Ray b runs along the x axis through camera a: they meet at a (range exactly 0), which
    # had been reported as 'behind camera a'.
    with pytest.raises(TriangulationError,
                       match=r'intersect too close to camera a \(range 0 m along its ray\)'):
        triangulate_pair((10.0, 0.0), 0.3, (0.0, 0.0), 0.0, 1e-3, 1e-3)


@pytest.mark.parametrize('max_iterations', [math.nan, math.inf, None])
def test_a_max_iterations_that_is_no_integer_is_an_invalid_request(max_iterations):
    # NaN had ended in ValueError ('cannot convert float NaN to integer'), inf in
    # OverflowError, None in TypeError.
    with pytest.raises(InvalidRequestError, match='max_iterations must be an integer >= 1'):
        triangulate([[0.0, 0.0], [10.0, 0.0]], [0.7, 2.3], 1e-3, max_iterations=max_iterations)


def test_a_sensor_position_that_is_a_mapping_is_an_invalid_request():
    # len() of a two-key mapping is 2, then value[0] had raised KeyError.
    with pytest.raises(InvalidRequestError, match=r'sensor_a_xy must be a pair of numbers'):
        triangulate_pair({'x': 0.0, 'y': 0.0}, 0.7, (10.0, 0.0), 2.3, 1e-3, 1e-3)


def test_names_of_the_wrong_count_are_refused_before_the_geometry():
    # Parallel rays: the TriangulationError's message indexed names[1] (IndexError for one
    # name, TypeError for None) or len() of an iterator (TypeError).
    with pytest.raises(InvalidRequestError, match='names must name the 2 cameras, got 1'):
        triangulate_pair((0.0, 0.0), 0.3, (5.0, 1.0), 0.3, 1e-3, 1e-3, names=('cam_00',))
    with pytest.raises(TriangulationError, match='the rays of a and b are'):
        triangulate_pair((0.0, 0.0), 0.3, (5.0, 1.0), 0.3, 1e-3, 1e-3, names=None)
    sensors = [[0.0, 0.0], [10.0, 0.0], [5.0, -10.0]]
    bearings = bearing_rad(np.array(sensors), np.array([5.0, 5.0]))
    bearings[2] += math.pi
    with pytest.raises(TriangulationError, match=r'behind camera\(s\) door'):
        triangulate(sensors, bearings, 1e-3, names=iter(['left', 'right', 'door']))


# --------------------------------------------------------------------------- geometry properties

@pytest.mark.parametrize('n', [3, 4, 5, 6])
@pytest.mark.parametrize('radius_m, sigma_rad', [(4.0, 1e-3), (25.0, 2e-2)])
def test_cameras_on_a_regular_polygon_hand_derived(n, radius_m, sigma_rad):
    # n cameras at distance r around the robot, equally spaced: h_k = perp(u_k) / r and
    # sum_k perp(u_k) perp(u_k)^T = (n / 2) I, so Sigma = (2 / n) sigma^2 r^2 I [m^2] and
    # gdop = sqrt(det (H^T H)^-1) = 2 r^2 / n [m^2].  Bearings sent whole turns away from
    # (-pi, pi] are the same rays.
    robot = np.array([3.0, -2.0])
    angles = 0.3 + 2.0 * math.pi * np.arange(n) / n
    sensors = robot + radius_m * np.c_[np.cos(angles), np.sin(angles)]
    bearings = bearing_rad(sensors, robot) + 2.0 * math.pi * np.array([(-1) ** k * k for k in
                                                                       range(n)])
    assert np.abs(bearings).max() > math.pi
    fix = triangulate(sensors, bearings, sigma_rad)
    np.testing.assert_allclose(fix.position, robot, atol=1e-9 * radius_m)
    np.testing.assert_allclose(fix.covariance, 2.0 / n * sigma_rad ** 2 * radius_m ** 2
                               * np.eye(2), rtol=1e-9, atol=1e-12 * sigma_rad ** 2 * radius_m ** 2)
    assert fix.gdop == pytest.approx(2.0 * radius_m ** 2 / n, rel=1e-9)
    assert fix.chi2 == pytest.approx(0.0, abs=1e-12)


coordinate = st.floats(min_value=-40.0, max_value=40.0)
geometry = st.tuples(
    st.tuples(coordinate, coordinate),                                   # robot
    st.floats(-math.pi, math.pi),                                        # first direction
    st.lists(st.tuples(st.floats(1.0, 30.0), st.floats(-0.15, 0.15), st.booleans(),
                       st.floats(-0.01, 0.01), st.floats(1e-3, 2e-2)),  # range, jitter, side,
             min_size=2, max_size=5))                                   # noise, stddev


def _cameras(robot, first, rows):
    """
    Return (sensors, noisy bearings, stddevs) of cameras around ``robot``.

    Camera k's direction from the robot is first + k pi / n + jitter, on either side: every
    pair's rays are at least pi / 5 - 0.3 = 0.33 rad from parallel.
    """
    robot = np.asarray(robot)
    ranges, jitter, side, noise, stddevs = (np.array(column) for column in zip(*rows))
    n = len(ranges)
    angles = first + np.arange(n) * math.pi / n + jitter + math.pi * side
    sensors = robot + ranges[:, None] * np.c_[np.cos(angles), np.sin(angles)]
    return sensors, bearing_rad(sensors, robot) + noise, stddevs


def _solve(sensors, bearings, stddevs):
    if len(sensors) == 2:
        return triangulate_pair(sensors[0], bearings[0], sensors[1], bearings[1], stddevs[0],
                                stddevs[1])
    return triangulate(sensors, bearings, stddevs)


@settings(max_examples=150, deadline=None)
@given(geometry, st.floats(-math.pi, math.pi), st.tuples(coordinate, coordinate),
       st.integers(-3, 3))
def test_a_rigid_motion_of_the_frame_moves_the_fix_and_rotates_its_covariance(
        cameras, turn, shift, whole_turns):
    # Rotating the frame by `turn` and moving it by `shift` adds `turn` to every bearing (here
    # also whole turns, leaving (-pi, pi]) and gives the fix R p + shift, covariance
    # R Sigma R^T [m^2], the same gdop [m^2] and chi2.
    sensors, bearings, stddevs = _cameras(*cameras)
    fix = _solve(sensors, bearings, stddevs)
    rotation = np.array([[math.cos(turn), -math.sin(turn)], [math.sin(turn), math.cos(turn)]])
    moved = _solve(sensors @ rotation.T + shift, bearings + turn + 2.0 * math.pi * whole_turns,
                   stddevs)
    np.testing.assert_allclose(moved.position, rotation @ fix.position + shift, atol=1e-7)
    size = float(np.trace(fix.covariance))
    np.testing.assert_allclose(moved.covariance, rotation @ fix.covariance @ rotation.T,
                               rtol=1e-6, atol=1e-9 * size)
    assert moved.gdop == pytest.approx(fix.gdop, rel=1e-6)
    assert moved.chi2 == pytest.approx(fix.chi2, rel=1e-5, abs=1e-9)


@settings(max_examples=150, deadline=None)
@given(geometry, st.floats(1e-2, 1e3), st.floats(0.1, 2.0))
def test_units_metres_squared_per_radian_squared(cameras, scale, noise_factor):
    # Coordinates times s: position times s, covariance and gdop times s^2 (both m^2).  Every
    # stddev times k: the covariance times k^2 (bearing variance in rad^2), the same fix.
    sensors, bearings, stddevs = _cameras(*cameras)
    fix = _solve(sensors, bearings, stddevs)
    scaled = _solve(sensors * scale, bearings, stddevs)
    np.testing.assert_allclose(scaled.position, fix.position * scale,
                               atol=1e-8 * scale * (1.0 + np.abs(fix.position).max()))
    size = float(np.trace(fix.covariance))
    np.testing.assert_allclose(scaled.covariance, fix.covariance * scale ** 2, rtol=1e-6,
                               atol=1e-9 * size * scale ** 2)
    assert scaled.gdop == pytest.approx(fix.gdop * scale ** 2, rel=1e-6)
    # (stddevs up to 0.04 rad: 3 (sigma_a + sigma_b) stays below the 0.33 rad between rays)
    noisier = _solve(sensors, bearings, stddevs * noise_factor)
    np.testing.assert_allclose(noisier.position, fix.position, atol=1e-8)
    np.testing.assert_allclose(noisier.covariance, fix.covariance * noise_factor ** 2,
                               rtol=1e-6, atol=1e-9 * size * noise_factor ** 2)


@settings(max_examples=200, deadline=None)
@given(geometry)
def test_the_covariance_is_symmetric_positive_definite_and_posed_row_major(cameras):
    sensors, bearings, stddevs = _cameras(*cameras)
    fix = _solve(sensors, bearings, stddevs)
    covariance = fix.covariance
    assert covariance.shape == (2, 2) and covariance[0, 1] == covariance[1, 0]
    assert np.isfinite(covariance).all() and np.linalg.eigvalsh(covariance).min() > 0.0
    # All the rays carry at least the information of any two of them: at the estimate,
    # det Sigma is no larger than that of any pair's first-order covariance there.
    if len(sensors) > 2:
        i, j = np.triu_indices(len(sensors), k=1)
        pairs = pair_covariance(sensors[i], sensors[j], fix.position, stddevs[i], stddevs[j])
        assert np.linalg.det(covariance) <= np.linalg.det(pairs).min() * (1.0 + 1e-9)
    pose = np.array(covariance_to_pose_covariance(covariance)).reshape(6, 6)
    np.testing.assert_array_equal(pose[:2, :2], covariance)   # rows x, y; columns x, y
    pose[:2, :2] = 0.0
    assert not pose.any()
