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
Speed and quality of the greedy placements on the seeded benchmark instances.

For each size of ``benchmarks.instances`` and several seeds: the fast mode
(``solve_greedy``, what ``algorithm: greedy`` runs) timed end to end — coverage, pair table,
greedy, local search, checker — and its count against the raw greedy cover, the paper's
two-stage set cover (which guarantees only α*/2), the packing lower bound and, where the
exact solver proves it within its time limit, the optimum.  Targets: the fast mode under 1 s
at 500 × 300 and within 10 % of every known optimum.

The pair table (every valid pair of every target, the fast mode's structure) is also built
at 2,000 × 800 for both instance families, in a fresh process each, and judged against the
structure target of ``bench_exact`` (under 10 s and 2 GiB): coverage + pair table timed, the
peak resident set while they are built and its increase over the process's baseline
(measured after the instance is generated); the whole fast mode (``solve_greedy``) is then
run in the same process for its time and peak.  ``--quick`` builds them at 500 × 300
in-process.

``python benchmarks/bench_greedy.py [--quick]`` prints markdown tables.  The exact solver is
imported lazily; without it the optimum column stays empty.
"""

import argparse
import math
from pathlib import Path
import statistics
import sys
import time
from typing import Any, Dict, List, Optional

if __package__ in (None, ''):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.instances import (  # noqa: E402
    make_benchmark_instance, SAMPLINGS, timed_coverage)
from benchmarks.isolation import MemoryWindow, run_isolated  # noqa: E402
from sensor_placement_ros.core.coverage import build_coverage  # noqa: E402
from sensor_placement_ros.core.errors import InfeasibleError  # noqa: E402
from sensor_placement_ros.core.placement.greedy import (  # noqa: E402
    build_pair_table, solve_greedy, two_stage_set_cover)

#: (targets, candidates, seeds, exact time limit [s]) of the full run.
FULL_CASES = ((65, 80, range(12), 60.0), (250, 150, range(6), 120.0),
              (500, 300, range(4), 120.0), (1000, 500, range(2), 0.0))
#: The same for ``--quick``.
QUICK_CASES = ((65, 80, range(4), 30.0), (250, 150, range(2), 30.0),
               (500, 300, range(2), 0.0))
TARGET_S = 1.0
TARGET_RATIO = 1.10
#: Size of the pair-table study (full run, quick run) and its target (bench_exact's).
PAIR_SIZE = (2000, 800)
QUICK_PAIR_SIZE = (500, 300)
PAIR_TARGET_S = 10.0
PAIR_TARGET_BYTES = 2 * 2**30
#: A pair-table child that gives no result within this many seconds is killed (error row).
PAIR_TIMEOUT_S = 900.0


def measure_pair_table(num_targets: int, num_candidates: int, sampling: str,
                       seed: int = 0) -> Dict[str, Any]:
    """Time coverage + pair table and their peak memory; then the whole fast mode."""
    instance, coverage, coverage_s, memory = timed_coverage(num_targets, num_candidates, seed,
                                                            sampling)
    started = time.perf_counter()
    table = build_pair_table(coverage)
    table_s = time.perf_counter() - started
    memory.stop()
    num_pairs = table.num_pairs
    del table
    fast_memory = MemoryWindow().start()
    started = time.perf_counter()
    fast = solve_greedy(instance, coverage)
    fast_s = time.perf_counter() - started
    fast_memory.stop()
    structure_s = coverage_s + table_s
    return {'sampling': sampling, 'num_targets': num_targets, 'num_candidates': num_candidates,
            'seed': seed, 'pairs': num_pairs, 'coverage_s': coverage_s, 'pair_table_s': table_s,
            'structure_s': structure_s, 'peak_rss_bytes': memory.peak_bytes,
            'structure_increase_bytes': memory.increase_bytes, 'peak_reset': memory.reset,
            'met': bool(structure_s < PAIR_TARGET_S and memory.peak_bytes < PAIR_TARGET_BYTES),
            'fast_mode_s': fast_s, 'fast_mode_peak_rss_bytes': fast_memory.peak_bytes,
            'fast_mode_increase_bytes': fast_memory.increase_bytes,
            'sensors': fast.num_sensors, 'valid': bool(fast.check.valid)}


def pair_table_study(quick: bool = False) -> List[Dict[str, Any]]:
    """Run ``measure_pair_table`` per sampling (fresh processes unless ``quick``)."""
    num_targets, num_candidates = QUICK_PAIR_SIZE if quick else PAIR_SIZE
    rows = []
    for sampling in SAMPLINGS:
        args = (num_targets, num_candidates, sampling)
        if quick:
            try:
                row = measure_pair_table(*args)
            except Exception as error:   # the same error row as from a fresh process
                row = {'error': f'{type(error).__name__}: {error}'}
        else:
            row = run_isolated('benchmarks.bench_greedy', 'measure_pair_table', args,
                               PAIR_TIMEOUT_S)
        rows.append(dict(row, sampling=sampling, num_targets=num_targets,
                         num_candidates=num_candidates))
    return rows


def _optimum(instance, coverage, time_limit_s: float) -> Optional[int]:
    """Return the optimum if the exact solver proves it within the limit, else None."""
    if time_limit_s <= 0.0:
        return None
    try:
        from sensor_placement_ros.core.placement.exact import solve_exact
        from sensor_placement_ros.core.placement.result import STATUS_OPTIMAL
    except ImportError:
        return None
    result = solve_exact(instance, coverage, time_limit_s=time_limit_s)
    return result.num_sensors if result.status == STATUS_OPTIMAL else None


def run(quick: bool = False) -> Dict[str, Any]:
    """Run every case; return the rows and a summary."""
    rows: List[Dict[str, Any]] = []
    cases = QUICK_CASES if quick else FULL_CASES
    for num_targets, num_candidates, seeds, exact_limit_s in cases:
        for seed in seeds:
            instance = make_benchmark_instance(num_targets, num_candidates, seed, sampling='grid')
            started = time.perf_counter()
            coverage = build_coverage(instance)
            coverage_s = time.perf_counter() - started
            try:
                started = time.perf_counter()
                fast = solve_greedy(instance, coverage)
                fast_s = time.perf_counter() - started
            except InfeasibleError as error:
                # Every benchmark instance is feasible by construction: this is a failure
                # (run_all counts the error row, and the exit code is 1), not a result.
                count = len(error.uncovered_targets)
                rows.append({'num_targets': num_targets, 'num_candidates': num_candidates,
                             'seed': seed, 'infeasible': count,
                             'error': f'InfeasibleError: {count} targets without a valid '
                                      'pair in a benchmark instance'})
                continue
            raw = solve_greedy(instance, coverage, local_search=False)
            two_stage = two_stage_set_cover(instance, coverage)
            optimum = _optimum(instance, coverage, exact_limit_s)
            rows.append({
                'num_targets': num_targets, 'num_candidates': num_candidates, 'seed': seed,
                'coverage_s': coverage_s, 'fast_s': fast_s, 'total_s': coverage_s + fast_s,
                'raw_s': raw.solve_time_s, 'raw_greedy': raw.num_sensors,
                'pruned': fast.details['pruned_count'], 'fast': fast.num_sensors,
                'search_steps': fast.details['local_search_rounds'],
                'two_stage': two_stage.num_sensors,
                'two_stage_full_window': two_stage.details['full_window_holds'],
                'lower_bound': fast.lower_bound, 'optimum': optimum,
                'ratio': fast.num_sensors / optimum if optimum else None,
                'valid': bool(fast.check.valid),
            })
    known = [row['ratio'] for row in rows if row.get('ratio') is not None]
    timed = [row['total_s'] for row in rows
             if (row['num_targets'], row['num_candidates']) == (500, 300) and 'total_s' in row]
    pair_rows = pair_table_study(quick)
    summary = {
        'pair_table_met': sum(bool(r.get('met')) for r in pair_rows),
        'pair_table_rows': len(pair_rows),
        'known_optima': len(known),
        'max_ratio': max(known) if known else math.nan,
        'median_ratio': statistics.median(known) if known else math.nan,
        'within_10_percent': sum(r <= TARGET_RATIO + 1e-12 for r in known),
        'max_total_s_500x300': max(timed) if timed else math.nan,
        'target_s': TARGET_S,
        'failed_rows': sum('error' in row for row in rows),
    }
    return {'rows': rows, 'pair_table': pair_rows, 'summary': summary}


def markdown(result: Dict[str, Any]) -> str:
    """Render the result as markdown tables."""
    summary = result['summary']
    lines = [
        f'Fast mode (greedy over pairs + pruning + row-weighting local search): '
        f'{summary["within_10_percent"]} of {summary["known_optima"]} known optima within '
        f'10 % (max ratio {summary["max_ratio"]:.3f}, median {summary["median_ratio"]:.3f}); '
        f'slowest 500 × 300 run {summary["max_total_s_500x300"]:.2f} s end to end '
        f'(target < {summary["target_s"]:g} s)'
        + (f'; {summary["failed_rows"]} instance(s) FAILED (not in these figures).'
           if summary.get('failed_rows') else '.'),
        '',
        '| T × C | seed | coverage | fast mode | raw greedy | pruned | fast | steps | '
        'two-stage (α*/2) | lower bound | optimum | fast / opt |',
        '|---|---|---|---|---|---|---|---|---|---|---|---|',
    ]
    for row in result['rows']:
        size = f'{row["num_targets"]} × {row["num_candidates"]}'
        if 'infeasible' in row:
            lines.append(f'| {size} | {row["seed"]} | infeasible: {row["infeasible"]} '
                         f'uncoverable targets | | | | | | | | | |')
            continue
        optimum = '' if row['optimum'] is None else str(row['optimum'])
        ratio = '' if row['ratio'] is None else f'{row["ratio"]:.3f}'
        full = ' (full window)' if row['two_stage_full_window'] else ''
        lines.append(
            f'| {size} | {row["seed"]} | {row["coverage_s"] * 1e3:.0f} ms | '
            f'{row["fast_s"] * 1e3:.0f} ms | {row["raw_greedy"]} | {row["pruned"]} | '
            f'{row["fast"]} | {row["search_steps"]} | {row["two_stage"]}{full} | '
            f'{row["lower_bound"]} | {optimum} | {ratio} |')
    lines += _pair_table_markdown(result.get('pair_table', []), summary)
    return '\n'.join(lines)


def _mib(value: Optional[int]) -> str:
    return '' if value is None else f'{value / 2**20:.0f} MiB'


def _pair_table_markdown(rows: List[Dict[str, Any]], summary: Dict[str, Any]) -> List[str]:
    """Render the pair-table study (one row per sampling)."""
    if not rows:
        return []
    lines = ['', f'Pair table (the structure of the fast mode), each in a fresh process unless '
             f'quick; target {PAIR_TARGET_S:g} s and 2 GiB for coverage + pair table: '
             f'{summary["pair_table_met"]} of {summary["pair_table_rows"]} met.  "peak RSS" '
             'is the peak of the process while coverage and pair table are built (the instance '
             'generated before, the high-water mark reset), "increase" that peak minus the '
             'resident set just before; the fast mode (`solve_greedy`, its own pair table '
             'included) is then run in the same process:', '',
             '| sampling | T × C | pairs | coverage | pair table | total | peak RSS | increase | '
             'target | fast mode | fast-mode peak RSS | fast-mode increase | sensors |',
             '|---|---|---|---|---|---|---|---|---|---|---|---|---|']
    for row in rows:
        size = f'{row["num_targets"]} × {row["num_candidates"]}'
        if 'error' in row:
            lines.append(f'| {row["sampling"]} | {size} | error: {row["error"]} | | | | | | '
                         'MISSED | | | | |')
            continue
        lines.append(
            f'| {row["sampling"]} | {size} | {row["pairs"]:,} | {row["coverage_s"]:.2f} s | '
            f'{row["pair_table_s"]:.2f} s | {row["structure_s"]:.2f} s | '
            f'{_mib(row["peak_rss_bytes"])} | {_mib(row["structure_increase_bytes"])} | '
            f'{"met" if row["met"] else "MISSED"} | {row["fast_mode_s"]:.2f} s | '
            f'{_mib(row["fast_mode_peak_rss_bytes"])} | '
            f'{_mib(row["fast_mode_increase_bytes"])} | {row["sensors"]} |')
    return lines


def main() -> None:
    """Print the figures as markdown."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--quick', action='store_true', help='fewer sizes and seeds')
    print(markdown(run(quick=parser.parse_args().quick)))


if __name__ == '__main__':
    main()
