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
Review of the solver process and the diagnostics: what a child can send, bad arguments.

The fake children below stand in for ``solver_worker._worker_main``; a ``spawn`` child
imports this module to find them (pytest puts ``test/`` on the path it passes on).
"""

import math
import multiprocessing
import os
import subprocess
import sys
import time

import pytest
from sensor_placement_ros import solver_worker
from sensor_placement_ros.conversions import PlacementDefaults
from sensor_placement_ros.core.errors import InvalidRequestError, SensorPlacementError, \
    SolverError
from sensor_placement_ros.core.instance import make_instance
from sensor_placement_ros.core.placement import solve
from sensor_placement_ros.ros_arguments import domain_problem
from sensor_placement_ros.solver_worker import ComputeJob, RemoteError, SolverWorker

SQUARE = [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]]

#: A pickle of the class ``nomodule.Foo``, which no process can import.
UNIMPORTABLE = b'\x80\x04\x95\x14\x00\x00\x00\x00\x00\x00\x00\x8c\x08nomodule\x94\x8c\x03Foo' \
    b'\x94\x93\x94.'

#: What a fake child sends: in place of its ready message, or after a good one, as its
#: answer to the first job.
BAD_MESSAGES = {
    'an int': ('answer', 42),
    'a triple': ('answer', ('ok', 1, 2)),
    'an unknown kind': ('answer', ('bogus', None)),
    'a malformed error': ('answer', ('error', 'x')),
    'an answer of the wrong type': ('answer', ('ok', 'a placement')),
    'a second ready message': ('answer', ('ready', {})),
    'bytes that are no pickle': ('answer', b'\x80\x04garbage'),
    'a pickle of a class nobody has': ('answer', UNIMPORTABLE),
    'an int for its ready message': ('ready', 7),
    'a string for its ready message': ('ready', 'hello'),
}


def _send(connection, message) -> None:
    if isinstance(message, bytes):
        connection.send_bytes(message)      # raw, as if written past the pickler
    else:
        connection.send(message)


def _garbage_child(connection, warm_up=True, heartbeat_s=5.0) -> None:
    """Child main: send the BAD_MESSAGES entry named by the environment, then wait."""
    when, message = BAD_MESSAGES[os.environ['REVIEW_BAD_MESSAGE']]
    if when == 'ready':
        _send(connection, message)
    else:
        connection.send(('ready', {}))
        connection.recv()
        _send(connection, message)
    time.sleep(60.0)


def small_instance():
    """Return an obstacle-free gdop instance the constant-factor algorithm solves at once."""
    return make_instance(SQUARE, (), target_spacing_m=2.0, candidate_spacing_m=2.0,
                         model='gdop', max_uncertainty=50.0)


@pytest.mark.parametrize('what', sorted(BAD_MESSAGES))
def test_a_child_that_sends_garbage_is_a_solver_error_and_is_replaced(monkeypatch, what):
    # They had escaped as TypeError, ValueError or UnpicklingError, most of them with the
    # child left running with the rest of its job; a bad ready message was 'the solver
    # process died (exit code unknown)' of a child still alive.
    monkeypatch.setenv('REVIEW_BAD_MESSAGE', what)
    monkeypatch.setattr(solver_worker, '_worker_main', _garbage_child)
    worker = SolverWorker(grace_s=5.0)
    try:
        worker.start()
        pid = worker.pid
        with pytest.raises(SolverError, match='the solver process sent .*; it was stopped '
                                              'and a new one started'):
            worker.solve(small_instance(), 'constant_factor', 'auto', 1.0)
        with pytest.raises(ProcessLookupError):
            os.kill(pid, 0)                 # stopped and reaped, not left running
        assert worker.pid is not None and worker.pid != pid
    finally:
        worker.stop()


@pytest.fixture(scope='module')
def worker():
    """Yield one real worker for the module."""
    solver = SolverWorker()
    solver.start()
    yield solver
    solver.stop()


@pytest.mark.parametrize('limit', [math.nan, -1.0, 0.0, math.inf, 10 ** 400, None, 'abc', True],
                         ids=['nan', '-1', '0', 'inf', '10**400', 'None', 'abc', 'True'])
def test_a_bad_time_limit_is_the_cores_invalid_request_and_keeps_the_child(worker, limit):
    # NaN had been 'ValueError: cannot convert float NaN to integer' (from the pipe's poll)
    # with the child killed, 10 ** 400 an OverflowError, None a TypeError, 'abc' a
    # ValueError, and True a solve of 1 s; the core refuses each of them (-1, 0 and inf
    # were refused by the child already).
    instance = small_instance()
    with pytest.raises(InvalidRequestError) as direct:
        solve(instance, 'constant_factor', time_limit_s=limit)
    worker.solve(instance, 'constant_factor', 'auto', 30.0)
    pid = worker.pid
    job = ComputeJob(defaults=PlacementDefaults(), algorithm='constant_factor', solver='auto',
                     time_limit_s=limit, frame_id='map', bearing_stddev_rad=0.02,
                     instance=instance)
    for run in (lambda: worker.solve(instance, 'constant_factor', 'auto', limit),
                lambda: worker.compute(job)):
        with pytest.raises(SensorPlacementError) as raised:
            run()
        assert (raised.value.code, str(raised.value)) == ('invalid_request', str(direct.value))
    assert worker.pid == pid


def _rebuild_in_the_parent_only():
    if multiprocessing.parent_process() is not None:
        raise RuntimeError('this object cannot be rebuilt in a child')
    return _ParentOnly()


class _ParentOnly:
    """An object that pickles, but that only the parent can unpickle."""

    def __reduce__(self):
        return _rebuild_in_the_parent_only, ()


def compute_job(**fields):
    """Return a constant-factor ComputeJob of the small instance."""
    values = {'defaults': PlacementDefaults(), 'algorithm': 'constant_factor',
              'solver': 'auto', 'time_limit_s': 30.0, 'frame_id': 'map',
              'bearing_stddev_rad': 0.02, 'instance': small_instance()}
    values.update(fields)
    return ComputeJob(**values)


def test_a_job_that_cannot_be_sent_or_read_is_refused_and_keeps_the_child(worker):
    # One that could not be pickled was a raw AttributeError, and it stopped the (idle,
    # healthy) child; one the child could not unpickle (a class it cannot import) killed the
    # child with a traceback: 'the solver process died (exit code 1)'.
    assert worker.compute(compute_job()).deployment.num_sensors >= 2
    pid = worker.pid
    with pytest.raises(InvalidRequestError, match='the job cannot be sent to the solver '
                                                  'process: AttributeError: Can.t pickle'):
        worker.compute(compute_job(defaults=lambda: None))
    assert worker.pid == pid
    with pytest.raises(RemoteError) as raised:
        worker.compute(compute_job(defaults=_ParentOnly()))
    assert raised.value.code == 'invalid_request'
    assert str(raised.value) == 'the solver process cannot read the job: RuntimeError: this ' \
                                'object cannot be rebuilt in a child'
    assert worker.pid == pid
    assert worker.compute(compute_job()).deployment.num_sensors >= 2


@pytest.mark.parametrize('text, problem', [
    ('010', ' without leading zeros (rcl reads 010 as octal: domain 8)'),
    ('08', ' without leading zeros (rcl reads 010 as octal: domain 8)'),
    ('0 ', ''),
    ('0\t', ''),
    ('\u20037', ''),
])
def test_a_domain_id_rcl_reads_otherwise_or_refuses_is_a_usage_error(text, problem):
    # rcl reads ROS_DOMAIN_ID with strtoul in base 0: '010' put the node in domain 8 without
    # a word, '08' and '0 ' passed this check and then failed rclpy.init (after a 0 nothing
    # may follow; white space other than C's is no white space to strtoul).
    assert domain_problem({'ROS_DOMAIN_ID': text}) == \
        f'environment variable ROS_DOMAIN_ID {text!r}: must be an integer from 0 to 232{problem}'


@pytest.mark.parametrize('text', ['', '0', ' 0', '7', ' 7 ', '7\n', '232'])
def test_a_domain_id_rcl_reads_as_written_passes(text):
    assert domain_problem({'ROS_DOMAIN_ID': text}) is None


ORPHAN = """
import os, sys, time
from sensor_placement_ros import solver_worker
parent = os.getpid()
if os.fork():
    os._exit(0)                     # the parent dies before its child's prctl
while os.getppid() == parent:
    time.sleep(0.01)
try:
    solver_worker._die_with_parent(parent)
except TypeError:                   # (before the fix it took no parent pid)
    solver_worker._die_with_parent()
open(sys.argv[1], 'w').write('ran on as an orphan')
"""


def test_an_orphan_exits_once_it_asks_for_the_death_signal(tmp_path):
    # A parent killed during the child's imports (about a second) sent no signal: the orphan
    # ran its warm-up (another second or more) and ended only when its ready message found
    # the pipe closed.
    mark = tmp_path / 'orphan'
    subprocess.run([sys.executable, '-c', ORPHAN, str(mark)], check=True, timeout=60.0)
    deadline = time.monotonic() + 2.0   # (a survivor writes its mark within milliseconds)
    while not mark.exists() and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not mark.exists()
