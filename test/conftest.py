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
Session-wide test settings.

Before any test imports rclpy, the test process is put in its own DDS domain with
localhost-only discovery and its ROS logs go to a temporary directory (see
``ros_helpers.py``); matplotlib draws off-screen and keeps its cache there too.

"""

import os
import shutil
import tempfile

import ros_helpers

_SESSION_DIR = tempfile.mkdtemp(prefix='sensor_placement_test_')
ros_helpers.apply_isolation(os.environ, os.path.join(_SESSION_DIR, 'ros'))
os.environ.setdefault('MPLBACKEND', 'Agg')
os.environ.setdefault('MPLCONFIGDIR', os.path.join(_SESSION_DIR, 'matplotlib'))


def pytest_configure(config) -> None:
    """Register this project's markers and hide one known upstream notice."""
    config.addinivalue_line(
        'markers', 'ros_graph: starts ROS processes that talk over DDS (isolated domain)')
    config.addinivalue_line(
        'markers', 'colcon: builds the packages with colcon in a temporary workspace (slow)')
    # PuLP 3.3 says at every CBC solve that its bundled CBC goes in 4.0 (requirements.txt pins
    # 3.3.2; the replacement needs the separate cbcbox wheel).  ~200 copies of it per run hid
    # the warnings that are this package's own.
    config.addinivalue_line(
        'filterwarnings', 'ignore:PULP_CBC_CMD is deprecated:DeprecationWarning')


def pytest_unconfigure(config) -> None:
    """Remove the session's temporary ROS log and cache directory."""
    shutil.rmtree(_SESSION_DIR, ignore_errors=True)
