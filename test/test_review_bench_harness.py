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

"""The benchmark harness, second review: warm-ups, whole result files, verdicts, children."""

import os
import subprocess
import sys
import time

REPO_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
if REPO_ROOT not in sys.path:
    sys.path.insert(0, REPO_ROOT)

from benchmarks import (bench_constant_factor, bench_directional,  # noqa: E402
                        bench_greedy, bench_reliability, run_all)
from benchmarks.instances import make_benchmark_instance  # noqa: E402
from benchmarks.isolation import run_isolated, write_atomic  # noqa: E402
import pytest  # noqa: E402
from sensor_placement_ros.core.instance import (instance_from_dict,  # noqa: E402
                                                instance_to_dict)


def test_directional_times_no_first_solve_of_a_field_of_view(monkeypatch) -> None:
    """Each field of view solves the tiny warm-up room, untimed, before its timed rooms."""
    real_solve = bench_directional.solve
    solved = []

    def recording_solve(instance, **kwargs):
        solved.append((instance.name, round(instance.field_of_view_rad, 6)))
        return real_solve(instance, **kwargs)
    monkeypatch.setattr(bench_directional, 'solve', recording_solve)
    monkeypatch.setattr(bench_directional, 'QUICK_SEEDS', range(1))
    result = bench_directional.run(quick=True)
    assert len(result['rows']) == len(bench_directional.FIELDS_OF_VIEW_RAD)
    first_of_each = {}
    for name, field_of_view in solved:
        first_of_each.setdefault(field_of_view, name)
    assert len(first_of_each) == 3
    assert set(first_of_each.values()) == {'bench_uniform_12x16_seed0'}, solved
    assert [name for name, _ in solved].count('bench_uniform_65x80_seed0') == 3


#: run_all.main in a process whose files may not grow past 100 kB (a full disk, in effect),
#: with one benchmark entry whose report is 200 kB.
_FULL_DISK_RUN = """
import resource, signal, sys
from pathlib import Path
sys.path.insert(0, sys.argv[1])
from benchmarks import run_all
entry = {'name': 'bench_big', 'file': 'benchmarks/bench_big.py', 'doc': '', 'result': {},
         'markdown': 'x' * 200_000, 'elapsed_s': 0.0}
run_all.discover = lambda only=(): [Path('bench_big.py')]
run_all.run_benchmark = lambda path, quick: dict(entry)
run_all.machine_info = lambda: {'commit': 'test'}
signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
resource.setrlimit(resource.RLIMIT_FSIZE, (100_000, 100_000))
try:
    run_all.main(['--output', sys.argv[2]])
except OSError as error:
    print('write failed', error.errno)
"""


def test_a_report_that_cannot_be_written_whole_leaves_the_previous_one(tmp_path) -> None:
    """A write that fails half-way (a file size limit) keeps the old latest.md, latest.json."""
    (tmp_path / 'latest.md').write_text('previous report\n')
    (tmp_path / 'latest.json').write_text('[]\n')
    done = subprocess.run([sys.executable, '-c', _FULL_DISK_RUN, REPO_ROOT, str(tmp_path)],
                          capture_output=True, text=True, timeout=120)
    assert 'write failed' in done.stdout, done.stdout + done.stderr
    assert (tmp_path / 'latest.md').read_text() == 'previous report\n'
    assert (tmp_path / 'latest.json').read_text() == '[]\n'
    assert sorted(path.name for path in tmp_path.iterdir()) == ['latest.json', 'latest.md']


def test_write_atomic_replaces_the_file_whole(tmp_path) -> None:
    """Text and bytes both land complete; no temporary file stays behind."""
    target = tmp_path / 'latest.json'
    target.write_text('old')
    write_atomic(target, 'new ✓')
    assert target.read_text(encoding='utf-8') == 'new ✓'
    write_atomic(str(target), b'\x89PNG')
    assert target.read_bytes() == b'\x89PNG'
    assert [path.name for path in tmp_path.iterdir()] == ['latest.json']


