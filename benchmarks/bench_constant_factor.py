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
Speed of the constant-factor placement (paper Section III) on a large open workspace.

A 100 m × 100 m workspace sampled at 0.25 m (401 × 401 = 160,801 targets); target: the
paper's algorithm (k = 1) in under 1 s with U ≤ α·U* (α = 6 on these explicit targets) for
U* = 25 m² (R = 5 m) and for smaller R, down to U* = 0.01 m² (2R = 0.2 m, below the grid
spacing: every target is a center, the case that took 4–5 s while selectCenters ran one
Python iteration per center); "ok" needs both.  The k = 7 trade-off
(α = 1.5, β = 21) is timed for information.  Each time is the median over repeats of the
whole ``constant_factor_placement`` call; ``select_centers`` alone is timed too.
``achieved / U*`` is the largest own-disk U over the targets divided by U*, an upper bound
on U(S, W)/U*; ``cameras / |C|`` is the count against the proven lower bound |C|.  Run
with ``python benchmarks/bench_constant_factor.py``; it prints a markdown table.
"""

import math
import statistics
import time
from typing import Any, Dict, List

import numpy as np

from sensor_placement_ros.core.placement.constant_factor import (
    constant_factor_placement, select_centers)

SIDE_M = 100.0
SPACING_M = 0.25
TARGET_S = 1.0
#: (U* [m²], k): R = 5 m, 2 m, 1 m and 0.1 m with the paper's k = 1, and k = 7 for
#: information.
CASES = ((25.0, 1), (4.0, 1), (1.0, 1), (0.01, 1), (25.0, 7), (1.0, 7))


def workspace_targets() -> np.ndarray:
    """Return the 0.25 m grid over the 100 m × 100 m square (boundary included)."""
    axis = np.linspace(0.0, SIDE_M, int(round(SIDE_M / SPACING_M)) + 1)
    grid_x, grid_y = np.meshgrid(axis, axis)
    return np.column_stack([grid_x.ravel(), grid_y.ravel()])


def meets_target(row: Dict[str, Any]) -> bool:
    """
    Judge a k = 1 row: under :data:`TARGET_S` and achieved U within α·U*; other k: True.

    α is the row's ``uncertainty_factor`` (6 here), with the package's 1e-12 tolerance of
    U ≤ U* for rounding.
    """
    if row['k'] != 1:
        return True     # for information: no target
    return bool(row['time_ms'] < TARGET_S * 1e3
                and row['achieved_over_U*'] <= row['uncertainty_factor'] * (1.0 + 1e-12))


def _median_s(function, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        started = time.perf_counter()
        function()
        times.append(time.perf_counter() - started)
    return statistics.median(times)


def run(quick: bool = False) -> Dict[str, Any]:
    """Time every case; return the rows and the workspace size."""
    targets = workspace_targets()
    repeat = 2 if quick else 7
    rows: List[Dict[str, Any]] = []
    for threshold, k in CASES:
        radius = math.sqrt(threshold)
        placement = constant_factor_placement(targets, threshold, k)  # warm-up and figures
        total_s = _median_s(lambda: constant_factor_placement(targets, threshold, k), repeat)
        select_s = _median_s(lambda: select_centers(targets, radius), repeat)
        cameras = len(placement.sensors)
        rows.append({
            'num_targets': len(targets),
            'U*_m2': threshold,
            'R_m': radius,
            'k': k,
            'time_ms': total_s * 1e3,
            'select_centers_ms': select_s * 1e3,
            'centers': placement.lower_bound,
            'cameras': cameras,
            'cameras_per_center': cameras / placement.lower_bound,
            'count_factor': placement.count_factor,
            'achieved_over_U*': placement.achieved_uncertainty / threshold,
            'uncertainty_factor': placement.uncertainty_factor,
        })
        rows[-1]['within_target'] = meets_target(rows[-1])
    return {'num_targets': len(targets), 'spacing_m': SPACING_M, 'side_m': SIDE_M,
            'target_s': TARGET_S, 'rows': rows}


def markdown(result: Dict[str, Any]) -> str:
    """Render the result as a markdown table."""
    lines = [
        f'{result["side_m"]:g} m × {result["side_m"]:g} m at {result["spacing_m"]:g} m: '
        f'{result["num_targets"]:,} targets; target for k = 1: < {result["target_s"]:g} s '
        'and achieved U / U* ≤ α ("ok" needs both).',
        '',
        '| U* [m²] | R [m] | k | time | selectCenters | centers (≤ OPT) | cameras | '
        'cameras / centers (β) | achieved U / U* (α) | ok |',
        '|---|---|---|---|---|---|---|---|---|---|',
    ]
    for row in result['rows']:
        ok = ('yes' if row['within_target'] else 'NO') if row['k'] == 1 else ''
        lines.append(
            f'| {row["U*_m2"]:g} | {row["R_m"]:g} | {row["k"]} | {row["time_ms"]:.0f} ms | '
            f'{row["select_centers_ms"]:.0f} ms | {row["centers"]} | {row["cameras"]} | '
            f'{row["cameras_per_center"]:.2f} ({row["count_factor"]}) | '
            f'{row["achieved_over_U*"]:.3f} ({row["uncertainty_factor"]:.3g}) | {ok} |')
    return '\n'.join(lines)


def main() -> None:
    """Print the figures as a markdown table."""
    print(markdown(run()))


if __name__ == '__main__':
    main()
