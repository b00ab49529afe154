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

"""The benchmarks' figures: percentiles, lost replies, time-outs, child processes."""

import math
import os
import sys
import time

REPO_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
if REPO_ROOT not in sys.path:
    sys.path.insert(0, REPO_ROOT)

from benchmarks import (bench_exact, bench_service_latency,  # noqa: E402
                        bench_triangulation, run_all)
import pytest  # noqa: E402


def test_latency_median_and_percentiles_are_the_standard_ones() -> None:
    """Median of an even count is the mean of the middle two; p90/p99 are nearest-rank."""
    values = [k / 1e3 for k in range(1, 101)]       # 1 .. 100 ms, shuffled order irrelevant
    figures = bench_service_latency._summary(list(reversed(values)))
    assert figures['count'] == 100
    assert math.isclose(figures['median_ms'], 50.5)
    assert math.isclose(figures['p90_ms'], 90.0)     # the 90th of 100 values, not the 91st
    assert math.isclose(figures['p99_ms'], 99.0)     # not the maximum
    assert math.isclose(bench_service_latency._percentile([0.003], 0.99), 0.003)
    assert math.isnan(bench_service_latency._percentile([], 0.5))


def _gone(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    return False


_SILENT = 'import os, sys, time; open(sys.argv[1], "w").write(str(os.getpid())); time.sleep(60)'
_READY = ('import os, sys, time; open(sys.argv[1], "w").write(str(os.getpid())); '
          'print("server ready", flush=True); time.sleep(60)')


def test_a_silent_server_is_stopped_at_its_start_timeout(tmp_path) -> None:
    """_start keeps its timeout for a process that prints nothing (it blocked in readline)."""
    pid_file = tmp_path / 'pid'
    started = time.monotonic()
    with pytest.raises(RuntimeError, match='did not start within 3 s'):
        bench_service_latency._start(['-c', _SILENT, str(pid_file)], dict(os.environ),
                                     'server ready', timeout_s=3.0)
    assert time.monotonic() - started < 15.0
    assert _gone(int(pid_file.read_text()))


def test_servers_already_started_are_stopped_when_a_later_one_fails(tmp_path) -> None:
    """The node must not outlive a reference server that fails to start."""
    first, second = tmp_path / 'first', tmp_path / 'second'
    commands = [(['-c', _READY, str(first)], 'server ready'),
                (['-c', _SILENT, str(second)], 'server ready')]
    with pytest.raises(RuntimeError, match='did not start'):
        with bench_service_latency._started(commands, dict(os.environ), timeout_s=5.0):
            pass
    assert _gone(int(first.read_text())) and _gone(int(second.read_text()))


def test_started_servers_are_stopped_when_the_measurement_fails(tmp_path) -> None:
    """An error (or Ctrl-C) in the measurement stops the servers: SIGINT first."""
    pid_file = tmp_path / 'pid'
    with pytest.raises(KeyboardInterrupt):
        with bench_service_latency._started([(['-c', _READY, str(pid_file)], 'server ready')],
                                            dict(os.environ)) as processes:
            assert processes[0].poll() is None
            raise KeyboardInterrupt
    assert processes[0].returncode != 0 and _gone(int(pid_file.read_text()))


def test_a_lost_localize_call_is_counted_not_a_latency() -> None:
    """A call never answered (nan) is 'lost'; max and p99 are over the answered calls."""
    timeline = [(-0.5, 2.0), (0.1, math.nan), (0.2, 5.0), (0.3, 4.0)]
    windows = bench_service_latency._edge_windows([(1.0, timeline)], window_s=0.5)
    assert windows['before'] == {'count': 1, 'lost': 0, 'max_ms': 2.0, 'p99_ms': 2.0}
    assert windows['start'] == {'count': 3, 'lost': 1, 'max_ms': 5.0, 'p99_ms': 5.0}
    lost_first = bench_service_latency._edge_windows([(1.0, [(0.2, 5.0), (0.1, math.nan)])])
    assert lost_first['start']['max_ms'] == 5.0 and lost_first['start']['lost'] == 1


def test_a_fast_side_stopped_at_its_limit_gives_no_speedup() -> None:
    """A windows run that hit its limit is not a solve time: the pair has no speedup."""
    base = {'sampling': 'grid', 'num_targets': 65, 'num_candidates': 80, 'seed': 3,
            'time_limit_s': 30.0}
    comparison = [dict(base, case='default', solve_s=0.07, status='optimal'),
                  dict(base, case='cbc windows', solve_s=30.2, status='feasible', rounds=4),
                  dict(base, case='cbc paper', solve_s=31.0, status='feasible')]
    pairs = {p['kind']: p for p in bench_exact._speedups(comparison)}
    same = pairs['same solver']
    assert same['speedup'] is None and 'not proven optimal within 30 s' in same['failed']
    default = pairs['default vs paper']
    assert math.isclose(default['speedup'], 31.0 / 0.07) and default['speedup_is_lower_bound']
    assert default['failed'] is None


_ISOLATION_VARIABLES = ('ROS_DOMAIN_ID', 'ROS_AUTOMATIC_DISCOVERY_RANGE', 'ROS_HOME',
                        'ROS_LOG_DIR', 'RCUTILS_LOGGING_BUFFERED_STREAM', 'PYTHONUNBUFFERED',
                        'ROS_STATIC_PEERS', 'ROS_DISCOVERY_SERVER', 'RMW_IMPLEMENTATION',
                        'FASTDDS_DEFAULT_PROFILES_FILE', 'ROS_LOCALHOST_ONLY')


def test_the_latency_client_itself_is_isolated(tmp_path, monkeypatch) -> None:
    """The measuring process drops static peers, discovery servers, another RMW, profiles."""
    for name in _ISOLATION_VARIABLES:       # restored by monkeypatch after the test
        if name in os.environ:
            monkeypatch.setenv(name, os.environ[name])
        else:
            monkeypatch.delenv(name, raising=False)
    monkeypatch.setenv('ROS_STATIC_PEERS', '192.0.2.7')
    monkeypatch.setenv('ROS_DISCOVERY_SERVER', '192.0.2.7:11811')
    monkeypatch.setenv('RMW_IMPLEMENTATION', 'rmw_cyclonedds_cpp')
    monkeypatch.setenv('FASTDDS_DEFAULT_PROFILES_FILE', '/nonexistent.xml')
    monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'SUBNET')
    env = bench_service_latency._isolate(str(tmp_path))
    for environ in (os.environ, env):
        for name in ('ROS_STATIC_PEERS', 'ROS_DISCOVERY_SERVER', 'RMW_IMPLEMENTATION',
                     'FASTDDS_DEFAULT_PROFILES_FILE'):
            assert name not in environ, name
        assert environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST'
        assert environ['ROS_LOG_DIR'] == str(tmp_path) == environ['ROS_HOME']
        assert environ['ROS_DOMAIN_ID'] == str(1 + (os.getpid() + 50) % 101)


