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

"""The solver child process: results, core errors with their codes, death and overrun."""

import os
import signal
import threading
import time

import numpy as np
import pytest

from rclpy.serialization import deserialize_message, serialize_message
from sensor_placement_interfaces.msg import SensorArray
from sensor_placement_ros import solver_worker
from sensor_placement_ros.conversions import (deployment_to_markers,
                                              deployment_to_sensor_array,
                                              instance_dict_to_request, message_to_yaml,
                                              PlacementDefaults, request_data,
                                              request_to_instance)
from sensor_placement_ros.core.deployment import Deployment, load_deployment
from sensor_placement_ros.core.errors import CanceledError, SolverError
from sensor_placement_ros.core.instance import make_instance, SizeLimits
from sensor_placement_ros.core.placement import solve
from sensor_placement_ros.core.placement.exact import available_solvers
from sensor_placement_ros.solver_worker import (ComputeJob, PROGRESS_MIN_INTERVAL_S,
                                                RemoteError, SolverWorker)
import shapely
from visualization_msgs.msg import MarkerArray

SQUARE = [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]]


@pytest.fixture(scope='module')
def worker():
    """Yield one worker for the module (its start-up imports take a second)."""
    solver = SolverWorker(grace_s=0.0)
    solver.start()
    yield solver
    solver.stop()


def small_instance():
    """Return an obstacle-free gdop instance the constant-factor algorithm solves at once."""
    return make_instance(SQUARE, (), target_spacing_m=2.0, candidate_spacing_m=2.0,
                         model='gdop', max_uncertainty=50.0)


def big_instance():
    """Return an instance of 250,000 targets (seconds of work in the child)."""
    return make_instance(SQUARE, (), target_spacing_m=0.02, candidate_spacing_m=2.0,
                         model='gdop', max_uncertainty=50.0,
                         limits=SizeLimits(max_targets=1_000_000, max_pairs=10 ** 10))


def test_a_result_comes_back_intact(worker):
    instance = small_instance()
    result = worker.solve(instance, 'constant_factor', 'auto', 30.0)
    local = solve(instance, 'constant_factor')
    assert result.algorithm == local.algorithm == 'constant_factor'
    np.testing.assert_array_equal(result.sensors, local.sensors)
    assert result.lower_bound == local.lower_bound >= 1
    assert result.check.max_uncertainty == local.check.max_uncertainty
    assert result.details['uncertainty_factor'] == local.details['uncertainty_factor']


def test_the_child_warms_every_installed_back_end_before_it_is_ready(worker):
    worker.solve(small_instance(), 'constant_factor', 'auto', 30.0)
    report = worker.warm_up_report
    assert report is not None
    assert sorted(report) == sorted(available_solvers() + ['exact'])
    for name, seconds in report.items():
        assert isinstance(seconds, float) and seconds >= 0.0, (name, seconds)


def test_core_errors_keep_their_code(worker):
    with pytest.raises(RemoteError) as raised:
        worker.solve(small_instance(), 'no_such_algorithm', 'auto', 30.0)
    assert raised.value.code == 'invalid_request'
    assert raised.value.kind == 'InvalidRequestError'
    assert 'no_such_algorithm' in str(raised.value)
    # The worker is still the same process afterwards.
    pid = worker.pid
    worker.solve(small_instance(), 'constant_factor', 'auto', 30.0)
    assert worker.pid == pid


ROOM_DATA = {'boundary': SQUARE, 'obstacles': [[[4.0, 4.0], [6.0, 4.0], [6.0, 6.0], [4.0, 6.0]]],
             'target_spacing': 1.0, 'candidate_spacing': 2.0, 'model': 'gdop',
             'max_uncertainty': 60.0}


def room_job(defaults=PlacementDefaults(), algorithm='greedy', **fields):
    """Return the ComputeJob of the room with a pillar, as the node sends it."""
    request = instance_dict_to_request(dict(ROOM_DATA, **fields.pop('data', {})))
    return ComputeJob(defaults=defaults, algorithm=algorithm, solver='auto',
                      time_limit_s=30.0, frame_id='floor', bearing_stddev_rad=0.02,
                      request=request_data(request, defaults), **fields), request


