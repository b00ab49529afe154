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
The README's room example, as a user runs it: its commands against a real placement_node.

The "Command lines" section plans a 10 m room with a pillar with the greedy mode and then
names the two cameras that serve (2.5, 7.5) and the bearings they measure of a robot there,
in the ros2 block and again in the placement_operator block.  Those names and bearings
depend on the greedy mode's choice among equal networks, and they had gone stale without a
word (cam_01 and cam_02, whose bearings gave "the rays intersect behind camera cam_00").
Here the operator block's own lines run (in a namespace of their own), and the ros2 block
must quote the same cameras and bearings.
"""

import math
from pathlib import Path
import re
import shlex
import subprocess

from node_client import placement_node
import pytest
from ros_helpers import isolated_env, REPO_ROOT, ROS_PYTHON
import yaml

pytestmark = pytest.mark.ros_graph

NAMESPACE = 'readme'
ROBOT = (2.5, 7.5)      # "a robot there": the position the README's assign line asks about


def _command_lines() -> str:
    """Return the README's 'Command lines' section."""
    text = (Path(REPO_ROOT) / 'README.md').read_text(encoding='utf-8')
    return text.split('\n### Command lines\n', 1)[1].split('\n### ', 1)[0]


def _operator_block() -> list:
    """Return the lines of the bash block that runs the room example through the operator."""
    blocks = re.findall(r'```bash\n(.*?)```', _command_lines(), flags=re.S)
    (block,) = [block for block in blocks if 'room.yaml' in block]
    return block.splitlines()


def _line(lines: list, command: str) -> str:
    (line,) = [line for line in lines
               if line.startswith(f'.venv/bin/python -m sensor_placement_ros.operator {command} ')
               and '--camera-frames' not in line]
    return line


def _run_operator(line: str) -> subprocess.CompletedProcess:
    """Run one README operator line (its comment dropped) in the test's namespace."""
    words = shlex.split(line, comments=True)
    assert words[:3] == ['.venv/bin/python', '-m', 'sensor_placement_ros.operator'], words
    return subprocess.run([ROS_PYTHON, '-m', 'sensor_placement_ros.operator', '--namespace',
                           NAMESPACE, *words[3:]], env=isolated_env(), cwd=REPO_ROOT,
                          capture_output=True, text=True, timeout=120.0)


@pytest.fixture(scope='module')
def room(tmp_path_factory):
    """Write room.yaml with the README's printf line; return its directory."""
    directory = tmp_path_factory.mktemp('readme_room')
    (printf,) = [line for line in _operator_block() if line.startswith('printf ')]
    subprocess.run(printf, shell=True, cwd=directory, check=True)
    return directory


def test_the_operator_block_plans_the_room_and_localizes_the_robot_with_the_named_cameras(
        room, tmp_path):
    lines = _operator_block()
    compute, assign = _line(lines, 'compute'), _line(lines, 'assign')
    localize = _line(lines, 'localize')
    named = [name.strip() for name in assign.split('#', 1)[1].split(',')]
    words = shlex.split(localize)
    ids = words[words.index('--ids') + 1:words.index('--bearings')]
    assert ids == named, (assign, localize)
    assert [float(word) for word in shlex.split(assign, comments=True)[-2:]] == list(ROBOT)
    with placement_node(str(tmp_path / 'deployment.json'), namespace='/' + NAMESPACE):
        run = _run_operator(compute.replace('room.yaml', str(room / 'room.yaml')))
        assert run.returncode == 0, run.stderr
        (response,) = [document for document in yaml.safe_load_all(run.stdout) if document]
        cameras = {sensor['id']: (sensor['position']['x'], sensor['position']['y'])
                   for sensor in response['placement']['sensors']}
        run = _run_operator(assign)
        assert run.returncode == 0, run.stderr
        (answer,) = [document for document in yaml.safe_load_all(run.stdout) if document]
        assert answer['sensor_ids'] == named, answer
        run = _run_operator(localize)
        assert run.returncode == 0, run.stderr
        (fix,) = [document for document in yaml.safe_load_all(run.stdout) if document]
        position = fix['pose']['pose']['pose']['position']
        assert math.hypot(position['x'] - ROBOT[0], position['y'] - ROBOT[1]) < 0.01, fix
    # The cameras stand where the ros2 block says, and the bearings are those of the robot
    # as they see it (world frame, rad).
    assert {camera: cameras[camera] for camera in ids} == _ros2_block_cameras(), cameras
    bearings = [float(word) for word in words[words.index('--bearings') + 1:]]
    for camera, bearing in zip(ids, bearings):
        x, y = cameras[camera]
        assert abs(math.atan2(ROBOT[1] - y, ROBOT[0] - x) - bearing) < 1e-4, (camera, bearing)


def _ros2_block_cameras() -> dict:
    """Return the cameras the ros2 block names, "(here cam_a at (x, y) and cam_b at (x, y))"."""
    quoted = re.search(r'\(here (cam_\d+) at \(([-\d.]+), ([-\d.]+)\) and (cam_\d+) at '
                       r'\(([-\d.]+), ([-\d.]+)\)\)', _command_lines())
    assert quoted, _command_lines()[:600]
    return {quoted.group(1): (float(quoted.group(2)), float(quoted.group(3))),
            quoted.group(4): (float(quoted.group(5)), float(quoted.group(6)))}


def test_the_ros2_block_quotes_the_operator_blocks_cameras_and_bearings():
    words = shlex.split(_line(_operator_block(), 'localize'))
    ids = words[words.index('--ids') + 1:words.index('--bearings')]
    bearings = words[words.index('--bearings') + 1:]
    assert f'sensor_ids: [{", ".join(ids)}], bearings: [{", ".join(bearings)}]' \
        in _command_lines()
    assert list(_ros2_block_cameras()) == ids
