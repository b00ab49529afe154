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
Branch-and-cut for the y-only placement model, with HiGHS solving the LPs.

min Σ y_c over y ∈ {0, 1}^C subject to the rows of :mod:`.cuts`.  The LP holds only an
*active set* of rows: cover rows and window rows are separated over all targets at once
whenever the LP solution violates them (at most one window per target per round, the most
violated first), and rows that are slack at the end of two nodes in a row leave the LP again
(the oracle re-adds them when needed), except rows that are nonbasic in the stored basis of an
open node: those stay, so that backtracking to that node always restarts from its parent's
basis.  At an integral LP solution the placement is checked exactly with
``Coverage.pair_valid``; each target it leaves uncovered yields a lazy cut (a maximal invalid
set) kept in a pool, so the search is exact for every model, windows or not.

With ``HALF_CUTS`` (off by default, see there for the measurements), once the cover and window
rows hold, {0, 1/2}-Chvátal–Gomory cuts of the active rows (:mod:`.half_cuts`) tighten the LP:
a few rounds at the root node of the tree (after the incumbent search, so they stop as soon as
the bound meets it) and one round at the nodes down to ``HALF_CUT_MAX_DEPTH``.  They are
globally valid and pooled: a cut that leaves the LP comes back whenever the LP solution
violates it again.  :meth:`BranchAndCut.root_bound` is the bound before these cuts.

The tree is searched depth first, the branch y_j = 1 first.  It branches on the y_j with the
best pseudo-cost score: each solved child records its LP gain per unit of the change of y_j,
and the score of a fractional y_j is the product of the estimated gains of its two children
(each capped at the gap to the cut-off); y_j never branched on count with the average gain,
so the first choices are the most fractional (strong branching to initialise the
pseudo-costs, at every node or only at the top, measured slower).  The objective is integral,
so a node is pruned once its LP bound exceeds (incumbent − 1); reduced costs fix variables
against the same cut-off (y_j = 0 when LP + d_j > incumbent − 1).  On a time limit the proven
lower bound is the smallest bound among the open nodes (and those being solved).

From ``PARALLEL_MIN_CANDIDATES`` candidates up, ``threads`` workers search the tree at once
(:func:`default_threads`).  Each has its own LP (the others start as copies of the first's
root LP: rows, bounds, basis) and its own depth-first stack; a worker whose stack is empty
takes the shallowest node of the fullest other stack, solves it from its own LP's current
basis, and the owner releases the taken node's pinned rows.  The incumbent, the pseudo-costs,
the reduced-cost fixings and the node count are shared under one lock; the LPs and the
separation run outside it, and HiGHS releases the GIL while it solves, which is most of the
work.  The lower bound counts the nodes being solved as well as the open ones.

