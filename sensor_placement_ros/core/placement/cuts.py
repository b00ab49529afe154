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
The rows of the y-only placement model and how to find violated ones.

The model has one binary y_c per candidate c.  For a target u with visible set V(u) (within
D*), any set B ⊆ V(u) among which no pair is valid for u forces a placed sensor outside B::

    Σ_{c ∈ V(u) ∖ B} y_c ≥ 1                                   (a "cut" of u)

and every valid placement has two sensors in V(u) (Σ_{V(u)} y ≥ 2, the "cover row").  With
all maximal B the rows are exactly the placement problem.

Windows.  A pair is valid only if the angle ∠ s_i u s_j lies in [α, π − α], that is, if the
orientations of the two lines (directions mod π) differ by at least α (mod π).  Sensors whose
orientations seen from u lie in a half-open arc [θ, θ + α) therefore form a set B with no valid
pair — a *window* — whatever the model (visibility, D* and U* only remove more pairs).  When
validity is the angle window alone (``Coverage.window_only``) and α ≤ π/3, every maximal B is
such a window, so the window rows plus the cover rows are the exact model.  There is at most
one window per visible sensor (the one starting at it); a window is kept only if it is not
contained in its predecessor.  For the gdop model with a threshold U*, a valid pair needs
sin∠ ≥ d_i·d_j/U* ≥ d_min(u)²/U*, which gives each target an implied window width.

Windows are shrunk by a margin of 1e-7 rad, so every pair inside a window is invalid beyond
the 1e-9 rad tolerance that :func:`~sensor_placement_ros.core.models.pair_is_valid` grants;
a pair within that margin of the boundary is left to the exact check.  Exactness never rests
on the windows: :meth:`CutOracle.uncovered` checks a placement with ``Coverage.pair_valid``
and :meth:`CutOracle.lazy_cut` turns an uncovered target into the row of a maximal invalid set
(grown greedily from the placed sensors), which is what the lazy formulation iterates on.

Everything over all targets is vectorised: the visible (target, candidate) entries are kept in
one array sorted by target and orientation, doubled for the wrap-around at π.
"""

import math
from typing import Dict, Optional, Tuple

import numpy as np

from ..coverage import Coverage
from ..models import gdop_uncertainty

__all__ = ['CutOracle', 'WINDOW_MARGIN_RAD', 'window_exact']

#: Windows are this much narrower than α, so that no valid pair can fall inside one [rad].
WINDOW_MARGIN_RAD = 1e-7
#: Separation visits only the entries of positive y beyond this many visible pairs.
SPARSE_SEPARATION_ENTRIES = 5_000
#: Key spacing between targets in the sorted entry array (orientations span < 2π < 10).
_KEY_STRIDE = 10.0


def window_exact(coverage: Coverage) -> bool:
    """Return True when the window rows are the exact model (angle-window validity, α ≤ π/3)."""
    return bool(coverage.window_only and coverage.min_angle_rad <= math.pi / 3.0 + 1e-12)


def _window_widths(coverage: Coverage) -> np.ndarray:
    """Return each target's window width [rad]: α, widened by U* for the gdop model."""
    instance = coverage.instance
    widths = np.full(instance.num_targets, float(coverage.min_angle_rad))
    u_star = instance.max_uncertainty
    if coverage.window_only or not math.isfinite(u_star) or u_star <= 0.0 \
            or instance.model.function is not gdop_uncertainty:
        return widths
    offset = instance.candidates[None, :, :] - instance.targets[:, None, :]
    distance = np.where(coverage.visible, np.hypot(offset[..., 0], offset[..., 1]), np.inf)
    nearest = distance.min(axis=1) if distance.shape[1] else np.full(len(widths), np.inf)
    ratio = np.where(np.isfinite(nearest), nearest * nearest / (u_star * (1.0 + 1e-9)), 0.0)
    implied = np.arcsin(np.clip(ratio, 0.0, 1.0))
    return np.maximum(widths, implied)


