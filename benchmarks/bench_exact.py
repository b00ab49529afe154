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
Speed of the exact placement on the seeded benchmark instances (``benchmarks.instances``).

Every study runs on both instance families of ``benchmarks.instances``: ``uniform`` (generic
points, the default) and ``grid`` (the paper's grids: degenerate, the hard case).

1. Structure: building visibility, coverage and the cut oracle (the window structure) for
   each size up to 2,000 × 800, with its peak resident memory and its increase over the
   process's baseline (both measured after the instance is generated), each in a fresh
   process.
   Target: 2,000 × 800 in under 10 s and 2 GiB.
2. Ladder: the default (``solve_exact`` with ``auto``: windows formulation, branch-and-cut)
   on several seeds per size, each in a fresh process (paper-size instances three times in
   it: the median run counts, the slowest is shown).  Targets: paper size (65 × 80) proven
   optimal in under 0.1 s, 500 × 300 in under 5 s, 1,000 × 500 in under 30 s, 2,000 × 800
   optimal or within 2 % in under 120 s.
3. Formulations side by side on the same instances and solvers: the y-only windows model
   against the paper's Eq. 3–8 (pruned), with HiGHS, CBC and CP-SAT, and the default
   branch-and-cut.  Target: the default at least 100× faster than the paper's formulation.

Times are wall-clock on the machine the report names; ``solve_s`` is the whole
``solve_exact`` call (cut oracle, coverability check, search and checker; not the instance,
the visibility and coverage, the process start or the warm-up), ``search_s`` the part under
the time limit.  A child that dies or gives no result in time is an error row, and an
errored row is a miss in every verdict.
``python benchmarks/bench_exact.py [--quick] [--json PATH]`` prints markdown tables (progress on
stderr); ``--quick`` runs in about a minute, in-process; ``--json`` also writes the raw rows.
"""

import argparse
import json
import math
from pathlib import Path
import statistics
import sys
import time
from typing import Any, Callable, Dict, List, Optional, Sequence

if __package__ in (None, ''):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.instances import (  # noqa: E402
    make_benchmark_instance, SAMPLINGS, timed_coverage, warm_up_instance)
from benchmarks.isolation import peak_rss_bytes, run_isolated, write_atomic  # noqa: E402
from sensor_placement_ros.core.coverage import build_coverage  # noqa: E402
from sensor_placement_ros.core.placement.cuts import CutOracle  # noqa: E402
from sensor_placement_ros.core.placement.exact import (  # noqa: E402
    available_solvers, solve_exact, warm_up_solver)
from sensor_placement_ros.core.placement.result import STATUS_OPTIMAL  # noqa: E402

#: Sizes of the structure study.
STRUCTURE_SIZES = ((65, 80), (250, 150), (500, 300), (1000, 500), (2000, 800))
#: (targets, candidates, seeds, time limit [s], target time [s], target gap, runs) of the
#: ladder.  An instance solved ``runs`` times (in the same fresh process) counts with the
#: median of its run times; the slowest run is reported next to it.  At paper size a single
#: run takes 30-90 ms, and one such run on this VM varies by 1.2-1.5x with the machine's
#: phase (same nodes, same LP iterations), so one run per instance measures the VM as much as
#: the code.
FULL_LADDER = ((65, 80, range(10), 10.0, 0.1, 0.0, 3), (250, 150, range(3), 60.0, None, 0.0, 1),
               (500, 300, range(3), 60.0, 5.0, 0.0, 1),
               (1000, 500, range(2), 120.0, 30.0, 0.0, 1),
               (2000, 800, range(1), 120.0, 120.0, 0.02, 1))
QUICK_LADDER = ((65, 80, range(5), 10.0, 0.1, 0.0, 3), (250, 150, range(1), 10.0, None, 0.0, 1))
#: (sampling, targets, candidates, seeds, time limit [s], formulations) of the side-by-side
#: comparison; beyond the paper's size only the y-only model (the paper's has millions of
#: pair variables there).  Grid seeds 2 and 3 are the paper-size rooms that take the tree
#: most nodes and the rounds back ends most rounds.
FULL_COMPARISON = (('uniform', 65, 80, range(3), 30.0, ('windows', 'paper')),
                   ('grid', 65, 80, range(4), 30.0, ('windows', 'paper')),
                   ('uniform', 500, 300, range(1), 60.0, ('windows',)))
QUICK_COMPARISON = (('uniform', 65, 80, range(1), 10.0, ('windows', 'paper')),)
STRUCTURE_TARGET_S = 10.0
STRUCTURE_TARGET_BYTES = 2 * 2**30
SPEEDUP_TARGET = 100.0


#: A structure child that gives no result within this many seconds is killed (an error row).
STRUCTURE_TIMEOUT_S = 900.0
#: The structure's growth exponents are fitted on this many of the largest sizes (the small
#: ones are dominated by fixed costs: the interpreter's pages and per-call overheads).
FIT_SIZES = 3


def measure_structure(num_targets: int, num_candidates: int, seed: int = 0,
                      sampling: str = 'uniform') -> Dict[str, Any]:
    """
    Time visibility + coverage, the coverability check and the cut oracle; their memory.

    The instance is generated first (its generator builds the coverage of a larger batch of
    targets); the high-water mark is then reset, so ``peak_rss_bytes`` is the process's peak
    while the structure is built and ``structure_increase_bytes`` that peak minus the
    resident set just before (``peak_reset``: the mark could be reset).
    """
    instance, coverage, coverage_s, memory = timed_coverage(num_targets, num_candidates, seed,
                                                            sampling)
    started = time.perf_counter()
    coverable = coverage.coverable_targets()
    coverable_s = time.perf_counter() - started
    started = time.perf_counter()
    oracle = CutOracle(coverage)
    oracle_s = time.perf_counter() - started
    memory.stop()
    return {'sampling': sampling, 'num_targets': num_targets, 'num_candidates': num_candidates,
            'visible_pairs': int(coverage.visible.sum()), 'coverage_s': coverage_s,
            'coverable_s': coverable_s, 'oracle_s': oracle_s,
            'structure_s': coverage_s + coverable_s + oracle_s,
            'windows': oracle.num_windows, 'full_model_nonzeros': oracle.full_model_nonzeros(),
            'coverable': int(coverable.sum()), 'peak_rss_bytes': memory.peak_bytes,
            'baseline_rss_bytes': memory.baseline_bytes,
            'structure_increase_bytes': memory.increase_bytes, 'peak_reset': memory.reset}


def measure_solve(num_targets: int, num_candidates: int, seed: int, time_limit_s: float,
                  solver: str = 'auto', formulation: str = 'auto',
                  mip_gap: float = 0.0, sampling: str = 'uniform',
                  runs: int = 1) -> Dict[str, Any]:
    """
    Run ``solve_exact`` ``runs`` times (coverage built outside the timing) and summarise it.

    A tiny instance is solved first, untimed, and the named back end's MIP once
    (``warm_up_solver``), as a long-running node would have done: the first HiGHS and CP-SAT
    calls of a process pay one-off set-up costs (CP-SAT about 0.2 s).  The tiny instance
    alone does not reach a MIP when the swap search meets its root bound.  ``solve_s`` is the
    median run's time (the middle one of an odd count), ``slowest_s`` the largest; the other
    fields are the median run's (``same_outcome``: every run gave the same status, size and
    node count).

    """
    _warm_up(solver, formulation)
    instance = make_benchmark_instance(num_targets, num_candidates, seed, sampling=sampling)
    coverage = build_coverage(instance)
    timed = []
    for _ in range(max(1, runs)):
        started = time.perf_counter()
        run = solve_exact(instance, coverage, solver=solver, formulation=formulation,
                          time_limit_s=time_limit_s, mip_gap=mip_gap)
        timed.append((time.perf_counter() - started, run))
    times = [seconds for seconds, _ in timed]
    outcomes = {(run.status, run.num_sensors, run.details.get('nodes')) for _, run in timed}
    # The run of median time (the middle one of an odd count) gives the other fields.
    solve_s, result = sorted(timed, key=lambda pair: pair[0])[len(timed) // 2]
    details = result.details
    return {'sampling': sampling, 'num_targets': num_targets,
            'num_candidates': num_candidates, 'seed': seed, 'solver': result.solver,
            'formulation': result.formulation,
            'status': result.status, 'sensors': result.num_sensors,
            'lower_bound': result.lower_bound, 'gap': result.gap,
            'root_lp_bound': details.get('root_lp_bound'),
            'root_node_bound': details.get('root_node_bound'), 'solve_s': solve_s,
            'runs': len(times), 'slowest_s': max(times),
            'same_outcome': len(outcomes) == 1,
            'search_s': details.get('search_time_s'), 'time_limit_s': time_limit_s,
            'nodes': details.get('nodes'), 'rounds': details.get('rounds'),
            'variables': details.get('variables'), 'valid': bool(result.check.valid),
            'peak_rss_bytes': peak_rss_bytes()}


_WARM = set()


def _warm_up(solver: str, formulation: str) -> None:
    if (solver, formulation) in _WARM:
        return
    _WARM.add((solver, formulation))
    solve_exact(warm_up_instance(), solver=solver, formulation=formulation, time_limit_s=10.0)
    if solver != 'auto':
        warm_up_solver(solver)


def _timeout_s(function: Callable[..., Dict[str, Any]], args: Sequence[Any]) -> float:
    """Return how long to wait for a child's result: generous, from the time limit."""
    if function is measure_solve:
        time_limit_s = float(args[3])
        runs = int(args[8]) if len(args) > 8 else 1
        # Warm-up, instance, coverage and checker on top of each run's limit, doubled.
        return 300.0 + 2.0 * (max(1, runs) + 1) * time_limit_s
    return STRUCTURE_TIMEOUT_S