This is ours rather than a MIP solver's because the rows are exponentially many but separate
in microseconds, and because the HiGHS MIP exposes no lazy-constraint callback: a solver that
needs every row up front (or one restart per round of lazy rows) spends its time on rows that
never bind.
"""

from dataclasses import dataclass, field
import math
import os
import threading
import time
from typing import Callable, Dict, List, Optional, Tuple

import numpy as np

from .cuts import CutOracle
from .half_cuts import separate_half_cuts

__all__ = ['BranchAndCut', 'BranchAndCutOutcome', 'default_threads', 'lp_threads', 'run_lp']

#: LP values closer than this to 0 or 1 count as integral.
_INTEGRAL_TOLERANCE = 1e-6
#: Separation rounds of cover and window rows at a node other than the root (integral LP
#: solutions are always checked and cut exactly, whatever this is).  With pseudo-cost
#: branching, mid set (250x150-1000x500) 31-37 s at 2, 30-33 s at 1, 46 s at 4; grid
#: 1000x500 seed 0 33 s at 2, 25 s at 1.
NODE_SEPARATION_ROUNDS = 1
#: Rows added per separation round (the most violated first).
ROWS_PER_ROUND = 100
#: {0, 1/2}-Chvátal–Gomory cuts (:mod:`.half_cuts`) of the active rows: True, False, or None
#: for instances of at least HALF_CUT_MIN_CANDIDATES candidates.  At paper size (80
#: candidates) they cut the nodes ~5x but the total over 20 instances grew ~7 % (1.05 s
#: against 0.975 s, 4-5 runs each); at 150 candidates (250 targets, 5 seeds per sampling)
#: grid 20.9 s -> 14.8 s and uniform 2.22 s -> 1.61 s, at grid 500x300 seed 2 25.9 s -> 20 s.
#: The bounds of the instances that time out (grid 500x300 seed 1: 11, uniform 2000x800
#: seed 0: 16) did not move.  Those figures were with most-fractional branching; with the
#: pseudo-costs and the small LP (rows out after two slack nodes) they no longer pay, so the
#: default is off: mid set (250x150-1000x500) 27.5 and 32.4 s off against 31.1 and 34.6 s on,
#: grid 1000x500 seeds 0 and 1 22.7 / 42.5 s against 26.3 / 58.4 s, grid 2000x800 20.7 and
#: 16.0 s against 18.8 and 18.3 s.
HALF_CUTS: Optional[bool] = False
HALF_CUT_MIN_CANDIDATES = 150
#: Half-cut rounds at the root and at other nodes (0 turns them off there), cuts per round,
#: least violation.
HALF_CUT_ROOT_ROUNDS = 20
HALF_CUT_NODE_ROUNDS = 1
HALF_CUTS_PER_ROUND = 50
#: Nodes deeper than this separate no new half cuts (pooled ones still come back).
HALF_CUT_MAX_DEPTH = 10
HALF_CUT_MIN_VIOLATION = 1e-3
#: A node stops its half-cut rounds once the last this many raised its bound by less than
#: HALF_CUT_STALL_GAIN.
HALF_CUT_STALL_ROUNDS = 3
HALF_CUT_STALL_GAIN = 0.01
#: HighsBasisStatus.kBasic as an int.
_BASIC = 1
#: Rows that stay slack at the end of more nodes than this leave the LP (unless a stored
#: basis needs them).  With the bases pinned, a small LP pays: mid set (250x150-1000x500)
#: 52-55 s at 3, 43-47 s at 1, 41-47 s at 0; grid 1000x500 seed 0 64 s at 3, 55 s at 1.
_MAX_ROW_AGE = 1
#: Threads of the tree search (None: the cores this process may use, at most
#: MAX_TREE_THREADS) for instances of at least PARALLEL_MIN_CANDIDATES candidates; smaller
#: trees are searched by one thread (their nodes take well under a millisecond).  On 2
#: cores, 2 threads against 1: grid 500x300 seed 2 7.6 -> 4.1 s, grid 1000x500 seed 1
#: 34.9 -> 22.5 s; 3 threads were slower than 2 (4.7 / 25.7 s against 4.0 / 21.1 s).
TREE_THREADS: Optional[int] = None
MAX_TREE_THREADS = 2
PARALLEL_MIN_CANDIDATES = 150
#: A node stops separating cover and window rows after this many rounds (its LP bound is
#: still valid; integral solutions are always checked exactly).
_MAX_SEPARATION_ROUNDS = 100


# The 'threads' option of the LPs' HiGHS objects.  HiGHS makes one thread scheduler per process
# at its first run, with that run's count, and fails every later run that asks for another
# count (model status 'Not Set').  One thread: the dual simplex of these LPs is serial, so a
# scheduler with workers would only hold idle threads in the solver process.  After another
# HiGHS model made the scheduler first (a PuLP HiGHS MIP, a user's own model), 0 ("whatever
# the scheduler has") is the count that runs.
_lp_threads = [1]


def lp_threads() -> int:
    """Return the 'threads' option to give a new HiGHS LP (see :func:`run_lp`)."""
    return _lp_threads[0]


def run_lp(highs) -> None:
    """
    Run a HiGHS LP made with :func:`lp_threads`; return once it has run.

    A run refused because the process's thread scheduler has another thread count is
    repeated with the option 0 ("whatever the scheduler has"), which new LPs then take too.

    """
    import highspy
    status = highs.run()
    if status == highspy.HighsStatus.kError and \
            highs.getModelStatus() == highspy.HighsModelStatus.kNotset and \
            highs.getOptionValue('threads')[1] != 0:
        _lp_threads[0] = 0
        highs.setOptionValue('threads', 0)
        highs.run()


@dataclass
class BranchAndCutOutcome:
    """What the search proved: the best placement (candidate indices) and a lower bound."""

    placement: Optional[np.ndarray]
    lower_bound: int
    proven: bool
    timed_out: bool
    root_bound: float
    stats: Dict[str, float] = field(default_factory=dict)


class _ActiveLp:
    """The LP relaxation with an active set of rows (cover, window and lazy rows)."""

    KIND_COVER, KIND_WINDOW, KIND_LAZY, KIND_HALF = 0, 1, 2, 3

    def __init__(self, oracle: CutOracle, useful: np.ndarray) -> None:
        import highspy
        self._highspy = highspy
        self.oracle = oracle
        count = oracle.num_candidates
        highs = highspy.Highs()
        highs.setOptionValue('output_flag', False)
        highs.setOptionValue('presolve', 'off')
        highs.setOptionValue('solver', 'simplex')
        highs.setOptionValue('simplex_dual_edge_weight_strategy', 2)
        highs.setOptionValue('threads', lp_threads())
        highs.addVars(count, np.zeros(count), useful.astype(float))
        highs.changeColsCost(count, np.arange(count, dtype=np.int32), np.ones(count))
        self.highs = highs
        self.useful = useful
        # HighsBasisStatus by int value, for restore().
        self._statuses = [highspy.HighsBasisStatus(value) for value in range(5)]
        self.kind = np.zeros(0, dtype=np.int8)
        self.ref = np.zeros(0, dtype=np.int64)
        self.age = np.zeros(0, dtype=np.int64)
        self.row_id = np.zeros(0, dtype=np.int64)
        self.low = np.zeros(0)
        self._next_row_id = 0
        # Per row id: how many open nodes hold a basis in which the row is nonbasic.  Such
        # rows stay in the LP (purge skips them), so that those bases still fit.
        self._pins = np.zeros(0, dtype=np.int64)
        self.half_pool: List[Tuple[np.ndarray, np.ndarray, int]] = []
        self.half_keys: set = set()
        self.in_half = np.zeros(0, dtype=bool)
        self._half_csr: Optional[Tuple[np.ndarray, ...]] = None
        self.half_rounds = 0
        self.half_time_s = 0.0
        self.restores = 0
        self.restore_failures = 0
        self.in_cover = np.zeros(oracle.num_targets, dtype=bool)
        self.in_window = np.zeros(len(oracle.entry_target), dtype=bool)
        self.pool: List[np.ndarray] = []
        self._pool_number: Dict[bytes, int] = {}
        self.in_pool = np.zeros(0, dtype=bool)
        self._pool_csr: Optional[Tuple[np.ndarray, np.ndarray]] = None
        self.lower = np.zeros(count)
        self.upper = useful.astype(float)
        self.solves = 0
        self.iterations = 0
        self.rows_added = 0
        self.lp_time_s = 0.0

    def set_bounds(self, lower: np.ndarray, upper: np.ndarray) -> None:
        changed = np.flatnonzero((lower != self.lower) | (upper != self.upper)).astype(np.int32)
        if len(changed):
            self.highs.changeColsBounds(len(changed), changed, lower[changed], upper[changed])
        self.lower = lower.copy()
        self.upper = upper.copy()

    def solve(self, time_left_s: float) -> Optional[Tuple[float, np.ndarray, np.ndarray]]:
        """Return (objective, y, reduced costs), or None if infeasible / out of time."""
        highs = self.highs
        # HiGHS measures its time limit against the run time accumulated over all runs.
        highs.setOptionValue('time_limit',
                             float(highs.getRunTime()) + max(1e-3, float(time_left_s)))
        started = time.perf_counter()
        run_lp(highs)
        self.lp_time_s += time.perf_counter() - started
        self.solves += 1
        # Two values of the info rather than getInfo(), which copies every record (~10 µs).
        self.iterations += int(highs.getInfoValue('simplex_iteration_count')[1])
        if highs.getModelStatus() != self._highspy.HighsModelStatus.kOptimal:
            return None
        solution = highs.getSolution()
        values = np.clip(np.asarray(solution.col_value, dtype=float), 0.0, 1.0)
        return (float(highs.getInfoValue('objective_function_value')[1]), values,
                np.asarray(solution.col_dual, dtype=float))

    def status_name(self) -> str:
        return self.highs.modelStatusToString(self.highs.getModelStatus())

    def _add(self, kinds: np.ndarray, refs: np.ndarray, lows: np.ndarray,
             starts: np.ndarray, index: np.ndarray,
             coefficients: Optional[np.ndarray] = None) -> None:
        if len(kinds) == 0:
            return
        inf = self._highspy.kHighsInf
        if coefficients is None:
            coefficients = np.ones(len(index))
        self.highs.addRows(len(kinds), lows, np.full(len(kinds), inf), len(index),
                           starts[:-1].astype(np.int32), index.astype(np.int32),
                           np.asarray(coefficients, dtype=float))
        self.low = np.concatenate([self.low, np.asarray(lows, dtype=float)])
        self.kind = np.concatenate([self.kind, kinds])
        self.ref = np.concatenate([self.ref, refs])
        self.age = np.concatenate([self.age, np.zeros(len(kinds), dtype=np.int64)])
        self.row_id = np.concatenate([self.row_id, self._next_row_id + np.arange(len(kinds))])
        self._next_row_id += len(kinds)
        self.rows_added += len(kinds)
        if len(self._pins) < self._next_row_id:
            grown = np.zeros(max(self._next_row_id, 2 * len(self._pins)), dtype=np.int64)
            grown[:len(self._pins)] = self._pins
            self._pins = grown

    def add_oracle_rows(self, entries: np.ndarray, targets: np.ndarray) -> int:
        entries = entries[~self.in_window[entries]]
        targets = targets[~self.in_cover[targets]]
        if len(entries) + len(targets) == 0:
            return 0
        starts, index = self.oracle.rows(entries, targets)
        kinds = np.concatenate([np.full(len(entries), self.KIND_WINDOW, dtype=np.int8),
                                np.full(len(targets), self.KIND_COVER, dtype=np.int8)])
        lows = np.concatenate([np.ones(len(entries)), np.full(len(targets), 2.0)])
        self._add(kinds, np.concatenate([entries, targets]), lows, starts, index)
        self.in_window[entries] = True
        self.in_cover[targets] = True
        return len(kinds)

    def add_lazy(self, target: int, support: np.ndarray) -> bool:
        """
        Add a lazy cut to the LP, and to the pool if it is new; False if the LP holds it.

        A pooled cut that left the LP comes back: the cut of an uncovered integral solution
        is violated by it, so it can never be in the LP already.

        """
        support = np.unique(np.asarray(support, dtype=np.int64))
        number = self._pool_number.get(support.tobytes())
        if number is None:
            number = len(self.pool)
            self._pool_number[support.tobytes()] = number
            self.pool.append(support)
            self.in_pool = np.append(self.in_pool, False)
            self._pool_csr = None
        elif self.in_pool[number]:
            return False
        self._add(np.array([self.KIND_LAZY], dtype=np.int8), np.array([number]), np.ones(1),
                  np.array([0, len(support)], dtype=np.int64), support)
        self.in_pool[number] = True
        return True

    def separate_pool(self, values: np.ndarray, tolerance: float = 1e-6) -> int:
        """Re-add pooled lazy cuts that the LP solution violates; return how many."""
        if not self.pool:
            return 0
        if self._pool_csr is None:
            lengths = np.array([len(row) for row in self.pool])
            self._pool_csr = (np.concatenate([[0], np.cumsum(lengths)[:-1]]),
                              np.concatenate(self.pool))
        starts, index = self._pool_csr
        activity = np.add.reduceat(values[index], starts) if len(index) else \
            np.zeros(len(starts))
        violated = np.flatnonzero((activity < 1.0 - tolerance) & ~self.in_pool)
        if len(violated):
            supports = [self.pool[cut] for cut in violated]
            lengths = np.array([len(support) for support in supports], dtype=np.int64)
            self._add(np.full(len(violated), self.KIND_LAZY, dtype=np.int8), violated,
                      np.ones(len(violated)), np.concatenate([[0], np.cumsum(lengths)]),
                      np.concatenate(supports))
            self.in_pool[violated] = True
        return len(violated)

    def _add_half(self, cuts: List[Tuple[np.ndarray, np.ndarray, int]]) -> None:
        lengths = np.array([len(cut[0]) for cut in cuts], dtype=np.int64)
        self._add(np.full(len(cuts), self.KIND_HALF, dtype=np.int8),
                  np.array([cut[3] for cut in cuts], dtype=np.int64),
                  np.array([float(cut[2]) for cut in cuts]),
                  np.concatenate([[0], np.cumsum(lengths)]),
                  np.concatenate([cut[0] for cut in cuts]),
                  np.concatenate([cut[1] for cut in cuts]))
        self.in_half[[cut[3] for cut in cuts]] = True

    def readd_half(self, values: np.ndarray, min_violation: float) -> int:
        """Re-add pooled {0, 1/2}-cuts that the LP solution violates; return how many."""
        if self._half_csr is None or len(self._half_csr[3]) != len(self.half_pool):
            lengths = np.array([len(cut[0]) for cut in self.half_pool])
            self._half_csr = (np.concatenate([[0], np.cumsum(lengths)[:-1]]),
                              np.concatenate([cut[0] for cut in self.half_pool]),
                              np.concatenate([cut[1] for cut in self.half_pool]),
                              np.array([cut[2] for cut in self.half_pool], dtype=float))
        starts, index, coefficients, rhs = self._half_csr
        activity = np.add.reduceat(coefficients * values[index], starts)
        violated = np.flatnonzero((activity < rhs - min_violation) & ~self.in_half)
        readd = [self.half_pool[number] + (int(number),) for number in violated]
        if readd:
            self._add_half(readd)
        return len(readd)

    def separate_half(self, values: np.ndarray, limit: int, min_violation: float) -> int:
        """
        Add new violated {0, 1/2}-cuts of the active rows; return how many.

        The cuts combine rows that are valid for every 0/1 placement (cover, window and lazy
        rows; not earlier half cuts, so every cut has rank 1), so they are globally valid and
        pooled like the lazy cuts.

        """
        started = time.perf_counter()
        try:
            if self.num_rows == 0:
                return 0
            self.half_rounds += 1
            # Rank-1 cuts only: half cuts of half cuts grow dense with large coefficients.
            rows = np.flatnonzero(self.kind != self.KIND_HALF).astype(np.int32)
            _, starts, index, entries = self.highs.getRowsEntries(len(rows), rows)
            starts = np.concatenate([np.asarray(starts, dtype=np.int64), [len(index)]])
            index = np.asarray(index, dtype=np.int64)
            entries = np.rint(np.asarray(entries)).astype(np.int64)
            low = np.rint(self.low[rows]).astype(np.int64)
            cuts = separate_half_cuts(starts, index, entries, low, values,
                                      min_violation=min_violation, max_cuts=limit)
            new = []
            for columns, coefficients, rhs in cuts:
                key = (columns.tobytes(), coefficients.tobytes(), rhs)
                if key in self.half_keys:
                    continue
                self.half_keys.add(key)
                self.half_pool.append((columns, coefficients, rhs))
                new.append((columns, coefficients, rhs, len(self.half_pool) - 1))
            if new:
                self.in_half = np.concatenate([self.in_half, np.zeros(len(new), dtype=bool)])
                self._add_half(new)
            return len(new)
        finally:
            self.half_time_s += time.perf_counter() - started

    def purge(self) -> None:
        """Drop rows slack at the end of more than ``_MAX_ROW_AGE`` nodes, unless pinned."""
        if len(self.kind) == 0:
            return
        activity = np.asarray(self.highs.getSolution().row_value, dtype=float)
        if len(activity) != len(self.kind):
            return
        self.age = np.where(activity - self.low > 1e-6, self.age + 1, 0)
        drop = np.flatnonzero((self.age > _MAX_ROW_AGE) & (self._pins[self.row_id] == 0))
        if len(drop) == 0:
            return
        self.highs.deleteRows(len(drop), drop.astype(np.int32))
        kinds, refs = self.kind[drop], self.ref[drop]
        self.in_window[refs[kinds == self.KIND_WINDOW]] = False
        self.in_cover[refs[kinds == self.KIND_COVER]] = False
        self.in_pool[refs[kinds == self.KIND_LAZY]] = False
        self.in_half[refs[kinds == self.KIND_HALF]] = False
        keep = np.ones(len(self.kind), dtype=bool)
        keep[drop] = False
        self.kind, self.ref, self.age = self.kind[keep], self.ref[keep], self.age[keep]
        self.low = self.low[keep]
        self.row_id = self.row_id[keep]

    def snapshot(self) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        """
        Return the current basis as (column status, row ids, row status) int8 arrays.

        Every row is Σ a·y ≥ low with no upper bound, so its status is basic or at its lower
        bound (kLower): the row statuses follow from the basic variables (one numpy array)
        rather than from the basis's list of enum objects, the slowest part of this call.

        """
        highs = self.highs
        columns = np.array([status.value for status in highs.getBasis().col_status],
                           dtype=np.int8)
        found, basic = highs.getBasicVariables()
        if found != self._highspy.HighsStatus.kOk:
            rows = np.array([status.value for status in highs.getBasis().row_status],
                            dtype=np.int8)
        else:
            basic = np.asarray(basic, dtype=np.int64)
            rows = np.zeros(len(self.row_id), dtype=np.int8)     # kLower
            rows[-1 - basic[basic < 0]] = _BASIC
        return columns, self.row_id.copy(), rows

    def pin(self, snapshot: Tuple[np.ndarray, np.ndarray, np.ndarray], count: int) -> None:
        """Keep the rows that are nonbasic in ``snapshot`` for ``count`` more open nodes."""
        _, ids, statuses = snapshot
        # Row ids are unique, so a plain fancy-index update counts each once (as np.add.at).
        self._pins[ids[statuses != _BASIC]] += count

    def restore(self, snapshot: Tuple[np.ndarray, np.ndarray, np.ndarray]) -> bool:
        """
        Install a basis taken by :meth:`snapshot` on the current rows; False if it does not fit.

        Rows added since are basic; the basis fits when the basic count still equals the
        number of rows, i.e. when every row deleted since was basic in it, which
        :meth:`pin` ensures for the bases of open nodes.

        """
        columns, ids, statuses = snapshot
        rows = np.ones(len(self.row_id), dtype=np.int8)
        if len(ids):
            where = np.minimum(np.searchsorted(ids, self.row_id), len(ids) - 1)
            found = ids[where] == self.row_id
            rows[found] = statuses[where[found]]
        if np.count_nonzero(columns == _BASIC) + np.count_nonzero(rows == _BASIC) != len(rows):
            self.restore_failures += 1
            return False
        table = self._statuses
        basis = self._highspy.HighsBasis()
        basis.col_status = [table[v] for v in columns.tolist()]
        basis.row_status = [table[v] for v in rows.tolist()]
        basis.valid = True
        # Not alien: the basis is one HiGHS had (with basic rows added or deleted since, which
        # keeps it nonsingular), so it need not be factorised (and checked) here as well as by
        # the next run.
        basis.alien = False
        ok = self.highs.setBasis(basis) == self._highspy.HighsStatus.kOk
        self.restores += ok
        self.restore_failures += not ok
        return ok

    def clone(self) -> '_ActiveLp':
        """
        Return a copy of this LP (rows, bounds, basis, lazy-cut pool) on its own HiGHS.

        The copy shares nothing mutable with the original, so another thread can solve it;
        no open node holds a basis of it yet, so none of its rows is pinned.

        """
        twin = _ActiveLp(self.oracle, self.useful)
        twin.highs.passModel(self.highs.getLp())
        twin.highs.setBasis(self.highs.getBasis())
        for name in ('kind', 'ref', 'age', 'row_id', 'low', 'in_cover', 'in_window', 'in_pool',
                     'in_half', 'lower', 'upper'):
            setattr(twin, name, getattr(self, name).copy())
        twin._next_row_id = self._next_row_id
        twin._pins = np.zeros_like(self._pins)
        twin.pool = list(self.pool)
        twin._pool_number = dict(self._pool_number)
        twin.half_pool = list(self.half_pool)
        twin.half_keys = set(self.half_keys)
        return twin

    @property
    def num_rows(self) -> int:
        return len(self.kind)


class _Node:
    """
    An open node: 0/1 bounds of the candidates, a lower bound and the parent's basis.

    The bound is the larger of the parent's LP bound and the parent's own node bound.

    """

    __slots__ = ('bound', 'lower', 'upper', 'basis', 'depth', 'branch')

    def __init__(self, bound: float, lower: np.ndarray, upper: np.ndarray,
                 basis: Optional[Tuple[np.ndarray, np.ndarray, np.ndarray]],
                 depth: int, branch: Optional[Tuple[int, int, float]] = None) -> None:
        self.bound = bound
        self.lower = lower
        self.upper = upper
        self.basis = basis
        self.depth = depth
        # (variable, side 0 = down / 1 = up, change of the variable's LP value)
        self.branch = branch


class _Worker:
    """One thread of the search: its own LP, its depth-first stack and the node it solves."""

    def __init__(self, lp: _ActiveLp, rng: np.random.Generator) -> None:
        self.lp = lp
        self.rng = rng
        self.open: List[_Node] = []
        # The child just created: the LP still holds its parent's basis.
        self.warm: Optional[_Node] = None
        self.current: Optional[_Node] = None
        # Bases of nodes another worker took from this stack: their pins are released by
        # this worker (only it touches its LP).
        self.released: List[Tuple[np.ndarray, np.ndarray, np.ndarray]] = []
        self.steals = 0
        # Statistics of the nodes this worker solved (summed by BranchAndCut.stats).
        self.separation_time_s = 0.0
        self.check_time_s = 0.0
        self.lazy_rounds = 0


def default_threads(num_candidates: int) -> int:
    """Return the tree's threads for an instance: TREE_THREADS, or 1 below the size limit."""
    if num_candidates < PARALLEL_MIN_CANDIDATES:
        return 1
    if TREE_THREADS is not None:
        return max(1, int(TREE_THREADS))
    try:
        cores = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        cores = os.cpu_count() or 1
    return max(1, min(MAX_TREE_THREADS, cores))


