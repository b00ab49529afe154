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

"""package.xml declares every ROS package the installed code imports (rosdep installs those)."""

import ast
from pathlib import Path
import xml.etree.ElementTree as ElementTree

REPO = Path(__file__).resolve().parents[1]

#: Top-level modules of ROS packages (the rest are Python's or pip/rosdep keys checked by
#: the colcon test).
_ROS_SUFFIXES = ('_msgs', '_interfaces', '_srvs')
_ROS_MODULES = {'rclpy', 'launch', 'launch_ros', 'ament_index_python', 'rosidl_runtime_py',
                'tf2_ros', 'rosbag2_py', 'message_filters'}


def _imported_ros_packages() -> set:
    found = set()
    for path in list((REPO / 'sensor_placement_ros').rglob('*.py')) + \
            list((REPO / 'launch').glob('*.py')):
        for node in ast.walk(ast.parse(path.read_text(encoding='utf-8'))):
            names = []
            if isinstance(node, ast.Import):
                names = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names = [node.module]
            for name in names:
                top = name.split('.')[0]
                if top.endswith(_ROS_SUFFIXES) or top in _ROS_MODULES:
                    found.add(top)
    return found


def test_every_imported_ros_package_is_an_exec_depend():
    root = ElementTree.parse(REPO / 'package.xml').getroot()
    declared = {element.text.strip() for element in root
                if element.tag in ('exec_depend', 'depend')}
    imported = _imported_ros_packages()
    assert {'rclpy', 'diagnostic_msgs', 'rcl_interfaces', 'builtin_interfaces',
            'ament_index_python'} <= imported
    assert imported - declared == set()