def _isolated(function: Callable[..., Dict[str, Any]], *args: Any,
              timeout_s: Optional[float] = None) -> Dict[str, Any]:
    """Run ``function(*args)`` in a fresh process (clean timing and peak memory)."""
    # The function must be importable by name in the child, however this file was loaded.
    return run_isolated('benchmarks.bench_exact', function.__name__, args,
                        _timeout_s(function, args) if timeout_s is None else timeout_s)


def _run(function, isolated: bool, *args) -> Dict[str, Any]:
    """Run ``function(*args)``, in a fresh process when ``isolated``; an error gives a row."""
    if isolated:
        return _isolated(function, *args)
    try:
        return function(*args)
    except Exception as error:   # the same error row as from a fresh process
        return {'error': f'{type(error).__name__}: {error}'}


def _slope(rows: List[Dict[str, Any]], key: str) -> float:
    """Return the log-log slope of ``key`` against targets × candidates (least squares)."""
    points = [(math.log(r['num_targets'] * r['num_candidates']), math.log(r[key]))
              for r in rows if r.get(key) and r[key] > 0]
    if len(points) < 2:
        return math.nan
    mean_x = statistics.fmean(x for x, _ in points)
    mean_y = statistics.fmean(y for _, y in points)
    numerator = sum((x - mean_x) * (y - mean_y) for x, y in points)
    denominator = sum((x - mean_x) ** 2 for x, _ in points)
    return numerator / denominator if denominator else math.nan


