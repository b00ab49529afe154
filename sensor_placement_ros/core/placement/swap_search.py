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
A weighted swap search that gives the exact solver its first incumbents.

The exact search prunes a node once its LP bound exceeds (incumbent − 1), so an incumbent of
optimal size saves most of the tree.  This search keeps k sensors and minimises the weight of
the targets they leave uncovered: each move swaps one placed sensor for one candidate that sees
a random uncovered target (the swap with the least uncovered weight after it, recently moved
sensors being tabu), and every target left uncovered gains weight, which steers the search out
of local minima.  Whenever the k sensors cover everything, it records them and drops the sensor
whose loss weighs least.  The greedy start can take a priority per candidate (the exact solver
passes the root LP's y values) that breaks its near ties and orders its pruning.

For candidate p, ``partners(p)[t, c]`` says whether (p, c) is a valid pair for target t; the
covered targets of a placement P are those where some p ∈ P has a partner in P.  For the
angle-window models partners come from the orientations (with pair_is_valid's 1e-9 rad
tolerance), and from ``Coverage.pair_valid`` where the two may round apart (at the window's
edges, at a zero gap), so that they are exactly the valid pairs; otherwise from
``Coverage.pair_valid``.  A move's cost needs, for every placed
sensor i, the targets that only pairs with i cover: they follow from the pair counts
``total[t, j]`` = Σ_{p ∈ P} partners(p)[t, j] of the placed j (k·T numbers, no k·T·k array
when partners are symmetric, as they are for the window models).  Every placement it returns
is confirmed by the exact check of :class:`~.cuts.CutOracle`.
"""

from collections import OrderedDict
import math
import time
from typing import Optional, Tuple

import numpy as np

from .cuts import CutOracle
from ..models import window_lower_edge

__all__ = ['SwapSearch', 'GREEDY_PRIORITY_WEIGHT']

#: Weight of the priority (e.g. the root LP's y) in the greedy's gain; a completed pair is 1000.
GREEDY_PRIORITY_WEIGHT = 100.0
#: How far the orientation gap of a pair and pair_is_valid's angle test may round apart [rad]
#: (both are within a few 1e-16 of the true angle).
ROUNDING_RAD = 1e-12
#: Up to this many (sensor, target) numbers (k · T) a move's costs are evaluated densely: at
#: paper size (k ≈ 10, T = 65) 118 against 149 µs a move over the 20 benchmark rooms (argmin
#: by method included); at 500 × 300 and beyond the sparse evaluation is 1.4-3.4x faster.
DENSE_COST_MAX_ELEMENTS = 2000


def _edge_of_window(gap: np.ndarray, alpha: float, u_star_edge: bool) -> np.ndarray:
    """
    Return where the orientation test of a pair may disagree with Coverage.pair_valid.

    That is within :data:`ROUNDING_RAD` of pair_is_valid's angle threshold
    :func:`~sensor_placement_ros.core.models.window_lower_edge` (α* − 1e-9, never below the
    1e-9 rad of collinear); with ``u_star_edge`` (the range model's U*, tested on
    U = 1/|sin|, not on the angle) anywhere from there up to α* + ROUNDING_RAD.

    """
    low = window_lower_edge(alpha)
    lower = low - ROUNDING_RAD
    upper = max(alpha, low) + ROUNDING_RAD if u_star_edge else low + ROUNDING_RAD
    # (lower, upper) as one comparison.
    return np.abs(gap - 0.5 * (lower + upper)) < 0.5 * (upper - lower)


class SwapSearch:
    """Greedy start plus tabu swap search on k sensors; see the module docstring."""

    def __init__(self, oracle: CutOracle, seed: int = 0,
                 cache_bytes: int = 256 * 2**20) -> None:
        self.oracle = oracle
        coverage = oracle.coverage
        self.visible = coverage.visible
        self.num_targets, self.num_candidates = self.visible.shape
        self.window_only = coverage.window_only
        # Window partners are symmetric by construction; other models are not assumed to be.
        self.symmetric = bool(coverage.window_only)
        self.orientation = np.mod(coverage.directions_rad, np.pi)
        self.alpha = coverage.min_angle_rad
        instance = coverage.instance
        self._u_star_edge = bool(instance.model.angle_only
                                 and math.isfinite(instance.max_uncertainty))
        self.rng = np.random.default_rng(seed)
        self._cache: 'OrderedDict[int, np.ndarray]' = OrderedDict()
        self._cache_limit = max(8, cache_bytes // max(1, self.visible.size))
        self.iterations = 0
        self.best = np.zeros(0, dtype=np.int64)
        self.stall = 0

    def partners(self, candidate: int) -> np.ndarray:
        """Return the (T, C) int8 matrix: (candidate, c) is a valid pair for target t."""
        cached = self._cache.get(candidate)
        if cached is not None:
            self._cache.move_to_end(candidate)
            return cached
        seen = self.visible[:, candidate]
        result = np.zeros(self.visible.shape, dtype=np.int8)
        rows = np.flatnonzero(seen)
        if len(rows):
            columns = np.arange(self.num_candidates)
            if self.window_only:
                gap = np.abs(self.orientation[rows] - self.orientation[rows, candidate][:, None])
                gap = np.minimum(gap, np.pi - gap)
                # A zero gap (a duplicate, or the target between or beyond both on one
                # line) never triangulates, whatever α* (pair_is_valid's rule).
                valid = (gap >= window_lower_edge(self.alpha)) & self.visible[rows]
                # Where the orientations and pair_is_valid's cross products may round apart,
                # Coverage.pair_valid decides, so that partners are exactly the valid pairs.
                near = _edge_of_window(gap, self.alpha, self._u_star_edge)
                if near.any():
                    row, column = np.nonzero(near)
                    valid[row, column] = self.oracle.coverage.pair_valid(
                        rows[row], columns[column], np.full(len(row), candidate))
            else:
                valid = self.oracle.coverage.pair_valid(rows[:, None], columns[None, :],
                                                        np.full((1, 1), candidate))
            valid[:, candidate] = False
            result[rows] = valid
        self._cache[candidate] = result
        if len(self._cache) > self._cache_limit:
            self._cache.popitem(last=False)
        return result

    def greedy(self, priority: Optional[np.ndarray] = None) -> np.ndarray:
        """
        Return a valid placement: add the candidate completing most pairs, then prune.

        Ties (and near ties) go to the candidate of highest ``priority`` in [0, 1] (such as
        the root LP's y values), then to the one that sees most open targets.

        """
        bonus = np.zeros(self.num_candidates) if priority is None else \
            GREEDY_PRIORITY_WEIGHT * np.clip(np.asarray(priority, dtype=float), 0.0, 1.0)
        placed = []
        total = np.zeros(self.visible.shape, dtype=np.int16)
        covered = np.zeros(self.num_targets, dtype=bool)
        coverable = np.zeros(self.num_targets, dtype=bool)
        coverable[self.oracle.entry_target] = True
        while not covered[coverable].all() and len(placed) < self.num_candidates:
            open_rows = ~covered & coverable
            gain = (total[open_rows] > 0).sum(axis=0) * 1000.0 \
                + self.visible[open_rows].sum(axis=0) + bonus \
                + self.rng.random(self.num_candidates)
            gain[placed] = -1.0
            best = int(np.argmax(gain))
            placed.append(best)
            total += self.partners(best)
            covered = (total[:, placed] > 0).any(axis=1)
        return self.prune(np.array(placed), priority)

    def _covered(self, total: np.ndarray, placed: list) -> np.ndarray:
        return (total[:, placed] > 0).any(axis=1)

    def prune(self, placed: np.ndarray, priority: Optional[np.ndarray] = None) -> np.ndarray:
        """Drop sensors whose removal keeps every covered target covered (low priority first)."""
        placed = [int(p) for p in placed]
        total = np.zeros(self.visible.shape, dtype=np.int16)
        for p in placed:
            total += self.partners(p)
        covered = self._covered(total, placed)
        rank = self.visible[:, placed].sum(axis=0).astype(float)
        if priority is not None:
            rank = np.asarray(priority, dtype=float)[placed] + 1e-6 * rank
        for p in [placed[i] for i in np.argsort(rank, kind='stable')]:
            rest = [q for q in placed if q != p]
            without = total - self.partners(p)
            if (self._covered(without, rest) | ~covered).all():
                placed, total = rest, without
        return np.array(sorted(placed), dtype=np.int64)

    def begin(self, placed: np.ndarray) -> None:
        """Start (or restart) the search from the valid placement ``placed``."""
        self.best = np.array(sorted(int(p) for p in placed), dtype=np.int64)
        self._coverable = np.zeros(self.num_targets, dtype=bool)
        self._coverable[self.oracle.entry_target] = True
        self._current = [int(p) for p in self.best]
        self._stack = np.stack([self.partners(p) for p in self._current])
        self._total = self._stack.sum(axis=0, dtype=np.int16)
        self._placed = np.zeros(self.num_candidates, dtype=bool)
        self._placed[self._current] = True
        self._weight = np.where(self._coverable, 1.0, 0.0)
        self._removed_at = np.full(self.num_candidates, -10**9)
        self._added_at = np.full(self.num_candidates, -10**9)
        self._iteration = 0
        self.stall = 0
        self._state = None
        if len(self._current) > 2:
            self._drop_one()

    def _drop_one(self) -> None:
        lost, _ = self._lost(self._total, self._current)
        loss = lost.astype(float) @ self._weight + 1e-6 * self.rng.random(len(self._current))
        index = int(np.argmin(loss))
        self._removed_at[self._current[index]] = self._iteration
        self._placed[self._current[index]] = False
        self._total = self._total - self._stack[index]
        del self._current[index]
        self._stack = np.delete(self._stack, index, axis=0)
        self._state = None

    def improve(self, placed: np.ndarray, target_size: int, deadline: float,
                max_stall: int = 4000, on_found=None) -> np.ndarray:
        """Search for smaller covers from ``placed`` (see :meth:`run`); return the best."""
        self.begin(placed)
        return self.run(target_size, deadline, max_stall, on_found)

    def run(self, target_size: int, deadline: float, max_stall: int = 4000,
            on_found=None, tabu_add: int = 3, tabu_remove: int = 1,
            max_moves: Optional[int] = None, return_on_found: bool = False) -> np.ndarray:
        """
        Continue the search; return the smallest valid cover found so far.

        Stops at ``target_size`` sensors (a proven lower bound), at ``deadline`` (monotonic
        seconds), once ``max_stall`` moves in a row found no smaller cover, or after
        ``max_moves`` moves of this call, or (``return_on_found``) once it has found a smaller
        cover, so that the caller can set new limits; the next call continues the same
        search.  Each move
        focuses on one uncovered target (at random): among the candidates that see it, it
        makes the swap that leaves the least uncovered weight.

        """
        coverable = self._coverable
        last = math.inf if max_moves is None else self.iterations + max_moves
        while len(self._current) >= 2 and len(self.best) > target_size \
                and self.stall < max_stall and self.iterations < last \
                and time.monotonic() < deadline:
            self._iteration += 1
            self.iterations += 1
            self.stall += 1
            iteration = self._iteration
            current = self._current
            # The previous move left (lost, covered) of this placement; use them once.
            state, self._state = self._state, None
            lost, covered = state if state is not None else self._lost(self._total, current)
            open_targets = np.flatnonzero(~covered & coverable)
            if len(open_targets) == 0:
                candidate = np.array(sorted(current), dtype=np.int64)
                if len(self.oracle.uncovered(candidate)) == 0:
                    self.best = candidate
                    self.stall = 0
                    if on_found is not None:
                        on_found(candidate)
                    if len(candidate) <= target_size:
                        break
                    self._drop_one()
                    if return_on_found:
                        break
                    continue
                open_targets = np.flatnonzero(coverable)
            # lost[i, t]: t is uncovered once sensor i is removed (or is uncovered now).
            lost |= ~covered[None, :]
            lost &= coverable[None, :]
            focus = open_targets[self.rng.integers(len(open_targets))]
            usable = self.visible[focus] & ~self._placed \
                & (self._removed_at <= iteration - tabu_add)
            columns = np.flatnonzero(usable)
            allowed = self._added_at[current] <= iteration - tabu_remove
            if len(columns) == 0 or not allowed.any():
                self._removed_at[:] = -10**9
                self._added_at[:] = -10**9
                continue
            cost = self._cost(lost, columns)
            cost[~allowed, :] = np.inf
            cost += 1e-4 * self.rng.random(cost.shape, dtype=np.float32)
            index, column = divmod(int(cost.argmin()), cost.shape[1])
            self._swap(int(index), int(columns[column]), iteration)
            self._state = self._lost(self._total, self._current)
            self._weight[~self._state[1] & coverable] += 1.0
        return self.best

    def _cost(self, lost: np.ndarray, columns: np.ndarray) -> np.ndarray:
        """
        Return the (k, len(columns)) float32 cost of swapping sensor i for candidate c.

        cost[i, c] is the weight of the targets lost without sensor i that adding c does not
        rescue; c rescues t if it has a partner at t among the sensors but i.  The dense
        evaluation (all k × T × len(columns) numbers in few numpy calls; small placements) and
        the sparse one (only the lost (i, t)) give the same array: the weights are whole
        numbers, so their float32 sums are exact in any order while they stay below 2**24.

        """
        total, stack = self._total, self._stack
        if lost.size <= DENSE_COST_MAX_ELEMENTS:
            partners_left = total[None, :, columns] - stack[:, :, columns]
            lost_weight = lost * self._weight.astype(np.float32)
            return np.matmul(lost_weight[:, None, :],
                             (partners_left <= 0).astype(np.float32))[:, 0, :]
        rows, targets = np.nonzero(lost)
        cost = np.zeros((len(stack), len(columns)), dtype=np.float32)
        if len(rows):
            partners_left = total[targets][:, columns] - stack[rows, targets][:, columns]
            values = np.where(partners_left > 0, np.float32(0.0),
                              self._weight[targets].astype(np.float32)[:, None])
            counts = np.bincount(rows, minlength=len(stack))
            present = np.flatnonzero(counts)
            starts = np.cumsum(counts[present]) - counts[present]
            cost[present] = np.add.reduceat(values, starts, axis=0)
        return cost

    def _swap(self, index: int, candidate: int, iteration: int) -> None:
        """Replace the sensor at ``index`` of the current placement by ``candidate``."""
        old = self._current[index]
        self._removed_at[old] = iteration
        self._added_at[candidate] = iteration
        self._placed[old] = False
        self._placed[candidate] = True
        new = self.partners(candidate)
        # In place: the search owns this array (begin() and _drop_one() make new ones).
        self._total -= self._stack[index]
        self._total += new
        self._stack[index] = new
        self._state = None
        self._current[index] = candidate

    def _lost(self, total: np.ndarray, current: list) -> Tuple[np.ndarray, np.ndarray]:
        """
        Return ((k, T) lost, (T,) covered): t is covered, but not without sensor i.

        ``total[t, j]`` counts the placed sensors that pair with j at t, so the ordered valid
        pairs among the placement number Σ_j total[t, j] over placed j, and those that
        involve sensor i number total[t, i] plus i's own partners among the placement.

        """
        mine = total[:, current].astype(np.int32)
        pairs = mine.sum(axis=1)
        if self.symmetric:
            with_i = 2 * mine.T
        else:
            with_i = mine.T + self._stack[:, :, current].sum(axis=2, dtype=np.int32)
        covered = pairs > 0
        return covered[None, :] & (with_i >= pairs[None, :]), covered