def test_constant_factor_ok_needs_the_uncertainty_bound_too() -> None:
    """A fast k = 1 row whose achieved U exceeds 6·U* misses the target; k = 7 has none."""
    row = {'k': 1, 'time_ms': 50.0, 'achieved_over_U*': 5.5, 'uncertainty_factor': 6.0}
    assert bench_constant_factor.meets_target(row)
    assert not bench_constant_factor.meets_target(dict(row, **{'achieved_over_U*': 6.2}))
    assert not bench_constant_factor.meets_target(dict(row, time_ms=1000.0))
    assert bench_constant_factor.meets_target(dict(row, k=7, time_ms=5000.0))
    lines = bench_constant_factor.markdown({
        'side_m': 100.0, 'spacing_m': 0.25, 'num_targets': 160801, 'target_s': 1.0,
        'rows': [dict(row, **{'U*_m2': 25.0, 'R_m': 5.0, 'select_centers_ms': 20.0,
                              'centers': 105, 'cameras': 315, 'cameras_per_center': 3.0,
                              'count_factor': 3, 'achieved_over_U*': 6.2,
                              'within_target': False})]}).splitlines()
    assert lines[-1].endswith('| 6.200 (6) | NO |')


def _running(pid: int) -> bool:
    """Tell whether ``pid`` runs (a zombie nobody has reaped yet does not)."""
    try:
        with open(f'/proc/{pid}/stat', encoding='ascii') as stream:
            return stream.read().rsplit(')', 1)[1].split()[0] != 'Z'
    except OSError:
        return False


def _assert_stopped(pid: int) -> None:
    """Assert that ``pid`` stops within 5 s (and kill it if not, so that nothing leaks)."""
    deadline = time.monotonic() + 5.0
    while _running(pid) and time.monotonic() < deadline:
        time.sleep(0.05)
    try:
        assert not _running(pid)
    finally:
        if _running(pid):
            os.kill(pid, 9)


def test_a_killed_child_takes_the_processes_it_started_along(tmp_path) -> None:
    """A child stopped at its timeout leaves no grandchild running (CBC, say)."""
    pid_file = tmp_path / 'pid'
    row = run_isolated('os', 'system', (f'sleep 60 & echo $! > {pid_file}; wait',),
                       timeout_s=2.0)
    assert 'no result within 2 s' in row['error']
    _assert_stopped(int(pid_file.read_text()))


def test_a_child_that_returns_leaves_nothing_running(tmp_path) -> None:
    """A result is returned and a process the child left behind is stopped."""
    pid_file = tmp_path / 'pid'
    row = run_isolated('subprocess', 'getoutput',
                       (f'(sleep 60 > /dev/null 2>&1 & echo $! > {pid_file})',), timeout_s=60.0)
    assert row == ''
    _assert_stopped(int(pid_file.read_text()))


def test_an_infeasible_greedy_instance_is_a_failed_row(monkeypatch) -> None:
    """A benchmark instance the fast mode finds infeasible counts as an error, not a result."""
    def unreachable(num_targets, num_candidates, seed, sampling):
        data = instance_to_dict(make_benchmark_instance(num_targets, num_candidates, seed,
                                                        sampling=sampling))
        data['max_distance'] = 0.1      # no pair of candidates covers anything
        return instance_from_dict(data)
    monkeypatch.setattr(bench_greedy, 'make_benchmark_instance', unreachable)
    monkeypatch.setattr(bench_greedy, 'QUICK_CASES', ((12, 16, range(1), 0.0),))
    monkeypatch.setattr(bench_greedy, 'QUICK_PAIR_SIZE', (12, 16))
    result = bench_greedy.run(quick=True)
    assert run_all.row_errors(result) == 1
    assert result['rows'][0]['error'].startswith('InfeasibleError: 12 targets')
    assert result['summary']['failed_rows'] == 1
    assert '1 instance(s) FAILED' in bench_greedy.markdown(result)


def test_a_silent_robot_is_given_up_at_the_start_timeout(monkeypatch) -> None:
    """A robot that never prints 'robot ready' nor exits stops the run at the deadline."""
    real_popen = bench_reliability.subprocess.Popen
    started = []

    def silent_robot(args, **kwargs):
        started.append(real_popen([sys.executable, '-c', 'import time; time.sleep(60)'],
                                  **kwargs))
        return started[-1]
    monkeypatch.setattr(bench_reliability.subprocess, 'Popen', silent_robot)
    monkeypatch.setattr(bench_reliability, 'ROBOTS', 2)
    monkeypatch.setattr(bench_reliability, 'ROBOT_START_TIMEOUT_S', 2.0, raising=False)
    began = time.monotonic()
    with pytest.raises(RuntimeError, match='silent for 2 s'):
        bench_reliability._load(None, 1.0, solve=False)
    assert time.monotonic() - began < 15.0
    assert len(started) == 2 and all(p.returncode is not None for p in started)