class CutOracle:
    """
    Cover rows, window rows and lazy cuts of one instance, over all targets at once.

    Entry k is a visible (target ``entry_target[k]``, candidate ``entry_candidate[k]``) pair;
    entries are sorted by target, then by orientation.  Window k is the set of entries of the
    same target whose orientation lies in [θ_k, θ_k + width − margin), i.e. the sorted
    positions k .. ``window_end[k]`` − 1 of the target's doubled list.

    """

    def __init__(self, coverage: Coverage) -> None:
        self.coverage = coverage
        instance = coverage.instance
        self.num_targets = instance.num_targets
        self.num_candidates = instance.num_candidates
        target, candidate = np.nonzero(coverage.visible)
        orientation = np.mod(coverage.directions_rad[target, candidate], np.pi)
        order = np.lexsort((orientation, target))
        target, candidate, orientation = target[order], candidate[order], orientation[order]
        self.entry_target = target
        self.entry_candidate = candidate
        self.counts = np.bincount(target, minlength=self.num_targets)
        self.starts = np.concatenate([[0], np.cumsum(self.counts)[:-1]]).astype(np.int64)
        count = len(target)
        local = np.arange(count) - self.starts[target]
        size = self.counts[target]
        # The doubled list of target t occupies [2·start_t, 2·start_t + 2·n_t).
        first = 2 * self.starts[target] + local
        second = first + size
        doubled_candidate = np.empty(2 * count, dtype=np.int64)
        doubled_candidate[first] = candidate
        doubled_candidate[second] = candidate
        doubled_key = np.empty(2 * count)
        doubled_key[first] = target * _KEY_STRIDE + orientation
        doubled_key[second] = target * _KEY_STRIDE + orientation + np.pi
        self._doubled_candidate = doubled_candidate
        self._local = local
        self._size = size
        self._base = 2 * self.starts[target]
        self.window_widths_rad = _window_widths(coverage)
        width = self.window_widths_rad[target] - WINDOW_MARGIN_RAD
        end = np.searchsorted(doubled_key, target * _KEY_STRIDE + orientation + width,
                              side='left') - self._base
        end = np.clip(end, local, local + size)
        self.window_end = end
        previous = np.empty_like(end)
        previous[1:] = end[:-1]
        is_first = local == 0
        last = self.starts + self.counts - 1
        previous[is_first] = end[last[target[is_first]]] - self.counts[target[is_first]]
        # A window is maximal unless its predecessor's window contains it; windows that hold
        # every visible candidate give an empty row (the target is uncoverable) and are
        # dropped here, because the infeasibility check reports those targets.
        self.maximal = (end != previous) & (width > 0.0) & (end - local < size)
        self._maximal_cover = self._containing_maximal()
        # Doubled-list positions of each entry (both copies) and of its window's end.
        self._first_copy = self._base + local
        self._second_copy = self._first_copy + size
        self._window_stop = self._base + end
        # Per-call constants of the dense separation.
        self._nonempty = self.counts > 0
        self._nonempty_starts = self.starts[self._nonempty]
        self._nonempty_counts = self.counts[self._nonempty]
        self._not_maximal = np.flatnonzero(~self.maximal)
        first_maximal = np.full(self.num_targets, np.iinfo(np.int64).max, dtype=np.int64)
        np.minimum.at(first_maximal, self.entry_target[self.maximal],
                      np.flatnonzero(self.maximal))
        self._first_maximal = np.where(first_maximal < np.iinfo(np.int64).max,
                                       first_maximal, -1)
        self._pair_cache: Dict[int, Tuple[np.ndarray, np.ndarray]] = {}

    def _containing_maximal(self) -> np.ndarray:
        """
        Return, per entry, a maximal window that contains its window (-1 if there is none).

        A window that is not maximal equals its predecessor's window cut at the front, so the
        nearest maximal window before it (cyclically, within the target) contains it.

        """
        index = np.arange(len(self.entry_target))
        marked = np.where(self.maximal, index, -1)
        nearest = np.maximum.accumulate(marked) if len(marked) else marked
        first = self.starts[self.entry_target] if len(marked) else marked
        last_maximal = np.full(self.num_targets, -1, dtype=np.int64)
        np.maximum.at(last_maximal, self.entry_target, marked)
        wrapped = last_maximal[self.entry_target] if len(marked) else marked
        return np.where(nearest >= first, nearest, wrapped)

    @property
    def num_windows(self) -> int:
        """Return the number of maximal windows (the rows of the full windows model)."""
        return int(self.maximal.sum())

    def full_model_nonzeros(self) -> int:
        """Return the nonzeros of the full windows model (all maximal windows + cover rows)."""
        lengths = self._size - (self.window_end - self._local)
        return int(lengths[self.maximal].sum() + len(self.entry_target))

    def masses(self, values: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        """Return (window mass per entry, Σ_{V(u)} y per target) for candidate values y."""
        weight = values[self._doubled_candidate]
        cumulative = np.empty(len(weight) + 1)
        cumulative[0] = 0.0
        np.cumsum(weight, out=cumulative[1:])
        window = cumulative[self._window_stop] - cumulative[self._first_copy]
        total = np.bincount(self.entry_target, weights=values[self.entry_candidate],
                            minlength=self.num_targets)
        return window, total

    def separate(self, values: np.ndarray, tolerance: float = 1e-6,
                 limit: Optional[int] = None,
                 rng: Optional[np.random.Generator] = None,
                 sparse: Optional[bool] = None) -> Tuple[np.ndarray, np.ndarray]:
        """
        Return (window entries, targets) of violated window rows and cover rows.

        At most one window per target, its most violated; with ``limit``, the most violated
        rows first (ties broken at random by ``rng``).  ``sparse`` picks the evaluation
        (default: sparse beyond ``SPARSE_SEPARATION_ENTRIES`` visible pairs); both give
        windows of the same violation.

        """
        values = np.asarray(values, dtype=float)
        if sparse is None:
            sparse = len(self.entry_target) > SPARSE_SEPARATION_ENTRIES
        evaluate = self._violated_sparse if sparse else self._violated_dense
        entries, violation, total = evaluate(values, tolerance)
        targets = np.flatnonzero(self._nonempty & (total < 2.0 - tolerance))
        if limit is not None and len(entries) + len(targets) > limit:
            score = np.concatenate([violation, 2.0 - total[targets]])
            noise = (rng or np.random.default_rng(0)).random(len(score))
            pick = np.lexsort((noise, -np.round(score, 9)))[:limit]
            split = len(entries)
            entries = entries[np.sort(pick[pick < split])]
            targets = targets[np.sort(pick[pick >= split] - split)]
        return entries, targets

    def _violated_dense(self, values: np.ndarray, tolerance: float):
        """Return (most violated maximal window per target, its violation, Σ_{V(u)} y)."""
        window, total = self.masses(values)
        violation = window - (total[self.entry_target] - 1.0)
        violation[self._not_maximal] = -np.inf
        entries = np.zeros(0, dtype=np.int64)
        if len(violation):
            best = np.maximum.reduceat(violation, self._nonempty_starts)
            spread = np.repeat(best, self._nonempty_counts)
            candidates = np.flatnonzero((violation == spread) & (violation > tolerance))
            owner = self.entry_target[candidates]
            keep = np.ones(len(candidates), dtype=bool)
            keep[1:] = owner[1:] != owner[:-1]
            entries = candidates[keep]
        return entries, violation[entries], total

    def _violated_sparse(self, values: np.ndarray, tolerance: float):
        """
        Return what :meth:`_violated_dense` does, visiting only the entries with y > 0.

        The heaviest window of a target can start at a positive entry (moving a window's
        start forward to its first positive entry loses nothing), and the maximal window that
        contains it is as heavy; a target without positive entries violates every window by 1.

        """
        positive = np.flatnonzero(values[self.entry_candidate] > 0.0)
        owner = self.entry_target[positive]
        weight = values[self.entry_candidate[positive]]
        total = np.bincount(owner, weights=weight, minlength=self.num_targets)
        per_target = np.bincount(owner, minlength=self.num_targets)
        entries = np.zeros(0, dtype=np.int64)
        violation = np.zeros(0)
        if len(positive):
            # Each target's positive entries, in orientation order and doubled for the wrap.
            offset = np.concatenate([[0], np.cumsum(per_target)[:-1]])
            rank = np.arange(len(positive)) - offset[owner]
            slot = 2 * offset[owner] + rank
            doubled = np.empty(2 * len(positive))
            doubled[slot] = weight
            doubled[slot + per_target[owner]] = weight
            keys = np.empty(2 * len(positive), dtype=np.int64)
            keys[slot] = self._first_copy[positive]
            keys[slot + per_target[owner]] = self._second_copy[positive]
            cumulative = np.concatenate([[0.0], np.cumsum(doubled)])
            end = np.searchsorted(keys, self._window_stop[positive], side='left')
            mass = cumulative[end] - cumulative[slot]
            cover = self._maximal_cover[positive]
            violation = np.where(cover >= 0, mass - (total[owner] - 1.0), -np.inf)
            best = np.maximum.reduceat(violation, offset[per_target > 0])
            spread = np.repeat(best, per_target[per_target > 0])
            chosen = np.flatnonzero((violation == spread) & (violation > tolerance))
            keep = np.ones(len(chosen), dtype=bool)
            keep[1:] = owner[chosen[1:]] != owner[chosen[:-1]]
            chosen = chosen[keep]
            entries = cover[chosen]
            violation = violation[chosen]
        empty = self._first_maximal[(self.counts > 0) & (per_target == 0)]
        empty = empty[empty >= 0]
        if len(empty) and 1.0 > tolerance:
            entries = np.concatenate([entries, empty])
            violation = np.concatenate([violation, np.ones(len(empty))])
            order = np.argsort(entries, kind='stable')
            entries, violation = entries[order], violation[order]
        return entries, violation, total

    def window_rows(self, entries: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        """Return CSR (starts, candidate indices) of the rows Σ_{V(u) ∖ window} y ≥ 1."""
        entries = np.asarray(entries, dtype=np.int64)
        low = self._base[entries] + self.window_end[entries]
        high = self._base[entries] + self._local[entries] + self._size[entries]
        return self._ranges(self._doubled_candidate, low, high)

    def rows(self, entries: np.ndarray,
             targets: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        """
        Return CSR (starts, candidate indices) of the window rows, then the cover rows.

        The same rows as :meth:`window_rows` of ``entries`` followed by :meth:`cover_rows` of
        ``targets``, in one pass: a target's visible candidates in orientation order are the
        first copy of its doubled list.

        """
        entries = np.asarray(entries, dtype=np.int64)
        targets = np.asarray(targets, dtype=np.int64)
        cover_low = 2 * self.starts[targets]
        low = np.concatenate([self._window_stop[entries], cover_low])
        high = np.concatenate([self._second_copy[entries], cover_low + self.counts[targets]])
        return self._ranges(self._doubled_candidate, low, high)

    def cover_rows(self, targets: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        """Return CSR (starts, candidate indices) of the rows Σ_{V(u)} y ≥ 2."""
        targets = np.asarray(targets, dtype=np.int64)
        low = self.starts[targets]
        return self._ranges(self.entry_candidate, low, low + self.counts[targets])

    @staticmethod
    def _ranges(source: np.ndarray, low: np.ndarray,
                high: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        lengths = high - low
        starts = np.concatenate([[0], np.cumsum(lengths)]).astype(np.int64)
        index = np.repeat(low - starts[:-1], lengths) + np.arange(starts[-1])
        return starts, source[index]

    def uncovered(self, placed: np.ndarray, chunk_elements: int = 2_000_000) -> np.ndarray:
        """
        Return the targets (indices) with no valid pair among the ``placed`` candidates.

        Exact (``Coverage.pair_valid``), over the placed sensors that see each target only:
        first each such sensor with the one half-way round the target's placed sensors in
        orientation (the likeliest valid partner), then every pair at the targets that leaves
        open, at most ``chunk_elements`` (target, pair) triples at a time, so time and memory
        follow the triples, not (targets x pairs of placed sensors).

        """
        placed = np.unique(np.asarray(placed, dtype=np.int64))
        if len(placed) < 2:
            return np.arange(self.num_targets)
        is_placed = np.zeros(self.num_candidates, dtype=bool)
        is_placed[placed] = True
        # The entries of placed sensors, sorted by target, then orientation.
        entries = np.flatnonzero(is_placed[self.entry_candidate])
        target = self.entry_target[entries]
        candidate = self.entry_candidate[entries]
        counts = np.bincount(target, minlength=self.num_targets)
        first = np.concatenate([[0], np.cumsum(counts)[:-1]])[target]
        rank = np.arange(len(entries)) - first
        size = counts[target]
        covered = np.zeros(self.num_targets, dtype=bool)
        probe = np.flatnonzero(size >= 2)
        partner = first[probe] + (rank[probe] + size[probe] // 2) % size[probe]
        self._mark_covered(covered, target[probe], candidate[probe], candidate[partner],
                           chunk_elements)
        # Every pair (entry, a later entry of its target) at the targets still open.
        rest = np.flatnonzero(~covered[target])
        later = size[rest] - 1 - rank[rest]
        rest, later = rest[later > 0], later[later > 0]
        ends = np.cumsum(later)
        start = 0
        while start < len(rest):
            done = ends[start - 1] if start else 0
            stop = max(start + 1, int(np.searchsorted(ends, done + chunk_elements, 'right')))
            own = rest[start:stop]
            own = own[~covered[target[own]]]
            repeat = size[own] - 1 - rank[own]
            one = np.repeat(own, repeat)
            offsets = np.arange(len(one)) - np.repeat(np.cumsum(repeat) - repeat, repeat)
            self._mark_covered(covered, target[one], candidate[one],
                               candidate[one + 1 + offsets], chunk_elements)
            start = stop
        return np.flatnonzero(~covered)

    def _mark_covered(self, covered: np.ndarray, target: np.ndarray, first: np.ndarray,
                      second: np.ndarray, chunk_elements: int) -> None:
        """Set ``covered`` at the targets where some (first, second) pair is valid."""
        for start in range(0, len(target), chunk_elements):
            part = slice(start, start + chunk_elements)
            valid = self.coverage.pair_valid(target[part], first[part], second[part])
            covered[target[part][valid]] = True

    def _target_pairs(self, target: int) -> Tuple[np.ndarray, np.ndarray]:
        cached = self._pair_cache.get(target)
        if cached is None:
            cached = self.coverage.target_pairs(target)
            if len(self._pair_cache) < 4096:
                self._pair_cache[target] = cached
        return cached

    def lazy_cut(self, target: int, placed: np.ndarray,
                 priority: Optional[np.ndarray] = None) -> np.ndarray:
        """
        Return the support V(u) ∖ B of a violated cut for an uncovered target.

        B starts as the placed sensors that see the target (no valid pair among them) and
        grows greedily — candidates in order of ``priority`` (descending; default: as close
        in orientation to B as possible) — into a maximal set without a valid pair.

        """
        candidates, valid = self._target_pairs(int(target))
        inside = np.isin(candidates, placed)
        if inside.any() and (valid[np.ix_(inside, inside)]).any():
            raise ValueError(f'target {target} is covered by the placement')
        if priority is None:
            orientation = np.mod(self.coverage.directions_rad[target, candidates], np.pi)
            if inside.any():
                anchor = orientation[inside][0]
                gap = np.abs(orientation - anchor)
                score = -np.minimum(gap, np.pi - gap)
            else:
                score = np.zeros(len(candidates))
        else:
            score = np.asarray(priority, dtype=float)[candidates]
        compatible = ~valid[:, inside].any(axis=1) & ~inside
        for index in np.argsort(-score, kind='stable'):
            if compatible[index]:
                inside[index] = True
                compatible &= ~valid[index]
                compatible[index] = False
        return candidates[~inside]
