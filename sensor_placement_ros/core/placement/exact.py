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
Exact placement: the smallest set of candidates that gives every target a valid pair.

Formulations (all exact; ``auto`` picks ``windows`` when it applies, else ``lazy``):

- ``windows``: placement variables y alone, with the rows of :mod:`.cuts` — for each target
  u the cover row Σ_{V(u)} y ≥ 2 and, for each maximal angular window B seen from u,
  Σ_{V(u) ∖ B} y ≥ 1.  These rows are the exact model when validity is the angle window
  (constrained model without U*, range model) and α ≤ π/3; the formulation refuses other
  instances.
- ``lazy``: the same y-only model for any model (gdop with U*, α > π/3, user models).  Window
  rows are still valid cuts; the missing rows are generated lazily: a placement that leaves a
  target uncovered (checked with ``Coverage.pair_valid``) gets the row of a maximal invalid set
  grown from its sensors, and the search goes on until no target is uncovered.
- ``paper``: the paper's Eq. 3–8 with the pruning of its Section VI (x^u_ij only for valid
  ordered pairs, z^u_i only for visible candidates) — the reference the benchmarks compare
  against.

Solvers:

- ``bc`` (default): our branch-and-cut (:mod:`.branch_and_cut`) with HiGHS solving the LPs;
  rows are separated at every node and lazy rows join at integral nodes, so nothing is
  restarted.  Its first incumbent comes from the caller's warm start and from a weighted swap
  search (:mod:`.swap_search`).  It cannot run the paper formulation.
