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
Greedy placement: the paper's two-stage set cover and the stronger fast mode.

The problem: choose a smallest set S of candidate locations such that every target w has a
*valid pair* (s_i, s_j) in S — both see w within D*, the angle ∠s_i w s_j lies in
[α*, π − α*] and, for models with a threshold, U(s_i, s_j, w) ≤ U*.

:func:`two_stage_set_cover` is the algorithm of the paper's Section IV (after Efrat et al.),
with the greedy set cover for both stages as in its Section VI:

1. C1 = greedy cover of the targets by R'(s) = {w : s sees w within D*}.  Each target's
   s1(w) is the C1 sensor that covered it first, in greedy order.
2. C2 = greedy cover by R''(s) = {w : s sees w within D*, ∠s1(w) w s ∈ [α*/2, π − α*/2]}.
   Sensors of C1 are already placed, so they cost nothing in this stage: every target that
   some C1 sensor already guards together with s1(w) counts as covered before the greedy
   starts.

It guarantees the *half* window [α*/2, π − α*/2] only (Lemma 3), exactly as the paper states;
its result reports the angle actually achieved and whether the full window happens to hold.
Its count: a full-window optimum OPT covers both set systems (every target sees one of its
sensors within D*, and by Lemma 3 one of them makes the half window with s1(w)), and the
greedy cover of a system whose largest set has n elements is at most H(n) = 1 + 1/2 + … +
1/n ≤ 1 + ln n times its smallest cover, so |C1 ∪ C2| ≤ (H(n1) + H(n2))·OPT, a log |X|
factor (``details['count_factor']``).  The paper's O(log OPT) needs the ε-net set cover of
Brönnimann and Goodrich for set systems of finite VC-dimension, which is not implemented
(the paper's own Section VI also used the greedy).

:func:`solve_greedy` is the fast mode (``algorithm: greedy``).  It guarantees the full window
(and U* for threshold models) at every target: a greedy over pairs — at each step the move
with the most newly covered targets per new sensor, where a move adds one sensor (cost 1) or
a pair of sensors (cost 2) — followed by a local search: redundant sensors are removed
(:func:`remove_redundant`), then a row-weighting local search (the classic scheme for unicost
set cover, adapted to pairs) looks for a cover one sensor smaller, by swapping the sensor
whose removal uncovers the least target weight for the candidate that re-covers the most,
while the weights of targets left uncovered grow.  It runs for a time budget (0.3 s by
default) or until it stops improving.  Every result passes
:func:`~sensor_placement_ros.core.coverage.check_placement` or the call raises
:class:`~sensor_placement_ros.core.errors.InfeasibleError` naming the targets that no pair of
candidates can cover.

Lower bound: greedy results carry the *packing bound* 2·k, where k targets have pairwise
disjoint sets of useful candidates (candidates that belong to at least one valid pair of the
target).  Each such target needs two sensors of its own set, and the sets share none, so any
valid placement has at least 2·k sensors.  The dispatcher may replace it with the LP bound.
"""

from dataclasses import dataclass, field
import math
import time
from typing import Callable, Optional

import numpy as np

from .result import PlacementResult, STATUS_FEASIBLE, STATUS_OPTIMAL
from ..coverage import build_coverage, check_placement, Coverage, PlacementCheck
from ..errors import InfeasibleError, InvalidRequestError, SolverError, TooLargeError
from ..instance import Instance
from ..models import (angle_edges_mask, angle_window_mask, LIMIT_TOLERANCE, pair_geometry,
                      window_lower_edge)
from ..values import integer_at_least, is_real, real_number, shown

__all__ = ['PairTable', 'build_pair_table', 'two_stage_set_cover', 'solve_greedy',
           'remove_redundant', 'packing_lower_bound', 'VARIANTS', 'STATUS_HALF_WINDOW']

#: Status of a two-stage result that meets only the guaranteed half window [α*/2, π − α*/2].
STATUS_HALF_WINDOW = 'half_window'

#: Variants of :func:`solve_greedy`: ``full_window`` is the greedy over pairs from nothing;
#: ``two_stage_full`` first places the visibility cover C1, then completes it with the same
#: full-window greedy (the paper's C2 restricted to [α*, π − α*], relative to any placed
#: sensor rather than a fixed s1(w), so that no fallback is ever needed).
VARIANTS = ('full_window', 'two_stage_full')

#: Default local-search budget [s] when ``time_limit_s`` is None.
DEFAULT_SEARCH_TIME_S = 0.3
#: The local search stops after this many swap steps without a smaller cover.
DEFAULT_PATIENCE = 3000
#: The most valid pairs the fast mode's table may hold; an instance with more is refused with
#: TooLargeError (``auto`` then runs the exact solver without the fast mode's start).  Below
#: 32,768 targets and candidates the table takes 6 bytes a pair (300 MB at this limit, and
#: as much again while it is built) and the sparse validity 8 more, plus 16 while it is built.
MAX_TABLE_PAIRS = 50_000_000
#: Seconds between two progress lines of one long step of the fast mode.
PROGRESS_PERIOD_S = 2.0
#: Number of the most promising pairs whose exact gain is evaluated at each greedy step.
_TOP_PAIRS = 8


@dataclass
class PairTable:
    """
    Every valid pair of every target, sorted by target (a CSR layout).

    Pair p is valid for target ``target[p]`` and joins candidates ``first[p] < second[p]``;
    the pairs of target t are ``target_start[t]:target_start[t + 1]``.  ``target`` and
    ``first`` / ``second`` hold indices in the narrowest type that fits (see
    :func:`_index_type`; int16 below 32,768), so an expression combining them must widen
    first (:func:`_flat_index`): ``target * num_candidates`` would wrap around.
    """

    num_targets: int
    num_candidates: int
    target: np.ndarray = field(repr=False)
    first: np.ndarray = field(repr=False)
    second: np.ndarray = field(repr=False)
    target_start: np.ndarray = field(repr=False)

    @property
    def num_pairs(self) -> int:
        """Return the number of (target, pair) entries."""
        return len(self.target)

    def coverable(self) -> np.ndarray:
        """Return a (T,) mask: targets with at least one valid pair."""
        return np.diff(self.target_start) > 0

    def pairs_of(self, targets: np.ndarray) -> np.ndarray:
        """Return the pair indices of the given targets, concatenated."""
        return _ranges(self.target_start, targets)

    def covered_counts(self, selected: np.ndarray) -> np.ndarray:
        """Return, per target, how many of its valid pairs lie in the ``selected`` mask."""
        return np.bincount(self.target[self.live_pairs(selected)], minlength=self.num_targets)

    def live_pairs(self, selected: np.ndarray) -> np.ndarray:
        """Return the indices of the pairs whose both candidates are ``selected``."""
        return np.flatnonzero(selected[self.first] & selected[self.second])

    def pair_keys(self, targets: np.ndarray) -> np.ndarray:
        """Return first·C + second (int64) of every pair of the ``targets`` mask."""
        pairs = self.pairs_of(np.flatnonzero(targets))
        return _flat_index(self.first[pairs], self.second[pairs], self.num_candidates)


def _index_type(count: int) -> type:
    """Return the narrowest signed integer type holding the indices 0, ..., count − 1."""
    if count < 2 ** 15:
        return np.int16
    return np.int32 if count < 2 ** 31 else np.int64


def _flat_index(rows: np.ndarray, cols: np.ndarray, num_cols: int) -> np.ndarray:
    """Return ``rows * num_cols + cols`` computed in int64, whatever the inputs' types."""
    flat = np.asarray(rows).astype(np.int64)
    flat *= num_cols
    flat += cols
    return flat


def _ranges(starts: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """Concatenate ``arange(starts[r], starts[r + 1])`` over ``rows``, vectorised."""
    rows = np.asarray(rows, dtype=np.int64)
    begin = starts[rows]
    lengths = starts[rows + 1] - begin
    total = int(lengths.sum())
    if total == 0:
        return np.zeros(0, dtype=np.int64)
    shift = np.repeat(begin - np.cumsum(lengths) + lengths, lengths)
    return shift + np.arange(total, dtype=np.int64)


class _Reporter:
    """Progress lines of a long loop, at most one every ``period_s`` (none without a sink)."""

    def __init__(self, progress: Optional[Callable[[str], None]],
                 period_s: Optional[float] = None) -> None:
        self._progress = progress
        self._period_s = PROGRESS_PERIOD_S if period_s is None else period_s
        self._next = time.monotonic() + self._period_s

    def __call__(self, message: Callable[[], str], now: bool = False) -> None:
        if self._progress is None:
            return
        moment = time.monotonic()
        if now or moment >= self._next:
            self._next = moment + self._period_s
            self._progress(message())


def build_pair_table(coverage: Coverage, exact_test: bool = False,
                     chunk_triples: int = 2_000_000,
                     progress: Optional[Callable[[str], None]] = None,
                     max_pairs: Optional[int] = None) -> PairTable:
    """
    List the valid pairs of every target.

    Raises TooLargeError once more than ``max_pairs`` (default :data:`MAX_TABLE_PAIRS`)
    pairs are valid; ``progress`` gets a line every :data:`PROGRESS_PERIOD_S` while the
    table is built.

    The window is tested by :func:`~sensor_placement_ros.core.models.angle_window_mask` on
    the target→candidate ray vectors, the arithmetic of
    :func:`~sensor_placement_ros.core.models.pair_is_valid` and of the checker, so that the
    three agree to the last bit (a stricter test here had dropped pairs the others accept:
    false 'infeasible' verdicts and a packing bound above the optimum).  For angle-window
    models (no distance-dependent U*) that is the whole test; otherwise, or with
    ``exact_test``, :meth:`Coverage.pair_valid` also decides.

    """
    visible = coverage.visible
    num_targets, num_candidates = visible.shape
    rows, cols = np.nonzero(visible)
    counts = np.bincount(rows, minlength=num_targets)
    row_start = np.concatenate([[0], np.cumsum(counts)])
    per_target = counts * (counts - 1) // 2
    alpha = coverage.min_angle_rad
    by_vectors = coverage.window_only and not exact_test
    instance = coverage.instance
    ray_x, ray_y, ray_length = _rays(instance, rows, cols)
    u_limit = _angle_only_limit(coverage)
    max_pairs = MAX_TABLE_PAIRS if max_pairs is None else int(max_pairs)
    # The table's pieces are gathered from narrow copies of the (target, candidate) indices.
    narrow_rows = rows.astype(_index_type(num_targets))
    narrow_cols = cols.astype(_index_type(num_candidates))
    pieces = []
    kept = 0
    report = _Reporter(progress)
    block_start = 0
    while block_start < num_targets:
        # A block of whole targets with at most ``chunk_triples`` candidate pairs (or one).
        totals = np.cumsum(per_target[block_start:])
        block_end = block_start + max(1, int(np.searchsorted(totals, chunk_triples, 'right')))
        entries = np.arange(row_start[block_start], row_start[block_end], dtype=np.int64)
        # Entry k pairs with the later entries of its target's row: k + 1, ..., row end − 1.
        partners = row_start[rows[entries] + 1] - entries - 1
        left = np.repeat(entries, partners)
        block_offsets = np.cumsum(partners) - partners
        within = np.arange(len(left), dtype=np.int64) - np.repeat(block_offsets, partners)
        right = left + 1 + within
        keep = _ray_pairs_valid(ray_x, ray_y, ray_length, left, right, alpha,
                                u_limit if by_vectors else None)
        if not by_vectors:
            keep[keep] = coverage.pair_valid(rows[left[keep]], cols[left[keep]],
                                             cols[right[keep]])
        left, right = left[keep], right[keep]
        kept += len(left)
        if kept > max_pairs:
            raise TooLargeError(
                f"the fast mode's table of valid pairs would hold more than {max_pairs:,} "
                f'pairs (the first {block_end:,} of {num_targets:,} targets have {kept:,}); '
                f'use a coarser candidate_spacing or target_spacing, a smaller max_distance, '
                f'or algorithm exact')
        pieces.append((narrow_rows[left], narrow_cols[left], narrow_cols[right]))
        block_start = block_end
        report(lambda: f'fast mode: valid pairs of {block_end:,} of {num_targets:,} targets '
                       f'({kept:,} so far)')
    if pieces:
        target, first, second = (np.concatenate(part) for part in zip(*pieces))
    else:
        target = np.zeros(0, narrow_rows.dtype)
        first = second = np.zeros(0, narrow_cols.dtype)
    del pieces
    return PairTable(num_targets, num_candidates, target, first, second,
                     _starts(target, num_targets))


def _rays(instance: Instance, rows: np.ndarray,
          cols: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return (x, y, length) of the target→candidate rays of the entries (rows, cols) [m]."""
    ray_x = instance.candidates[cols, 0] - instance.targets[rows, 0]
    ray_y = instance.candidates[cols, 1] - instance.targets[rows, 1]
    return ray_x, ray_y, np.hypot(ray_x, ray_y)


def _angle_only_limit(coverage: Coverage) -> Optional[float]:
    """Return U*·(1 + tolerance) of an angle-only model with a finite U* > 0, else None."""
    threshold = coverage.threshold
    return threshold * (1.0 + LIMIT_TOLERANCE) if coverage.instance.model.angle_only and \
        math.isfinite(threshold) and threshold > 0.0 else None


def _ray_pairs_valid(ray_x: np.ndarray, ray_y: np.ndarray, ray_length: np.ndarray,
                     left: np.ndarray, right: np.ndarray, alpha: float,
                     u_limit: Optional[float]) -> np.ndarray:
    """
    Return where the rays ``left`` and ``right`` (entry indices) make a valid pair by vectors.

    The window of :func:`~sensor_placement_ros.core.models.angle_window_mask` and, with
    ``u_limit``, U = |a||b| / |a × b| ≤ ``u_limit``.  The answer does not depend on the order
    of the two rays (every operation is commutative or only changes a sign inside abs).

    """
    cross = np.abs(ray_x[left] * ray_y[right] - ray_y[left] * ray_x[right])
    dot = ray_x[left] * ray_x[right] + ray_y[left] * ray_y[right]
    product = ray_length[left] * ray_length[right]
    keep = angle_window_mask(cross, dot, product, alpha)
    if u_limit is not None:
        # An angle-only model (range: U = |a||b| / |a x b|, the arithmetic of
        # models.range_uncertainty) with U*: its window alone lets through pairs a hair
        # above U*, which pair_is_valid and the checker refuse.
        with np.errstate(divide='ignore', invalid='ignore', over='ignore'):   # inf: not valid
            keep &= product / cross <= u_limit
    return keep


def _useful_candidates(coverage: Coverage, chunk_pairs: int = 2_000_000) -> np.ndarray:
    """
    Return the (T, C) mask of useful candidates: those in some valid pair of the target.

    For window models (``coverage.window_only``) only, with the test of
    :func:`build_pair_table` (the same arithmetic, so the same mask as its table gives),
    without listing the pairs.  Each visible candidate is first tried with the two visible
    candidates whose bearings from the target lie nearest to perpendicular to its own (the
    pairs most likely valid, by sin∠ and by U = 1/sin∠); only those this does not settle are
    tested against every other visible candidate of their target, in chunks of at most
    ``chunk_pairs`` pairs (or one candidate).  The probes only choose which pairs to test, so
    the mask is exact.

    """
    visible = coverage.visible
    num_targets, num_candidates = visible.shape
    rows, cols = np.nonzero(visible)
    useful = np.zeros(visible.shape, dtype=bool)
    if len(rows) == 0:
        return useful
    ray_x, ray_y, ray_length = _rays(coverage.instance, rows, cols)
    alpha = coverage.min_angle_rad
    u_limit = _angle_only_limit(coverage)
    counts = np.bincount(rows, minlength=num_targets)
    row_start = np.concatenate([[0], np.cumsum(counts)])
    # The entries of each target sorted by bearing mod π, and the position of the bearing
    # perpendicular to each entry's among them (a search on target·4 + bearing, monotone).
    bearing = np.mod(np.arctan2(ray_y, ray_x), math.pi)
    order = np.lexsort((bearing, rows))
    key = rows[order] * 4.0 + bearing[order]
    begin = row_start[rows[order]]
    size = counts[rows[order]]
    turned = np.mod(bearing[order] + 0.5 * math.pi, math.pi)
    slot = np.searchsorted(key, rows[order] * 4.0 + turned) - begin
    settled = np.zeros(len(rows), dtype=bool)
    for step in (0, -1):
        partner = order[begin + np.mod(slot + step, size)]
        settled |= _ray_pairs_valid(ray_x, ray_y, ray_length, order, partner, alpha, u_limit)
    found = np.zeros(len(rows), dtype=bool)
    found[order] = settled
    # The rest (a lone ray pairs with itself above: cross 0, never valid): every other ray.
    rest = order[~settled & (size > 1)]
    if rest.size:
        per = counts[rows[rest]]
        totals = np.cumsum(per)
        start = 0
        while start < rest.size:
            done = totals[start - 1] if start else 0
            stop = max(start + 1, int(np.searchsorted(totals, done + chunk_pairs, 'right')))
            some = rest[start:stop]
            left = np.repeat(some, per[start:stop])
            right = _ranges(row_start, rows[some])
            valid = _ray_pairs_valid(ray_x, ray_y, ray_length, left, right, alpha, u_limit)
            found[left[valid]] = True
            start = stop
    useful[rows[found], cols[found]] = True
    return useful


def packing_lower_bound(table: PairTable) -> int:
    """
    Return 2·k for k targets whose useful-candidate sets are pairwise disjoint (at least 2).

    A candidate is useful for a target when it belongs to one of the target's valid pairs.
    Targets are taken greedily, those with the fewest useful candidates first.  Returns 0
    when no target is coverable.

    """
    useful = np.zeros(table.num_targets * table.num_candidates, dtype=bool)
    useful[_flat_index(table.target, table.first, table.num_candidates)] = True
    useful[_flat_index(table.target, table.second, table.num_candidates)] = True
    return _packing_bound(useful.reshape(table.num_targets, table.num_candidates))


def _packing_bound(useful: np.ndarray) -> int:
    """Return :func:`packing_lower_bound` from the (T, C) mask of useful candidates."""
    sizes = useful.sum(axis=1)
    coverable = np.flatnonzero(sizes > 0)    # (a target with one valid pair has two)
    if len(coverable) == 0:
        return 0
    used = np.zeros(useful.shape[1], dtype=bool)
    packed = 0
    for target in coverable[np.argsort(sizes[coverable], kind='stable')]:
        if not (used & useful[target]).any():
            used |= useful[target]
            packed += 1
    return max(2, 2 * packed)


class _DenseValidity:
    """Pair validity as a dense (T, C, C) bool array: fast slices, C²·T bytes."""

    def __init__(self, table: PairTable, reach_start: np.ndarray, reach: np.ndarray,
                 count_type: type) -> None:
        num_c, num_t = table.num_candidates, table.num_targets
        self.valid = np.zeros((num_t, num_c, num_c), dtype=bool)
        self.valid[table.target, table.first, table.second] = True
        self.valid[table.target, table.second, table.first] = True
        # Each candidate's rows valid[reach(c), c, :] as a ready-made count block, when
        # they fit: a move then adds one contiguous block.
        self.blocks = None
        if len(reach) * num_c * np.dtype(count_type).itemsize <= DENSE_LIMIT_BYTES:
            self.blocks = [self.valid[reach[reach_start[c]:reach_start[c + 1]], c, :]
                           .astype(count_type) for c in range(num_c)]

    def bump(self, partners: np.ndarray, candidate: int, rows: np.ndarray, step: int) -> None:
        """Add ``step`` to ``partners[t, j]`` for every valid pair (candidate, j) of t."""
        block = self.valid[rows, candidate, :] if self.blocks is None \
            else self.blocks[candidate]
        if step > 0:
            partners[rows] += block
        else:
            partners[rows] -= block

    def pair_targets(self, first: np.ndarray, second: np.ndarray) -> np.ndarray:
        """Return (K, T): is the pair (first[k], second[k]) valid for target t."""
        return self.valid[:, first, second].T


class _SparseValidity:
    """The same queries answered from the pair table, for instances of any size."""

    def __init__(self, table: PairTable) -> None:
        self.table = table
        # Per candidate, the (target, partner) of each of its pairs, grouped by candidate:
        # one stable sort of the pairs' ends (a radix sort for 16-bit keys), in the narrow
        # index types of _index_type, since these arrays hold two entries per pair.
        num_c = table.num_candidates
        target = table.target.astype(_index_type(table.num_targets), copy=False)
        first = table.first.astype(_index_type(num_c), copy=False)
        second = table.second.astype(_index_type(num_c), copy=False)
        ends = np.concatenate([first, second])
        key = ends.astype(np.uint16) if ends.itemsize > 2 and num_c < 2 ** 16 else ends
        order = np.argsort(key, kind='stable')
        del key, ends
        self.start = np.concatenate(
            [[0], np.cumsum(np.bincount(first, minlength=num_c)
                            + np.bincount(second, minlength=num_c))]).astype(np.int64)
        self.target = np.concatenate([target, target])[order]
        self.partner = np.concatenate([second, first])[order]

    def bump(self, partners: np.ndarray, candidate: int, rows: np.ndarray, step: int) -> None:
        """Add ``step`` to ``partners[t, j]`` for every valid pair (candidate, j) of t."""
        span = slice(self.start[candidate], self.start[candidate + 1])
        partners[self.target[span], self.partner[span]] += step  # (t, j) are distinct

    def pair_targets(self, first: np.ndarray, second: np.ndarray) -> np.ndarray:
        """Return (K, T): is the pair (first[k], second[k]) valid for target t."""
        out = np.zeros((len(first), self.table.num_targets), dtype=bool)
        lengths = self.start[first + 1] - self.start[first]
        entries = _ranges(self.start, first)
        slot = np.repeat(np.arange(len(first)), lengths)
        match = self.partner[entries] == second[slot]
        out[slot[match], self.target[entries[match]]] = True
        return out


@dataclass
class _Solution:
    """
    A selection with its partner counts.

    ``partners[t, c]``: selected sensors that form a valid pair with c for target t;
    ``pairs[t]``: valid pairs of target t inside the selection (0 = uncovered).
    """

    selected: np.ndarray
    partners: np.ndarray
    pairs: np.ndarray

    @property
    def size(self) -> int:
        """Return the number of selected sensors."""
        return int(self.selected.sum())

    def copy(self) -> '_Solution':
        """Return an independent copy."""
        return _Solution(self.selected.copy(), self.partners.copy(), self.pairs.copy())


#: The dense validity array is used when its C²·T bytes stay below this.
DENSE_LIMIT_BYTES = 64_000_000


class _Engine:
    """
    Greedy, pruning and the local-search moves over one pair table.

    Every operation is a handful of whole-array numpy calls on the (T, C) partner counts;
    validity comes from a dense (T, C, C) array when it fits in :data:`DENSE_LIMIT_BYTES`,
    from the pair table otherwise.
    """

    def __init__(self, table: PairTable, rng: np.random.Generator) -> None:
        self.table = table
        self.rng = rng
        self.coverable = table.coverable()
        # useful[t, c]: candidate c belongs to some valid pair of target t.
        self.useful = np.zeros((table.num_targets, table.num_candidates), dtype=bool)
        self.useful[table.target, table.first] = True
        self.useful[table.target, table.second] = True
        # reach[c]: the targets for which c belongs to a valid pair (its rows of validity).
        flat = np.flatnonzero(self.useful.T)
        self.reach_start = _starts(flat // table.num_targets, table.num_candidates)
        self.reach = (flat % table.num_targets).astype(np.int64)
        # Partner counts never exceed C; int16 halves the memory traffic of every move.
        self.count_type = np.int16 if table.num_candidates < 2 ** 15 else np.int32
        dense = table.num_candidates ** 2 * table.num_targets <= DENSE_LIMIT_BYTES
        self.validity = (_DenseValidity(table, self.reach_start, self.reach, self.count_type)
                         if dense else _SparseValidity(table))

    # -- bookkeeping ----------------------------------------------------------------------
    def start(self, selected: np.ndarray) -> _Solution:
        """Return the solution of a selection mask."""
        table = self.table
        solution = _Solution(np.zeros(table.num_candidates, dtype=bool),
                             np.zeros((table.num_targets, table.num_candidates),
                                      self.count_type),
                             np.zeros(table.num_targets, dtype=np.int64))
        for candidate in np.flatnonzero(selected):
            self.add(solution, int(candidate))
        return solution

    def add(self, solution: _Solution, candidate: int) -> None:
        """Select ``candidate`` (in place)."""
        rows = self.reach[self.reach_start[candidate]:self.reach_start[candidate + 1]]
        solution.pairs[rows] += solution.partners[rows, candidate]
        self.validity.bump(solution.partners, candidate, rows, 1)
        solution.selected[candidate] = True

    def remove(self, solution: _Solution, candidate: int) -> None:
        """Deselect ``candidate`` (in place)."""
        rows = self.reach[self.reach_start[candidate]:self.reach_start[candidate + 1]]
        solution.selected[candidate] = False
        self.validity.bump(solution.partners, candidate, rows, -1)
        solution.pairs[rows] -= solution.partners[rows, candidate]

    def uncovered(self, solution: _Solution) -> np.ndarray:
        """Return the mask of coverable targets without a valid pair in the solution."""
        return self.coverable & (solution.pairs == 0)

    def losses(self, solution: _Solution, weights: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Return (selected indices, weight of the targets each one alone keeps covered)."""
        chosen = np.flatnonzero(solution.selected)
        involved = solution.partners[:, chosen]
        alone = (involved == solution.pairs[:, None]) & (solution.pairs[:, None] > 0)
        return chosen, weights @ alone

    # -- greedy ---------------------------------------------------------------------------
    def greedy(self, solution: _Solution, targets: np.ndarray,
               report: Optional[_Reporter] = None) -> _Solution:
        """
        Add sensors until each of ``targets`` is covered; return the new solution.

        A move adds one sensor (cost 1) or two (cost 2); the move with the most newly covered
        targets per new sensor wins, ties going to the single sensor.  A pair's gain is
        bounded by what it covers alone plus what each of its sensors completes with the
        placed ones; the most promising pairs by that bound get their exact gain.  A pair
        that covers no pending target alone gains at most what its two sensors gain singly,
        never more than twice the best single move, so only the pairs that do are looked at:
        the work of a step follows those pairs, not C² (at 4,000 × 5,000 the C² bound, its
        partition and the count's update had taken 44 of the greedy's 48 s).

        """
        solution = solution.copy()
        pending = np.zeros(self.table.num_targets, dtype=bool)
        pending[targets] = True
        pending &= self.uncovered(solution)
        if not pending.any():
            return solution
        closed = solution.selected.copy()
        # pair_count[i·C + j], i < j: pending targets that the pair (i, j) covers on its own;
        # live: the pairs (keys) that may still have a count and two open candidates.
        num_c = self.table.num_candidates
        pair_count = np.bincount(self.table.pair_keys(pending), minlength=num_c * num_c)
        live = np.flatnonzero(pair_count)
        while pending.any():
            move, live = self._best_move(solution, pending, closed, pair_count, live)
            for candidate in move:
                self.add(solution, candidate)
                closed[candidate] = True
            newly = pending & (solution.pairs > 0)
            pending &= ~newly
            if newly.any() and pending.any():
                np.subtract.at(pair_count, self.table.pair_keys(newly), 1)
            if report is not None:
                report(lambda: f'fast mode: greedy cover of {solution.size} sensors, '
                               f'{int(pending.sum()):,} targets to go')
        return solution

    def _best_move(self, solution: _Solution, pending: np.ndarray, closed: np.ndarray,
                   pair_count: np.ndarray, live: np.ndarray) -> tuple:
        """Return (the sensors of the best move, the pairs still live) (see :meth:`greedy`)."""
        num_c = len(closed)
        gain = np.count_nonzero(solution.partners[pending] > 0, axis=0).astype(float)
        gain[closed] = -1.0
        best_single = int(np.argmax(gain))
        single_score = float(gain[best_single])
        first, second = np.divmod(live, num_c)
        keep = (pair_count[live] > 0) & ~closed[first] & ~closed[second]
        live, first, second = live[keep], first[keep], second[keep]
        if live.size:
            bound = pair_count[live] + gain[first] + gain[second]
            if bound.max() > 2.0 * single_score:
                top = min(_TOP_PAIRS, len(bound))
                best = np.argpartition(-bound, top - 1)[:top]
                pair_i, pair_j = first[best], second[best]
                covered = (self.validity.pair_targets(pair_i, pair_j)
                           | (solution.partners[:, pair_i] > 0).T
                           | (solution.partners[:, pair_j] > 0).T)
                exact = np.count_nonzero(covered & pending[None, :], axis=1).astype(float)
                winner = int(np.argmax(exact))
                if exact[winner] > 2.0 * single_score:
                    return (int(pair_i[winner]), int(pair_j[winner])), live
        if single_score <= 0.0:  # pragma: no cover - a pending target always has a pair
            raise SolverError('greedy found no move although targets remain coverable')
        return (best_single,), live

    # -- pruning --------------------------------------------------------------------------
    def prune(self, solution: _Solution) -> _Solution:
        """
        Remove redundant sensors one at a time, the one in the fewest pairs first.

        A sensor is redundant when every target the solution covers stays covered without
        it (targets it leaves uncovered do not count, so a partial cover is pruned too); the
        covered set never changes, so it is taken once.

        """
        solution = solution.copy()
        covered = solution.pairs > 0
        while True:
            chosen = np.flatnonzero(solution.selected)
            involved = solution.partners[:, chosen]
            left = solution.pairs[covered, None] - involved[covered]
            removable = (left >= 1).all(axis=0)
            if not removable.any():
                return solution
            involvement = involved.sum(axis=0)[removable]
            lowest = chosen[removable][involvement == involvement.min()]
            victim = int(lowest[0] if len(lowest) == 1 else self.rng.choice(lowest))
            self.remove(solution, victim)


def _weighted_search(engine: _Engine, solution: _Solution, deadline: float,
                     patience: int) -> tuple[_Solution, int]:
    """
    Row-weighting local search for a placement one sensor smaller than the best.

    The classic scheme for unicost set cover, with pairs: after each complete cover the
    cheapest sensor is removed; then every step swaps the selected sensor whose removal
    uncovers the least target weight for the candidate that re-covers the most weight
    among those useful to a random uncovered target, and the weight of every target left
    uncovered grows by one, so that hard targets steer later steps.  The sensor just added
    is not removed next, nor the one just removed added back.  Returns the smallest
    complete cover seen and the number of swap steps.

    """
    rng = engine.rng
    weights = np.ones(engine.table.num_targets)
    best = engine.prune(solution)
    current = best.copy()
    last_added = last_removed = -1
    steps = stale = 0
    while stale < patience and time.monotonic() < deadline:
        uncovered = engine.uncovered(current)
        if not uncovered.any():
            current = engine.prune(current)
            if current.size < best.size:
                best = current.copy()
                stale = 0
            if current.size <= 2:
                break
            chosen, loss = engine.losses(current, weights)
            victim = int(chosen[np.argmin(loss + 1e-9 * rng.random(len(loss)))])
            engine.remove(current, victim)
            last_removed = victim
            continue
        steps += 1
        stale += 1
        chosen, loss = engine.losses(current, weights)
        loss = loss + 1e-9 * rng.random(len(loss))
        loss[chosen == last_added] = np.inf
        victim = int(chosen[np.argmin(loss)])
        engine.remove(current, victim)
        uncovered = engine.uncovered(current)
        focus = int(rng.choice(np.flatnonzero(uncovered)))
        open_mask = ~current.selected
        open_mask[victim] = False
        if last_removed >= 0:
            open_mask[last_removed] = False
        helpful = engine.useful[focus] & open_mask
        if not helpful.any():
            helpful = engine.useful[focus] & ~current.selected
        completes = current.partners[uncovered] > 0
        score = weights[uncovered] @ completes + 1e-9 * rng.random(len(open_mask))
        finishing = helpful & (current.partners[focus] > 0)
        pool = finishing if finishing.any() else helpful
        addition = int(np.flatnonzero(pool)[np.argmax(score[pool])])
        engine.add(current, addition)
        last_added, last_removed = addition, victim
        weights[engine.uncovered(current)] += 1.0
    return best, steps


def _starts(sorted_targets: np.ndarray, num_targets: int) -> np.ndarray:
    """
    Return the (num_targets + 1,) CSR starts of an ascending array of target indices.

    A binary search per target, in the array's own type: a bincount had widened the table's
    int16 targets to int64 first (360 MB and some 0.2-0.4 s for 45 million pairs).
    """
    bounds = np.arange(num_targets + 1, dtype=np.int64)
    if sorted_targets.dtype != np.int64 and num_targets <= np.iinfo(sorted_targets.dtype).max:
        bounds = bounds.astype(sorted_targets.dtype)
    return np.searchsorted(sorted_targets, bounds).astype(np.int64)


def _mask(indices: np.ndarray, size: int) -> np.ndarray:
    mask = np.zeros(size, dtype=bool)
    mask[np.asarray(indices, dtype=np.int64)] = True
    return mask


def _raise_if_infeasible(instance: Instance, coverable: np.ndarray) -> None:
    uncovered = np.flatnonzero(~coverable)
    if len(uncovered):
        first = instance.targets[uncovered[0]]
        raise InfeasibleError(
            f'{len(uncovered)} of {instance.num_targets} targets have no valid pair of '
            f'candidates (first: index {uncovered[0]} at ({first[0]:g}, {first[1]:g})); '
            f'{instance.coverage_hint}',
            uncovered_targets=uncovered, uncovered_points=instance.targets[uncovered])


def remove_redundant(coverage: Coverage, selected_indices: np.ndarray,
                     table: Optional[PairTable] = None) -> np.ndarray:
    """
    Drop sensors whose removal leaves every covered target covered; return sorted indices.

    Sensors are removed one at a time, the one in the fewest valid pairs first, until each
    remaining sensor is the only way to cover some target the selection covers (a partial
    cover is pruned too; the targets it leaves uncovered stay so).  ``table`` may pass a
    prebuilt :class:`PairTable` of the same coverage.  Raises InvalidRequestError for
    indices that are not candidate indices.

    """
    table = build_pair_table(coverage) if table is None else table
    indices = np.asarray(selected_indices)
    if indices.size and (indices.dtype.kind not in 'iu' or indices.min() < 0
                         or indices.max() >= table.num_candidates):
        raise InvalidRequestError(
            f'selected_indices must be candidate indices 0..{table.num_candidates - 1}, '
            f'got {shown(selected_indices)}')
    selected = _mask(indices, table.num_candidates)
    engine = _Engine(table, np.random.default_rng(0))
    return np.flatnonzero(engine.prune(engine.start(selected)).selected)


@dataclass
class _Plan:
    """What one run of the fast mode produced, before checking."""

    indices: np.ndarray
    greedy_count: int
    pruned_count: int
    rounds: int
    #: The engine's (T, C) mask of useful candidates (for the packing bound).
    useful: np.ndarray


def _plan(table: PairTable, coverage: Coverage, variant: str, local_search: bool,
          budget_s: float, seed: int, patience: int,
          report: Optional[_Reporter] = None) -> _Plan:
    instance = coverage.instance
    engine = _Engine(table, np.random.default_rng(seed))
    selected = np.zeros(instance.num_candidates, dtype=bool)
    if variant == 'two_stage_full':
        selected[_visibility_cover(coverage.visible)[0]] = True
    solution = engine.greedy(engine.start(selected), np.arange(instance.num_targets), report)
    greedy_count = pruned_count = solution.size
    rounds = 0
    if local_search:
        solution = engine.prune(solution)
        pruned_count = solution.size
        solution, rounds = _weighted_search(engine, solution, time.monotonic() + budget_s,
                                            patience)
    return _Plan(np.flatnonzero(solution.selected), greedy_count, pruned_count, rounds,
                 engine.useful)


#: Rounds of :func:`_satisfy_checker` before giving up.
_CHECKER_REPAIR_ROUNDS = 4


def _satisfy_checker(instance: Instance, table: PairTable,
                     indices: np.ndarray) -> tuple[np.ndarray, PlacementCheck, int]:
    """
    Run the checker; add sensors for any target it rejects although the table covers it.

    The table and the checker share one angle test and U formula, so they should not
    disagree; this is the safety net should they ever do (a user model that answers
    differently for the same pair in two calls, say).  For each rejected target the valid
    pair whose farther sensor is nearest is added (in later rounds the next nearest).
    Returns (indices, check, number of repair rounds); raises SolverError if the checker
    still disagrees.

    """
    check = check_placement(instance, instance.candidates[indices],
                            headings_rad=instance.headings_of(indices))
    repairs = 0
    while not check.valid:
        if repairs == _CHECKER_REPAIR_ROUNDS:
            raise SolverError(f'internal error: the greedy placement fails the checker '
                              f'({check.message}); please report this instance')
        repairs += 1
        added = []
        for target in check.uncovered_targets:
            pairs = np.arange(table.target_start[target], table.target_start[target + 1])
            ends = instance.candidates[np.stack([table.first[pairs], table.second[pairs]])]
            reach = np.hypot(*(ends - instance.targets[target]).transpose(2, 0, 1)).max(axis=0)
            # Skip, in later rounds, the pairs tried before (they sit in the selection).
            order = np.argsort(reach, kind='stable')
            choice = pairs[order[min(repairs - 1, len(order) - 1)]]
            added += [table.first[choice], table.second[choice]]
        indices = np.union1d(indices, np.asarray(added, dtype=np.int64))
        check = check_placement(instance, instance.candidates[indices],
                                headings_rad=instance.headings_of(indices))
    return indices, check, repairs


def solve_greedy(instance: Instance, coverage: Optional[Coverage] = None, *,
                 variant: str = 'full_window', local_search: bool = True,
                 time_limit_s: Optional[float] = None, seed: int = 0,
                 patience: int = DEFAULT_PATIENCE,
                 progress: Optional[Callable[[str], None]] = None) -> PlacementResult:
    """
    Run the fast mode: a full-window greedy cover, then local search (see the module doc).

    Guarantees every constraint of the instance at every target (the full window
    [α*, π − α*], D*, visibility and U* where the model has one).  ``local_search`` False
    returns the raw greedy cover.  ``time_limit_s`` is the local search's budget, counted
    from the end of the greedy (default :data:`DEFAULT_SEARCH_TIME_S`; the call also builds
    the pair table and runs the checker); the search also stops after ``patience`` swap
    steps without a smaller cover.  Deterministic for a given ``seed`` unless the time limit
    cuts the search short, which it usually does on large instances.  Raises
    InfeasibleError listing the targets no pair of candidates can cover, TooLargeError when
    the table of valid pairs would exceed :data:`MAX_TABLE_PAIRS`.  ``progress`` gets a line
    at least every :data:`PROGRESS_PERIOD_S` of the table's and the greedy's long loops.

    """
    if variant not in VARIANTS:
        raise InvalidRequestError(
            f'unknown greedy variant {variant!r}; expected one of {", ".join(VARIANTS)}')
    if time_limit_s is not None:
        message = (f'time_limit_s must be a non-negative number of seconds, got '
                   f'{shown(time_limit_s)}')
        # (real_number: an int beyond a double's range, 10**400, is not a number here)
        seconds = real_number(time_limit_s, InvalidRequestError, message) \
            if is_real(time_limit_s) else math.nan
        if not (math.isfinite(seconds) and seconds >= 0.0):
            raise InvalidRequestError(message)
    integer_at_least(seed, 0, InvalidRequestError, 'seed')
    integer_at_least(patience, 0, InvalidRequestError, 'patience')
    started = time.monotonic()
    budget = DEFAULT_SEARCH_TIME_S if time_limit_s is None else float(time_limit_s)
    coverage = build_coverage(instance) if coverage is None else coverage
    table = build_pair_table(coverage, progress=progress)
    _raise_if_infeasible(instance, table.coverable())
    report = _Reporter(progress)
    plan = _plan(table, coverage, variant, local_search, budget, seed, patience, report)
    report(lambda: f'fast mode: {len(plan.indices)} sensors; checking them', now=True)
    indices, check, repairs = _satisfy_checker(instance, table, plan.indices)
    plan.indices = indices
    count = len(plan.indices)
    bound = _packing_bound(plan.useful)
    message = (f'{count} sensors (greedy {plan.greedy_count}, pruned {plan.pruned_count}, '
               f'{plan.rounds} local-search rounds); full window '
               f'[{coverage.min_angle_rad:.4g}, {math.pi - coverage.min_angle_rad:.4g}] rad '
               f'guaranteed at every target; lower bound {bound} (disjoint-target packing)')
    details = {'variant': variant, 'greedy_count': plan.greedy_count,
               'pruned_count': plan.pruned_count, 'local_search_rounds': plan.rounds,
               'num_valid_pairs': table.num_pairs, 'lower_bound_kind': 'packing',
               'checker_repairs': repairs,
               'min_angle_achieved_rad': check.min_angle_achieved_rad}
    return PlacementResult(status=STATUS_OPTIMAL if bound >= count else STATUS_FEASIBLE,
                           algorithm='greedy', sensors=instance.candidates[plan.indices],
                           candidate_indices=plan.indices, lower_bound=bound,
                           solve_time_s=time.monotonic() - started, check=check,
                           message=message, details=details,
                           headings_rad=instance.headings_of(plan.indices))


def _visibility_cover(visible: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """
    Greedy set cover of the targets by the candidates' visible sets (stage 1).

    Returns (C1 in greedy order, s1 per target: the first C1 sensor that covered it, −1 for
    targets no candidate sees).  Ties go to the lowest candidate index.

    """
    num_targets = visible.shape[0]
    first_cover = np.full(num_targets, -1, dtype=np.int64)
    pending = visible.any(axis=1)
    chosen = []
    gains, retire = _cover_gains(visible, pending)
    while pending.any():
        best = int(np.argmax(gains))
        newly = pending & visible[:, best]
        first_cover[newly] = best
        pending &= ~newly
        retire(newly)
        chosen.append(best)
    return np.asarray(chosen, dtype=np.int64), first_cover


def _cover_gains(sets: np.ndarray, pending: np.ndarray) -> tuple[np.ndarray, Callable]:
    """
    Return (gains, retire) for a greedy set cover by the columns of the (T, C) ``sets``.

    ``gains[c]`` counts the ``pending`` targets in set c; ``retire(newly)`` subtracts the
    targets of the ``newly`` mask once they are covered, from the nonzero entries of their
    rows only, so a whole cover costs O(nonzeros), not O(T·C) per pick (a dense
    matrix-vector product each step had taken 5 s at 10,000 × 2,000).
    """
    rows, cols = np.nonzero(sets)
    start = _starts(rows, sets.shape[0])
    gains = np.bincount(cols[pending[rows]], minlength=sets.shape[1])

    def retire(newly: np.ndarray) -> None:
        gains[:] -= np.bincount(cols[_ranges(start, np.flatnonzero(newly))],
                                minlength=sets.shape[1])

    return gains, retire


def two_stage_set_cover(instance: Instance, coverage: Optional[Coverage] = None, *,
                        first_stage_free: bool = True) -> PlacementResult:
    """
    Run the paper's Section IV two-stage greedy set cover (see the module doc).

    Guarantees visibility and D* with both sensors and the half window
    [α*/2, π − α*/2] at every target, not the full window, with at most
    ``details['count_factor']`` = H(n1) + H(n2) times the full-window optimum's sensors (n1,
    n2: the largest sets of the two stages).  ``details`` holds C1, C2, s1 and
    s2 per target, ``min_angle_achieved_rad`` (the worst over targets of the best angle
    margin min(∠, π − ∠) any visible pair within D* offers) and ``full_window_holds``.  The
    status is :data:`STATUS_HALF_WINDOW` when some target misses the full window (the
    checker, which judges the full window, then calls the placement invalid), otherwise
    feasible.  Defined for window models (no distance-dependent U*); raises InfeasibleError
    when some target has no valid full-window pair, since the guarantee assumes one exists.
    With ``first_stage_free`` False, C2 is the paper's independent greedy cover of every
    target (C1 sensors it picks again count once in C1 ∪ C2) instead of crediting C1 first.

    """
    started = time.monotonic()
    coverage = build_coverage(instance) if coverage is None else coverage
    if not coverage.window_only:
        raise InvalidRequestError(
            'two-stage set cover handles angle-window models (constrained without U*, range); '
            'use solve_greedy for models with a distance-dependent max_uncertainty')
    # Its checks need only the useful candidates of each target, not the list of pairs.
    useful = _useful_candidates(coverage)
    _raise_if_infeasible(instance, useful.any(axis=1))
    half_angle = 0.5 * coverage.min_angle_rad
    c1, s1 = _visibility_cover(coverage.visible)
    targets, candidates = instance.targets, instance.candidates
    # R''(s) of the paper: s sees w within D* and makes the half window with s1(w); tested
    # on the visible (target, candidate) entries only.
    rows, cols = np.nonzero(coverage.visible)
    other = cols != s1[rows]
    rows, cols = rows[other], cols[other]
    valid = _half_window_pairs(instance, candidates[s1[rows]], candidates[cols], targets[rows],
                               _half_window_edge(coverage.min_angle_rad))
    guard = np.zeros(coverage.visible.shape, dtype=bool)
    guard[rows[valid], cols[valid]] = True
    placed = _mask(c1, instance.num_candidates)
    pending = ~(guard & placed[None, :]).any(axis=1) if first_stage_free \
        else np.ones(instance.num_targets, dtype=bool)
    c2 = []
    # |C1| <= H(n1)·OPT and |C2| <= H(n2)·OPT, n the largest set of each system.
    count_factor = _harmonic(int(coverage.visible.sum(axis=0).max())) \
        + _harmonic(int(guard.sum(axis=0).max()))
    gains, retire = _cover_gains(guard, pending)
    while pending.any():
        best = int(np.argmax(gains))
        if gains[best] == 0:  # pragma: no cover - Lemma 3 rules this out
            raise SolverError('two-stage set cover: a target has no half-window partner')
        newly = pending & guard[:, best]
        pending &= ~newly
        retire(newly)
        if not placed[best]:
            c2.append(best)
        placed[best] = True
    indices = np.flatnonzero(placed)
    # s2(w): a placed partner of s1(w), the one with the largest angle margin.
    _, _, angle = pair_geometry(candidates[s1][:, None, :], candidates[indices][None, :, :],
                                targets[:, None, :])
    margin = np.where(guard[:, indices], np.minimum(angle, math.pi - angle), -1.0)
    s2 = indices[np.argmax(margin, axis=1)]
    achieved = _best_angle_margin(coverage, indices)
    bound = _packing_bound(useful)
    sensors = candidates[indices]
    check = check_placement(instance, sensors, headings_rad=instance.headings_of(indices))
    full = bool(check.valid)
    guaranteed = f'[{half_angle:.4g}, {math.pi - half_angle:.4g}] rad (alpha*/2)'
    if full:
        verdict = 'the full window happens to hold at every target'
    else:
        verdict = (f'the full window fails at {len(check.uncovered_targets)} targets, so the '
                   f'checker (which judges the full window) reports it invalid')
    message = (f"{len(indices)} sensors (|C1| = {len(c1)}, |C2 new| = {len(c2)}); the paper's "
               f'two-stage set cover guarantees only the half window {guaranteed} and at most '
               f'{count_factor:.4g} times the optimum; achieved worst angle margin '
               f'{achieved:.4g} rad; {verdict}')
    details = {'c1': c1, 'c2': np.asarray(c2, dtype=np.int64), 's1': s1, 's2': s2,
               'min_angle_achieved_rad': achieved, 'full_window_holds': full,
               'guaranteed_min_angle_rad': half_angle, 'lower_bound_kind': 'packing',
               'count_factor': count_factor}
    status = (STATUS_OPTIMAL if bound >= len(indices) else STATUS_FEASIBLE) if full \
        else STATUS_HALF_WINDOW
    return PlacementResult(status=status, algorithm='two_stage', sensors=sensors,
                           candidate_indices=indices, lower_bound=bound,
                           solve_time_s=time.monotonic() - started, check=check,
                           message=message, details=details,
                           headings_rad=instance.headings_of(indices))


def _half_window_edge(min_angle_rad: float) -> float:
    """
    Return the lower edge [rad] of the second stage's half window for α* = ``min_angle_rad``.

    Lemma 3: if s_a, s_b make an angle in [e, π − e] at w, one of them makes one in
    [e/2, π − e/2] with any third sensor s1(w) (were both within e/2 of s1's ray or of its
    opposite, or one of each, the angle between them would be below e or above π − e).  e
    is the full window's edge as the package tests it, ``window_lower_edge(α*)`` =
    max(α* − 10⁻⁹, COLLINEAR_RAD), so the half window's edge is at most e/2: it is
    ``window_lower_edge(α*/2)`` = max(α*/2 − 10⁻⁹, COLLINEAR_RAD), which is that, except
    below α* = 3·10⁻⁹ (α* = 0 with D* alone, say), where COLLINEAR_RAD exceeds e/2 and a
    target whose valid pairs all lie within 10⁻⁹ rad of s1(w)'s ray had no partner at all
    (the second stage raised SolverError on a feasible instance); there it is e/2.

    """
    return min(window_lower_edge(0.5 * min_angle_rad), 0.5 * window_lower_edge(min_angle_rad))


def _half_window_pairs(instance: Instance, sensor_a: np.ndarray, sensor_b: np.ndarray,
                       targets: np.ndarray, edge_rad: float) -> np.ndarray:
    """
    Return where U is finite and ∠ s_a w s_b lies in [``edge_rad``, π − ``edge_rad``].

    The arithmetic of :func:`~sensor_placement_ros.core.models.angle_window_mask`, through
    :func:`~sensor_placement_ros.core.models.angle_edges_mask`, without its floor of
    COLLINEAR_RAD, which the half window's edge (:func:`_half_window_edge`) may lie below.
    Visibility and D* are the caller's.

    """
    to_a = sensor_a - targets
    to_b = sensor_b - targets
    with np.errstate(over='ignore', invalid='ignore'):    # (as pair_is_valid: not valid)
        cross = np.abs(to_a[:, 0] * to_b[:, 1] - to_a[:, 1] * to_b[:, 0])
        dot = to_a[:, 0] * to_b[:, 0] + to_a[:, 1] * to_b[:, 1]
        product = np.hypot(to_a[:, 0], to_a[:, 1]) * np.hypot(to_b[:, 0], to_b[:, 1])
    return angle_edges_mask(cross, dot, product, edge_rad) & \
        np.isfinite(instance.model(sensor_a, sensor_b, targets))


def _harmonic(count: int) -> float:
    """Return H(count) = 1 + 1/2 + ... + 1/count (0 for count 0)."""
    return float(np.sum(1.0 / np.arange(1, count + 1)))


def _best_angle_margin(coverage: Coverage, indices: np.ndarray) -> float:
    """Return min over targets of the best min(∠, π − ∠) over placed pairs seeing it [rad]."""
    instance = coverage.instance
    sensors = instance.candidates[indices]
    pair_i, pair_j = np.triu_indices(len(indices), k=1)
    worst = math.pi / 2
    step = max(1, 2_000_000 // max(1, len(pair_i)))
    for start in range(0, instance.num_targets, step):
        rows = slice(start, start + step)
        _, _, angle = pair_geometry(sensors[pair_i][None], sensors[pair_j][None],
                                    instance.targets[rows][:, None, :])
        seen = coverage.visible[rows][:, indices]
        usable = seen[:, pair_i] & seen[:, pair_j]
        margin = np.where(usable, np.minimum(angle, math.pi - angle), -math.inf)
        worst = min(worst, float(margin.max(axis=1, initial=-math.inf).min()))
    return max(worst, 0.0) if math.isfinite(worst) else 0.0