def _say(message: str) -> None:
    print(message, file=sys.stderr, flush=True)


def _ladder_targets(sampling: str, rows: List[Dict[str, Any]], num_targets: int,
                    num_candidates: int, target_s: Optional[float],
                    target_gap: float) -> Optional[Dict[str, Any]]:
    """Return one size's verdict; an errored instance counts as a miss (``errors``)."""
    good = [r for r in rows if 'error' not in r]
    errors = len(rows) - len(good)
    if target_s is None or not rows:
        return None
    met = [r for r in good if r['gap'] <= target_gap + 1e-12 and r['solve_s'] <= target_s]
    return {'sampling': sampling, 'size': f'{num_targets} × {num_candidates}',
            'target': f'{"optimal" if target_gap == 0 else "gap ≤ 2 %"} in < {target_s:g} s',
            'met': f'{len(met)} of {len(rows)}'
                   + (f', {errors} error{"s" if errors > 1 else ""}' if errors else ''),
            'all_met': len(met) == len(rows), 'errors': errors,
            'max_solve_s': max((r['solve_s'] for r in good), default=None),
            'slowest_run_s': max((r.get('slowest_s', r['solve_s']) for r in good),
                                 default=None),
            'runs_over': sum(r.get('slowest_s', r['solve_s']) > target_s for r in good),
            'median_solve_s': statistics.median(r['solve_s'] for r in good) if good else None,
            'max_gap': max((r['gap'] for r in good), default=None)}


