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
Placement algorithms behind one entry point, :func:`solve`.

=================  ==========================================================================
algorithm          what it does and what it guarantees
=================  ==========================================================================
``exact``          ILP (y-only formulation by default, the paper's Eq. 3–8 as reference):
                   proven optimal, or on timeout the best placement with a proven lower bound
``greedy``         fast mode: full-window greedy cover plus local search; valid placements,
                   lower bound 2·k from k targets with disjoint useful candidates (the
                   packing bound), so proven optimal only where that bound meets the count
``constant_factor``  the paper's Section III (6, 3) algorithm for ``gdop`` without obstacles:
                   |S| ≤ 3·OPT and U(S, W) ≤ α·U*, lower bound |C| (Lemma 1); α = 6 for
                   explicit targets, larger on a target grid, whose disks grow by half a
                   grid diagonal (α = 6·(1 + m/2R)², reported in the result); with
                   ``cover_disks`` k, |S| ≤ 3k'·OPT and α = 6·(r(k) + m/2R)² (``factors``)
``auto``           the exact solver within the time limit, warm-started from the fast mode;
                   when the limit is hit, the better of the two placements with the better
                   of the two bounds; a fast-mode refusal (too large, infeasible) leaves
                   the verdict to the exact solver
=================  ==========================================================================

Every result has passed :func:`~sensor_placement_ros.core.coverage.check_placement`.
"""

import math
import time
from typing import Callable, Optional

import numpy as np

from .result import PlacementResult, relative_gap, STATUS_FEASIBLE, STATUS_OPTIMAL
from ..coverage import build_coverage, check_placement, verification_grid
from ..errors import InfeasibleError, InvalidRequestError, SolverError, TooLargeError
from ..instance import Instance, make_instance, SizeLimits
from ..workspace import open_plane_workspace

__all__ = ['ALGORITHMS', 'solve', 'PlacementResult', 'STATUS_OPTIMAL', 'STATUS_FEASIBLE',
           'relative_gap', 'open_plane_instance']

ALGORITHMS = ('auto', 'exact', 'greedy', 'constant_factor')

Progress = Optional[Callable[[str], None]]


def solve(instance: Instance, algorithm: str = 'auto', solver: str = 'auto',
          time_limit_s: float = 60.0, progress: Progress = None,
          cover_disks: int = 1, threads: Optional[int] = None) -> PlacementResult:
    """
    Place sensors for ``instance`` with ``algorithm`` (see the module table).

    ``solver`` names the ILP back-end for ``exact``/``auto``: ``bc`` (the branch-and-cut),
    ``highs``, ``cpsat`` or ``cbc`` as installed, or ``auto``, the first installed of these
    (:func:`.exact.available_solvers`).  ``time_limit_s`` bounds the exact search (``auto``:
    what is left of it after the fast mode) and the fast mode's local search (at most
    :data:`.greedy.DEFAULT_SEARCH_TIME_S`, in ``auto`` at most a quarter of the limit).
    The steps before a search (visibility, the fast mode's pair table and greedy cover) and
    the checker after it run to their end, and so does, in ``auto``, the LP relaxation that
    bounds the fast mode's placement when the fast mode leaves the exact search no time
    (at 2,000 x 800: 6.8 s greedy, then 2 s LP, against a limit of 0.01 s); ``progress``
    gets their lines during the long ones.  ``cover_disks`` (1..7)
    selects the (α, β) trade-off of the constant-factor algorithm.  ``threads`` is how many
    threads the exact search may use (None: :func:`.branch_and_cut.default_threads`).  For a
    directional instance the result's ``headings_rad`` holds each camera's heading.

    """
    if not isinstance(instance, Instance):
        raise InvalidRequestError(f'solve needs an Instance, got {type(instance).__name__}')
    if progress is not None and not callable(progress):
        raise InvalidRequestError(f'progress must be a callable or None, got {progress!r}')
    if algorithm not in ALGORITHMS:
        raise InvalidRequestError(
            f'unknown algorithm {algorithm!r}; expected one of {", ".join(ALGORITHMS)}')
    from . import exact, greedy
    time_limit_s = exact.check_time_limit(time_limit_s, 'time_limit')
    exact.check_threads(threads)
    if algorithm == 'constant_factor':
        if instance.directional:
            raise InvalidRequestError(
                'constant_factor placement places omnidirectional cameras (paper Section '
                'III); use exact, greedy or auto for cameras with a field_of_view')
        return _solve_constant_factor(instance, cover_disks)
    if solver != 'auto' and solver not in exact.available_solvers():
        raise InvalidRequestError(
            f'solver {solver!r} is not available; installed: '
            f'{", ".join(exact.available_solvers())}')
    started = time.monotonic()
    coverage = build_coverage(instance)
    if algorithm == 'greedy':
        return greedy.solve_greedy(instance, coverage, progress=progress,
                                   time_limit_s=_search_budget(time_limit_s, started))
    if algorithm == 'exact':
        return exact.solve_exact(instance, coverage, solver=solver, time_limit_s=time_limit_s,
                                 progress=progress, threads=threads)
    try:
        # At most a quarter of the limit for the fast mode's local search: the rest is the
        # exact search's.
        fast = greedy.solve_greedy(instance, coverage, progress=progress,
                                   time_limit_s=_search_budget(0.25 * time_limit_s, started))
    except (TooLargeError, InfeasibleError, SolverError) as error:
        # The exact solver gives its own verdict on infeasibility (the same pair test, and
        # it names the targets); a fast-mode refusal is never the last word.
        if progress is not None and not isinstance(error, InfeasibleError):
            progress(f'no fast-mode start ({error}); the exact solver runs alone')
        result = exact.solve_exact(instance, coverage, solver=solver,
                                   time_limit_s=max(0.05, time_limit_s
                                                    - (time.monotonic() - started)),
                                   progress=progress, threads=threads)
        result.algorithm = 'auto'
        return result
    remaining = time_limit_s - (time.monotonic() - started)
    if remaining <= 0.05:
        return _with_lp_bound(fast, instance, coverage)
    try:
        result = exact.solve_exact(instance, coverage, solver=solver, time_limit_s=remaining,
                                   progress=progress, warm_start=fast.candidate_indices,
                                   threads=threads)
    except SolverError as error:
        if progress is not None:
            progress(f'exact solver gave no placement ({error}); using the fast mode')
        return _with_lp_bound(fast, instance, coverage)
    if result.status == STATUS_OPTIMAL or result.num_sensors <= fast.num_sensors:
        result.algorithm = 'auto'
        if fast.lower_bound > result.lower_bound:   # a short exact run can prove less
            kind = fast.details.get('lower_bound_kind', 'fast mode')
            result.lower_bound = fast.lower_bound
            result.message += (f"; the fast mode's {kind} bound raises the lower bound to "
                               f'{fast.lower_bound}')
            result.details['lower_bound_kind'] = kind
            if result.lower_bound >= result.num_sensors:
                result.status = STATUS_OPTIMAL
        return result
    if result.lower_bound > fast.lower_bound:
        fast.lower_bound = result.lower_bound
        fast.message += f'; the exact solver proved the lower bound {result.lower_bound}'
        fast.details['lower_bound_kind'] = 'exact'
    fast.algorithm = 'auto'
    fast.status = STATUS_OPTIMAL if fast.lower_bound >= fast.num_sensors else STATUS_FEASIBLE
    return fast


def _search_budget(limit_s: float, started: float) -> float:
    """Return the fast mode's local-search budget [s]: its default, within ``limit_s``."""
    from .greedy import DEFAULT_SEARCH_TIME_S
    return max(0.0, min(DEFAULT_SEARCH_TIME_S, limit_s - (time.monotonic() - started)))


def _with_lp_bound(result: PlacementResult, instance: Instance, coverage) -> PlacementResult:
    """Tighten an approximation's lower bound with the exact model's LP relaxation."""
    from . import exact
    result.algorithm = 'auto'
    try:
        bound = exact.lp_lower_bound(instance, coverage)
    except SolverError:
        return result
    relaxed = int(math.ceil(bound - 1e-6))
    if relaxed > result.lower_bound:
        result.lower_bound = relaxed
        result.message += f'; the LP relaxation of the exact model raises the lower bound to ' \
                          f'{relaxed}'
        result.details['lower_bound_kind'] = 'lp'
    if result.lower_bound >= result.num_sensors:
        result.status = STATUS_OPTIMAL
    return result


_UNLIMITED = SizeLimits(max_targets=2**62, max_candidates=2**62, max_pairs=2**62)


def open_plane_instance(instance: Instance, sensors: np.ndarray,
                        max_uncertainty: float) -> Instance:
    """
    Return the instance in an obstacle-free plane holding every sensor, with U* replaced.

    This is the constant-factor algorithm's evaluation model: no walls, cameras anywhere in
    the plane, and ``max_uncertainty`` = its guarantee α·U*.

    """
    box = np.asarray(open_plane_workspace(instance.workspace, sensors).boundary.exterior.coords)
    return make_instance(box[:-1].tolist(), (), targets=instance.targets, candidates=sensors,
                         model=instance.model, max_uncertainty=max_uncertainty,
                         name=instance.name, limits=_UNLIMITED)


def _solve_constant_factor(instance: Instance, cover_disks: int) -> PlacementResult:
    """
    Run the Section III algorithm; cameras anywhere in the plane, walls do not occlude.

    The algorithm guarantees U(S, W) ≤ α·U*, not U* (α = 6 for one disk per center), so the
    checker judges the placement against α·U*; the achieved value is reported as is.  With a
    target grid, each disk grows by half a grid diagonal m so that the guarantee also holds
    between samples, at every free point within m of a grid target (α grows accordingly, to
    6·(1 + m/2R)² for one disk per center; see ``constant_factor.factors``).  A part of the
    room narrower than the grid that holds no grid target is outside that reach: the
    checker's verification grid reports such points as uncovered.

    """
    from .constant_factor import constant_factor_placement
    if instance.model.name != 'gdop':
        raise InvalidRequestError('constant_factor placement is defined for the gdop model only')
    if instance.workspace.obstacles:
        raise InvalidRequestError(
            'constant_factor placement assumes no obstacles (paper Section III); use exact, '
            'greedy or auto for workspaces with obstacles')
    if instance.min_angle_rad > 0.0 or math.isfinite(instance.max_distance_m):
        raise InvalidRequestError(
            'constant_factor placement takes no min_angle or max_distance; use exact, greedy '
            'or auto for the constrained variant')
    started = time.monotonic()
    # Grow each disk by half a grid diagonal so the guarantee holds between samples too.
    margin_m = 0.0 if instance.target_spacing_m is None \
        else instance.target_spacing_m * math.sqrt(0.5)
    placement = constant_factor_placement(instance.targets, instance.max_uncertainty,
                                          cover_disks, margin_m=margin_m)
    elapsed = time.monotonic() - started
    open_plane = open_plane_instance(instance, placement.sensors,
                                     placement.guaranteed_uncertainty)
    check = check_placement(open_plane, placement.sensors,
                            fine_points=verification_grid(instance))
    count = len(placement.sensors)
    return PlacementResult(
        status=STATUS_OPTIMAL if placement.lower_bound >= count else STATUS_FEASIBLE,
        algorithm='constant_factor', sensors=placement.sensors, candidate_indices=None,
        lower_bound=int(placement.lower_bound), solve_time_s=elapsed, check=check,
        message=(f'{count} cameras around {len(placement.centers)} centers; guaranteed '
                 f'|S| <= {placement.count_factor}*OPT and U(S, W) <= '
                 f'{placement.uncertainty_factor:g}*U* = {placement.guaranteed_uncertainty:g} '
                 f'(walls do not occlude in this model)'),
        details={'centers': placement.centers, 'center_radii_m': placement.center_radii_m,
                 'uncertainty_factor': placement.uncertainty_factor,
                 'count_factor': placement.count_factor,
                 'guaranteed_uncertainty': placement.guaranteed_uncertainty})
