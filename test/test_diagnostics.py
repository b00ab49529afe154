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
The statuses placement_node publishes on /diagnostics, built from hand-made node states.

(test_node.py checks them from a running node over DDS.)
"""

import dataclasses
import time

from diagnostic_msgs.msg import DiagnosticStatus
import numpy as np
import pytest
from sensor_placement_ros.core.deployment import Deployment
from sensor_placement_ros.core.instance import make_instance
from sensor_placement_ros.diagnostics import DiagnosticsBuilder, MAX_TEXT_CHARS, NodeHealth

ROOM = [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]]
CAMERAS = np.array([[1.0, 1.0], [9.0, 1.0], [9.0, 9.0], [1.0, 9.0]])


def values_of(status):
    """Return {key: value} of a DiagnosticStatus."""
    return {pair.key: pair.value for pair in status.values}


@pytest.fixture
def deployment():
    """Four cameras in an empty room, stamped 100 s after the epoch."""
    instance = make_instance(ROOM, [], target_spacing_m=2.0, candidate_spacing_m=2.0,
                             model='gdop', max_uncertainty=200.0)
    return Deployment.from_placement(instance, CAMERAS, max_uncertainty=12.5,
                                     bearing_stddev_rad=0.01, frame_id='map', stamp_s=100.0,
                                     algorithm='exact', status='optimal', lower_bound=4)


@pytest.fixture
def builder():
    """Return a builder for /floor1/placement_node on host 'robot-pc'."""
    return DiagnosticsBuilder('/floor1/placement_node', hardware_id='robot-pc')


def test_statuses_are_named_after_the_node_and_its_tasks(builder, deployment):
    array = builder.build(deployment, NodeHealth(), '/tmp/d.json', 1234)
    assert [status.name for status in array.status] == [
        'floor1/placement_node: network', 'floor1/placement_node: planner',
        'floor1/placement_node: queries', 'floor1/placement_node: parameters']
    assert {status.hardware_id for status in array.status} == {'robot-pc'}
    assert DiagnosticsBuilder('/placement_node').prefix == 'placement_node'


def test_a_deployed_network_is_ok_with_its_figures(builder, deployment):
    status = builder.network(deployment, NodeHealth(), '/tmp/d.json')
    assert status.level == DiagnosticStatus.OK
    assert status.message == '4 sensors deployed (gdop, max U 12.5, optimal)'
    values = values_of(status)
    assert values['sensors'] == '4' and values['max_uncertainty'] == '12.5'
    assert values['lower_bound'] == '4' and values['status'] == 'optimal'
    assert values['computed_at'] == '1970-01-01T00:01:40+00:00'
    assert values['source'] == 'compute_placement'
    assert values['deployment_file'] == '/tmp/d.json'


def test_no_network_warns_and_says_what_the_robots_get(builder):
    status = builder.network(None, NodeHealth(), '')
    assert status.level == DiagnosticStatus.WARN
    assert 'RESULT_NO_DEPLOYMENT' in status.message
    assert values_of(status) == {'sensors': '0', 'deployment_file': '(none)'}
    health = NodeHealth()
    health.started('workspace_file /etc/floor.yaml')
    status = builder.network(None, health, '')
    assert status.level == DiagnosticStatus.WARN
    assert status.message == 'no network deployed yet: computing the workspace_file ' \
                             '/etc/floor.yaml'


def test_an_unusable_file_or_a_failed_deploy_is_an_error(builder, deployment):
    health = NodeHealth(load_error='deployment file unusable: checksum mismatch')
    status = builder.network(None, health, '/tmp/d.json')
    assert status.level == DiagnosticStatus.ERROR
    assert status.message == 'no network deployed: deployment file unusable: checksum mismatch'
    health = NodeHealth(deploy_error='cannot write deployment file /x: read-only')
    status = builder.network(deployment, health, '/x')
    assert status.level == DiagnosticStatus.ERROR
    assert status.message.startswith('the last deploy failed: cannot write deployment file '
                                     '/x: read-only; the previous network stays deployed: '
                                     '4 sensors deployed')


def test_a_network_loaded_from_the_backup_copy_warns(builder, deployment):
    loaded = dataclasses.replace(deployment, load_warning='damaged; loaded d.json.bak')
    status = builder.network(loaded, NodeHealth(), '/tmp/d.json')
    assert status.level == DiagnosticStatus.WARN
    assert status.message.endswith('; damaged; loaded d.json.bak')


def test_a_loaded_network_the_unusable_workspace_file_could_not_check_warns(builder, deployment):
    unchecked = 'workspace_file /tmp/room.yaml is unusable (no such file)'
    status = builder.network(deployment, NodeHealth(workspace_error=unchecked), '/tmp/d.json')
    assert status.level == DiagnosticStatus.WARN
    assert status.message.startswith('4 sensors deployed')
    assert status.message.endswith(f'; {unchecked}')
    # With the backup copy loaded too, both are said.
    loaded = dataclasses.replace(deployment, load_warning='damaged; loaded d.json.bak')
    status = builder.network(loaded, NodeHealth(workspace_error=unchecked), '/tmp/d.json')
    assert status.level == DiagnosticStatus.WARN
    assert status.message.endswith(f'; damaged; loaded d.json.bak; {unchecked}')


def test_the_planner_reports_idle_computing_and_internal_errors(builder):
    health = NodeHealth()
    status = builder.planner(health, None)
    assert (status.level, status.message) == (DiagnosticStatus.OK, 'idle')
    assert values_of(status)['solver_process'].startswith('not running')
    health.started('compute_placement')
    health.computing_since -= 2.0
    status = builder.planner(health, 77)
    assert status.level == DiagnosticStatus.OK
    assert status.message.startswith('computing (compute_placement) for 2.')
    assert values_of(status)['solver_process'] == 'running, pid 77'
    health.finished('RESULT_INTERNAL_ERROR', 'solver process died', internal_error=True)
    status = builder.planner(health, 77)
    assert status.level == DiagnosticStatus.WARN
    assert status.message == 'the last computation failed: solver process died'
    assert 2.0 <= float(values_of(status)['last_duration_s']) < 60.0
    # A bad request is the caller's: OK again, with its result.
    health.started('compute_placement')
    health.finished('RESULT_INVALID_REQUEST', 'boundary: too few vertices',
                    internal_error=False)
    status = builder.planner(health, 77)
    assert status.level == DiagnosticStatus.OK
    assert status.message.startswith('idle; last: RESULT_INVALID_REQUEST in 0.')
    values = values_of(status)
    assert values['computations'] == '2' and values['last_message'] == \
        'boundary: too few vertices'


def test_queries_count_the_calls_since_the_last_status(builder):
    health = NodeHealth()
    health.localize.calls, health.get_assignment.calls = 10, 4
    time.sleep(0.05)
    status = builder.queries(health)
    assert status.level == DiagnosticStatus.OK
    assert '0 of 14 refused' in status.message
    # Of the next 4 calls 3 are refused: more than half, a warning with the last reason.
    health.localize.calls += 4
    health.localize.refused += 3
    health.localize.last_refusal = "sensor_ids: unknown sensor 'cam_99'"
    status = builder.queries(health)
    assert status.level == DiagnosticStatus.WARN
    assert '3 of 4 refused' in status.message
    assert status.message.endswith("last refusal: sensor_ids: unknown sensor 'cam_99'")
    values = values_of(status)
    assert values['localize_calls'] == '14' and values['localize_refused'] == '3'
    assert values['get_assignment_last_refusal'] == '-'
    # Calls the network cannot serve there (robots outside the covered area) are no
    # refusals: 8 of 10 of them stay OK, counted apart.
    health.get_assignment.calls += 10
    health.get_assignment.unserved += 8
    status = builder.queries(health)
    assert status.level == DiagnosticStatus.OK
    assert '0 of 10 refused, 8 not servable there' in status.message
    assert values_of(status)['get_assignment_not_servable'] == '8'
    # Half refused is not more than half; no calls at all is OK too.
    health.get_assignment.calls += 2
    health.get_assignment.refused += 1
    assert builder.queries(health).level == DiagnosticStatus.OK
    assert builder.queries(health).level == DiagnosticStatus.OK


def test_the_warning_quotes_the_most_recent_refusal_of_either_service(builder):
    # Equal refusal counts, get_assignment refused last: the status had quoted localize's
    # last refusal whenever localize had as many refusals as get_assignment in the period.
    health = NodeHealth()
    builder.queries(health)
    health.localize.calls, health.get_assignment.calls = 1, 1
    health.localize.refuse("sensor_ids: unknown sensor 'cam_99'")
    health.get_assignment.refuse('position: got (nan, 3.0)')
    status = builder.queries(health)
    assert status.level == DiagnosticStatus.WARN
    assert status.message.endswith('last refusal: position: got (nan, 3.0)')
    assert health.localize.refused == 1 and health.get_assignment.refused == 1
    # More localize refusals, but get_assignment's is the latest: still the latest.
    health.localize.calls += 2
    health.localize.refuse('a')
    health.localize.refuse('b')
    health.get_assignment.calls += 1
    health.get_assignment.refuse('c')
    assert builder.queries(health).message.endswith('last refusal: c')
    health.localize.calls += 1
    health.localize.refuse('d')
    assert builder.queries(health).message.endswith('last refusal: d')


def test_a_status_sent_on_an_event_does_not_cut_the_queries_period_short(builder):
    # A robot at 10 Hz: 9 good calls, a status on an event (a computation ends), 1 refused
    # call.  The event's status had started a new period: the timer's status then judged
    # '1 of 1 refused' (WARN) over a few milliseconds instead of 1 of 10 over the period.
    def find(array, task):
        return next(s for s in array.status if s.name.endswith(f'placement_node: {task}'))

    health = NodeHealth()
    builder.build(None, health, '', None)                    # the timer: a period starts
    health.localize.calls = 9
    time.sleep(0.05)
    event = find(builder.build(None, health, '', None, periodic=False), 'queries')
    assert event.message == find(builder.build(None, health, '', None, periodic=False),
                                 'queries').message
    assert '0 of 0 refused' in event.message                 # the last periodic status
    health.localize.calls += 1
    health.localize.refused += 1
    health.localize.last_refusal = 'unknown sensor'
    timer = find(builder.build(None, health, '', None), 'queries')
    assert timer.level == DiagnosticStatus.OK
    assert '1 of 10 refused' in timer.message
    # Before any periodic status an event's status counts since the start, and starts no
    # period either.
    fresh = DiagnosticsBuilder('/placement_node', hardware_id='host')
    health = NodeHealth()
    health.localize.calls, health.localize.refused = 4, 1
    assert '1 of 4 refused' in find(fresh.build(None, health, '', None, periodic=False),
                                    'queries').message
    health.localize.calls += 1
    assert '1 of 5 refused' in find(fresh.build(None, health, '', None), 'queries').message


def test_refused_configured_values_are_an_error_naming_each(builder):
    status = builder.parameters(NodeHealth())
    assert (status.level, status.message) == (DiagnosticStatus.OK,
                                              'every configured value is in use')
    reason = "the configured value is refused (sideways); the default 'all' is in use"
    health = NodeHealth(parameter_errors={'localize_mode': reason})
    status = builder.parameters(health)
    assert status.level == DiagnosticStatus.ERROR
    assert status.message.startswith('1 configured value refused at start-up, the defaults '
                                     'are in use: localize_mode: ')
    assert values_of(status) == {'localize_mode': reason}


def test_long_texts_are_cut(builder):
    health = NodeHealth(load_error='x' * 5000)
    status = builder.network(None, health, 'y' * 5000)
    assert len(status.message) == MAX_TEXT_CHARS and status.message.endswith('...')
    assert max(len(pair.value) for pair in status.values) == MAX_TEXT_CHARS