def _structure_verdict(rows: List[Dict[str, Any]]) -> Dict[str, Any]:
    """Judge the structure target on the largest size attempted (failed or not)."""
    largest = max(rows, key=lambda r: r['num_targets'] * r['num_candidates'])
    good = sorted((r for r in rows if 'error' not in r),
                  key=lambda r: r['num_targets'] * r['num_candidates'])
    fitted = good[-FIT_SIZES:]
    verdict: Dict[str, Any] = {
        'largest': f'{largest["num_targets"]} × {largest["num_candidates"]}',
        'errors': len(rows) - len(good),
        'fit_sizes': [f'{r["num_targets"]} × {r["num_candidates"]}' for r in fitted],
        'time_slope': _slope(fitted, 'structure_s'),
        'memory_slope': _slope(fitted, 'structure_increase_bytes')}
    if 'error' in largest:
        verdict.update(error=largest['error'], seconds=None, peak_rss_gib=None,
                       increase_gib=None, met=False)
        return verdict
    verdict.update(seconds=largest['structure_s'],
                   peak_rss_gib=largest['peak_rss_bytes'] / 2**30,
                   increase_gib=largest['structure_increase_bytes'] / 2**30,
                   met=bool(largest['structure_s'] < STRUCTURE_TARGET_S
                            and largest['peak_rss_bytes'] < STRUCTURE_TARGET_BYTES))
    return verdict


