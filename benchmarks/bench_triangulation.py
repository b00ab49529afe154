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
Speed of the triangulation core (issue 5 targets).

* ``batch_triangulate_pairs`` on 100,000 random well-posed pairs: target < 100 ms.
* ``triangulate_pair`` (one closed-form fix with covariance): target < 50 us.
* ``triangulate`` with 4 bearings (Gauss-Newton), for information (no target).

Each figure is the median over repeats measured with ``timeit``.  Run with
``python benchmarks/bench_triangulation.py``; it prints the markdown table that
``run_all.py`` reports (:func:`markdown`: each figure, its target and whether it is met).
"""

import math
import statistics
import timeit
from typing import Dict

import numpy as np

from sensor_placement_ros.core.triangulation import (
    batch_triangulate_pairs, bearing_rad, triangulate, triangulate_pair)

BATCH_SIZE = 100_000
BATCH_TARGET_MS = 100.0
PAIR_TARGET_US = 50.0


def _median_seconds(stmt, number: int, repeat: int) -> float:
    times = timeit.repeat(stmt, number=number, repeat=repeat)
    return statistics.median(times) / number


def _batch_inputs(rng: np.random.Generator, m: int):
    targets = rng.uniform(-20.0, 20.0, (m, 2))
    phi_a = rng.uniform(-math.pi, math.pi, m)
    phi_b = phi_a + rng.uniform(0.3, math.pi - 0.3, m)
    a = targets - rng.uniform(1.0, 30.0, (m, 1)) * np.c_[np.cos(phi_a), np.sin(phi_a)]
    b = targets - rng.uniform(1.0, 30.0, (m, 1)) * np.c_[np.cos(phi_b), np.sin(phi_b)]
    return (a, bearing_rad(a, targets) + rng.normal(0, 1e-3, m),
            b, bearing_rad(b, targets) + rng.normal(0, 1e-3, m), targets)


def run() -> Dict[str, float]:
    """Measure and return the figures (times in ms / us, plus the batch's valid fraction)."""
    rng = np.random.default_rng(0)
    a, ta, b, tb, _ = _batch_inputs(rng, BATCH_SIZE)
    _, _, valid = batch_triangulate_pairs(a, ta, b, tb, 1e-3, 1e-3)
    batch_s = _median_seconds(
        lambda: batch_triangulate_pairs(a, ta, b, tb, 1e-3, 1e-3), number=1, repeat=15)

    sa, sb = (float(a[0, 0]), float(a[0, 1])), (float(b[0, 0]), float(b[0, 1]))
    ta0, tb0 = float(ta[0]), float(tb[0])
    pair_s = _median_seconds(
        lambda: triangulate_pair(sa, ta0, sb, tb0, 1e-3, 1e-3), number=2000, repeat=15)
    sa_np, sb_np = a[0].copy(), b[0].copy()
    pair_np_s = _median_seconds(
        lambda: triangulate_pair(sa_np, ta[0], sb_np, tb[0], 1e-3, 1e-3),
        number=2000, repeat=15)

    target = np.array([1.0, 2.0])
    sensors = np.array([[-8.0, -3.0], [9.0, -4.0], [7.0, 10.0], [-6.0, 9.0]])
    theta = bearing_rad(sensors, target) + rng.normal(0, 1e-3, 4)
    fix = triangulate(sensors, theta, 1e-3)
    n_ray_s = _median_seconds(lambda: triangulate(sensors, theta, 1e-3), number=200, repeat=9)
    return {
        'batch_pairs': float(BATCH_SIZE),
        'batch_valid_fraction': float(valid.mean()),
        'batch_ms': batch_s * 1e3,
        'batch_ns_per_pair': batch_s * 1e9 / BATCH_SIZE,
        'pair_us': pair_s * 1e6,
        'pair_numpy_args_us': pair_np_s * 1e6,
        'n_ray_4_us': n_ray_s * 1e6,
        'n_ray_4_iterations': float(fix.iterations),
    }


def markdown(result: Dict[str, float]) -> str:
    """Render :func:`run`'s figures as a markdown table with the targets and verdicts."""
    r = result
    rows = [
        (f'batch_triangulate_pairs, {int(r["batch_pairs"]):,} pairs', f'{r["batch_ms"]:.1f} ms',
         f'< {BATCH_TARGET_MS:.0f} ms', r['batch_ms'] < BATCH_TARGET_MS),
        ('  per pair', f'{r["batch_ns_per_pair"]:.0f} ns', '', None),
        ('  valid fraction', f'{r["batch_valid_fraction"]:.4f}', '1.0', None),
        ('triangulate_pair (float args)', f'{r["pair_us"]:.1f} us', f'< {PAIR_TARGET_US:.0f} us',
         r['pair_us'] < PAIR_TARGET_US),
        ('triangulate_pair (numpy args)', f'{r["pair_numpy_args_us"]:.1f} us',
         f'< {PAIR_TARGET_US:.0f} us', r['pair_numpy_args_us'] < PAIR_TARGET_US),
        (f'triangulate, 4 bearings ({int(r["n_ray_4_iterations"])} GN steps)',
         f'{r["n_ray_4_us"]:.0f} us', '', None),
    ]
    lines = ['| case | median | target | ok |', '|---|---|---|---|']
    for name, value, target, ok in rows:
        mark = '' if ok is None else ('yes' if ok else 'NO')
        lines.append(f'| {name} | {value} | {target} | {mark} |')
    return '\n'.join(lines)


def main() -> None:
    """Print the figures as a markdown table."""
    print(markdown(run()))


if __name__ == '__main__':
    main()