def test_a_compute_job_returns_the_deployment_its_messages_and_file(worker, tmp_path):
    job, request = room_job(messages=True)
    reports = []
    before = time.time()
    outcome = worker.compute(job, reports.append)
    after = time.time()
    # The same as building everything here, in this process.
    instance = request_to_instance(request, job.defaults)
    local = solve(instance, 'greedy')          # deterministic
    np.testing.assert_array_equal(outcome.result.sensors, local.sensors)
    # The sizes first, then progress lines (which keep the watchdog waiting).
    assert reports[0] == {'num_targets': instance.num_targets,
                          'num_candidates': instance.num_candidates, 'model': 'gdop'}
    assert [list(report) for report in reports[1:]] == [['message']] * (len(reports) - 1)
    assert reports[-1]['message'] == f'{len(local.sensors)} sensors placed; building the ' \
        'deployment'
    assert (outcome.num_targets, outcome.num_candidates) == \
        (instance.num_targets, instance.num_candidates)
    deployment = outcome.deployment
    expected = Deployment.from_placement(
        instance, local.sensors, local.max_uncertainty, bearing_stddev_rad=0.02,
        frame_id='floor', stamp_s=deployment.stamp_s, algorithm=local.algorithm,
        status=local.status, lower_bound=local.lower_bound)
    assert deployment.to_dict() == expected.to_dict()      # (== fails on NaN headings)
    assert before <= deployment.stamp_s <= after
    assert shapely.is_prepared(deployment.workspace.free_space)
    assert deployment.assign([2.5, 7.5]) == expected.assign([2.5, 7.5])
    # The messages this process would build, after the same trip through CDR, field by
    # field (as YAML: their NaN headings defeat ==, CDR padding bytes are not defined).

    def as_sent(message):
        return message_to_yaml(deserialize_message(serialize_message(message), type(message)))

    sensors = deserialize_message(outcome.sensors_message, SensorArray)
    assert message_to_yaml(sensors) == as_sent(deployment_to_sensor_array(expected))
    markers = deserialize_message(outcome.markers_message, MarkerArray)
    assert {(m.header.stamp.sec, m.header.stamp.nanosec) for m in markers.markers} == {(0, 0)}
    assert len(markers.markers) == 3 + 1 + deployment.num_sensors + 1
    assert message_to_yaml(markers) == as_sent(deployment_to_markers(expected))
    path = tmp_path / 'deployment.json'
    path.write_bytes(outcome.file_bytes)
    assert outcome.file_error == ''
    assert load_deployment(path).to_dict() == deployment.to_dict()


def test_a_compute_job_without_messages_or_markers(worker):
    outcome = worker.compute(room_job()[0])
    assert outcome.sensors_message is outcome.markers_message is outcome.file_bytes is None
    outcome = worker.compute(room_job(messages=True, markers=False)[0])
    assert outcome.markers_message is None
    assert deserialize_message(outcome.sensors_message, SensorArray).sensors
    assert outcome.file_bytes and outcome.deployment._uncertainty_map is not None


def test_compute_job_errors_keep_their_code_and_the_worker(worker):
    pid = worker.pid
    with pytest.raises(RemoteError) as raised:
        worker.compute(room_job(data={'model': 'sonar'})[0])
    assert raised.value.code == 'invalid_request' and 'sonar' in str(raised.value)
    small = PlacementDefaults(limits=SizeLimits(max_targets=10))
    with pytest.raises(RemoteError) as raised:
        worker.compute(room_job(defaults=small)[0])
    assert raised.value.code == 'too_large'
    assert str(raised.value) == '100 targets exceed the limit of 10'
    with pytest.raises(RemoteError) as raised:
        worker.compute(room_job(data={'max_uncertainty': 0.01})[0])
    assert raised.value.code == 'infeasible'
    assert worker.pid == pid


