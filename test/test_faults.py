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
Faults test_node.py does not cover: SIGKILL during a solve, crashes mid-write, bad checksums.

test_node.py already covers SIGKILL after a deploy, a truncated main file with a good
``.bak``, both copies broken, and an unwritable ``deployment_file``.  Here:

* the node SIGKILLed while a ``deploy: true`` solve runs: its solver process dies with it,
  the file is byte-for-byte the previous network, and the restarted node serves that one;
* every state a SIGKILL during :meth:`Deployment.save` can leave on disk (a half-written
  temporary file next to the old main file; the new main file with the old ``.bak``; a
  half-written temporary ``.bak``), plus a torn main file (a non-atomic writer or a disk
  fault) next to a good ``.bak``: the node serves the last good copy, with a clear log line
  when it had to fall back;
* a deployment file that is valid JSON but fails its checksum: a log line naming the
  checksum, then the ``.bak`` copy, or no network when there is none;
* many threads querying one Deployment at once (what the node's executor threads do): the
  process survives and each query gets the answer one thread alone gets (GEOS prepared
  geometries are not thread-safe, the queries share a segment buffer; a lock serialises them).

The files are written by the core (:meth:`Deployment.save`) in the test process.
"""

import json
import os
import subprocess
import sys
import time

from fuzz_requests import compute_request, positions_of, TINY, TINY_L
from node_client import NodeClient, placement_node, sensor_positions
import numpy as np
import pytest
from sensor_placement_interfaces.msg import SensorArray
from sensor_placement_interfaces.srv import ComputePlacement, GetAssignment, Localize
from sensor_placement_ros.core.deployment import Deployment, load_deployment
from sensor_placement_ros.core.instance import make_instance
from sensor_placement_ros.core.placement import solve

pytestmark = pytest.mark.ros_graph

#: A 24 m x 16 m hall with two walls: its exact solve takes seconds (as in test_node.py).
LONG = {'boundary': [[0.0, 0.0], [24.0, 0.0], [24.0, 16.0], [0.0, 16.0]],
        'obstacles': [[[6.0, 5.0], [7.0, 5.0], [7.0, 11.0], [6.0, 11.0]],
                      [[16.0, 5.0], [17.0, 5.0], [17.0, 11.0], [16.0, 11.0]]],
        'target_spacing': 0.5, 'candidate_spacing': 1.0, 'model': 'gdop',
        'max_uncertainty': 40.0}


def core_deployment(data):
    """Return the Deployment of an instance mapping, placed by the core's greedy."""
    instance = make_instance(data['boundary'], data['obstacles'],
                             target_spacing_m=data['target_spacing'],
                             candidate_spacing_m=data['candidate_spacing'],
                             model=data['model'], max_uncertainty=data['max_uncertainty'])
    result = solve(instance, 'greedy', time_limit_s=10.0)
    return Deployment.from_placement(instance, result.sensors, result.max_uncertainty,
                                     bearing_stddev_rad=0.01, algorithm=result.algorithm,
                                     status=result.status, lower_bound=result.lower_bound)


@pytest.fixture(scope='module')
def networks(tmp_path_factory):
    """Return two different deployments (old, new) and their file bytes."""
    directory = tmp_path_factory.mktemp('networks')
    old, new = core_deployment(TINY), core_deployment(TINY_L)
    assert positions_of(old) != positions_of(new)
    old.save(directory / 'old.json')
    new.save(directory / 'new.json')
    return (old, (directory / 'old.json').read_bytes(),
            new, (directory / 'new.json').read_bytes())


def children_of(pid, attempts=20):
    """
    Return the pids of the direct children of ``pid`` (Linux /proc).

    Each thread lists the children it forked; a thread that ends between the listing of the
    threads and the read of its file takes the file with it (its children pass to another
    thread), so such a scan is repeated.

    """
    for _ in range(attempts):
        children = []
        try:
            for task in os.listdir(f'/proc/{pid}/task'):
                with open(f'/proc/{pid}/task/{task}/children', encoding='ascii') as stream:
                    children += [int(c) for c in stream.read().split()]
        except (FileNotFoundError, ProcessLookupError):
            continue
        return children
    raise RuntimeError(f'could not list the children of process {pid} in {attempts} scans')


def alive(pid):
    """Return True while ``pid`` exists and is not a zombie."""
    try:
        with open(f'/proc/{pid}/stat', encoding='ascii') as stream:
            return stream.read().rsplit(')', 1)[1].split()[0] != 'Z'
    except (FileNotFoundError, ProcessLookupError):
        return False


def served_network(namespace, timeout_s=15.0):
    """Return the latched network of the node in ``namespace`` and one get_assignment."""
    helper = NodeClient(f'faults_{namespace}', namespace=namespace)
    try:
        latched = helper.first_message(SensorArray, 'deployed_sensors', timeout_s=timeout_s)
        request = GetAssignment.Request()
        # A planning target of TINY and TINY_L, so covered by any placement the node makes
        # (a free point such as (1, 1) may hold a camera, where no pair is valid), and no
        # candidate.
        request.position.x, request.position.y = 0.5, 0.5
        answer = helper.call(GetAssignment, 'get_assignment', request)
    finally:
        helper.close()
    return sensor_positions(latched), answer


def test_sigkill_during_a_deploying_solve_keeps_the_previous_network(tmp_path):
    path = str(tmp_path / 'deployment.json')
    with placement_node(path, namespace='/killsolve') as first:
        helper = NodeClient('killsolve_client', namespace='killsolve')
        try:
            deployed = helper.call(ComputePlacement, 'compute_placement',
                                   compute_request(TINY, deploy=True), timeout_s=60.0)
            assert deployed.success, deployed.message
            before = open(path, 'rb').read()
            solvers = children_of(first.popen.pid)
            assert solvers, 'the node has no solver process'
            _, done = helper.call_async(
                ComputePlacement, 'compute_placement',
                compute_request(LONG, algorithm='exact', time_limit=20.0, deploy=True))
            first.wait_for_line('deploy=True', timeout_s=10.0)
            time.sleep(1.0)                       # inside the solve
            assert not done.is_set(), 'the solve finished before the kill'
            first.popen.kill()                    # SIGKILL: no clean-up at all
            first.popen.wait(10.0)
        finally:
            helper.close()
        # The solver process dies with the node (PR_SET_PDEATHSIG): no orphaned solve.
        deadline = time.monotonic() + 10.0
        while any(alive(pid) for pid in solvers) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert not any(alive(pid) for pid in solvers), 'the solver outlived the node'
    assert open(path, 'rb').read() == before
    assert open(path + '.bak', 'rb').read() == before
    assert not [name for name in os.listdir(tmp_path) if name.endswith('.tmp')]
    with placement_node(path, namespace='/killsolve') as second:
        assert 'deployed network loaded from' in second.output
        assert 'damaged' not in second.output
        network, answer = served_network('killsolve')
        assert network == sensor_positions(deployed.placement)
        assert answer.success, answer.message
        assert second.interrupt() == 0


def _torn(data):
    """Return the first half of a file's bytes: what a crash mid-write leaves."""
    return data[:len(data) // 2]


# name, main file, .bak, temporary files (name -> bytes), which network is served, log line
CRASH_STATES = [
    ('crash while writing the temporary main file', 'old', 'old',
     {'.deployment.json.k3j9x_1.tmp': 'new/torn'}, 'old', None),
    ('crash after the rename, before the backup', 'new', 'old', {}, 'new', None),
    ('crash while writing the temporary backup', 'new', 'old',
     {'.deployment.json.bak.q8w2e_0.tmp': 'new/torn'}, 'new', None),
    ('torn main file next to a good backup', 'new/torn', 'old',
     {'.deployment.json.a1b2c3.tmp': 'new/torn'}, 'old', 'not valid JSON'),
]


@pytest.mark.parametrize('label,main,backup,temporaries,served,log', CRASH_STATES,
                         ids=[state[0] for state in CRASH_STATES])
def test_a_crash_mid_write_leaves_a_servable_last_good_copy(tmp_path, networks, label, main,
                                                            backup, temporaries, served,
                                                            log):
    old, old_bytes, new, new_bytes = networks
    contents = {'old': old_bytes, 'new': new_bytes, 'new/torn': _torn(new_bytes)}
    path = tmp_path / 'deployment.json'
    path.write_bytes(contents[main])
    (tmp_path / 'deployment.json.bak').write_bytes(contents[backup])
    for name, content in temporaries.items():
        (tmp_path / name).write_bytes(contents[content])
    namespace = f'crash{CRASH_STATES.index(next(s for s in CRASH_STATES if s[0] == label))}'
    with placement_node(str(path), namespace='/' + namespace) as process:
        if log is None:
            assert 'damaged' not in process.output and 'unusable' not in process.output
            assert f'deployed network loaded from {path}:' in process.output
        else:
            line = process.wait_for_line('deployment file damaged', timeout_s=5.0)
            assert log in line and 'using the last good copy' in line
            assert f'deployed network loaded from {path}.bak' in process.output
        network, answer = served_network(namespace)
        expected = positions_of(old if served == 'old' else new)
        assert network == expected
        assert answer.success, answer.message
        # The next deploy writes both copies whole again, leftovers or not.
        helper = NodeClient(f'{namespace}_deploy', namespace=namespace)
        try:
            response = helper.call(ComputePlacement, 'compute_placement',
                                   compute_request(TINY, deploy=True), timeout_s=60.0)
        finally:
            helper.close()
        assert response.success, response.message
        for copy in (path, tmp_path / 'deployment.json.bak'):
            assert positions_of(load_deployment(copy, fallback=False)) == \
                sensor_positions(response.placement)
        assert 'Traceback' not in process.output
        assert process.interrupt() == 0


def _edited(data):
    """Return a file whose JSON is valid but whose first sensor moved 1 m (checksum kept)."""
    document = json.loads(data)
    document['deployment']['sensors'][0]['x'] += 1.0
    return json.dumps(document).encode('utf-8')


@pytest.mark.parametrize('with_backup', [True, False], ids=['with backup', 'no backup'])
def test_a_wrong_checksum_is_reported_and_never_served(tmp_path, networks, with_backup):
    old, old_bytes, new, new_bytes = networks
    path = tmp_path / 'deployment.json'
    path.write_bytes(_edited(new_bytes))
    if with_backup:
        (tmp_path / 'deployment.json.bak').write_bytes(old_bytes)
    namespace = 'checksum_bak' if with_backup else 'checksum_none'
    with placement_node(str(path), namespace='/' + namespace) as process:
        if with_backup:
            line = process.wait_for_line('deployment file damaged', timeout_s=5.0)
            assert 'fails its checksum' in line and 'using the last good copy' in line
            network, answer = served_network(namespace)
            assert network == positions_of(old)
            assert answer.success, answer.message
        else:
            line = process.wait_for_line('deployment file unusable', timeout_s=5.0)
            assert 'fails its checksum' in line and 'starting with no deployed network' in line
            helper = NodeClient(f'{namespace}_client', namespace=namespace)
            try:
                request = Localize.Request(sensor_ids=['cam_00', 'cam_01'],
                                           bearings=[0.0, 1.0])
                response = helper.call(Localize, 'localize', request)
                assert response.result == Localize.Response.RESULT_NO_DEPLOYMENT
                assert helper.no_message(SensorArray, 'deployed_sensors', wait_s=1.0)
            finally:
                helper.close()
        # The edited file is left as it was, for the operator to inspect.
        assert path.read_bytes() == _edited(new_bytes)
        assert 'Traceback' not in process.output
        assert process.interrupt() == 0


def test_the_edited_file_really_is_valid_json_with_a_stale_checksum(networks):
    # Guards the fixture above: the edit keeps the JSON and the recorded digest.
    _, _, _, new_bytes = networks
    edited = json.loads(_edited(new_bytes))
    assert edited['sha256'] == json.loads(new_bytes)['sha256']
    assert np.isclose(edited['deployment']['sensors'][0]['x'],
                      json.loads(new_bytes)['deployment']['sensors'][0]['x'] + 1.0)


_CONCURRENT_QUERIES = """
import json, math, sys, threading, time
sys.path.insert(0, sys.argv[1])
from fuzz_requests import positions_of, TINY_L
from sensor_placement_ros.core.errors import SensorPlacementError
from test_faults import core_deployment
deployment = core_deployment(TINY_L)
positions = positions_of(deployment)
QUERIES, THREADS, DURATION_S = 100, 4, float(sys.argv[2])
def query(phase, tick):
    angle = phase + 0.05 * tick
    x, y = 2.0 + 1.5 * math.cos(angle), 6.0 + 1.5 * math.sin(angle)
    try:
        ids, value = deployment.assign([x, y])
        fix = deployment.localize(ids, [math.atan2(y - positions[i][1], x - positions[i][0])
                                        for i in ids])
    except SensorPlacementError as error:
        return type(error).__name__, str(error)
    return ids, value, fix.fix.position.tolist(), fix.fix.covariance.tolist()
# The answers of one thread alone; then all threads at once send the same queries, round
# after round for DURATION_S (at least one round), and compare.
expected = {(k, t): query(k, t) for k in range(THREADS) for t in range(QUERIES)}
failures, wrong, rounds = [], [], []
start = threading.Barrier(THREADS)
def work(phase):
    start.wait()
    stop = time.monotonic() + DURATION_S
    count = 0
    while not count or time.monotonic() < stop:
        for tick in range(QUERIES):
            try:
                answer = query(phase, tick)
            except BaseException as error:     # an untyped error: reported, not swallowed
                failures.append(f'{phase}/{tick}: {type(error).__name__}: {error}')
                continue
            if answer != expected[(phase, tick)]:
                wrong.append([phase, tick, expected[(phase, tick)], answer])
        count += 1
    rounds.append(count)
threads = [threading.Thread(target=work, args=(k,)) for k in range(THREADS)]
for thread in threads:
    thread.start()
for thread in threads:
    thread.join()
print(json.dumps({'failures': failures[:5], 'wrong': len(wrong), 'examples': wrong[:3],
                  'rounds': rounds, 'queries': len(expected),
                  'served': sum(isinstance(answer[0], list) for answer in expected.values())}))
"""


def test_concurrent_queries_on_one_deployment_answer_as_one_thread_does():
    # The node's executor threads query one Deployment at once; GEOS prepared geometries
    # are not thread-safe, and this crashed with SIGSEGV before the deployment's lock (the
    # queries also share the deployment's segment buffer).  Four threads send, for 4 s, the
    # queries one thread answered alone, and must get the same answers: a fix or the same
    # typed error, never another exception.  In a child process, so that a crash is a
    # failure and not the end of the test run.
    completed = subprocess.run(
        [sys.executable, '-c', _CONCURRENT_QUERIES, os.path.dirname(__file__), '4'],
        capture_output=True, text=True, timeout=300)
    assert completed.returncode == 0, (completed.returncode, completed.stderr[-2000:])
    report = json.loads(completed.stdout.strip().splitlines()[-1])
    assert report['failures'] == [] and report['wrong'] == 0, report
    assert len(report['rounds']) == 4 and min(report['rounds']) >= 1, report
    # Nearly every query is a fix (the rest typed errors), so the geometry really ran.
    assert report['queries'] == 400 and report['served'] >= 360, report
