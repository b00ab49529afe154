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
{0, 1/2}-Chvátal–Gomory cuts for covering rows a·y ≥ b (a ≥ 0 integral) over y ∈ {0, 1}^C.

For a set R of rows with c = Σ_R a_r and B = Σ_R b_r, and a set U of upper-bound rows
−y_j ≥ −1 (j ∈ U), the combination has coefficients c − 1_U and right-hand side B − |U|; when
that is odd, halving it and rounding up (y ≥ 0) gives the valid cut

    Σ_j ⌈(c_j − [j ∈ U]) / 2⌉ y_j ≥ (B − |U| + 1) / 2.

At an LP point y* its violation is (1 − Σ_R s_r − Σ_{odd j ∉ U} y*_j − Σ_{j ∈ U} (1 − y*_j)) / 2
with row slacks s_r = a_r·y* − b_r, so only rows with s_r < 1 can take part, columns at 0 cost
nothing when odd, columns at 1 nothing when complemented.

Separation is the Gaussian-elimination heuristic of Koster, Zymolka and Kutschka
("Algorithms to separate {0, 1/2}-Chvátal–Gomory cuts", Algorithmica 2009) as in SCIP's
zerohalf separator: over GF(2), the rows with slack < 1 restricted to the fractional columns,
with the rhs parity after complementing the columns at 1, and the two bound rows of each
fractional column (y_j ≥ 0 with slack y*_j, −y_j ≥ −1 with slack 1 − y*_j and odd rhs, which is
how a column is left odd at a cost).  Column by column, the row of least slack that holds the
column is added to every other row that holds it (slacks add up) and then retired; rows whose
slack reaches 1 leave, and so do rows that sum more than ``max_combined`` original rows
(rows of zero slack combine for free into dense cuts with large coefficients, which measured
weaker per LP second); a row with no column left and an odd rhs is a violated combination.
Rows are bit-packed in uint64 words, so one elimination step is a few numpy XORs.  Each
combination found is then re-evaluated exactly (the best U for its R) and strengthened by
capping coefficients at the rhs (valid for covering rows over binaries).
"""

from typing import List, Optional, Tuple

import numpy as np

__all__ = ['HalfCut', 'combine', 'combine_many', 'separate_half_cuts']

#: LP values within this distance of 0 or 1 count as at the bound.
_BOUND_TOLERANCE = 1e-9

#: A cut: (columns, integral coefficients > 0, integral rhs), meaning Σ coef·y[columns] ≥ rhs.
HalfCut = Tuple[np.ndarray, np.ndarray, int]


def _pack(bits: np.ndarray) -> np.ndarray:
    """Pack a (rows, n) bool matrix into (rows, ⌈n/64⌉) uint64 words."""
    rows, count = bits.shape
    words = max(1, (count + 63) // 64)
    padded = np.zeros((rows, words * 64), dtype=bool)
    padded[:, :count] = bits
    return np.packbits(padded.reshape(rows, words, 64), axis=2,
                       bitorder='little').view(np.uint64).reshape(rows, words)


def combine_many(starts: np.ndarray, index: np.ndarray, coefficients: np.ndarray,
                 rhs: np.ndarray, members: np.ndarray, values: np.ndarray
                 ) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """
    Return the best {0, 1/2}-cut (any U) of each row set and its violation at ``values``.

    The rows are given in CSR form (``starts`` of length rows + 1, column ``index``, integral
    ``coefficients``) with right-hand sides ``rhs``; ``members`` is a (sets, rows) bool matrix.
    Returns (coefficient matrix (sets, columns), rhs per set, violation per set); a set whose
    combined rhs no choice of U makes odd gets rhs 0 and violation −inf.

    """
    values = np.asarray(values, dtype=float)
    count = len(values)
    members = np.asarray(members, dtype=bool)
    sets = len(members)
    owner_set, rows = np.nonzero(members)
    lengths = starts[rows + 1] - starts[rows]
    position = np.repeat(starts[rows] - np.concatenate([[0], np.cumsum(lengths)[:-1]]),
                         lengths) + np.arange(int(lengths.sum()))
    key = np.repeat(owner_set, lengths) * count + index[position]
    total = np.rint(np.bincount(key, weights=coefficients[position],
                                minlength=sets * count)).astype(np.int64).reshape(sets, count)
    right = np.rint(np.bincount(owner_set, weights=rhs[rows], minlength=sets)).astype(np.int64)
    odd = total % 2 == 1
    keep_cost = np.broadcast_to(values, (sets, count))
    flip_cost = 1.0 - keep_cost
    flip = odd & (flip_cost < keep_cost)
    even = (right - flip.sum(axis=1)) % 2 == 0
    # Where the rhs is even, change the choice of the odd column where that costs least.
    change_cost = np.where(odd, np.abs(flip_cost - keep_cost), np.inf)
    change = np.argmin(change_cost, axis=1)
    possible = np.isfinite(change_cost[np.arange(sets), change])
    fix = np.flatnonzero(even & possible)
    flip[fix, change[fix]] = ~flip[fix, change[fix]]
    total -= flip
    right -= flip.sum(axis=1)
    cut_rhs = np.where(even & ~possible, 0, (right + 1) // 2)
    coefficient = np.minimum((total + 1) // 2, cut_rhs[:, None])
    violation = np.where(cut_rhs > 0, cut_rhs - coefficient @ values, -np.inf)
    return coefficient, cut_rhs, violation


def combine(starts: np.ndarray, index: np.ndarray, coefficients: np.ndarray,
            rhs: np.ndarray, rows: np.ndarray, values: np.ndarray
            ) -> Optional[Tuple[HalfCut, float]]:
    """
    Return the best {0, 1/2}-cut of the rows ``rows`` (any U) and its violation at ``values``.

    Rows as in :func:`combine_many`; None when no choice of U makes the combined rhs odd.

    """
    members = np.zeros((1, len(starts) - 1), dtype=bool)
    members[0, np.asarray(rows, dtype=np.int64)] = True
    coefficient, cut_rhs, violation = combine_many(starts, index, coefficients, rhs, members,
                                                   values)
    if cut_rhs[0] <= 0:
        return None
    columns = np.flatnonzero(coefficient[0] > 0)
    return (columns, coefficient[0, columns], int(cut_rhs[0])), float(violation[0])


def separate_half_cuts(starts: np.ndarray, index: np.ndarray, coefficients: np.ndarray,
                       rhs: np.ndarray, values: np.ndarray, min_violation: float = 1e-3,
                       max_cuts: int = 50, max_rows: int = 4000,
                       max_combined: int = 30) -> List[HalfCut]:
    """
    Return violated {0, 1/2}-cuts of the rows Σ coef·y ≥ rhs at the LP point ``values``.

    Rows are in CSR form (``starts``, column ``index``, integral ``coefficients`` ≥ 0);
    ``values`` lie in [0, 1].  At most ``max_rows`` rows of least slack take part, at most
    ``max_combined`` of them in one cut (long sums of tight rows give dense, weak cuts with
    large coefficients).  The cuts returned are distinct, each violated by more than
    ``min_violation``, the most violated (per coefficient norm) first.

    """
    values = np.clip(np.asarray(values, dtype=float), 0.0, 1.0)
    starts = np.asarray(starts, dtype=np.int64)
    index = np.asarray(index, dtype=np.int64)
    coefficients = np.asarray(coefficients, dtype=np.int64)
    rhs = np.asarray(rhs, dtype=np.int64)
    num_rows = len(starts) - 1
    if num_rows <= 0:
        return []
    lengths = np.diff(starts)
    owner = np.repeat(np.arange(num_rows), lengths)
    activity = np.bincount(owner, weights=coefficients * values[index], minlength=num_rows)
    slack = np.maximum(activity - rhs, 0.0)
    fractional = (values > _BOUND_TOLERANCE) & (values < 1.0 - _BOUND_TOLERANCE)
    at_one = values >= 1.0 - _BOUND_TOLERANCE
    odd_entry = coefficients % 2 == 1
    # Rhs parity after complementing the columns at 1 (their bound rows cost nothing).
    parity = (rhs + np.bincount(owner, weights=(odd_entry & at_one[index]).astype(float),
                                minlength=num_rows).astype(np.int64)) % 2
    candidates = np.flatnonzero(slack < 1.0 - min_violation)
    if len(candidates) > max_rows:
        candidates = candidates[np.argsort(slack[candidates], kind='stable')[:max_rows]]
    columns = np.flatnonzero(fractional)
    if len(candidates) == 0:
        return []
    column_position = np.full(len(values), -1, dtype=np.int64)
    column_position[columns] = np.arange(len(columns))
    local = np.full(num_rows, -1, dtype=np.int64)
    local[candidates] = np.arange(len(candidates))
    entry = (local[owner] >= 0) & odd_entry & fractional[index]
    bits = np.zeros((len(candidates) + 2 * len(columns), max(1, len(columns))), dtype=bool)
    bits[local[owner[entry]], column_position[index[entry]]] = True
    # The bound rows y_j ≥ 0 (even rhs) and −y_j ≥ −1 (odd rhs) of the fractional columns.
    span = np.arange(len(columns))
    bits[len(candidates) + span, span] = True
    bits[len(candidates) + len(columns) + span, span] = True
    row_parity = np.concatenate([parity[candidates], np.zeros(len(columns), dtype=np.int64),
                                 np.ones(len(columns), dtype=np.int64)]).astype(bool)
    row_slack = np.concatenate([slack[candidates], values[columns], 1.0 - values[columns]])
    # One packed word array per mod-2 row: its columns, then its rhs parity (one word), then
    # which original (candidate) rows it combines, so that one XOR updates all three.
    origin = np.zeros((len(bits), len(candidates)), dtype=bool)
    origin[np.arange(len(candidates)), np.arange(len(candidates))] = True
    column_words = _pack(bits[:, :len(columns)]) if len(columns) else \
        np.zeros((len(bits), 1), dtype=np.uint64)
    words = column_words.shape[1]
    state = np.concatenate([column_words, row_parity.astype(np.uint64)[:, None],
                            _pack(origin)], axis=1)
    # How many original rows each mod-2 row sums (an upper bound: XOR may cancel some).
    row_count = np.concatenate([np.ones(len(candidates)), np.zeros(2 * len(columns))])
    alive = row_slack < 1.0 - min_violation
    found: List[Tuple[float, np.ndarray]] = []

    def harvest(rows: np.ndarray) -> None:
        part = state[rows]
        empty = rows[alive[rows] & (part[:, words] == 1) & ~part[:, :words].any(axis=1)]
        for row in empty:
            found.append((float(row_slack[row]), state[row, words + 1:].copy()))
        alive[empty] = False

    harvest(np.arange(len(bits)))
    # Columns of large fractionality first (they are the expensive ones to leave odd).
    order = np.argsort(-np.minimum(values[columns], 1.0 - values[columns]), kind='stable')
    for column in order:
        if not alive.any():
            break
        word, bit = divmod(int(column), 64)
        holds = alive & ((state[:, word] >> np.uint64(bit)) & np.uint64(1)).astype(bool)
        holders = np.flatnonzero(holds)
        if len(holders) == 0:
            continue
        # The row of least slack, of fewest summed rows among ties.
        pivot = int(holders[np.argmin(row_slack[holders] + 1e-7 * row_count[holders])])
        others = holders[holders != pivot]
        state[others] ^= state[pivot]
        row_slack[others] += row_slack[pivot]
        row_count[others] += row_count[pivot]
        alive[pivot] = False
        alive[others] &= (row_slack[others] < 1.0 - min_violation) \
            & (row_count[others] <= max_combined)
        harvest(others)
    if not found:
        return []
    estimate = np.array([cost for cost, _ in found])
    best = np.argsort(estimate, kind='stable')[:4 * max_cuts]
    packed = np.stack([found[k][1] for k in best])
    members = np.zeros((len(best), num_rows), dtype=bool)
    combined = np.unpackbits(packed.view(np.uint8), axis=1,
                             bitorder='little')[:, :len(candidates)].astype(bool)
    members[:, candidates] = combined
    coefficient, cut_rhs, violation = combine_many(starts, index, coefficients, rhs, members,
                                                   values)
    good = np.flatnonzero(violation > min_violation)
    if len(good) == 0:
        return []
    table = np.concatenate([coefficient[good], cut_rhs[good, None]], axis=1)
    _, first = np.unique(table, axis=0, return_index=True)
    good = good[first]
    score = violation[good] / np.linalg.norm(coefficient[good], axis=1)
    good = good[np.argsort(-score, kind='stable')[:max_cuts]]
    cuts: List[HalfCut] = []
    for k in good:
        columns = np.flatnonzero(coefficient[k] > 0)
        cuts.append((columns, coefficient[k, columns], int(cut_rhs[k])))
    return cuts
