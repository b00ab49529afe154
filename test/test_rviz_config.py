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
config/placement.rviz shows what the node publishes: its marker topic, QoS, frame, namespaces.

RViz is not on PyPI, so the file is read, not opened in RViz; what it is checked against comes
from the node and the conversions themselves, so a renamed topic or namespace fails here.
"""

import ast
from pathlib import Path

import numpy as np
from rclpy.qos import DurabilityPolicy, ReliabilityPolicy
from sensor_placement_ros.conversions import deployment_to_markers
from sensor_placement_ros.core.deployment import Deployment
from sensor_placement_ros.core.instance import make_instance
from sensor_placement_ros.node import LATCHED_QOS
import yaml

REPO = Path(__file__).resolve().parents[1]


def _displays():
    document = yaml.safe_load((REPO / 'config' / 'placement.rviz').read_text(encoding='utf-8'))
    manager = document['Visualization Manager']
    return manager, {display['Class']: display for display in manager['Displays']}


def _marker_topic_of_the_node() -> str:
    """Return the topic node.py creates its MarkerArray publisher on (read from its source)."""
    tree = ast.parse((REPO / 'sensor_placement_ros' / 'node.py').read_text(encoding='utf-8'))
    (topic,) = [call.args[1].value for call in ast.walk(tree) if isinstance(call, ast.Call)
                and isinstance(call.func, ast.Attribute)
                and call.func.attr == 'create_publisher' and len(call.args) >= 2
                and isinstance(call.args[0], ast.Name) and call.args[0].id == 'MarkerArray'
                and isinstance(call.args[1], ast.Constant)]
    return topic


def test_the_marker_display_subscribes_like_the_node_publishes():
    manager, displays = _displays()
    markers = displays['rviz_default_plugins/MarkerArray']
    topic = markers['Topic']
    # The node's name is relative: at the root namespace (the file's case) it is /<name>.
    assert topic['Value'] == '/' + _marker_topic_of_the_node()
    assert topic['Depth'] == LATCHED_QOS.depth
    assert LATCHED_QOS.durability == DurabilityPolicy.TRANSIENT_LOCAL
    assert topic['Durability Policy'] == 'Transient Local'
    assert LATCHED_QOS.reliability == ReliabilityPolicy.RELIABLE
    assert topic['Reliability Policy'] == 'Reliable'
    assert markers['Enabled'] is True


def test_the_fixed_frame_is_the_node_default_frame():
    manager, _ = _displays()
    parameters = yaml.safe_load((REPO / 'config' / 'placement_node.yaml').read_text(
        encoding='utf-8'))['/**']['ros__parameters']
    assert manager['Global Options']['Fixed Frame'] == parameters['frame_id'] == 'map'
    assert manager['Views']['Current']['Class'] == 'rviz_default_plugins/TopDownOrtho'


def test_the_listed_namespaces_are_the_ones_the_markers_use():
    instance = make_instance([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]],
                             [[[4.0, 4.0], [6.0, 4.0], [6.0, 6.0], [4.0, 6.0]]],
                             target_spacing_m=1.0, candidate_spacing_m=2.0, model='gdop',
                             max_uncertainty=200.0)
    deployment = Deployment.from_placement(
        instance, np.array([[1.0, 1.0], [9.0, 1.0], [9.0, 9.0], [1.0, 9.0]]),
        max_uncertainty=100.0, bearing_stddev_rad=0.01)
    markers = deployment_to_markers(deployment).markers
    used = {marker.ns for marker in markers if marker.ns}
    assert {marker.header.frame_id for marker in markers[1:]} == {'map'}
    # Directional cameras add their fields of view.
    directional = make_instance([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]], (),
                                target_spacing_m=2.0, candidate_spacing_m=5.0,
                                model='gdop', max_uncertainty=200.0, field_of_view_rad=2.0)
    cameras = Deployment.from_placement(
        directional, np.array([[0.0, 0.0], [10.0, 0.0]]), max_uncertainty=100.0,
        bearing_stddev_rad=0.01, headings_rad=[0.8, 2.3])
    used |= {marker.ns for marker in deployment_to_markers(cameras).markers if marker.ns}
    _, displays = _displays()
    listed = displays['rviz_default_plugins/MarkerArray']['Namespaces']
    assert 'fields_of_view' in used
    assert set(listed) == used and all(listed.values())