class BranchAndCut:
    """
    Exact search for the smallest valid placement over the oracle's candidates.

    ``progress`` receives one line per new incumbent and a status line every few seconds.
    ``threads`` (default :func:`default_threads`) workers search the tree at once.

    """

    def __init__(self, oracle: CutOracle, deadline: float,
                 progress: Optional[Callable[[str], None]] = None,
                 rows_per_round: Optional[int] = None, lazy_cuts_per_round: int = 20,
                 seed: int = 0, mip_gap: float = 0.0, threads: Optional[int] = None) -> None:
        self.oracle = oracle
        self.deadline = deadline
        self.progress = progress
        self.rows_per_round = ROWS_PER_ROUND if rows_per_round is None else rows_per_round
        self.lazy_cuts_per_round = lazy_cuts_per_round
        self.seed = seed
        self.mip_gap = float(mip_gap)
        self.threads = default_threads(oracle.num_candidates) if threads is None \
            else max(1, int(threads))
        useful = np.zeros(oracle.num_candidates, dtype=bool)
        useful[oracle.entry_candidate] = True
        self.useful = useful
        self.lp = _ActiveLp(oracle, useful)
        self._workers = [_Worker(self.lp, np.random.default_rng(seed))]
        # One lock guards the open stacks, the incumbent and the pseudo-costs; the LPs and
        # the separation run outside it (HiGHS releases the GIL while it solves).
        self._lock = threading.RLock()
        self._wake = threading.Condition(self._lock)
        self.incumbent: Optional[np.ndarray] = None
        self.upper = math.inf
        self.nodes = 0
        # Time of the incumbent checks of offer(); the workers keep their own figures.
        self.check_time_s = 0.0
        self.max_open = 0
        self._last_report = time.monotonic()
        self._started = False
        self._root_bound: Optional[float] = None
        self._root_reduced: Optional[np.ndarray] = None
        self._root_values: Optional[np.ndarray] = None
        self._root_node_bound: Optional[float] = None
        self._fixed_zero = np.zeros(oracle.num_candidates, dtype=bool)
        self._fixed_one = np.zeros(oracle.num_candidates, dtype=bool)
        self._slice_end: Optional[float] = None
        # Pseudo-costs: LP gain per unit change of y_j summed, and counted, per side.
        self._gain_sum = np.zeros((2, oracle.num_candidates))
        self._gain_count = np.zeros((2, oracle.num_candidates), dtype=np.int64)

    def _say(self, message: str) -> None:
        if self.progress is not None:
            self.progress(message)

    def offer(self, placement: np.ndarray, source: str) -> bool:
        """Take a placement (candidate indices) as incumbent if it is valid and smaller."""
        placement = np.unique(np.asarray(placement, dtype=np.int64))
        if len(placement) >= self.upper:
            return False
        started = time.perf_counter()
        uncovered = self.oracle.uncovered(placement)
        with self._lock:
            self.check_time_s += time.perf_counter() - started
            if len(uncovered) or len(placement) >= self.upper:
                return False
            self.incumbent = placement
            self.upper = len(placement)
            self._say(f'incumbent {len(placement)} sensors ({source})')
            self._fix_globally()
            return True

    def _fix_globally(self) -> None:
        """Fix variables by the root LP's reduced costs against the current cut-off."""
        if self._root_reduced is None or not math.isfinite(self.upper):
            return
        slack = self._goal() - 1.0 - self._root_bound
        self._fixed_zero |= self._root_reduced > slack + 1e-7
        self._fixed_one |= self.useful & (self._root_reduced < -(slack + 1e-7))

    def _half_cuts(self) -> bool:
        if HALF_CUTS is None:
            return self.oracle.num_candidates >= HALF_CUT_MIN_CANDIDATES
        return bool(HALF_CUTS)

    def _half_cut_rounds(self, depth: int) -> int:
        """
        Return the {0, 1/2}-cut rounds a node at ``depth`` of the tree may run.

        The root's rounds wait for the tree (the incumbent then ends them once the bound
        reaches it), so :meth:`root_bound` stays the bound of the plain LP.

        """
        if not self._half_cuts() or depth > HALF_CUT_MAX_DEPTH:
            return 0
        return HALF_CUT_ROOT_ROUNDS if depth == 0 else HALF_CUT_NODE_ROUNDS

    def _goal(self) -> float:
        """Return the lower bound that closes the requested gap for the incumbent."""
        if not math.isfinite(self.upper):
            return math.inf
        return float(math.ceil(self.upper * (1.0 - self.mip_gap) - 1e-9))

    def _cutoff(self) -> float:
        return self._goal() - 1.0 + 1e-6

    def _time_left(self) -> float:
        """Return the seconds left of the current slice (of the whole search outside one)."""
        end = self.deadline if self._slice_end is None else self._slice_end
        return end - time.monotonic()

    def _deadline_left(self) -> float:
        return self.deadline - time.monotonic()

    def _solve_node(self, worker: _Worker, lower: np.ndarray, upper: np.ndarray, basis=None,
                    half_limit: int = 0):
        """
        Solve one node's LP with separation to a fixpoint.

        Returns ('infeasible' | 'pruned' | 'integral' | 'fractional' | 'timeout', bound, y, d).
        Only the deadline interrupts a node, not the end of a slice: the tree's path does not
        depend on where the slices fall (nor, then, on the machine's speed at the moment).

        """
        lp = worker.lp
        # Rows leave the LP only between nodes: within a node the rows only grow, so the
        # separation loop below ends (there are finitely many rows).
        lp.purge()
        lp.set_bounds(lower, upper)
        if basis is not None:
            lp.restore(basis)
        rounds = 0
        half_rounds = 0
        half_bounds: List[float] = []
        while True:
            if self._deadline_left() <= 0.0:
                return 'timeout', -math.inf, None, None
            rounds += 1
            solved = lp.solve(self._deadline_left())
            if solved is None:
                status = lp.status_name()
                if 'nfeasible' in status:
                    return 'infeasible', math.inf, None, None
                if self._deadline_left() <= 0.0 or 'ime limit' in status:
                    return 'timeout', -math.inf, None, None
                raise RuntimeError(f'HiGHS could not solve a node LP: {status}')
            bound, values, reduced = solved
            if bound > self._cutoff():
                return 'pruned', bound, values, reduced
            started = time.perf_counter()
            added = 0
            if rounds <= (_MAX_SEPARATION_ROUNDS if self._root_bound is None
                          else NODE_SEPARATION_ROUNDS):
                entries, targets = self.oracle.separate(values, limit=self.rows_per_round,
                                                        rng=worker.rng)
                added = lp.add_oracle_rows(entries, targets)
                if added == 0:
                    added = lp.separate_pool(values)
                if added == 0 and lp.half_pool:
                    added = lp.readd_half(values, HALF_CUT_MIN_VIOLATION)
            worker.separation_time_s += time.perf_counter() - started
            if added:
                continue
            fractional = np.minimum(values, 1.0 - values)
            if fractional.max(initial=0.0) > _INTEGRAL_TOLERANCE:
                half_bounds.append(bound)
                stalled = len(half_bounds) > HALF_CUT_STALL_ROUNDS and \
                    bound - half_bounds[-1 - HALF_CUT_STALL_ROUNDS] < HALF_CUT_STALL_GAIN
                if half_rounds < half_limit and not stalled:
                    half_rounds += 1
                    if lp.separate_half(values, HALF_CUTS_PER_ROUND, HALF_CUT_MIN_VIOLATION):
                        continue
                    half_rounds = half_limit
                return 'fractional', bound, values, reduced
            placement = np.flatnonzero(values > 0.5)
            started = time.perf_counter()
            uncovered = self.oracle.uncovered(placement)
            new_cuts = 0
            for target in uncovered[:self.lazy_cuts_per_round]:
                support = self.oracle.lazy_cut(int(target), placement)
                new_cuts += lp.add_lazy(int(target), support)
            worker.check_time_s += time.perf_counter() - started
            if len(uncovered) == 0:
                return 'integral', bound, values, reduced
            worker.lazy_rounds += 1
            if new_cuts == 0:
                raise RuntimeError('an uncovered integral placement produced no new cut')

    def root_bound(self) -> Optional[float]:
        """Solve the root LP (rows separated to a fixpoint); None if out of time."""
        if self._root_bound is None:
            status, bound, values, reduced = self._solve_node(
                self._workers[0], np.zeros(self.oracle.num_candidates),
                self.useful.astype(float))
            if status == 'timeout':
                return None
            self._root_bound = bound
            if values is not None:
                self._root_values = values.copy()
            if reduced is not None and status == 'fractional':
                self._root_reduced = reduced.copy()
                self._fix_globally()
            self._say(f'root LP bound {bound:.4f} ({self.lp.num_rows} active rows, '
                      f'{self.lp.solves} LP solves)')
        return self._root_bound

    @property
    def root_values(self) -> Optional[np.ndarray]:
        """Return the root LP's y values (None before :meth:`root_bound` has solved it)."""
        return self._root_values

    def _pending(self) -> List[_Node]:
        """Return the nodes not yet solved: the open ones and those being solved."""
        with self._lock:
            return [node for worker in self._workers for node in worker.open] + \
                [worker.current for worker in self._workers if worker.current is not None]

    def lower_bound(self) -> float:
        """Return the proven lower bound so far (fractional; the optimum is at least its ceil)."""
        root = self._root_bound if self._root_bound is not None else -math.inf
        if not self._started:
            return root
        pending = self._pending()
        if not pending:
            return max(root, self._goal()) if self.incumbent is not None else math.inf
        open_bound = min(node.bound for node in pending)
        return max(root, min(open_bound, self._goal()))

    @property
    def finished(self) -> bool:
        """Return True when the tree is exhausted (the incumbent is then proven)."""
        return self._started and not self._pending()

    def _push(self, worker: _Worker, node: _Node) -> None:
        worker.open.append(node)
        self.max_open = max(self.max_open, sum(len(w.open) for w in self._workers))

    def run(self, until: Optional[float] = None) -> BranchAndCutOutcome:
        """
        Search until the tree is exhausted, the deadline, or ``until`` (monotonic seconds).

        A search stopped at ``until`` keeps its open nodes and continues on the next call.

        """
        self._slice_end = self.deadline if until is None else min(until, self.deadline)
        count = self.oracle.num_candidates
        if not self._started:
            self._started = True
            self._push(self._workers[0], _Node(-math.inf, np.zeros(count, dtype=np.int8),
                                               self.useful.astype(np.int8), None, 0))
        try:
            if self.threads > 1 and self._root_bound is not None:
                self._run_threads()
            else:
                self._work(self._workers[0])
        finally:
            self._slice_end = None
            for worker in self._workers:
                self._release_taken(worker)
        return self.outcome()

    def _run_threads(self) -> None:
        """Run the workers (the first in this thread) until the slice ends or the tree does."""
        while len(self._workers) < self.threads:
            # The LP of the first worker holds the root's rows and basis: a good start.
            self._workers.append(_Worker(self.lp.clone(),
                                         np.random.default_rng(self.seed + len(self._workers))))
        errors: List[BaseException] = []

        def work(worker: _Worker) -> None:
            try:
                self._work(worker)
            except BaseException as error:   # re-raised in the calling thread below
                with self._wake:
                    errors.append(error)
                    self._slice_end = -math.inf
                    self._wake.notify_all()

        others = [threading.Thread(target=work, args=(worker,), daemon=True)
                  for worker in self._workers[1:]]
        for thread in others:
            thread.start()
        work(self._workers[0])
        for thread in others:
            thread.join()
        if errors:
            raise errors[0]

    def _take(self, worker: _Worker) -> Optional[_Node]:
        """
        Return the worker's next node: its own stack's top, else another's shallowest.

        The other stack is the fullest; None when every stack is empty.  Call with the lock
        held.  A node taken from another worker loses its basis, which stays with its owner,
        who releases it.

        """
        if worker.open:
            return worker.open.pop()
        victim = max(self._workers, key=lambda other: len(other.open))
        if not victim.open:
            return None
        node = victim.open.pop(0)
        if node.basis is not None:
            victim.released.append(node.basis)
            node.basis = None
        worker.steals += 1
        return node

    def _release_taken(self, worker: _Worker) -> None:
        """Unpin the bases of the nodes other workers took from this one (lock held)."""
        while worker.released:
            worker.lp.pin(worker.released.pop(), -1)

    def _work(self, worker: _Worker) -> None:
        """Solve nodes from the worker's stack (or others') until the slice or the tree ends."""
        while True:
            with self._wake:
                self._release_taken(worker)
                node = None
                while node is None:
                    if self._time_left() <= 0.0:
                        return
                    node = self._take(worker)
                    if node is None:
                        if all(other.current is None for other in self._workers):
                            self._wake.notify_all()
                            return
                        self._wake.wait(timeout=max(1e-3, min(0.05, self._time_left())))
                if node.bound > self._cutoff() or node.lower[self._fixed_zero].any() \
                        or (node.upper[self._fixed_one] == 0).any():
                    self._release(worker, node)
                    continue
                worker.current = node
                lower = node.lower.astype(float)
                upper = node.upper.astype(float)
                upper[self._fixed_zero] = 0.0
                lower[self._fixed_one] = 1.0
            # The LP holds the parent's basis when the node is the child just created.
            basis = node.basis if node is not worker.warm else None
            worker.warm = None
            status, bound, values, reduced = self._solve_node(
                worker, lower, upper, basis, self._half_cut_rounds(node.depth))
            children = None
            if status == 'fractional':
                children = self._children(worker, node, lower, upper, bound, values, reduced)
            with self._wake:
                worker.current = None
                if status == 'timeout':
                    self._push(worker, node)
                    return
                self._release(worker, node)
                self.nodes += 1
                if node.branch is not None and status != 'infeasible':
                    variable, side, change = node.branch
                    self._gain_sum[side, variable] += max(0.0, bound - node.bound) / change
                    self._gain_count[side, variable] += 1
                if node.depth == 0 and self._root_node_bound is None:
                    self._root_node_bound = bound
                if status == 'integral':
                    self.offer(np.flatnonzero(values > 0.5), f'branch-and-cut node {self.nodes}')
                if children:
                    for child in children:
                        self._push(worker, child)
                    worker.warm = children[-1]
                self._wake.notify_all()
                self._report()

    def _release(self, worker: _Worker, node: _Node) -> None:
        """Unpin the rows of a node's basis: the node has been solved or discarded."""
        if node.basis is not None:
            worker.lp.pin(node.basis, -1)

    def _children(self, worker: _Worker, node, lower, upper, bound, values,
                  reduced) -> List[_Node]:
        """
        Fix by reduced costs, then return the children of the best-scored y_j (up last).

        The children hold the LP's basis (pinned once per child) and the larger of the
        node's LP bound and its parent's (both bound the node's whole subtree; the node's
        own LP can be weaker when rows its parent's LP had left it).

        """
        if math.isfinite(self.upper):
            # Reduced-cost fixing holds against this LP's own objective, not the parent's.
            slack = self._goal() - 1.0 - bound
            lower, upper = lower.copy(), upper.copy()
            upper[(lower == 0.0) & (reduced > slack + 1e-7)] = 0.0
            lower[(upper == 1.0) & (reduced < -(slack + 1e-7))] = 1.0
        fractional = np.minimum(values, 1.0 - values)
        fractional[lower == upper] = -1.0
        basis = worker.lp.snapshot()
        with self._lock:
            branch = self._choose(fractional, values, bound)
        lower8, upper8 = lower.astype(np.int8), upper.astype(np.int8)
        bound = max(bound, node.bound)
        if fractional[branch] <= _INTEGRAL_TOLERANCE:
            # Reduced-cost fixing moved every fractional variable: solve the node again.
            worker.lp.pin(basis, 1)
            return [_Node(bound, lower8, upper8, basis, node.depth)]
        worker.lp.pin(basis, 2)
        zero_upper = upper8.copy()
        zero_upper[branch] = 0
        one_lower = lower8.copy()
        one_lower[branch] = 1
        value = float(values[branch])
        return [_Node(bound, lower8, zero_upper, basis, node.depth + 1, (branch, 0, value)),
                _Node(bound, one_lower, upper8, basis, node.depth + 1, (branch, 1, 1.0 - value))]

    def _choose(self, fractional: np.ndarray, values: np.ndarray, bound: float) -> int:
        """Return the fractional y_j with the best pseudo-cost score (see the module docstring)."""
        candidates = np.flatnonzero(fractional > _INTEGRAL_TOLERANCE)
        if len(candidates) == 0:
            return int(np.argmax(fractional))
        counts = self._gain_count[:, candidates]
        known = self._gain_count.sum(axis=1)
        average = np.where(known > 0, self._gain_sum.sum(axis=1) / np.maximum(known, 1), 1.0)
        unit = np.where(counts > 0, self._gain_sum[:, candidates] / np.maximum(counts, 1),
                        average[:, None])
        down = unit[0] * values[candidates]
        up = unit[1] * (1.0 - values[candidates])
        gap = self._cutoff() - bound
        if math.isfinite(gap) and gap > 0.0:
            down, up = np.minimum(down, gap), np.minimum(up, gap)
        score = np.maximum(down, 1e-6) * np.maximum(up, 1e-6)
        return int(candidates[np.argmax(score + 1e-9 * fractional[candidates])])

    def outcome(self) -> BranchAndCutOutcome:
        """Return the incumbent and the proven bound as of now."""
        bound = self.lower_bound()
        finished = self.finished
        if math.isfinite(self.upper):
            bound = min(bound, self.upper)
        integral_bound = int(math.ceil(bound - 1e-6)) if math.isfinite(bound) else 0
        proven = finished and self.incumbent is not None and integral_bound >= self.upper
        return BranchAndCutOutcome(
            placement=self.incumbent, lower_bound=integral_bound, proven=proven,
            timed_out=not finished and time.monotonic() >= self.deadline,
            root_bound=self._root_bound if self._root_bound is not None else -math.inf,
            stats=self.stats())

    def _report(self) -> None:
        now = time.monotonic()
        if self.progress is None or now - self._last_report < 2.0:
            return
        self._last_report = now
        self._say(f'{self.nodes} nodes, {sum(len(w.open) for w in self._workers)} open, '
                  f'bound {self.lower_bound():.3f}, incumbent '
                  f'{self.upper if math.isfinite(self.upper) else "none"}, '
                  f'{self.lp.num_rows} active rows')

    def stats(self) -> Dict[str, float]:
        """Return search statistics for the result's details (LP figures summed over workers)."""
        lps = [worker.lp for worker in self._workers]

        def total(name: str) -> float:
            return sum(getattr(lp, name) for lp in lps)

        return {'nodes': self.nodes, 'threads': len(self._workers),
                'steals': sum(worker.steals for worker in self._workers),
                'lp_solves': total('solves'), 'lp_iterations': total('iterations'),
                'lp_time_s': round(total('lp_time_s'), 4), 'rows_added': total('rows_added'),
                'active_rows': self.lp.num_rows,
                'lazy_cuts': max(len(lp.pool) for lp in lps),
                'lazy_rounds': sum(worker.lazy_rounds for worker in self._workers),
                'max_open_nodes': self.max_open,
                'basis_restores': total('restores'),
                'basis_restore_failures': total('restore_failures'),
                'globally_fixed': int(self._fixed_zero.sum() + self._fixed_one.sum()),
                'separation_time_s': round(
                    sum(worker.separation_time_s for worker in self._workers), 4),
                'half_cuts': max(len(lp.half_pool) for lp in lps),
                'half_cut_rounds': total('half_rounds'),
                'half_cut_time_s': round(total('half_time_s'), 4),
                'root_node_bound': self._root_node_bound,
                'check_time_s': round(self.check_time_s + sum(
                    worker.check_time_s for worker in self._workers), 4)}
