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
Measure where the windows LP's gap sits: local rank rows and a half-room decomposition.

Two lower bounds on one seeded benchmark room, beside the windows LP bound (the full
windows model, every maximal window row written out):

* local rank rows: for the targets R within ``radius_m`` of each target, Σ_{C(R)} y ≥ opt(R),
  where C(R) are the candidates that see a target of R and opt(R) is the optimum of R's rows
  alone (a HiGHS MIP); the LP with all of them;
* a Lagrangian decomposition over the two halves of the room (targets at x < 0.5 m and
  x ≥ 0.5 m): max over cost splits c_left + c_right = 1 of the sum of the halves' MIP optima
  at those costs, by subgradient steps; every step's value is a valid lower bound.  Its limit
  is the LP over the intersection of the two halves' integer hulls.

This is a study, not a benchmark with a target (``run_all.py`` does not run it; the README's
exact-placement section quotes its figures).  Example::

    python benchmarks/bound_study.py --sampling grid --targets 65 --candidates 80 --seed 2

"""

import argparse
from pathlib import Path
import sys
import time
from typing import List, Sequence, Tuple

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from benchmarks.instances import make_benchmark_instance  # noqa: E402
import numpy as np  # noqa: E402
from sensor_placement_ros.core.coverage import build_coverage  # noqa: E402
from sensor_placement_ros.core.placement.cuts import CutOracle  # noqa: E402

#: A row: (candidate indices, lower bound of their sum).
Row = Tuple[np.ndarray, float]


def windows_model(oracle: CutOracle) -> Tuple[List[Row], np.ndarray]:
    """Return the full windows model's rows and the target of each row."""
    rows: List[Row] = []
    owners: List[int] = []
    starts, index = oracle.cover_rows(np.arange(oracle.num_targets))
    for target in range(oracle.num_targets):
        rows.append((index[starts[target]:starts[target + 1]], 2.0))
        owners.append(target)
    entries = np.flatnonzero(oracle.maximal)
    starts, index = oracle.window_rows(entries)
    for k, entry in enumerate(entries):
        rows.append((index[starts[k]:starts[k + 1]], 1.0))
        owners.append(int(oracle.entry_target[entry]))
    return rows, np.asarray(owners)


def solve(num_candidates: int, rows: Sequence[Row], costs: np.ndarray,
          integer: bool) -> Tuple[float, np.ndarray]:
    """Return (optimum, y) of min costs·y over the rows, 0 ≤ y ≤ 1 (integral with ``integer``)."""
    import highspy
    highs = highspy.Highs()
    highs.setOptionValue('output_flag', False)
    columns = np.arange(num_candidates, dtype=np.int32)
    highs.addVars(num_candidates, np.zeros(num_candidates), np.ones(num_candidates))
    highs.changeColsCost(num_candidates, columns, np.asarray(costs, dtype=float))
    for support, low in rows:
        highs.addRow(low, highspy.kHighsInf, len(support), support.astype(np.int32),
                     np.ones(len(support)))
    if integer:
        highs.setOptionValue('mip_rel_gap', 0.0)
        highs.changeColsIntegrality(num_candidates, columns,
                                    np.full(num_candidates, highspy.HighsVarType.kInteger))
    highs.run()
    return float(highs.getObjectiveValue()), np.round(highs.getSolution().col_value)


def local_rank_bound(instance, oracle: CutOracle, radius_m: float) -> Tuple[float, int]:
    """Return (LP bound with the local rank rows of ``radius_m``, how many rows were added)."""
    rows, owners = windows_model(oracle)
    count = oracle.num_candidates
    ones = np.ones(count)
    points = instance.targets
    extra: List[Row] = []
    for center in range(oracle.num_targets):
        members = np.flatnonzero(np.hypot(*(points - points[center]).T) <= radius_m)
        own = [rows[i] for i in np.flatnonzero(np.isin(owners, members))]
        relaxed, _ = solve(count, own, ones, integer=False)
        optimum, _ = solve(count, own, ones, integer=True)
        if optimum > relaxed + 1e-6:
            support = np.flatnonzero(oracle.coverage.visible[members].any(axis=0))
            extra.append((support, optimum))
    bound, _ = solve(count, rows + extra, ones, integer=False)
    return bound, len(extra)


def half_room_bound(instance, oracle: CutOracle, steps: int,
                    target_value: float) -> List[Tuple[int, float, float]]:
    """
    Return (step, best bound so far, seconds) of a subgradient run on the half-room split.

    ``target_value`` is the Polyak step's aim (above the optimum); the step size halves
    after ten steps without a better bound.

    """
    rows, owners = windows_model(oracle)
    count = oracle.num_candidates
    left = instance.targets[:, 0] < 0.5
    halves = [[rows[i] for i in np.flatnonzero(np.isin(owners, np.flatnonzero(side)))]
              for side in (left, ~left)]
    costs = np.full((2, count), 0.5)
    best, scale, stalled = -np.inf, 1.0, 0
    history = []
    started = time.perf_counter()
    for step in range(steps):
        solved = [solve(count, half, costs[k], integer=True) for k, half in enumerate(halves)]
        value = sum(optimum for optimum, _ in solved)
        placements = np.array([placement for _, placement in solved])
        if value > best + 1e-9:
            best, stalled = value, 0
        else:
            stalled += 1
            if stalled >= 10:
                scale, stalled = scale / 2.0, 0
        history.append((step, best, time.perf_counter() - started))
        direction = placements - placements.mean(axis=0)
        norm = float((direction ** 2).sum())
        if norm < 1e-12:
            break  # both halves chose the same placement: the bound is that placement's cost
        costs = costs + scale * (target_value - value) / norm * direction
    return history


def main(argv: Sequence[str] = ()) -> int:
    """Print the windows LP bound, local rank bounds and the half-room bound of one room."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--sampling', default='grid', choices=('grid', 'uniform'))
    parser.add_argument('--targets', type=int, default=65)
    parser.add_argument('--candidates', type=int, default=80)
    parser.add_argument('--seed', type=int, default=2)
    parser.add_argument('--radii', type=float, nargs='*', default=[0.1, 0.2, 0.3, 0.4],
                        help='local rank radii [m]')
    parser.add_argument('--steps', type=int, default=200, help='subgradient steps')
    args = parser.parse_args(list(argv) or None)
    instance = make_benchmark_instance(args.targets, args.candidates, args.seed,
                                       sampling=args.sampling)
    oracle = CutOracle(build_coverage(instance))
    rows, _ = windows_model(oracle)
    ones = np.ones(oracle.num_candidates)
    relaxed, _ = solve(oracle.num_candidates, rows, ones, integer=False)
    optimum, _ = solve(oracle.num_candidates, rows, ones, integer=True)
    print(f'{instance.name}: windows LP {relaxed:.4f}, optimum {optimum:.0f}', flush=True)
    for radius in args.radii:
        bound, added = local_rank_bound(instance, oracle, radius)
        print(f'local rank rows within {radius} m: {added} rows, LP {bound:.4f}', flush=True)
    for step, best, seconds in half_room_bound(instance, oracle, args.steps, optimum + 0.5):
        if step % 20 == 0 or step == args.steps - 1:
            print(f'half-room step {step}: bound {best:.4f} ({seconds:.1f} s)', flush=True)
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