def test_a_killed_child_is_reported_and_replaced(worker):
    big = big_instance()
    pid = worker.pid
    assert pid is not None
    killer = threading.Timer(0.3, lambda: os.kill(pid, signal.SIGKILL))
    killer.start()
    started = time.monotonic()
    # The answer says how it died (it had said 'exit code None': read before the reaping).
    with pytest.raises(SolverError,
                       match='died \\(killed by SIGKILL: out of memory, or a kill -9\\)'):
        worker.solve(big, 'constant_factor', 'auto', 60.0)
    assert time.monotonic() - started < 10.0
    killer.join()
    result = worker.solve(small_instance(), 'constant_factor', 'auto', 30.0)
    assert worker.pid != pid and result.num_sensors >= 2


def test_a_child_that_dies_before_it_is_ready_is_replaced_without_the_warm_up():
    """A child lost in its start-up (imports, warm-up) must not take every later child down."""
    big = big_instance()
    solver = SolverWorker(grace_s=0.0)
    try:
        solver.start()
        pid = solver.pid
        # Its imports and warm-up take well over a second; 0.2 s in, it is not ready yet.
        killer = threading.Timer(0.2, lambda: os.kill(pid, signal.SIGKILL))
        killer.start()
        with pytest.raises(SolverError, match='died'):
            solver.solve(big, 'constant_factor', 'auto', 60.0)
        killer.join()
        result = solver.solve(small_instance(), 'constant_factor', 'auto', 30.0)
        assert solver.pid != pid and result.num_sensors >= 2
        assert solver.warm_up_report == {}
    finally:
        solver.stop()


def test_an_overrunning_solve_is_stopped(worker):
    big = big_instance()
    assert big.num_targets > 200_000
    worker.solve(small_instance(), 'constant_factor', 'auto', 30.0)   # warm
    pid = worker.pid
    started = time.monotonic()
    with pytest.raises(SolverError, match='no answer and no sign of life for'):
        worker.solve(big, 'constant_factor', 'auto', 0.05)
    assert time.monotonic() - started < 5.0
    assert worker.pid is None or worker.pid != pid
    assert np.isfinite(worker.solve(small_instance(), 'constant_factor', 'auto',
                                    30.0).lower_bound)


def test_a_child_that_beats_is_not_stopped_however_long_its_silent_steps():
    # The 250,000-target solve reports no progress for about 0.6 s: longer than the silence
    # the watchdog allows here (2 x 0.05 + 0.1 s), so it was stopped as hung; the child's
    # heartbeat thread (every 0.02 s here, 5 s in the node) now says it is working.
    big = big_instance()
    beating = SolverWorker(grace_s=0.1, heartbeat_s=0.02)
    silent = SolverWorker(grace_s=0.1, heartbeat_s=3600.0)
    try:
        for solver in (beating, silent):
            solver.solve(small_instance(), 'constant_factor', 'auto', 30.0)   # warm
        started = time.monotonic()
        assert beating.solve(big, 'constant_factor', 'auto', 0.05).num_sensors >= 2
        elapsed = time.monotonic() - started
        assert elapsed > 0.3, 'the solve was too quick to outlast the silence it is allowed'
        with pytest.raises(SolverError, match='no answer and no sign of life'):
            silent.solve(big, 'constant_factor', 'auto', 0.05)
    finally:
        beating.stop()
        silent.stop()


def test_a_job_past_the_hard_limit_is_stopped_with_its_own_message(monkeypatch):
    # A child that beats is never silent; past 2 x limit + JOB_HARD_LIMIT_EXTRA_S it is stopped
    # all the same, and the answer says so.  The message had been dead code: it tested
    # 'ready' after the stop had cleared it, and said 'no sign of life' of a beating child.
    monkeypatch.setattr(solver_worker, 'JOB_HARD_LIMIT_EXTRA_S', 0.0)
    beating = SolverWorker(grace_s=100.0, heartbeat_s=0.02)
    try:
        beating.solve(small_instance(), 'constant_factor', 'auto', 30.0)   # warm
        started = time.monotonic()
        with pytest.raises(SolverError, match='gave no answer within .* at most 2 x the limit'):
            beating.solve(big_instance(), 'constant_factor', 'auto', 0.05)
        assert time.monotonic() - started < 5.0
        assert beating.solve(small_instance(), 'constant_factor', 'auto', 30.0).num_sensors >= 2
    finally:
        beating.stop()


