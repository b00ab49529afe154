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

"""package.xml declares what the code and the tests import (rosdep installs those)."""

import ast
from pathlib import Path
import sys
import xml.etree.ElementTree as ElementTree

REPO = Path(__file__).resolve().parents[1]

#: Top-level modules of ROS packages (their rosdep key is the package name).
_ROS_SUFFIXES = ('_msgs', '_interfaces', '_srvs')
_ROS_MODULES = {'rclpy', 'launch', 'launch_ros', 'ament_index_python', 'rosidl_runtime_py',
                'tf2_ros', 'rosbag2_py', 'message_filters', 'ros2launch'}
#: The other third-party modules the package imports and the rosdep key declaring each; None:
#: an optional solver back-end without a rosdep key (README: install it with pip).
_PYTHON_KEYS = {'numpy': 'python3-numpy', 'shapely': 'python3-shapely', 'yaml': 'python3-yaml',
                'matplotlib': 'python3-matplotlib', 'pulp': 'python3-pulp',
                'highspy': None, 'ortools': None}
#: Those only the tests import.
_TEST_KEYS = {'pytest': 'python3-pytest', 'hypothesis': 'python3-hypothesis'}


def _is_ros(top: str) -> bool:
    return top.endswith(_ROS_SUFFIXES) or top in _ROS_MODULES


def _imported_modules(paths) -> set:
    """Return the top-level modules that ``paths`` import absolutely."""
    found = set()
    for path in paths:
        for node in ast.walk(ast.parse(path.read_text(encoding='utf-8'))):
            names = []
            if isinstance(node, ast.Import):
                names = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names = [node.module]
            found.update(name.split('.')[0] for name in names)
    return found


def _package_modules() -> set:
    return _imported_modules(list((REPO / 'sensor_placement_ros').rglob('*.py'))
                             + list((REPO / 'launch').glob('*.py')))


def _test_modules() -> set:
    """Return what test/ imports, less the standard library and the repository's own code."""
    local = {path.stem for path in (REPO / 'test').glob('*.py')}
    local |= {'sensor_placement_ros', 'benchmarks'}
    return {top for top in _imported_modules((REPO / 'test').glob('*.py'))
            if top not in sys.stdlib_module_names and top not in local}


def _declared(*tags: str) -> set:
    root = ElementTree.parse(REPO / 'package.xml').getroot()
    return {element.text.strip() for element in root if element.tag in tags}


def _imported_ros_packages() -> set:
    return {top for top in _package_modules() if _is_ros(top)}


def test_every_imported_ros_package_is_an_exec_depend():
    declared = _declared('exec_depend', 'depend')
    imported = _imported_ros_packages()
    assert {'rclpy', 'diagnostic_msgs', 'rcl_interfaces', 'builtin_interfaces',
            'ament_index_python'} <= imported
    assert imported - declared == set()


def test_every_ros_exec_depend_is_imported_or_a_command_the_package_uses():
    # A run-time dependency nothing imports is installed on every robot for nothing (std_srvs
    # was, for a benchmark and the tests: a test_depend).  ros2launch is a command, not an
    # import, which `ros2 launch` of launch/*.launch.py needs.
    declared = {key for key in _declared('exec_depend', 'depend') if _is_ros(key)}
    assert declared - _imported_ros_packages() - {'ros2launch'} == set()


def test_the_launch_files_command_is_an_exec_depend():
    # `ros2 launch sensor_placement_ros placement_node.launch.py` (README) needs ros2launch,
    # which launch and launch_ros do not pull in (the ROS 2 tutorial "Integrating launch
    # files into ROS 2 packages" declares it for this reason).
    assert list((REPO / 'launch').glob('*.launch.py'))
    assert 'ros2launch' in _declared('exec_depend')


def test_every_other_imported_module_has_its_rosdep_key_declared():
    others = {top for top in _package_modules()
              if top not in sys.stdlib_module_names and not _is_ros(top)
              and top != 'sensor_placement_ros'}
    assert others - set(_PYTHON_KEYS) == set(), 'add the new import to _PYTHON_KEYS'
    keys = {_PYTHON_KEYS[top] for top in others} - {None}
    assert keys - _declared('exec_depend', 'depend') == set()


def test_what_the_tests_import_and_use_is_declared():
    imported = _test_modules()
    unknown = {top for top in imported
               if not _is_ros(top) and top not in _PYTHON_KEYS and top not in _TEST_KEYS}
    assert unknown == set(), 'add the new import to _TEST_KEYS'
    declared = _declared('exec_depend', 'depend', 'test_depend')
    assert {top for top in imported if _is_ros(top)} - declared == set()
    keys = {_PYTHON_KEYS.get(top) or _TEST_KEYS.get(top) for top in imported} - {None}
    assert keys - declared == set()
    # pytest.mark.timeout does nothing (an unknown mark) without the pytest-timeout plugin.
    uses_timeout = any('pytest.mark.timeout(' in path.read_text(encoding='utf-8')
                       for path in (REPO / 'test').glob('*.py')
                       if path.name != Path(__file__).name)
    assert uses_timeout
    assert 'python3-pytest-timeout' in _declared('test_depend')
