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
placement_node's start-up with ``workspace_file`` and a persisted network, over real DDS.

Each test runs its own node processes (a first run computes and persists the network, the
restart loads it), in the session's isolated domain.
"""

from diagnostic_msgs.msg import DiagnosticStatus
from node_client import NodeClient, placement_node, sensor_positions, SMALL_INSTANCE
import pytest
from sensor_placement_interfaces.msg import SensorArray
import yaml

pytestmark = pytest.mark.ros_graph

#: The small room with a boundary that crosses itself: an instance file no one can load.
CROSSED = dict(SMALL_INSTANCE, boundary=[[0.0, 0.0], [10.0, 10.0], [10.0, 0.0], [0.0, 10.0]])


def _latched(namespace):
    """Return the deployed network latched on ``namespace``'s deployed_sensors topic."""
    helper = NodeClient('startup_review_client', namespace=namespace.strip('/'))
    try:
        return helper.first_message(SensorArray, 'deployed_sensors')
    finally:
        helper.close()


def _first_run(workspace, path, arguments, namespace):
    """Run the node once: it computes ``workspace`` and persists it; return the network."""
    with placement_node(path, *arguments, namespace=namespace) as first:
        first.wait_for_line(f'sensors for {workspace}', timeout_s=60.0)
        latched = _latched(namespace)
        assert first.interrupt() == 0
    return latched


@pytest.mark.parametrize('edit', ['crossed', 'deleted'])
def test_a_workspace_file_unusable_at_a_restart_is_reported_and_the_loaded_network_served(
        tmp_path, edit):
    # The network loaded from deployment_file could not be checked against the file: the
    # node served it with no word in the log or on /diagnostics (network OK), as if the
    # file it was told to plan were the one deployed.
    workspace = tmp_path / 'room.yaml'
    workspace.write_text(yaml.safe_dump(SMALL_INSTANCE))
    path = str(tmp_path / 'deployment.json')
    arguments = (f'workspace_file:={workspace}', 'algorithm:=greedy')
    latched = _first_run(workspace, path, arguments, '/edited')
    if edit == 'crossed':
        workspace.write_text(yaml.safe_dump(CROSSED))
    else:
        workspace.unlink()
    with placement_node(path, *arguments, namespace='/edited') as second:
        assert 'deployed network loaded from' in second.output
        line = second.wait_for_line(f'workspace_file {workspace} is unusable', timeout_s=5.0)
        assert '[ERROR]' in line and 'the network loaded from' in line
        assert ('Self-intersection' if edit == 'crossed' else 'No such file') in line, line
        helper = NodeClient('startup_review_client', namespace='edited')
        try:
            again = helper.first_message(SensorArray, 'deployed_sensors')
            network = helper.diagnostic_status(
                'edited/placement_node: network',
                accept=lambda status: status.level != DiagnosticStatus.OK)
        finally:
            helper.close()
        assert sensor_positions(again) == sensor_positions(latched)     # still served
        assert network.level == DiagnosticStatus.WARN
        assert network.message.startswith(f'{len(latched.sensors)} sensors deployed')
        assert f'workspace_file {workspace} is unusable' in network.message
        assert 'computing the placement' not in second.output
        assert second.interrupt() == 0


def test_a_restart_with_another_frame_id_recomputes_the_workspace_file_in_it(tmp_path):
    # The network persisted in frame 'map' was served again after a restart with frame_id
    # 'world' (the file's content had not changed): robots sending 'world' were refused and
    # /tf_static kept the old parent frame.
    workspace = tmp_path / 'room.yaml'
    workspace.write_text(yaml.safe_dump(SMALL_INSTANCE))
    path = str(tmp_path / 'deployment.json')
    arguments = (f'workspace_file:={workspace}', 'algorithm:=greedy')
    latched = _first_run(workspace, path, arguments + ('frame_id:=map',), '/reframed')
    assert latched.header.frame_id == 'map'
    with placement_node(path, *arguments, 'frame_id:=world', namespace='/reframed') as second:
        line = second.wait_for_line("the frame_id parameter is 'world'; recomputing",
                                    timeout_s=5.0)
        assert "in frame 'map'" in line
        second.wait_for_line(f'sensors for {workspace}', timeout_s=60.0)
        again = _latched('reframed')
        assert again.header.frame_id == 'world'
        assert sensor_positions(again) == sensor_positions(latched)    # same room, same plan
        assert second.interrupt() == 0


def test_a_surveyed_network_keeps_its_frame_at_a_restart_with_another_frame_id(tmp_path):
    # Measured positions cannot be recomputed: the surveyed network stays, with a warning.
    from sensor_placement_ros import cli
    workspace = tmp_path / 'room.yaml'
    workspace.write_text(yaml.safe_dump(SMALL_INSTANCE))
    placement = tmp_path / 'placement.json'
    path = str(tmp_path / 'deployment.json')
    assert cli.main(['solve', str(workspace), '--algorithm', 'greedy', '--quiet',
                     '--output', str(placement)]) == 0
    assert cli.main(['deploy', str(workspace), str(placement), '--quiet', '--frame-id',
                     'map', '--output', path]) == 0
    arguments = (f'workspace_file:={workspace}', 'algorithm:=greedy', 'frame_id:=world')
    with placement_node(path, *arguments, namespace='/surveyed') as node:
        line = node.wait_for_line("stays in its frame 'map'", timeout_s=5.0)
        assert '[WARN]' in line and "frame_id parameter ('world')" in line
        served = _latched('surveyed')
        assert served.header.frame_id == 'map'
        assert 'computing the placement' not in node.output
        assert node.interrupt() == 0