- ``highs`` and ``cbc`` through PuLP, and ``cpsat`` (OR-Tools CP-SAT, direct): the y-only model
  starts from the rows of the root LP and is re-solved with the rows its solution violates
  added, until the solution is valid (each round's optimum is a lower bound); the paper
  formulation is solved once.

A time limit bounds the search; the result then holds the best placement found, the proven
lower bound (the largest of the root LP bound, the bound of the open branch-and-cut nodes or
the solver's bound on the last round) and the gap.  Targets that no pair can cover raise
InfeasibleError before any solver runs.  Every returned placement has passed
:func:`~sensor_placement_ros.core.coverage.check_placement` (``result.check``).
"""

import importlib.util
import math
import os
import subprocess
import tempfile
import threading
import time
from typing import Callable, Dict, List, Optional, Tuple

import numpy as np

from .branch_and_cut import BranchAndCut, lp_threads, run_lp
from .cuts import CutOracle, window_exact
from .result import PlacementResult, STATUS_FEASIBLE, STATUS_OPTIMAL
from .swap_search import SwapSearch
from ..coverage import build_coverage, check_placement, Coverage
from ..errors import InfeasibleError, InvalidRequestError, SolverError, TooLargeError
from ..instance import Instance
from ..values import is_real, NOT_A_NUMBER, shown

__all__ = ['available_solvers', 'default_solver', 'solve_exact', 'lp_lower_bound',
           'warm_up_solver', 'check_threads', 'check_time_limit', 'FORMULATIONS', 'SOLVERS',
           'CPSAT_WORKERS', 'PAPER_MAX_VARIABLES']

FORMULATIONS = ('auto', 'windows', 'lazy', 'paper')
#: Solver back-ends, best first (measured in benchmarks/bench_exact.py).
SOLVERS = ('bc', 'highs', 'cpsat', 'cbc')
#: CP-SAT search workers; with its 2-worker default on two cores it stalls on these models.
CPSAT_WORKERS = 8
#: Upper limit of the ``threads`` argument.
MAX_THREADS = 64
#: The paper formulation is refused beyond this many variables (x, z and y together).
PAPER_MAX_VARIABLES = 3_000_000
#: The MIP back-ends start from a swap-search incumbent: at most this share of the time
#: limit, this many seconds, this many moves without improvement.
SWAP_SEARCH_SHARE = 0.05
SWAP_SEARCH_MAX_S = 2.0
SWAP_SEARCH_WARM_STALL = 150
#: The swap search gives up after this many moves without a smaller cover.
SWAP_SEARCH_STALL = 4000
#: Branch-and-cut and swap search alternate in slices that start here and double [s].
FIRST_SLICE_S = 0.02
MAX_SLICE_S = 8.0
#: The swap search's first burst, before the first branch-and-cut slice, lasts at most this
#: long [s]; it ends earlier after FIRST_SWAP_BURST_STALL moves without a smaller cover, or
#: after FIRST_SWAP_BURST_GAP_STALL if its cover is still two or more above the root bound.
#: 40 moves: the paper-size rooms whose optimum the burst finds find it within 25 moves of
#: the previous smaller cover (grid seeds 5 and 8; at 20, grid seed 5 took 24 nodes, not 1).
FIRST_SWAP_BURST_S = 0.03
FIRST_SWAP_BURST_STALL = 40
FIRST_SWAP_BURST_GAP_STALL = 200
FIRST_SWAP_BURST_MIN_MOVES = 300
FIRST_SWAP_BURST_MAX_S = 0.1
#: The greedy start breaks near ties by the root LP's y values.
GREEDY_LP_PRIORITY = True
#: From this many candidates up, a first burst that ends above the root bound is followed by
#: a second one from the greedy cover without the LP's guidance (another start; up to
#: SWAP_SEARCH_SHARE of the time left, at most SWAP_SEARCH_MAX_S, until
#: SWAP_SEARCH_WARM_STALL moves find nothing smaller).
SECOND_START_MIN_CANDIDATES = 150
#: A swap-search slice lasts this share of the preceding branch-and-cut slice; the share
#: halves after each slice without a smaller cover, down to the minimum.  Slices run only
#: while the cover is at least SWAP_SLICE_MIN_GAP above the tree's bound: one above, the
#: question is whether the bound is tight, and the tree answers it faster (paper size, 20
#: instances x 3 runs: 0.644 s in all, max 91 ms, against 0.705 s, max 110 ms, at 1; mid
#: set 18.2 s against 19.5 s).
SWAP_SLICE_SHARE = 0.5
SWAP_SLICE_MIN_SHARE = 0.0625
SWAP_SLICE_MIN_GAP = 2
#: Seconds PuLP needs per nonzero to hand a model to CBC (MPS file, measured on 2 cores).
CBC_TRANSFER_S_PER_NONZERO = 2.0e-4
#: CBC's "infeasible" for a (always feasible) model is taken as a time-out when the call
#: used at least this share of its limit: its preprocessing cut short by a budget of a
#: fraction of a second says so (14 of 72 runs at 0.15-0.4 s limits on a loaded machine).
CBC_CUT_SHORT_SHARE = 0.5
#: CBC is killed this long after its time limit (model transfer included) and the call
#: counts as a time-out: CBC looks at its limit only after its root LP, which on paper
#: models ran on for minutes (250 x 150 grid: over 900 s against 0.5 s).
CBC_KILL_GRACE_S = 0.5
#: Lazy rows added per round of the MIP back-ends (most uncovered targets first).
ROUND_CUTS = 50
#: After a first round whose optimum leaves targets uncovered, these back ends get the whole
#: windows model (when it has at most ROUNDS_FULL_MODEL_NONZEROS nonzeros), so that the
#: second round is the last.  Paper size, grid seeds 2 and 3 (8 and 13-15 rounds before):
#: cpsat 0.81 -> 0.49 s and 3.7 -> 0.80 s, highs 2.2 -> 0.91 s and 11.5 -> 3.4 s; cbc was
#: slower on the whole model (1.8 -> 3.6 s on seed 2), so it keeps adding rows by rounds.
ROUNDS_FULL_MODEL_NONZEROS = 50_000
ROUNDS_FULL_MODEL_SOLVERS = ('highs', 'cpsat')

Progress = Optional[Callable[[str], None]]


def _has_module(name: str) -> bool:
    try:
        return importlib.util.find_spec(name) is not None
    except (ImportError, ValueError):
        return False


def available_solvers() -> List[str]:
    """Return the installed back-ends, best first (a subset of ``SOLVERS``)."""
    found = []
    has_highspy = _has_module('highspy')
    if has_highspy:
        found.append('bc')
    if _has_module('pulp'):
        import pulp
        if has_highspy and pulp.HiGHS(msg=False).available():
            found.append('highs')
        if _has_module('ortools'):
            found.append('cpsat')
        if pulp.PULP_CBC_CMD(msg=False).available():
            found.append('cbc')
    elif _has_module('ortools'):
        found.append('cpsat')
    return found


def default_solver() -> str:
    """Return the back-end ``auto`` picks: the first available of ``SOLVERS``."""
    solvers = available_solvers()
    if not solvers:
        raise SolverError('no solver is installed (need highspy, PuLP with CBC, or ortools)')
    return solvers[0]


def _check_coverable(instance: Instance, coverage: Coverage) -> None:
    """Raise InfeasibleError naming the targets that no pair of candidates can cover."""
    coverable = coverage.coverable_targets()
    if coverable.all():
        return
    missing = np.flatnonzero(~coverable)
    first = instance.targets[missing[0]]
    raise InfeasibleError(
        f'{len(missing)} of {instance.num_targets} targets have no valid pair of candidates '
        f'(first: index {missing[0]} at ({first[0]:g}, {first[1]:g})); '
        f'{instance.coverage_hint}',
        missing, instance.targets[missing])


def lp_lower_bound(instance: Instance, coverage: Optional[Coverage] = None) -> float:
    """
    Return the LP relaxation bound of the default formulation (a lower bound on OPT).

    The bound is the root LP of the y-only model with every violated cover and window row
    separated (for window models this is the LP of the full windows formulation).

    """
    coverage = _coverage_of(instance, coverage, 'lp_lower_bound')
    if not _has_module('highspy'):
        raise SolverError('the LP bound needs highspy')
    oracle = CutOracle(coverage)
    bound = BranchAndCut(oracle, time.monotonic() + 600.0).root_bound()
    if bound is None or not math.isfinite(bound):
        raise SolverError('the LP relaxation did not solve')
    return float(bound)


def _coverage_of(instance: Instance, coverage: Optional[Coverage], caller: str) -> Coverage:
    """Return ``coverage`` (built if None) after checking that it is ``instance``'s own."""
    if not isinstance(instance, Instance):
        raise InvalidRequestError(f'{caller} needs an Instance, got {type(instance).__name__}')
    if coverage is None:
        return build_coverage(instance)
    if not isinstance(coverage, Coverage) or coverage.instance is not instance:
        raise InvalidRequestError(f'{caller}: coverage must be build_coverage(instance) of the '
                                  f'instance it is given with')
    return coverage


def _check_solver(solver: str, allow_auto: bool = True) -> List[str]:
    """Refuse an unknown or uninstalled solver name; return the installed back ends."""
    installed = available_solvers()
    if solver == 'auto' and allow_auto:
        return installed
    if solver not in SOLVERS:
        raise InvalidRequestError(f'unknown solver {solver!r}; expected '
                                  f'{"auto or " if allow_auto else ""}one of '
                                  f'{", ".join(SOLVERS)}')
    if solver not in installed:
        raise SolverError(f'solver {solver!r} is not installed; installed: '
                          f'{", ".join(installed) or "none"}')
    return installed


def _resolve(coverage: Coverage, solver: str, formulation: str) -> Tuple[str, str]:
    if formulation not in FORMULATIONS:
        raise InvalidRequestError(f'unknown formulation {formulation!r}; expected one of '
                                  f'{", ".join(FORMULATIONS)}')
    installed = _check_solver(solver)
    exact_windows = window_exact(coverage)
    if formulation == 'auto':
        formulation = 'windows' if exact_windows else 'lazy'
    if formulation == 'windows' and not exact_windows:
        raise InvalidRequestError(
            'the windows formulation is exact only when validity is the angle window (no '
            'distance-dependent U*) with min_angle <= pi/3; use lazy or auto')
    if solver == 'auto':
        usable = [name for name in installed if formulation != 'paper' or name != 'bc']
        if not usable:
            raise SolverError(f'no installed solver can run the {formulation} formulation')
        solver = usable[0]
    if formulation == 'paper' and solver == 'bc':
        raise InvalidRequestError('the branch-and-cut solver runs the y-only formulations '
                                  'only; use highs, cbc or cpsat for the paper formulation')
    return solver, formulation


def check_time_limit(time_limit_s: float, name: str = 'time_limit_s') -> float:
    """Return ``time_limit_s`` [s] as a float; InvalidRequestError unless positive and finite."""
    seconds = math.nan
    if is_real(time_limit_s):
        try:
            seconds = float(time_limit_s)
        except OverflowError:       # an int beyond float's range
            seconds = math.inf
    if not (math.isfinite(seconds) and seconds > 0.0):
        raise InvalidRequestError(f'{name} must be a positive number of seconds, got '
                                  f'{shown(time_limit_s)}')
    return seconds


def check_threads(threads: Optional[int]) -> None:
    """Raise InvalidRequestError unless ``threads`` is None or an integer in [1, MAX_THREADS]."""
    if threads is not None and not (isinstance(threads, int) and not isinstance(threads, bool)
                                    and 1 <= threads <= MAX_THREADS):
        raise InvalidRequestError(f'threads must be an integer in [1, {MAX_THREADS}] or None, '
                                  f'got {threads!r}')


def warm_up_solver(solver: str) -> float:
    """
    Solve a three-variable model once with ``solver``'s back end; return the seconds taken.

    The first call of a back end in a process pays its one-time set-up (CP-SAT: about
    0.25 s on the project's 2-core machine, 4 ms for this model on the next call, 15-20 ms
    for a paper-size round).  A benchmark that times one solve, or a process that will serve
    requests with a non-default back end, calls this first so that the set-up is not charged
    to a real solve.  ``bc`` warms HiGHS's LP, the others their MIP path (``cbc`` runs as a
    subprocess per solve, so there is little to warm).

    """
    _check_solver(solver, allow_auto=False)
    started = time.monotonic()
    # min y0 + y1 + y2 subject to y0 + y1 >= 1 and y1 + y2 >= 1: the optimum is y1 alone.
    if solver == 'bc':
        import highspy
        highs = highspy.Highs()
        highs.setOptionValue('output_flag', False)
        highs.setOptionValue('threads', lp_threads())
        highs.addVars(3, np.zeros(3), np.ones(3))
        highs.changeColsCost(3, np.arange(3, dtype=np.int32), np.ones(3))
        highs.addRows(2, np.ones(2), np.full(2, highspy.kHighsInf), 4,
                      np.array([0, 2], dtype=np.int32), np.array([0, 1, 1, 2], dtype=np.int32),
                      np.ones(4))
        run_lp(highs)
        values = np.asarray(highs.getSolution().col_value, dtype=float)
    else:
        rows = _Rows()
        rows.add(np.array([0, 1]), 1)
        rows.add(np.array([1, 2]), 1)
        values, _, _ = _solve_y_mip(solver, 3, rows, 10.0, None, None, 0.0)
    if values is None or not np.allclose(values, [0.0, 1.0, 0.0], atol=1e-6):
        raise SolverError(f'{solver} answered the warm-up model wrongly: {values}')
    return time.monotonic() - started


def solve_exact(instance: Instance, coverage: Optional[Coverage] = None, *,
                solver: str = 'auto', formulation: str = 'auto', time_limit_s: float = 60.0,
                progress: Progress = None, warm_start: Optional[np.ndarray] = None,
                mip_gap: float = 0.0, threads: Optional[int] = None) -> PlacementResult:
    """
    Return a proven-optimal placement, or at the time limit the best one with its bound.

    ``warm_start`` holds candidate indices of a known placement (used if valid).  The search
    stops once (|S| − bound)/|S| ≤ ``mip_gap`` (the paper formulation, a reference, always
    solves to optimality or its limit).  ``threads``: threads of the branch-and-cut
    tree search (None: :func:`.branch_and_cut.default_threads`, by instance size; the MIP
    back-ends ignore it).  Raises InfeasibleError (naming the targets) before any solver
    runs when some target has no valid pair among all candidates, and SolverError when a
    solver fails or nothing valid was found in time.  The time limit bounds the search, not
    the steps that always run to their end: the row oracle, the first greedy cover (the
    placement to fall back on) and the checker after the search (at 2,000 x 800, 0.1-0.2 s
    each: a limit of 0.01 s took 0.4-0.7 s in all).  Beyond those it holds for every
    formulation and solver but two cases.  The paper formulation (a reference for the
    benchmarks; nothing else runs it) builds its model and hands it to the back end before
    any clock runs (250 x 150 grid: 4 s to build, 4-5 s more to write CBC's MPS file or copy
    it into HiGHS).  CBC looks at its limit only after its root LP (on paper models it ran
    on for minutes), so its process is killed ``CBC_KILL_GRACE_S`` after the limit, which is
    then a time-out; up to that much beyond a short limit is CBC's process start and file
    transfer.

    """
    started = time.monotonic()
    seconds = check_time_limit(time_limit_s)
    if progress is not None and not callable(progress):
        raise InvalidRequestError(f'progress must be a callable or None, got {progress!r}')
    if not (isinstance(mip_gap, (int, float)) and 0.0 <= mip_gap < 1.0):
        raise InvalidRequestError(f'mip_gap must be in [0, 1), got {mip_gap!r}')
    check_threads(threads)
    deadline = started + seconds
    coverage = _coverage_of(instance, coverage, 'solve_exact')
    solver, formulation = _resolve(coverage, solver, formulation)
    _check_coverable(instance, coverage)
    warm = _valid_warm_start(instance, warm_start)
    details: Dict[str, object] = {'formulation': formulation, 'solver': solver,
                                  'time_limit_s': seconds}
    if formulation == 'paper':
        placement, lower_bound, proven = _solve_paper(coverage, solver, deadline, progress,
                                                      warm, details)
    elif solver == 'bc':
        placement, lower_bound, proven = _solve_branch_and_cut(
            coverage, deadline, progress, warm, mip_gap, details, threads)
    else:
        placement, lower_bound, proven = _solve_rounds(coverage, solver, deadline, progress,
                                                       warm, mip_gap, details, formulation)
    if placement is None:
        raise SolverError(f'{solver} found no valid placement within {seconds:g} s '
                          f'({details.get("stopped", "time limit")})')
    placement = np.unique(np.asarray(placement, dtype=np.int64))
    solve_time = time.monotonic() - started
    check = check_placement(instance, instance.candidates[placement],
                            headings_rad=instance.headings_of(placement))
    if not check.valid:
        raise SolverError(f'{solver} returned a placement the checker rejects: {check.message}')
    lower_bound = int(min(max(lower_bound, 2), len(placement)))
    proven = proven or lower_bound >= len(placement)
    details['check_time_s'] = round(time.monotonic() - started - solve_time, 4)
    gap = (len(placement) - lower_bound) / len(placement)
    message = 'proven optimal' if proven else (
        f'best placement found, lower bound {lower_bound} (gap {100.0 * gap:.1f} %)'
        + (' at the time limit' if details.get('timed_out') else ' within the requested gap'))
    return PlacementResult(
        status=STATUS_OPTIMAL if proven else STATUS_FEASIBLE, algorithm='exact',
        sensors=instance.candidates[placement], candidate_indices=placement,
        lower_bound=lower_bound, solve_time_s=solve_time, check=check, solver=solver,
        formulation=formulation, message=message, details=details,
        headings_rad=instance.headings_of(placement))


def _valid_warm_start(instance: Instance,
                      warm_start: Optional[np.ndarray]) -> Optional[np.ndarray]:
    if warm_start is None:
        return None
    try:
        raw = np.asarray(warm_start)
        given = raw.astype(float).ravel() if raw.dtype.kind in 'iuf' else np.array([math.nan])
    except NOT_A_NUMBER:
        given = np.array([math.nan])
    if not np.all(np.isfinite(given)) or not np.array_equal(given, np.round(given)):
        raise InvalidRequestError('warm_start must hold candidate indices (integers) in '
                                  f'[0, {instance.num_candidates}), got {shown(warm_start)}')
    warm = np.unique(given.astype(np.int64))
    if len(warm) == 0 or warm.min() < 0 or warm.max() >= instance.num_candidates:
        raise InvalidRequestError('warm_start must hold candidate indices in '
                                  f'[0, {instance.num_candidates})')
    return warm


def _gap_target(size: int, mip_gap: float) -> int:
    """Return the lower bound that closes the requested gap for a placement of ``size``."""
    return int(math.ceil(size * (1.0 - mip_gap) - 1e-9))


def _incumbent_search(oracle: CutOracle, offer: Callable[[np.ndarray, str], bool],
                      warm: Optional[np.ndarray], target_size: int, until: float,
                      details: Dict[str, object], max_stall: int = 4000,
                      priority: Optional[np.ndarray] = None) -> SwapSearch:
    """
    Offer the warm start and the greedy cover, then run the swap search until ``until``.

    ``priority`` (such as the root LP's y values) breaks the greedy's near ties.

    """
    started = time.monotonic()
    search = SwapSearch(oracle)
    if warm is not None:
        offer(warm, 'warm start')
    greedy = search.greedy(priority if GREEDY_LP_PRIORITY else None)
    offer(greedy, 'greedy')
    start = greedy
    if warm is not None and len(warm) < len(greedy) and len(oracle.uncovered(warm)) == 0:
        start = warm
    search.begin(start)
    search.run(target_size, until, max_stall=max_stall,
               on_found=lambda placement: offer(placement, 'swap search'))
    details['incumbent_time_s'] = round(time.monotonic() - started, 4)
    return search


def _warm_search_end(deadline: float) -> float:
    """Return when an incumbent search before the MIP ends: a share of the time left, capped."""
    now = time.monotonic()
    return min(deadline, now + min(SWAP_SEARCH_MAX_S,
                                   SWAP_SEARCH_SHARE * max(0.0, deadline - now)))


def _second_start(oracle: CutOracle, offer: Callable[[np.ndarray, str], bool],
                  search: SwapSearch, target_size: int, deadline: float,
                  details: Dict[str, object]) -> SwapSearch:
    """Run a swap search from the unguided greedy cover; return the better of the two."""
    second_details: Dict[str, object] = {}
    second = _incumbent_search(oracle, offer, None, target_size, _warm_search_end(deadline),
                               second_details, max_stall=SWAP_SEARCH_WARM_STALL)
    details['second_start_time_s'] = second_details['incumbent_time_s']
    return second if len(second.best) < len(search.best) else search


def _solve_branch_and_cut(coverage: Coverage, deadline: float, progress: Progress,
                          warm: Optional[np.ndarray], mip_gap: float,
                          details: Dict[str, object], threads: Optional[int] = None):
    """
    Alternate branch-and-cut and swap search in growing time slices.

    The swap search is good at finding covers of optimal size, the branch-and-cut at proving
    them: each slice of the tree search starts from the best cover known, each slice of the
    swap search aims at the tree's current lower bound.  Both stop as soon as they meet.

    """
    built = time.monotonic()
    oracle = CutOracle(coverage)
    details['build_time_s'] = round(time.monotonic() - built, 4)
    details.update(_model_size(oracle))
    tree = BranchAndCut(oracle, deadline, progress, mip_gap=mip_gap, threads=threads)
    root = tree.root_bound()
    details['root_lp_bound'] = root
    target = int(math.ceil(root - 1e-6)) if root is not None else 2
    # The root LP's y values guide the greedy.
    root_values = tree.root_values
    # The greedy cover (and the warm start), a short burst of swap search, then the slices.
    burst_started = time.monotonic()
    burst_end = min(deadline, burst_started + FIRST_SWAP_BURST_S)
    search = _incumbent_search(oracle, tree.offer, warm, target, burst_end, details,
                               max_stall=FIRST_SWAP_BURST_STALL, priority=root_values)
    _finish_burst(search, tree, target, burst_started, deadline)
    details['incumbent_time_s'] = round(time.monotonic() - burst_started, 4)
    if oracle.num_candidates >= SECOND_START_MIN_CANDIDATES and len(search.best) > target \
            and time.monotonic() < deadline:
        search = _second_start(oracle, tree.offer, search, target, deadline, details)
    solve_started = time.monotonic()
    length = FIRST_SLICE_S
    share = SWAP_SLICE_SHARE
    while True:
        tree.run(until=time.monotonic() + length)
        if tree.finished or time.monotonic() >= deadline:
            break
        target = int(math.ceil(tree.lower_bound() - 1e-6))
        if tree.incumbent is not None and len(tree.incumbent) < len(search.best):
            search.begin(tree.incumbent)
        if search.stall < SWAP_SEARCH_STALL and len(search.best) >= target + SWAP_SLICE_MIN_GAP:
            size = len(search.best)
            search.run(target, min(deadline, time.monotonic() + share * length),
                       max_stall=SWAP_SEARCH_STALL,
                       on_found=lambda placement: tree.offer(placement, 'swap search'))
            # A slice that found nothing smaller halves the next one's share.
            share = SWAP_SLICE_SHARE if len(search.best) < size else \
                max(SWAP_SLICE_MIN_SHARE, 0.5 * share)
        length = min(MAX_SLICE_S, 2.0 * length)
    outcome = tree.outcome()
    details['search_time_s'] = round(time.monotonic() - solve_started, 4)
    details['swap_search_iterations'] = search.iterations
    details.update(outcome.stats)
    details['timed_out'] = outcome.timed_out
    return outcome.placement, max(outcome.lower_bound, target), outcome.proven


def _finish_burst(search: SwapSearch, tree: BranchAndCut, target: int, started: float,
                  deadline: float) -> None:
    """
    Run the first swap-search burst to its end (see FIRST_SWAP_BURST_S and below).

    Two or more above the root bound the cover is rarely optimal yet, so the burst stalls
    only after FIRST_SWAP_BURST_GAP_STALL moves; each smaller cover found sets the stall
    limit anew (one above the bound: FIRST_SWAP_BURST_STALL).  A burst whose clock ends
    before it has made FIRST_SWAP_BURST_MIN_MOVES moves goes on to that many (until
    FIRST_SWAP_BURST_MAX_S), so a slow moment of the machine does not change what it finds.

    """
    def offer(placement: np.ndarray) -> None:
        tree.offer(placement, 'swap search')

    hard_end = min(deadline, started + FIRST_SWAP_BURST_MAX_S)
    while len(search.best) > target:
        stall = FIRST_SWAP_BURST_GAP_STALL if len(search.best) - target >= 2 \
            else FIRST_SWAP_BURST_STALL
        now = time.monotonic()
        if search.stall >= stall or now >= hard_end:
            return
        if now < started + FIRST_SWAP_BURST_S:
            end, moves = min(deadline, started + FIRST_SWAP_BURST_S), None
        elif search.iterations < FIRST_SWAP_BURST_MIN_MOVES:
            end, moves = hard_end, FIRST_SWAP_BURST_MIN_MOVES - search.iterations
        else:
            return
        before = search.iterations
        search.run(target, end, max_stall=stall, on_found=offer, max_moves=moves,
                   return_on_found=True)
        if search.iterations == before and time.monotonic() < end:
            return      # nothing to move (a cover of fewer than two sensors)


def _model_size(oracle: CutOracle) -> Dict[str, object]:
    """Return the size of the full y-only windows model (what the separation avoids)."""
    return {'variables': oracle.num_candidates,
            'full_model_rows': oracle.num_windows + oracle.num_targets,
            'full_model_nonzeros': oracle.full_model_nonzeros(),
            'visible_pairs': int(len(oracle.entry_target))}


# --- MIP back-ends: y-only rounds -------------------------------------------------------------


class _Rows:
    """A growing list of rows Σ_{support} y ≥ rhs, deduplicated."""

    def __init__(self) -> None:
        self.supports: List[np.ndarray] = []
        self.rhs: List[int] = []
        self._seen = set()

    def add(self, support: np.ndarray, rhs: int) -> bool:
        support = np.unique(np.asarray(support, dtype=np.int64))
        key = (rhs, support.tobytes())
        if key in self._seen:
            return False
        self._seen.add(key)
        self.supports.append(support)
        self.rhs.append(rhs)
        return True

    def add_csr(self, starts: np.ndarray, index: np.ndarray, rhs: int) -> int:
        return sum(self.add(index[starts[k]:starts[k + 1]], rhs) for k in range(len(starts) - 1))

    @property
    def nonzeros(self) -> int:
        return int(sum(len(support) for support in self.supports))


def _root_rows(oracle: CutOracle, deadline: float) -> Tuple[_Rows, Optional[float]]:
    """Return the rows of the root LP (cover and window rows the LP needed) and its bound."""
    rows = _Rows()
    bound = None
    if _has_module('highspy'):
        search = BranchAndCut(oracle, deadline)
        bound = search.root_bound()
        lp = search.lp
        for kind, ref in zip(lp.kind.tolist(), lp.ref.tolist()):
            if kind == lp.KIND_COVER:
                rows.add_csr(*oracle.cover_rows(np.array([ref])), 2)
            elif kind == lp.KIND_WINDOW:
                rows.add_csr(*oracle.window_rows(np.array([ref])), 1)
    else:
        rows.add_csr(*oracle.cover_rows(np.arange(oracle.num_targets)), 2)
    return rows, bound


def _violated_rows(oracle: CutOracle, placement: np.ndarray, uncovered: np.ndarray,
                   formulation: str, rows: _Rows) -> int:
    """Add rows that cut off ``placement`` for (some of) its uncovered targets."""
    added = 0
    values = np.zeros(oracle.num_candidates)
    values[placement] = 1.0
    if formulation == 'windows':
        window, total = oracle.masses(values)
        inside = oracle.maximal & (window >= total[oracle.entry_target] - 0.5)
        entries = np.flatnonzero(inside & np.isin(oracle.entry_target, uncovered))
        added += rows.add_csr(*oracle.window_rows(entries), 1)
        short = uncovered[total[uncovered] < 1.5]
        added += rows.add_csr(*oracle.cover_rows(short), 2)
    if added == 0:
        for target in uncovered[:ROUND_CUTS]:
            added += rows.add(oracle.lazy_cut(int(target), placement), 1)
    return added


def _solve_rounds(coverage: Coverage, solver: str, deadline: float, progress: Progress,
                  warm: Optional[np.ndarray], mip_gap: float, details: Dict[str, object],
                  formulation: str):
    built = time.monotonic()
    oracle = CutOracle(coverage)
    rows, root = _root_rows(oracle, deadline)
    details['build_time_s'] = round(time.monotonic() - built, 4)
    details.update(_model_size(oracle))
    details['root_lp_bound'] = root
    lower_bound = int(math.ceil(root - 1e-6)) if root is not None else 2
    best: List[Optional[np.ndarray]] = [None]

    def offer(placement: np.ndarray, source: str) -> bool:
        placement = np.unique(np.asarray(placement, dtype=np.int64))
        if best[0] is not None and len(placement) >= len(best[0]):
            return False
        if len(oracle.uncovered(placement)):
            return False
        best[0] = placement
        if progress is not None:
            progress(f'incumbent {len(placement)} sensors ({source})')
        return True

    _incumbent_search(oracle, offer, warm, lower_bound, _warm_search_end(deadline), details,
                      max_stall=SWAP_SEARCH_WARM_STALL)
    rounds = 0
    proven = False
    timed_out = False
    full = False
    solve_time = 0.0
    while True:
        if best[0] is not None and lower_bound >= _gap_target(len(best[0]), mip_gap):
            proven = lower_bound >= len(best[0])
            break
        remaining = deadline - time.monotonic()
        if remaining <= 0.0:
            timed_out = True
            break
        rounds += 1
        started = time.monotonic()
        bound_before = lower_bound
        values, round_bound, optimal = _solve_y_mip(
            solver, oracle.num_candidates, rows, remaining, best[0], progress, mip_gap)
        solve_time += time.monotonic() - started
        if round_bound is not None:
            lower_bound = max(lower_bound, int(math.ceil(round_bound - 1e-6)))
        if values is None:
            timed_out = True
            break
        placement = np.flatnonzero(values > 0.5)
        uncovered = oracle.uncovered(placement)
        if progress is not None:
            progress(f'round {rounds}: {len(placement)} sensors, {len(uncovered)} targets '
                     f'uncovered, {len(rows.supports)} rows, bound {lower_bound}')
        if len(uncovered) == 0:
            improved = offer(placement, f'{solver} round {rounds}')
            if not optimal:
                timed_out = True
                break
            if not improved and lower_bound <= bound_before:
                # The MIP's optimum (within the gap) on these rows, with its own bound: a
                # next round would get the same answer.  The bound is the solver's dual
                # bound, never len(placement): HiGHS 1.16 had handed back its start's values
                # with the objective of a better solution.
                break
            continue
        if not optimal and deadline - time.monotonic() <= 0.0:
            timed_out = True
            break
        if _violated_rows(oracle, placement, uncovered, formulation, rows) == 0:
            raise SolverError(f'{solver}: an invalid placement produced no new row')
        if formulation == 'windows' and not full and solver in ROUNDS_FULL_MODEL_SOLVERS \
                and oracle.full_model_nonzeros() <= ROUNDS_FULL_MODEL_NONZEROS:
            # One round was not enough: give the MIP the whole (exact) windows model.
            full = True
            rows.add_csr(*oracle.window_rows(np.flatnonzero(oracle.maximal)), 1)
            rows.add_csr(*oracle.cover_rows(np.flatnonzero(oracle.counts > 0)), 2)
    details.update({'rounds': rounds, 'rows': len(rows.supports), 'nonzeros': rows.nonzeros,
                    'search_time_s': round(solve_time, 4), 'timed_out': timed_out})
    if best[0] is not None and lower_bound >= len(best[0]):
        proven = True
    return best[0], lower_bound, proven


def _solve_y_mip(solver: str, count: int, rows: _Rows, time_limit_s: float,
                 start: Optional[np.ndarray], progress: Progress, mip_gap: float):
    """Solve min Σy over the rows; return (y or None, proven bound or None, optimal)."""
    if solver == 'cpsat':
        return _solve_y_cpsat(count, rows, time_limit_s, start, progress, mip_gap)
    import pulp
    problem = pulp.LpProblem('placement_y', pulp.LpMinimize)
    y = [_binary_variable(problem, f'y{j}') for j in range(count)]
    problem += pulp.lpSum(y)
    for support, rhs in zip(rows.supports, rows.rhs):
        problem += pulp.LpAffineExpression([(y[j], 1.0) for j in support]) >= rhs
    values, bound, optimal = _run_pulp(problem, y, solver, time_limit_s, start, progress,
                                       mip_gap, nonzeros=rows.nonzeros)
    return values, bound, optimal


def _binary_variable(problem, name: str):
    """
    Return a new binary PuLP variable of ``problem``.

    PuLP 3.3 deprecates building an LpVariable directly (4.0 keeps only
    ``problem.add_variable``); older PuLP, such as Ubuntu 24.04's python3-pulp for a Jazzy
    install, has only LpVariable.

    """
    import pulp
    add = getattr(problem, 'add_variable', None)
    return add(name, cat='Binary') if add is not None else pulp.LpVariable(name, cat='Binary')


class _HighsWithStart:
    """
    Factory for a PuLP HiGHS solver that passes a start solution and forwards its log.

    HiGHS runs in a thread of its own (:func:`_run_interruptibly`): a Ctrl-C stops it at its
    next MIP or simplex interrupt check and is raised once it has returned.  Given a start,
    HiGHS 1.16 with presolve ends a MIP with status Optimal, the objective and dual bound of
    a better solution, and the start's column values (paper-size uniform seed 2: objective
    12, the 13-sensor start handed back, in its improving-solution callback too); without
    presolve it returns the solution it found, so a MIP with a start runs without presolve.

    """

    @staticmethod
    def make(time_limit_s: float, start_values: Optional[Dict[str, float]],
             progress: Progress, mip_gap: float):
        import highspy
        import pulp

        deadline = time.monotonic() + time_limit_s
        stopping = threading.Event()
        kinds = highspy.cb.HighsCallbackType

        def callback(callback_type, message, data_out, data_in, user_data):
            if callback_type == kinds.kCallbackLogging:
                text = str(message).rstrip()
                if text and progress is not None:
                    progress(text)
            elif stopping.is_set():
                data_in.user_interrupt = True

        class Solver(pulp.HiGHS):

            def callSolver(self, lp):  # noqa: N802 (PuLP's method name)
                # PuLP has just copied the model into HiGHS; the limit counts that too.
                lp.solverModel.setOptionValue(
                    'time_limit', max(0.01, deadline - time.monotonic()))
                if start_values is not None:
                    # With presolve, HiGHS 1.16 hands back the start's values (see above).
                    lp.solverModel.setOptionValue('presolve', 'off')
                    solution = highspy.HighsSolution()
                    column = [0.0] * len(lp.variables())
                    for variable in lp.variables():
                        column[variable.index] = start_values.get(variable.name, 0.0)
                    solution.col_value = column
                    lp.solverModel.setSolution(solution)
                _run_interruptibly(lp.solverModel.run, stopping.set, 'highs_solve')

        active = [kinds.kCallbackMipInterrupt, kinds.kCallbackSimplexInterrupt]
        if progress is not None:
            active.append(kinds.kCallbackLogging)
        return Solver(msg=progress is not None, timeLimit=max(0.01, time_limit_s),
                      gapRel=mip_gap if mip_gap > 0.0 else None,
                      callbackTuple=(callback, None), callbacksToActivate=active)


def _run_pulp(problem, variables, solver: str, time_limit_s: float,
              start: Optional[np.ndarray], progress: Progress, mip_gap: float,
              nonzeros: int = 0):
    """
    Solve a PuLP problem with HiGHS or CBC within ``time_limit_s`` (model transfer included).

    PuLP hands the model to CBC through an MPS file; that transfer is not under CBC's clock,
    so CBC gets the limit minus an estimate of it (``CBC_TRANSFER_S_PER_NONZERO``).  The
    bound returned is a proven lower bound: the HiGHS MIP's dual bound; for CBC the optimum,
    or, when it stopped within ``mip_gap`` (which PuLP also reads as optimal), the lower
    bound its log states.

    """
    import pulp
    start_values = None
    if start is not None:
        chosen = {int(j) for j in start}
        start_values = {v.name: (1.0 if int(v.name[1:]) in chosen else 0.0)
                        for v in variables if v.name.startswith('y')}
    log_path = None
    if solver == 'highs':
        backend = _HighsWithStart.make(time_limit_s, start_values, progress, mip_gap)
    else:
        if start_values is not None:
            for variable in problem.variables():
                variable.setInitialValue(start_values.get(variable.name, 0.0))
        handle, log_path = tempfile.mkstemp(prefix='cbc_', suffix='.log')
        os.close(handle)
        budget = time_limit_s - CBC_TRANSFER_S_PER_NONZERO * nonzeros
        backend = _cbc_command()(msg=False, timeLimit=round(max(0.05, budget), 2),
                                 warmStart=start_values is not None, logPath=log_path,
                                 gapRel=mip_gap if mip_gap > 0.0 else None)
        backend.kill_at = time.monotonic() + time_limit_s + CBC_KILL_GRACE_S
    started = time.monotonic()
    on_gap, gap_bound = False, None
    try:
        problem.solve(backend)
    except pulp.PulpSolverError as error:
        raise SolverError(f'{solver} failed: {error}') from None
    finally:
        if log_path is not None:
            on_gap, gap_bound = _forward_log(log_path, progress)
    values = np.array([v.varValue if v.varValue is not None else 0.0 for v in variables])
    has_solution = problem.sol_status in (pulp.LpSolutionOptimal,
                                          pulp.LpSolutionIntegerFeasible)
    optimal = problem.status == pulp.LpStatusOptimal and \
        problem.sol_status == pulp.LpSolutionOptimal
    bound = None
    if solver == 'highs' and getattr(problem, 'solverModel', None) is not None:
        info = problem.solverModel.getInfo()
        bound = float(info.mip_dual_bound) if math.isfinite(info.mip_dual_bound) else None
    if optimal and bound is None:
        bound = float(pulp.value(problem.objective) or 0.0)
        if on_gap:
            # CBC stopped by its gapRel: the solution is within the gap, not optimal, and
            # the objective is no bound.  CBC stops once (objective - bound) <= gapRel times
            # the larger of the two.
            fallback = bound * (1.0 - mip_gap)
            bound = min(bound, fallback if gap_bound is None or not math.isfinite(gap_bound)
                        else gap_bound)
    if problem.status == pulp.LpStatusInfeasible:
        if solver == 'cbc' and time.monotonic() - started >= CBC_CUT_SHORT_SHARE * time_limit_s:
            # The model is feasible (every candidate placed satisfies it): CBC's
            # preprocessing, cut short by a budget of a fraction of a second (the last round
            # before the deadline, a loaded machine), says 'infeasible'.  A time-out, then.
            if progress is not None:
                progress('cbc: preprocessing cut short by the time limit says infeasible; '
                         'taken as a time-out')
            return None, None, False
        raise SolverError(f'{solver} reports the model infeasible (the coverability check '
                          f'passed, so this is a solver failure)')
    return (values if has_solution else None), bound, optimal


def _cbc_command():
    """
    Return a PuLP CBC command class whose process is ours: stopped on Ctrl-C, files removed.

    CBC still running at ``kill_at`` (a monotonic time) is killed, and the solve ends
    'not solved' without a solution: a time-out.

    PuLP's PULP_CBC_CMD waits for CBC in ``Popen.wait()`` and deletes its MPS, start and
    solution files only after a normal end: a Ctrl-C (KeyboardInterrupt out of that wait)
    left CBC running on, up to its time limit or beyond (a SIGINT sent to the Python process
    alone never reaches it), and the files in the temporary directory.  This command runs the
    same CBC command line in a temporary directory of its own, waits in short waits, kills
    CBC on any exception (re-raised) and removes the directory whatever happens.

    """
    import pulp

    class Command(pulp.PULP_CBC_CMD):

        kill_at = math.inf

        def actualSolve(self, lp, **kwargs):  # noqa: N802 (PuLP's method name)
            if not self.executable(self.path):
                raise pulp.PulpSolverError(f'cannot execute {self.path}')
            with tempfile.TemporaryDirectory(prefix='sensor_placement_cbc_') as folder:
                mps, start, solution = (os.path.join(folder, f'model.{ext}')
                                        for ext in ('mps', 'mst', 'sol'))
                names = lp.writeMPS(mps, rename=1)
                variables, variable_names, constraint_names, _ = names
                args = [self.path, mps] + (['-max'] if lp.sense == pulp.LpMaximize else [])
                if self.optionsDict.get('warmStart', False):
                    self.writesol(start, lp, variables, variable_names, constraint_names)
                    args += ['-mips', start]
                if self.timeLimit is not None:
                    args += ['-sec', str(self.timeLimit)]
                for option in self.options + self.getOptions():
                    args += ('-' + option).split()
                args += ['-solve' if self.mip else '-initialSolve', '-printingOptions', 'all',
                         '-solution', solution]
                finished = False
                if time.monotonic() < self.kill_at:     # writing the files took the time
                    with open(self.optionsDict['logPath'], 'w') as log:
                        finished = _wait_for_cbc(subprocess.Popen(
                            args, stdout=log, stderr=log, stdin=subprocess.DEVNULL),
                            self.kill_at)
                if not finished:
                    lp.assignStatus(pulp.LpStatusNotSolved, pulp.LpSolutionNoSolutionFound)
                    return lp.status
                if not os.path.exists(solution):
                    raise pulp.PulpSolverError(f'{self.path} wrote no solution')
                status, values, costs, prices, slacks, sol_status = self.readsol_MPS(
                    solution, lp, variables, variable_names, constraint_names)
            lp.assignVarsVals(values)
            lp.assignVarsDj(costs)
            lp.assignConsPi(prices)
            lp.assignConsSlack(slacks, activity=True)
            lp.assignStatus(status, sol_status)
            return status

    return Command


def _wait_for_cbc(process: subprocess.Popen, kill_at: float) -> bool:
    """
    Wait for CBC; return False if it was killed at ``kill_at``, True if it ended by itself.

    On any exception (a Ctrl-C) CBC is killed and reaped, and the exception re-raised.

    """
    import pulp
    try:
        while True:
            try:
                code = process.wait(0.05)
                break
            except subprocess.TimeoutExpired:
                if time.monotonic() >= kill_at:
                    process.kill()
                    process.wait()
                    return False
    except BaseException:  # noqa: B902 - re-raised once CBC is gone
        process.kill()
        while True:         # further Ctrl-Cs wait for it: it ends within moments
            try:
                process.wait()
                break
            except KeyboardInterrupt:
                continue
        raise
    if code != 0:
        raise pulp.PulpSolverError(f'cbc exited with code {code}')
    return True


def _forward_log(path: str, progress: Progress) -> Tuple[bool, Optional[float]]:
    """
    Pass CBC's log to ``progress`` and delete it; return (stopped on gap, its lower bound).

    CBC ends a search cut short by its gapRel with 'Result - Optimal solution found (within
    gap tolerance)', then 'Objective value:' and 'Lower bound:' lines; the bound is None if
    the log has none.

    """
    on_gap, lower = False, None
    try:
        with open(path, encoding='utf-8', errors='replace') as handle:
            for line in handle:
                text = line.strip()
                if progress is not None and text:
                    progress(line.rstrip())
                if text.startswith('Result - '):
                    on_gap = 'gap tolerance' in text
                elif on_gap and text.startswith('Lower bound:'):
                    try:
                        lower = float(text.split(':', 1)[1])
                    except ValueError:
                        lower = None
    except OSError:
        pass
    finally:
        try:
            os.unlink(path)
        except OSError:
            pass
    return on_gap, lower


def _solve_y_cpsat(count: int, rows: _Rows, time_limit_s: float, start: Optional[np.ndarray],
                   progress: Progress, mip_gap: float):
    from ortools.sat.python import cp_model
    model = cp_model.CpModel()
    y = [model.new_bool_var(f'y{j}') for j in range(count)]
    for support, rhs in zip(rows.supports, rows.rhs):
        if rhs == 1:
            model.add_bool_or([y[j] for j in support])
        else:
            model.add(sum(y[j] for j in support) >= rhs)
    model.minimize(sum(y))
    if start is not None:
        chosen = {int(j) for j in start}
        for j in range(count):
            model.add_hint(y[j], 1 if j in chosen else 0)
    values, bound, optimal = _run_cpsat(model, y, time_limit_s, progress, mip_gap)
    return values, bound, optimal


def _run_interruptibly(solve: Callable[[], object], stop: Callable[[], None],
                       name: str) -> object:
    """
    Return ``solve()``, run in a thread of its own; a Ctrl-C calls ``stop()`` and is raised.

    Python runs its SIGINT handler in the main thread only, between bytecodes: a solver
    that holds the main thread in native code sees a Ctrl-C late or not at all (CP-SAT
    caught SIGINT itself and ended its search as at a time limit, so the CLI went on and
    exited 0; HiGHS caught the KeyboardInterrupt raised in its log callback, printed its
    stack and went on, and without a callback solved to its time limit before Python saw
    the signal).  Here the main thread waits in short waits, where Python raises
    KeyboardInterrupt at once, asks the solver to stop, waits for it and re-raises.

    """
    outcome: Dict[str, object] = {}
    # Awaited through an Event, not Thread.join: Python 3.11's join, cut by a
    # KeyboardInterrupt, can mark a running thread stopped (bpo-45274's handling), and a
    # solver thread still running as the interpreter exits aborts the process.
    done = threading.Event()

    def run() -> None:
        try:
            outcome['result'] = solve()
        except BaseException as error:  # noqa: B902 - re-raised in the caller's thread
            outcome['error'] = error
        finally:
            done.set()

    threading.Thread(target=run, name=name, daemon=True).start()
    try:
        while not done.wait(0.05):
            pass
    except KeyboardInterrupt:
        stop()
        while True:         # the search ends within moments; further Ctrl-Cs wait for it
            try:
                if done.wait(0.05):
                    break
            except KeyboardInterrupt:
                continue
        raise
    if 'error' in outcome:
        raise outcome['error']
    return outcome['result']


def _run_cpsat(model, y, time_limit_s: float, progress: Progress, mip_gap: float):
    from ortools.sat.python import cp_model
    engine = cp_model.CpSolver()
    engine.parameters.max_time_in_seconds = max(0.01, float(time_limit_s))
    engine.parameters.num_workers = CPSAT_WORKERS
    if mip_gap > 0.0:
        engine.parameters.relative_gap_limit = float(mip_gap)
    if progress is not None:
        engine.parameters.log_search_progress = True
        engine.log_callback = lambda line: progress(line) if line.strip() else None
    # CP-SAT leaves SIGINT to Python (see _run_interruptibly).
    engine.parameters.catch_sigint_signal = False
    status = _run_interruptibly(lambda: engine.solve(model), engine.stop_search, 'cpsat_solve')
    if status == cp_model.INFEASIBLE:
        raise SolverError('cpsat reports the model infeasible (the coverability check passed, '
                          'so this is a solver failure)')
    if status not in (cp_model.OPTIMAL, cp_model.FEASIBLE):
        bound = engine.best_objective_bound if status == cp_model.UNKNOWN else None
        return None, (bound if bound is not None and math.isfinite(bound) else None), False
    values = np.array([engine.value(v) for v in y], dtype=float)
    return values, float(engine.best_objective_bound), status == cp_model.OPTIMAL


# --- the paper's formulation -------------------------------------------------------------------


def _paper_pairs(coverage: Coverage):
    """Yield (target, visible candidates, valid ordered pairs as (i, j) index arrays)."""
    for target in range(coverage.instance.num_targets):
        candidates, valid = coverage.target_pairs(target)
        first, second = np.nonzero(valid)
        yield target, candidates, candidates[first], candidates[second]


def _solve_paper(coverage: Coverage, solver: str, deadline: float, progress: Progress,
                 warm: Optional[np.ndarray], details: Dict[str, object]):
    """
    Solve Eq. 3–8: min Σ y_j; y_j ≥ x^u_ij; Σ_i z^u_i = 2; Σ_i x^u_ij = z^u_j; Σ_j x^u_ij = z^u_i.

    Pruned as in the paper's Section VI: x^u_ij exists only for valid ordered pairs (Eq. 5),
    z^u_i only for candidates that see u within D*.

    """
    instance = coverage.instance
    built = time.monotonic()
    pair_count = int(coverage.visible.sum(axis=1).astype(np.int64) @
                     coverage.visible.sum(axis=1).astype(np.int64))
    if pair_count > PAPER_MAX_VARIABLES:
        raise TooLargeError(f'the paper formulation would need up to {pair_count} pair '
                            f'variables here (limit {PAPER_MAX_VARIABLES}); use windows or lazy')
    structure = list(_paper_pairs(coverage))
    num_x = int(sum(len(first) for _, _, first, _ in structure))
    num_z = int(sum(len(candidates) for _, candidates, _, _ in structure))
    details.update({'variables': instance.num_candidates + num_x + num_z, 'x_variables': num_x,
                    'z_variables': num_z,
                    'constraints': num_x + len(structure) + 2 * num_z,
                    'nonzeros': 2 * num_x + num_z + 2 * (num_x + num_z)})
    # The placement to fall back on (and CP-SAT's hint): the warm start if it is valid,
    # else the greedy cover if valid, else every candidate (valid: coverability was checked).
    oracle = CutOracle(coverage)
    fallback, source = warm, 'warm start'
    if fallback is not None and len(oracle.uncovered(fallback)):
        fallback = None
    if fallback is None:
        fallback, source = SwapSearch(oracle).greedy(), 'greedy'
        if len(oracle.uncovered(fallback)):
            fallback, source = np.arange(instance.num_candidates), 'all candidates'
    if solver == 'cpsat':
        model, y = _paper_cpsat(instance.num_candidates, structure)
        details['build_time_s'] = round(time.monotonic() - built, 4)
        chosen = {int(j) for j in fallback}
        for j, variable in enumerate(y):
            model.add_hint(variable, 1 if j in chosen else 0)
        started = time.monotonic()
        values, bound, optimal = _run_cpsat(model, y, deadline - time.monotonic(), progress,
                                            0.0)
    else:
        problem, y = _paper_pulp(instance.num_candidates, structure)
        details['build_time_s'] = round(time.monotonic() - built, 4)
        started = time.monotonic()
        values, bound, optimal = _run_pulp(problem, y, solver, deadline - time.monotonic(),
                                           None, progress, 0.0,
                                           nonzeros=int(details['nonzeros']))
    details['search_time_s'] = round(time.monotonic() - started, 4)
    details['timed_out'] = not optimal
    details['rounds'] = 1
    lower_bound = int(math.ceil(bound - 1e-6)) if bound is not None else 2
    placement = None if values is None else np.flatnonzero(values > 0.5)
    if placement is None or len(fallback) < len(placement):
        placement = fallback
        details['incumbent_source'] = source
    proven = optimal and lower_bound >= len(placement)
    return placement, lower_bound, proven


def _paper_pulp(count: int, structure):
    import pulp
    problem = pulp.LpProblem('placement_paper', pulp.LpMinimize)
    y = [_binary_variable(problem, f'y{j}') for j in range(count)]
    problem += pulp.lpSum(y)
    for target, candidates, first, second in structure:
        z = {int(c): _binary_variable(problem, f'z{target}_{c}') for c in candidates}
        out_of = {int(c): [] for c in candidates}
        into = {int(c): [] for c in candidates}
        for i, j in zip(first.tolist(), second.tolist()):
            x = _binary_variable(problem, f'x{target}_{i}_{j}')
            problem += y[j] - x >= 0                                  # Eq. 4
            out_of[i].append(x)
            into[j].append(x)
        problem += pulp.lpSum(z.values()) == 2                        # Eq. 6
        for c, variable in z.items():
            problem += pulp.lpSum(into[c]) - variable == 0            # Eq. 7
            problem += pulp.lpSum(out_of[c]) - variable == 0          # Eq. 8
    return problem, y


def _paper_cpsat(count: int, structure):
    from ortools.sat.python import cp_model
    model = cp_model.CpModel()
    y = [model.new_bool_var(f'y{j}') for j in range(count)]
    for target, candidates, first, second in structure:
        z = {int(c): model.new_bool_var(f'z{target}_{c}') for c in candidates}
        out_of = {int(c): [] for c in candidates}
        into = {int(c): [] for c in candidates}
        for i, j in zip(first.tolist(), second.tolist()):
            x = model.new_bool_var(f'x{target}_{i}_{j}')
            model.add_implication(x, y[j])                            # Eq. 4
            out_of[i].append(x)
            into[j].append(x)
        model.add(sum(z.values()) == 2)                               # Eq. 6
        for c, variable in z.items():
            model.add(sum(into[c]) == variable)                       # Eq. 7
            model.add(sum(out_of[c]) == variable)                     # Eq. 8
    model.minimize(sum(y))
    return model, y
