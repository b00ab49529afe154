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

"""The benchmark harness: failed children, errored rows in verdicts, the scaling plot."""

import os
import sys

REPO_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
if REPO_ROOT not in sys.path:
    sys.path.insert(0, REPO_ROOT)

from benchmarks import bench_exact, run_all  # noqa: E402
from benchmarks.isolation import MemoryWindow, run_isolated  # noqa: E402


def test_dead_child_gives_an_error_row() -> None:
    """A child that exits without a result is an error row, not a hang."""
    row = run_isolated('os', '_exit', (3,), timeout_s=60.0)
    assert 'exit code 3' in row['error']


def test_silent_child_is_killed_at_the_timeout() -> None:
    """A child that gives no result in time is killed and gives an error row."""
    row = run_isolated('time', 'sleep', (60.0,), timeout_s=0.5)
    assert 'no result within' in row['error']


def test_child_exception_gives_an_error_row() -> None:
    """An exception in the child is reported with its type."""
    row = run_isolated('math', 'sqrt', (-1.0,), timeout_s=60.0)
    assert row['error'].startswith('ValueError')


def test_errored_instances_count_as_misses() -> None:
    """Two errors out of three seeds: met 1 of 3, not all met."""
    ok = {'gap': 0.0, 'solve_s': 1.0, 'slowest_s': 1.0}
    rows = [dict(ok), {'error': 'MemoryError'}, {'error': 'killed'}]
    verdict = bench_exact._ladder_targets('grid', rows, 500, 300, 5.0, 0.0)
    assert verdict['met'] == '1 of 3, 2 errors'
    assert not verdict['all_met'] and verdict['errors'] == 2
    only_errors = bench_exact._ladder_targets('grid', rows[1:], 500, 300, 5.0, 0.0)
    assert only_errors['met'] == '0 of 2, 2 errors' and only_errors['max_solve_s'] is None


def test_structure_verdict_names_a_failed_largest_size() -> None:
    """The structure target is judged on the largest size attempted, failed or not."""
    def row(t: int, c: int) -> dict:
        return {'num_targets': t, 'num_candidates': c, 'structure_s': t * c * 1e-6,
                'peak_rss_bytes': 2**27, 'structure_increase_bytes': t * c * 100}
    rows = [row(65, 80), row(500, 300), row(1000, 500),
            {'num_targets': 2000, 'num_candidates': 800, 'error': 'killed'}]
    verdict = bench_exact._structure_verdict(rows)
    assert verdict['largest'] == '2000 × 800' and not verdict['met']
    assert verdict['error'] == 'killed' and verdict['errors'] == 1
    assert abs(verdict['memory_slope'] - 1.0) < 1e-9
    assert verdict['fit_sizes'] == ['65 × 80', '500 × 300', '1000 × 500']


def test_speedup_pairs_with_a_failed_side_are_listed() -> None:
    """A pair whose paper run failed is listed as failed, with no speedup."""
    base = {'sampling': 'grid', 'num_targets': 65, 'num_candidates': 80, 'seed': 0}
    comparison = [dict(base, case='default', solve_s=0.05, status='optimal'),
                  dict(base, case='highs paper', error='killed'),
                  dict(base, case='highs windows', solve_s=0.05, status='optimal', rounds=0)]
    pairs = bench_exact._speedups(comparison)
    assert len(pairs) == 2
    assert all(p['speedup'] is None and 'paper: killed' in p['failed'] for p in pairs)
    same = [p for p in pairs if p['kind'] == 'same solver'][0]
    assert bench_exact._rounds(dict(same, fast_rounds=0)) == ' (no MIP run)'
    assert bench_exact._rounds(dict(same, fast_rounds=2)) == ' (2 MIP rounds)'


def test_run_all_reports_errored_rows() -> None:
    """A benchmark whose rows carry errors is 'errors', not 'ok'."""
    result = {'rows': [{'n': 1, 'x_s': 1.0}, {'n': 2, 'error': 'killed'}]}
    assert run_all.row_errors(result) == 1
    assert run_all.entry_status({'row_errors': 1}).startswith('errors')
    assert run_all.entry_status({}) == 'ok'


def test_scaling_series_keep_every_point() -> None:
    """Status does not split a series; limits are not timings; stopped rows are marked."""
    rows = [{'num_targets': 65, 'solve_s': 0.1, 'time_limit_s': 10.0, 'status': 'optimal'},
            {'num_targets': 500, 'solve_s': 1.0, 'time_limit_s': 10.0, 'status': 'optimal'},
            {'num_targets': 2000, 'solve_s': 10.0, 'time_limit_s': 10.0, 'status': 'feasible'},
            {'num_targets': 65, 'solve_s': 3.0, 'status': 'optimal', 'solver': 'other'}]
    size, lines = run_all._series(rows)
    assert size == 'num_targets'
    assert all(line[3] == 'solve_s' for line in lines)
    main = [line for line in lines if not line[0].startswith('other')][0]
    assert main[1] == [65.0, 500.0] and main[4] == [(2000.0, 10.0)]
    assert any(line[0].startswith('other') and line[1] == [65.0] for line in lines)


def test_memory_window_measures_an_allocation() -> None:
    """The increase covers memory touched between start and stop."""
    window = MemoryWindow().start()
    block = bytearray(64 * 2**20)
    block[::4096] = b'\x01' * len(block[::4096])
    window.stop()
    assert window.peak_bytes >= window.baseline_bytes
    if window.reset:
        assert window.increase_bytes >= 32 * 2**20
