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
Directional cameras: what a field of view below 2π costs the exact solver, and in cameras.

The paper-size rooms of ``benchmarks.instances`` (65 targets × 80 candidate locations,
constrained model, D* = 0.4 m, α* = π/4, uniform sampling) with omnidirectional cameras and
with 120° and 90° ones (6 and 8 headings per location: 480 and 640 candidates), each solved
by ``solve(algorithm='exact')`` end to end (coverage, model, search, checker), one run per
seed.  Before the first timed room of each field of view the process solves a tiny room
with those cameras, untimed (``benchmarks.instances.warm_up_instance``): the first exact solve
of a process pays its one-off set-up, which had made seed 0 of 360° (the first row) several
times slower than the same solve a second time.  No target: the figures say how time and
camera count grow with narrower views.

``python benchmarks/bench_directional.py [--quick]`` prints a markdown table.
"""

import argparse
import math
from pathlib import Path
import statistics
import sys
import time
from typing import Any, Dict, List

if __package__ in (None, ''):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.instances import (  # noqa: E402
    make_benchmark_instance, warm_up_instance, with_field_of_view)
from sensor_placement_ros.core.placement import solve, STATUS_OPTIMAL  # noqa: E402

#: Fields of view [rad]: 0 = omnidirectional.
FIELDS_OF_VIEW_RAD = (0.0, 2.0 * math.pi / 3.0, math.pi / 2.0)
SEEDS = range(5)
QUICK_SEEDS = range(2)
TIME_LIMIT_S = 60.0


def directional_instance(seed: int, field_of_view_rad: float):
    """Return the paper-size uniform room of ``seed`` with cameras of that field of view."""
    return with_field_of_view(make_benchmark_instance(65, 80, seed=seed, sampling='uniform'),
                              field_of_view_rad)


def run(quick: bool = False) -> Dict[str, Any]:
    """Solve every room at every field of view; return the rows and medians per view."""
    rows: List[Dict[str, Any]] = []
    for field_of_view in FIELDS_OF_VIEW_RAD:
        solve(warm_up_instance(field_of_view), algorithm='exact', time_limit_s=TIME_LIMIT_S)
        for seed in QUICK_SEEDS if quick else SEEDS:
            instance = directional_instance(seed, field_of_view)
            started = time.perf_counter()
            result = solve(instance, algorithm='exact', time_limit_s=TIME_LIMIT_S)
            rows.append({'field_of_view_deg': round(math.degrees(field_of_view)) or 360,
                         'seed': seed, 'num_targets': instance.num_targets,
                         'num_candidates': instance.num_candidates,
                         'headings': instance.num_headings,
                         'solve_s': time.perf_counter() - started,
                         'sensors': result.num_sensors, 'lower_bound': result.lower_bound,
                         'optimal': result.status == STATUS_OPTIMAL,
                         'valid': bool(result.check.valid)})
    summary = {}
    for degrees in sorted({row['field_of_view_deg'] for row in rows}, reverse=True):
        chosen = [row for row in rows if row['field_of_view_deg'] == degrees]
        summary[f'median_solve_s_{degrees}deg'] = statistics.median(
            row['solve_s'] for row in chosen)
        summary[f'median_sensors_{degrees}deg'] = statistics.median(
            row['sensors'] for row in chosen)
        summary[f'optimal_{degrees}deg'] = f'{sum(row["optimal"] for row in chosen)} of ' \
                                           f'{len(chosen)}'
    return {'rows': rows, 'summary': summary}


def markdown(result: Dict[str, Any]) -> str:
    """Render the result as a markdown table."""
    lines = ['| field of view | seed | candidates (× headings) | exact solve | sensors | '
             'lower bound | optimal | valid |', '|---|---|---|---|---|---|---|---|']
    for row in result['rows']:
        lines.append(f'| {row["field_of_view_deg"]}° | {row["seed"]} | '
                     f'{row["num_candidates"]} (× {row["headings"]}) | '
                     f'{row["solve_s"] * 1e3:.0f} ms | {row["sensors"]} | '
                     f'{row["lower_bound"]} | {row["optimal"]} | {row["valid"]} |')
    return '\n'.join(lines)


def main() -> None:
    """Command line: print the markdown table."""
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument('--quick', action='store_true', help='two seeds per field of view')
    print(markdown(run(quick=parser.parse_args().quick)))


if __name__ == '__main__':
    main()