def test_a_child_not_ready_in_time_is_reported_as_such_and_replaced():
    # It had been reported as a solve silent for 2 x the time limit + grace (here 60 s).
    solver = SolverWorker(grace_s=0.0)
    try:
        with pytest.raises(SolverError, match='not ready within 0.05 s'):
            solver.solve(small_instance(), 'constant_factor', 'auto', 30.0,
                         startup_timeout_s=0.05)
        # The replacement skips the warm-up: one that slow would time out every restart.
        assert solver.solve(small_instance(), 'constant_factor', 'auto',
                            30.0).num_sensors >= 2
        assert solver.warm_up_report == {}
    finally:
        solver.stop()


def test_a_job_stops_once_it_should_and_the_next_one_runs(worker):
    from benchmarks.instances import make_benchmark_instance
    from sensor_placement_ros.core.instance import instance_to_dict
    # An exact solve of tens of seconds, stopped after one second.
    hard = instance_dict_to_request(instance_to_dict(
        make_benchmark_instance(500, 300, seed=1, sampling='grid')))
    defaults = PlacementDefaults()
    job = ComputeJob(defaults=defaults, algorithm='exact', solver='auto', time_limit_s=120.0,
                     frame_id='floor', bearing_stddev_rad=0.02,
                     request=request_data(hard, defaults))
    worker.solve(small_instance(), 'constant_factor', 'auto', 30.0)   # warm
    pid = worker.pid
    reports = []
    started = time.monotonic()
    with pytest.raises(CanceledError, match='canceled'):
        worker.compute(job, reports.append,
                       should_stop=lambda: time.monotonic() - started > 1.0)
    assert time.monotonic() - started < 3.0
    assert worker.pid is not None and worker.pid != pid  # replaced at once
    # The solver's progress lines came through before the stop, at most 1 / 0.2 s.
    assert reports[0] == {'num_targets': 500, 'num_candidates': 300, 'model': 'constrained'}
    lines = [report['message'] for report in reports[1:]]
    assert lines and all(isinstance(line, str) for line in lines)
    assert len(lines) <= 1.0 / PROGRESS_MIN_INTERVAL_S + 2
    outcome = worker.compute(room_job()[0])
    assert outcome.deployment.num_sensors >= 2


def test_a_child_started_from_a_thread_that_ends_lives_on(worker):
    """
    PR_SET_PDEATHSIG fires when the thread that started the child ends, not the process.

    The node starts a replacement from a computation's own thread (after a cancel, a crash or
    an overrun); such a child had been SIGKILLed when that thread finished.
    """
    worker.stop()
    # The thread lives until the child is ready (it has set the death signal by then).
    starter = threading.Thread(
        target=lambda: worker.solve(small_instance(), 'constant_factor', 'auto', 30.0))
    starter.start()
    starter.join()
    pid = worker.pid
    assert pid is not None
    time.sleep(1.0)
    assert worker.pid == pid
    result = worker.solve(small_instance(), 'constant_factor', 'auto', 30.0)
    assert result.num_sensors >= 2 and worker.pid == pid


@pytest.mark.parametrize('failure', [RuntimeError('should_stop failed'), KeyboardInterrupt()])
def test_a_wait_cut_short_does_not_hand_its_result_to_the_next_job(worker, failure):
    # The child ran on with the abandoned job, and the next job was answered with its
    # result: the 250,000-target placement came back for the 100 targets of the room.
    big = ComputeJob(defaults=PlacementDefaults(), algorithm='constant_factor', solver='auto',
                     time_limit_s=30.0, frame_id='floor', bearing_stddev_rad=0.02,
                     instance=big_instance())
    worker.compute(room_job()[0])                   # warm
    pid = worker.pid
    started = time.monotonic()

    def should_stop():
        if time.monotonic() - started > 0.3:
            raise failure
        return False

    with pytest.raises(type(failure)):
        worker.compute(big, should_stop=should_stop)
    after = worker.pid
    outcome = worker.compute(room_job()[0])
    assert outcome.num_targets == 100 and outcome.deployment.num_sensors >= 2
    assert after != pid             # (the abandoned solve is not left to run)