def test_run_all_refuses_an_unknown_benchmark_name(tmp_path, capsys) -> None:
    """--only with a misspelt name is a usage error, not a silently shorter run."""
    with pytest.raises(SystemExit) as stopped:
        run_all.main(['--only', 'triangulation', 'grredy', '--output', str(tmp_path)])
    assert stopped.value.code == 2
    assert 'no benchmark named grredy' in capsys.readouterr().err
    assert not (tmp_path / 'latest.md').exists()
    assert [p.stem for p in run_all.discover(['bench_exact.py', 'greedy'])] == [
        'bench_exact', 'bench_greedy']


def test_the_triangulation_report_judges_its_targets() -> None:
    """run_all's report shows the targets and verdicts, not only the raw numbers."""
    figures = {'batch_pairs': 100_000.0, 'batch_valid_fraction': 1.0, 'batch_ms': 150.0,
               'batch_ns_per_pair': 1500.0, 'pair_us': 7.0, 'pair_numpy_args_us': 60.0,
               'n_ray_4_us': 300.0, 'n_ray_4_iterations': 4.0}
    rows = bench_triangulation.markdown(figures).splitlines()
    assert rows[0] == '| case | median | target | ok |'
    assert rows[2] == '| batch_triangulate_pairs, 100,000 pairs | 150.0 ms | < 100 ms | NO |'
    assert rows[5] == '| triangulate_pair (float args) | 7.0 us | < 50 us | yes |'
    assert rows[6].endswith('| 60.0 us | < 50 us | NO |')


def test_robots_already_started_are_stopped_when_a_later_start_fails(monkeypatch) -> None:
    """A robot start that fails (or Ctrl-C during the starts) stops the robots started."""
    from benchmarks import bench_reliability

    real_popen = bench_reliability.subprocess.Popen
    started = []

    def popen(*args, **kwargs):
        if len(started) == 2:
            raise OSError('fork failed')      # the third start fails
        started.append(real_popen(*args, **kwargs))
        return started[-1]
    monkeypatch.setattr(bench_reliability.subprocess, 'Popen', popen)
    with pytest.raises(OSError, match='fork failed'):
        bench_reliability._load(None, 1.0, solve=False)
    assert len(started) == 2
    assert all(process.returncode is not None for process in started)
