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
from sensor_placement_ros.core.errors import TriangulationError
from sensor_placement_ros.core.instance import make_instance
from sensor_placement_ros.core.triangulation import triangulate, triangulate_pair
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
    # SystemError.  A stamp in ms or ns in a deployment file is such a stamp.
    deployment = network(stamp_s)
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