def run(quick: bool = False, samplings: Sequence[str] = SAMPLINGS) -> Dict[str, Any]:
    """Run the three studies on each sampling; return their rows and a summary."""
    isolated = not quick
    structure = []
    for sampling in samplings:
        for t, c in (STRUCTURE_SIZES[:3] if quick else STRUCTURE_SIZES):
            structure.append(dict(_run(measure_structure, isolated, t, c, 0, sampling),
                                  sampling=sampling, num_targets=t, num_candidates=c))
            _say(f'structure {sampling} {t} x {c}: {structure[-1].get("structure_s")}')
    ladder = []
    targets = []
    for sampling in samplings:
        for num_targets, num_candidates, seeds, limit, target_s, target_gap, runs in \
                (QUICK_LADDER if quick else FULL_LADDER):
            rows = []
            for seed in seeds:
                row = _run(measure_solve, isolated, num_targets, num_candidates, seed, limit,
                           'auto', 'auto', 0.0, sampling, runs)
                rows.append(dict(row, sampling=sampling, seed=seed, num_targets=num_targets,
                                 num_candidates=num_candidates))
                _say(f'ladder {sampling} {num_targets} x {num_candidates} seed {seed}: '
                     f'{row.get("status")} {row.get("sensors")} (bound '
                     f'{row.get("lower_bound")}) in {row.get("solve_s")}')
            ladder.extend(rows)
            summary_row = _ladder_targets(sampling, rows, num_targets, num_candidates,
                                          target_s, target_gap)
            if summary_row is not None:
                targets.append(summary_row)
    comparison = []
    mip_solvers = [name for name in available_solvers() if name != 'bc']
    for sampling, num_targets, num_candidates, seeds, limit, formulations in \
            (QUICK_COMPARISON if quick else FULL_COMPARISON):
        if sampling not in samplings:
            continue
        for seed in seeds:
            default = _run(measure_solve, isolated, num_targets, num_candidates, seed, limit,
                           'auto', 'auto', 0.0, sampling)
            comparison.append(dict(default, case='default', sampling=sampling, seed=seed,
                                   num_targets=num_targets, num_candidates=num_candidates))
            for solver in (mip_solvers[:1] if quick else mip_solvers):
                for formulation in formulations:
                    row = _run(measure_solve, isolated, num_targets, num_candidates, seed,
                               limit, solver, formulation, 0.0, sampling)
                    comparison.append(dict(row, case=f'{solver} {formulation}', seed=seed,
                                           solver=solver, formulation=formulation,
                                           sampling=sampling, num_targets=num_targets,
                                           num_candidates=num_candidates))
                    _say(f'comparison {sampling} seed {seed} {solver} {formulation}: '
                         f'{row.get("solve_s")}')
    speedups = _speedups(comparison)
    summary: Dict[str, Any] = {'speedup_target': SPEEDUP_TARGET,
                               'structure_target': f'< {STRUCTURE_TARGET_S:g} s and < 2 GiB'}
    for sampling in samplings:
        rows = [r for r in structure if r['sampling'] == sampling]
        if rows:
            summary[f'structure_{sampling}'] = _structure_verdict(rows)
    for solver in mip_solvers:
        for kind, key in (('default vs paper', 'default_vs_paper'),
                          ('same solver', 'windows_vs_paper')):
            pairs = [s for s in speedups if s['kind'] == kind and s['solver'] == solver]
            values = [s['speedup'] for s in pairs if s['speedup'] is not None]
            summary[f'min_speedup_{key}_{solver}'] = min(values, default=math.nan)
            summary[f'failed_pairs_{key}_{solver}'] = len(pairs) - len(values)
        ran = [s['speedup'] for s in speedups if s['kind'] == 'same solver'
               and s['solver'] == solver and s['speedup'] is not None and s['fast_rounds']]
        summary[f'min_speedup_mip_ran_{solver}'] = min(ran, default=math.nan)
    return {'quick': quick, 'structure': structure, 'ladder': ladder, 'targets': targets,
            'comparison': comparison, 'speedups': speedups, 'summary': summary}


def _speedups(comparison: List[Dict[str, Any]]) -> List[Dict[str, Any]]:
    """
    Return paper time / windows time per (instance, solver), and paper / default.

    A pair with a failed side, or whose fast side was not proven optimal (stopped at its
    time limit), has no speedup and says why in ``failed``; a paper side that stopped short
    makes the speedup a lower bound (``speedup_is_lower_bound``).

    """
    rows = []
    by_key = {(r['sampling'], r['num_targets'], r['num_candidates'], r['seed'], r['case']): r
              for r in comparison}
    for (sampling, t, c, seed, case), paper in by_key.items():
        if not case.endswith(' paper'):
            continue
        solver = case.split()[0]
        pairs = [('same solver', by_key.get((sampling, t, c, seed, f'{solver} windows'))),
                 ('default vs paper', by_key.get((sampling, t, c, seed, 'default')))]
        for kind, fast in pairs:
            if fast is None:
                continue    # not measured (not an error)
            row = {'sampling': sampling, 'num_targets': t, 'num_candidates': c,
                   'seed': seed, 'kind': kind, 'solver': solver, 'fast_case': fast['case'],
                   'fast_s': fast.get('solve_s'), 'paper_s': paper.get('solve_s'),
                   'paper_status': paper.get('status'), 'fast_rounds': fast.get('rounds'),
                   'speedup': None, 'speedup_is_lower_bound': False, 'failed': None}
            failed = [f'{side}: {r["error"]}' for side, r in (('paper', paper), ('fast', fast))
                      if 'error' in r]
            if not failed and fast['status'] != STATUS_OPTIMAL:
                # Its time is its limit, not a solve time: the ratio would be no bound at all.
                failed = [f'fast: {fast["status"]}, not proven optimal within '
                          f'{fast.get("time_limit_s", math.nan):g} s']
            if failed:
                row['failed'] = '; '.join(failed)
            else:
                row['speedup'] = paper['solve_s'] / fast['solve_s']
                row['speedup_is_lower_bound'] = paper['status'] != STATUS_OPTIMAL
            rows.append(row)
    return rows


