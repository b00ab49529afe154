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
The node's RViz markers and camera frames, checked against what RViz 2 and tf2 do with them.

RViz 2 (rviz_default_plugins, displays/marker) transforms a marker into the fixed frame when
it arrives, and again every frame only when it is ``frame_locked``; a marker whose transform
failed on arrival is hidden until it is sent again.  It refuses a marker holding NaN or inf,
warns on a zero scale, and draws the per-point colours only when there is one per point.
"""

import math

import numpy as np
from sensor_placement_ros.conversions import deployment_to_markers
from sensor_placement_ros.core.deployment import Deployment
from sensor_placement_ros.core.instance import make_instance
from visualization_msgs.msg import Marker

ROOM = [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]]
PILLAR = [[4.0, 4.0], [6.0, 4.0], [6.0, 6.0], [4.0, 6.0]]


def _omnidirectional() -> Deployment:
    instance = make_instance(ROOM, [PILLAR], target_spacing_m=1.0, candidate_spacing_m=1.0,
                             model='gdop', max_uncertainty=200.0)
    cameras = np.array([[1.0, 1.0], [9.0, 1.0], [9.0, 9.0], [1.0, 9.0]])
    return Deployment.from_placement(instance, cameras, 12.5, 0.02, frame_id='floor',
                                     stamp_s=10.5)


def _directional() -> Deployment:
    instance = make_instance(ROOM, [], target_spacing_m=1.0, candidate_spacing_m=2.0,
                             model='constrained', min_angle_rad=0.5, max_distance_m=0.0,
                             field_of_view_rad=math.pi / 2.0, num_headings=4)
    cameras = np.array([[0.5, 0.5], [9.5, 0.5], [9.5, 9.5]])
    return Deployment.from_placement(instance, cameras, 1.0, 0.01,
                                     headings_rad=[0.7, 2.3, -2.3])


def _drawn(deployment: Deployment) -> list:
    markers = deployment_to_markers(deployment, max_points=300).markers
    assert markers[0].action == Marker.DELETEALL
    assert all(marker.action == Marker.ADD for marker in markers[1:])
    return markers[1:]


def test_every_marker_is_frame_locked_so_rviz_keeps_transforming_it():
    # Not frame-locked, RViz transformed each marker once, when it arrived: a viewer whose
    # fixed frame is odom that got the latched markers before map -> odom had none to show
    # (hidden until the next network), and one that had it kept them where map was then.
    for deployment in (_omnidirectional(), _directional()):
        markers = _drawn(deployment)
        assert {marker.ns for marker in markers} >= {'boundary', 'sensors', 'uncertainty'}
        assert [marker.ns for marker in markers if not marker.frame_locked] == []


def test_the_markers_are_ones_rviz_draws():
    for deployment in (_omnidirectional(), _directional()):
        markers = _drawn(deployment)
        keys = [(marker.ns, marker.id) for marker in markers]
        assert len(keys) == len(set(keys))
        for marker in markers:
            values = [marker.pose.position.x, marker.pose.position.y, marker.pose.position.z,
                      marker.scale.x, marker.scale.y, marker.scale.z]
            values += [value for point in marker.points for value in (point.x, point.y, point.z)]
            assert all(math.isfinite(value) for value in values), marker.ns
            assert (marker.lifetime.sec, marker.lifetime.nanosec) == (0, 0)   # forever
            if marker.type in (Marker.LINE_LIST, Marker.LINE_STRIP):
                assert marker.scale.x > 0.0 and len(marker.points) >= 2
            elif marker.type == Marker.TEXT_VIEW_FACING:
                assert marker.scale.z > 0.0 and marker.text.strip()
            else:
                assert min(marker.scale.x, marker.scale.y, marker.scale.z) > 0.0, marker.ns
            if marker.type == Marker.LINE_LIST:
                assert len(marker.points) % 2 == 0
            colors = marker.colors or [marker.color]
            assert len(marker.colors) in (0, len(marker.points))
            assert all(color.a > 0.0 for color in colors), marker.ns