def _seconds(value: Optional[float]) -> str:
    if value is None:
        return ''
    return f'{value * 1e3:.0f} ms' if value < 1.0 else f'{value:.2f} s'


def _rounds(row: Dict[str, Any]) -> str:
    """Render the MIP rounds of a same-solver pair's windows side ('no MIP run' for 0)."""
    rounds = row.get('fast_rounds')
    if rounds is None:
        return ''
    return ' (no MIP run)' if rounds == 0 else f' ({rounds} MIP round{"s" * (rounds != 1)})'


def _cut_bound(bound: Optional[float]) -> str:
    """Render the bound of the tree's first node ('closed': it left nothing open)."""
    if bound is None:
        return '—'
    return f'{bound:.2f}' if math.isfinite(bound) else 'closed'


def markdown(result: Dict[str, Any]) -> str:
    """Render the result as markdown tables."""
    summary = result['summary']
    quick = bool(result.get('quick'))
    where = 'all in one process (quick mode: peaks accumulate over rows)' if quick \
        else 'each in a fresh process'
    sizes = 'all sizes in one process (quick mode)' if quick else 'each size in a fresh process'
    lines = ['Structure (visibility within D*, coverage, coverability check, window oracle), '
             f'{sizes}.  The instance is generated first, then the high-water mark '
             'is reset: "peak RSS" is the process\'s peak while the structure is built, '
             '"structure increase" that peak minus the resident set just before it (the '
             'interpreter, the imports and the instance):', '',
             '| sampling | T × C | visible pairs | coverage | coverable | oracle | total | '
             'windows | full-model nonzeros | peak RSS | structure increase |',
             '|---|---|---|---|---|---|---|---|---|---|---|']
    for row in result['structure']:
        if 'error' in row:
            lines.append(f'| {row.get("sampling")} | {row.get("num_targets")} × '
                         f'{row.get("num_candidates")} | error: {row["error"]} '
                         '| | | | | | | | |')
            continue
        increase = row.get('structure_increase_bytes')
        lines.append(
            f'| {row["sampling"]} | {row["num_targets"]} × {row["num_candidates"]} | '
            f'{row["visible_pairs"]} | {_seconds(row["coverage_s"])} | '
            f'{_seconds(row["coverable_s"])} | {_seconds(row["oracle_s"])} | '
            f'{_seconds(row["structure_s"])} | {row["windows"]} | '
            f'{row["full_model_nonzeros"]} | {row["peak_rss_bytes"] / 2**20:.0f} MiB | '
            f'{"—" if increase is None else f"{increase / 2**20:.0f} MiB"}'
            f'{"" if row.get("peak_reset", True) else " (mark not reset: lifetime peak)"} |')
    lines.append('')
    for key, value in summary.items():
        if key.startswith('structure_') and isinstance(value, dict):
            name = key[len('structure_'):]
            if value.get('error'):
                head = (f'Largest {name} ({value["largest"]}): FAILED ({value["error"]}); '
                        f'target {summary["structure_target"]}: MISSED')
            else:
                head = (f'Largest {name} ({value["largest"]}): {value["seconds"]:.2f} s, peak '
                        f'RSS {value["peak_rss_gib"]:.2f} GiB, structure increase '
                        f'{value["increase_gib"]:.2f} GiB (target '
                        f'{summary["structure_target"]}: '
                        f'{"met" if value["met"] else "MISSED"})')
            errors = f', {value["errors"]} size(s) failed' if value.get('errors') else ''
            fit = ', '.join(value['fit_sizes'])
            lines.append(
                f'{head}{errors}; fitted over {fit}: time grows as '
                f'(T·C)^{value["time_slope"]:.2f}, the structure increase as '
                f'(T·C)^{value["memory_slope"]:.2f}.')
    lines += ['', f'Default exact solver (windows formulation, branch-and-cut), {where} '
              '("root node": the bound of the first node of the tree, with the '
              'reduced-cost fixing of the incumbent; "closed": that node left nothing open):',
              '',
              '"solve" is the wall-clock time of the `solve_exact` call: it includes the '
              'window oracle (`CutOracle`), the coverability check, the search and the '
              'checker; it excludes generating the instance, the visibility and coverage '
              '(`build_coverage`, built before and passed in), the process start and imports, '
              'and the untimed warm-up solve.  "search" is the part under the time limit.  '
              'An instance run more than once (paper size: three runs in its process) shows the '
              'median run in "solve" and its slowest run in "slowest".  "peak RSS" is the '
              "process's lifetime peak (ru_maxrss: generating the instance, the warm-up and "
              'every run included; the mark is not reset as in the structure table).', '',
              '| sampling | T × C | seed | status | sensors | lower bound | root LP | '
              'root node | gap | solve | slowest | search | limit | nodes | peak RSS |',
              '|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|']
    for row in result['ladder']:
        if 'error' in row:
            lines.append(f'| {row.get("sampling")} | {row.get("num_targets")} × '
                         f'{row.get("num_candidates")} | {row.get("seed")} | '
                         f'error: {row["error"]} | | | | | | | | | | | |')
            continue
        root, cut = row['root_lp_bound'], row.get('root_node_bound')
        lines.append(
            f'| {row["sampling"]} | {row["num_targets"]} × {row["num_candidates"]} | '
            f'{row["seed"]} | {row["status"]} | {row["sensors"]} | {row["lower_bound"]} | '
            f'{"" if root is None else f"{root:.2f}"} | '
            f'{_cut_bound(cut)} | {100 * row["gap"]:.1f} % | '
            f'{_seconds(row["solve_s"])} | '
            f'{_seconds(row["slowest_s"]) if row.get("runs", 1) > 1 else ""}'
            f'{"" if row.get("same_outcome", True) else " (runs differ)"} | '
            f'{_seconds(row["search_s"])} | '
            f'{row["time_limit_s"]:g} s | {row["nodes"]} | '
            f'{row["peak_rss_bytes"] / 2**20:.0f} MiB |')
    lines += ['', '| sampling | size | target | met | median | max | max gap | slowest run | '
              'instances with a run over |',
              '|---|---|---|---|---|---|---|---|---|']
    for row in result['targets']:
        gap = '' if row['max_gap'] is None else f'{100 * row["max_gap"]:.1f} %'
        lines.append(f'| {row["sampling"]} | {row["size"]} | {row["target"]} | {row["met"]} | '
                     f'{_seconds(row["median_solve_s"])} | {_seconds(row["max_solve_s"])} | '
                     f'{gap} | {_seconds(row["slowest_run_s"])} | {row["runs_over"]} |')
    lines += ['', 'An instance whose run failed (error) counts as a miss; median, max and gap '
              'are over the instances that ran.']
    lines += ['', 'Formulations side by side (same instances; time limit per run as listed):',
              '', '| sampling | T × C | seed | case | status | sensors | lower bound | solve | '
              'variables |', '|---|---|---|---|---|---|---|---|---|']
    for row in result['comparison']:
        if 'error' in row:
            lines.append(f'| {row.get("sampling")} | {row.get("num_targets")} × '
                         f'{row.get("num_candidates")} | {row.get("seed")} | {row.get("case")} | '
                         f'error: {row["error"]} | | | | |')
            continue
        lines.append(
            f'| {row["sampling"]} | {row["num_targets"]} × {row["num_candidates"]} | '
            f'{row["seed"]} | {row["case"]} | {row["status"]} | {row["sensors"]} | '
            f'{row["lower_bound"]} | {_seconds(row["solve_s"])} | {row["variables"]} |')
    lines += ['', '| sampling | T × C | seed | comparison | paper (solver) | fast case | '
              'speedup |',
              '|---|---|---|---|---|---|---|']
    for row in result['speedups']:
        if row.get('failed'):
            speedup = f'failed ({row["failed"]})'
        else:
            bound = '≥ ' if row['speedup_is_lower_bound'] else ''
            speedup = f'{bound}{row["speedup"]:.0f}×'
        paper = f'{_seconds(row["paper_s"])} {row["paper_status"] or ""}'.strip() or 'error'
        lines.append(
            f'| {row["sampling"]} | {row["num_targets"]} × {row["num_candidates"]} | '
            f'{row["seed"]} | {row["kind"]} | {paper} '
            f'({row["solver"]}) | {row["fast_case"]} {_seconds(row["fast_s"])}'
            f'{_rounds(row) if row["kind"] == "same solver" else ""} | {speedup} |')
    lines.append('')
    for key, value in summary.items():
        if not key.startswith('min_speedup_') or key.startswith('min_speedup_mip_ran_'):
            continue
        what, solver = key[len('min_speedup_'):].rsplit('_', 1)
        failed = summary.get(f'failed_pairs_{what}_{solver}', 0)
        failures = f'; {failed} pair(s) with a failed side' if failed else ''
        if not math.isnan(value):
            lines.append(f'Smallest speedup, {what.replace("_", " ")} with {solver}: '
                         f'{value:.0f}× (target ≥ {summary["speedup_target"]:g}×){failures}.')
        elif failed:
            lines.append(f'Smallest speedup, {what.replace("_", " ")} with {solver}: none '
                         f'measured{failures}.')
    lines.append('"≥" marks a paper-formulation run that hit its time limit; a fast side '
                 'that hit its limit gives no speedup (listed as failed).  In the "same '
                 'solver" rows the windows side shows its MIP rounds: "no MIP run" (0 rounds) '
                 'means the root LP (the HiGHS LP of this package) and the swap search proved '
                 'the optimum before the named MIP solver was called, so that row compares the '
                 'heuristics and bound of this package against the paper model on the named '
                 'solver, not the two formulations on the same MIP solver.')
    for key, value in summary.items():
        if key.startswith('min_speedup_mip_ran_') and not math.isnan(value):
            lines.append(f'Smallest same-solver speedup over the pairs where '
                         f'{key[len("min_speedup_mip_ran_"):]} ran (≥ 1 MIP round): '
                         f'{value:.0f}×.')
    return '\n'.join(lines)


def main() -> None:
    """Print the figures as markdown (and write them as JSON with ``--json``)."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--quick', action='store_true',
                        help='smaller sizes, fewer seeds, in-process (about a minute)')
    parser.add_argument('--sampling', choices=SAMPLINGS, action='append',
                        help='instance family (repeatable; default: all)')
    parser.add_argument('--json', metavar='PATH', help='also write the raw rows as JSON')
    args = parser.parse_args()
    result = run(quick=args.quick, samplings=args.sampling or SAMPLINGS)
    if args.json:
        write_atomic(args.json, json.dumps(result, indent=1, default=str) + '\n')
    print(markdown(result))


if __name__ == '__main__':
    main()
