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
Seeded benchmark instances of the paper's kind (Tekdas & Isler, Section VI).

Every instance lives in the unit square [0, 1]² [m] with a few rectangular and triangular
obstacles placed by the seed, the constrained model with D* = 0.4 m and the angle window
[π/4, 3π/4] (α* = π/4).  Two ways to sample targets and candidates (``sampling``):

- ``'uniform'`` (the default): independent uniform points in the free space (seeded).  This is
  the generic case: no three points are collinear and no two orientations seen from a target
  coincide.
- ``'grid'``: square grids over the free space (plus the square's corners, as the product
  samples them), as in the paper's Section VI.  The grid spacing is the largest one that
  yields at least the requested number of points, and the few surplus points are dropped at
  random (seeded), so that an instance has exactly the requested sizes.  Grids are
  degenerate: many candidates lie on common lines through a target, so orientations tie
  exactly, many placements of equal size cover the same targets, and an exact search must
  refute all of these symmetric alternatives.  They are the hard case of the benchmarks.

Either way an instance has exactly the requested sizes, and targets that no pair of
candidates can cover (a point hidden behind an obstacle) are left out before the draw, so
every benchmark instance is feasible.

D* is NOT scaled with the grid: a finer grid means more targets to cover and more candidates
to choose from in the same room, so the optimum stays about the same number of sensors while
each target sees more candidates.  This is the harder reading of "larger instances" (the
problem does not decompose into small independent pieces), and it is what the issue's timings
refer to.

Usage::

    from benchmarks.instances import make_benchmark_instance, BENCHMARK_SIZES
    instance = make_benchmark_instance(500, 300, seed=0)
"""

import math
import time
from typing import Callable, List, Optional, Sequence, Tuple

from benchmarks.isolation import MemoryWindow
import numpy as np

from sensor_placement_ros.core.coverage import build_coverage, Coverage
from sensor_placement_ros.core.instance import (Instance, instance_from_dict, instance_to_dict,
                                                make_instance, SizeLimits)
from sensor_placement_ros.core.workspace import Workspace

__all__ = ['make_benchmark_instance', 'benchmark_obstacles', 'grid_with_count',
           'uniform_with_count', 'BENCHMARK_SIZES', 'PAPER_SIZE', 'MAX_DISTANCE_M',
           'MIN_ANGLE_RAD', 'SAMPLINGS', 'with_field_of_view', 'warm_up_instance']

#: D* of the paper's simulations [m].
MAX_DISTANCE_M = 0.4
#: α* of the window [π/4, 3π/4] [rad]: the paper's "angle constraint ... π/2" read as a
#: window of width π/2 around the right angle (α* = π/2 would leave right angles only).
MIN_ANGLE_RAD = math.pi / 4.0
#: The paper's first environment had 68 targets and 84 candidates.
PAPER_SIZE = (65, 80)
#: (targets, candidates) of the benchmark ladder, from the paper's size to the largest target.
BENCHMARK_SIZES: Tuple[Tuple[int, int], ...] = (
    (65, 80), (250, 150), (500, 300), (1000, 500), (2000, 800))

#: The two ways to sample targets and candidates (see the module notes), default first.
SAMPLINGS = ('uniform', 'grid')
_UNIT_SQUARE = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
_LIMITS = SizeLimits(max_targets=100_000, max_candidates=20_000, max_pairs=400_000_000)


def benchmark_obstacles(seed: int, count: int = 3) -> List[List[List[float]]]:
    """
    Return ``count`` obstacles for ``seed``: rectangles and one triangle in every three.

    Each obstacle has a side of 0.1–0.22 m and keeps at least 0.05 m from the square's
    boundary, so that the free space stays connected around it.

    """
    rng = np.random.default_rng(seed)
    obstacles = []
    for index in range(count):
        width, height = rng.uniform(0.10, 0.22, size=2)
        x0 = rng.uniform(0.05, 0.95 - width)
        y0 = rng.uniform(0.05, 0.95 - height)
        if index % 3 == 2:
            apex = x0 + rng.uniform(0.0, width)
            shape = [[x0, y0], [x0 + width, y0], [apex, y0 + height]]
        else:
            shape = [[x0, y0], [x0 + width, y0], [x0 + width, y0 + height], [x0, y0 + height]]
        obstacles.append([[float(x), float(y)] for x, y in shape])
    return obstacles


def _spacing_for(workspace: Workspace, count: int) -> float:
    """Return the largest grid spacing (bisection) whose grid holds at least ``count`` points."""
    def size(spacing: float) -> int:
        return len(workspace.sample_grid(spacing, include_boundary_vertices=True))

    high = math.sqrt(workspace.area_m2 / max(1, count)) * 2.0
    low = high / 8.0
    while size(low) < count:
        low /= 2.0
    for _ in range(40):
        middle = 0.5 * (low + high)
        if size(middle) >= count:
            low = middle
        else:
            high = middle
    return low


def grid_with_count(workspace: Workspace, count: int, rng: np.random.Generator,
                    keep: Optional[Callable[[np.ndarray], np.ndarray]] = None) -> np.ndarray:
    """
    Return exactly ``count`` points of a square grid (plus corners) over the free space.

    The spacing is the largest whose grid holds at least ``count`` points that pass ``keep``
    (a mask function, default all); the surplus, usually a few percent, is dropped at random.

    """
    wanted = count
    for _ in range(20):
        points = workspace.sample_grid(_spacing_for(workspace, wanted),
                                       include_boundary_vertices=True)
        if keep is not None:
            points = points[keep(points)]
        if len(points) >= count:
            chosen = np.sort(rng.choice(len(points), size=count, replace=False))
            return points[chosen]
        wanted = int(math.ceil(wanted * count / max(1, len(points)))) + 1
    raise RuntimeError(f'cannot find {count} usable grid points')


def uniform_with_count(workspace: Workspace, count: int, rng: np.random.Generator,
                       keep: Optional[Callable[[np.ndarray], np.ndarray]] = None) -> np.ndarray:
    """Return ``count`` independent uniform points of the free space that pass ``keep``."""
    low = np.asarray(workspace.boundary.bounds[:2])
    high = np.asarray(workspace.boundary.bounds[2:])
    chosen = np.zeros((0, 2))
    for _ in range(50):
        batch = low + (high - low) * rng.random((2 * count + 16, 2))
        batch = batch[workspace.contains(batch)]
        if keep is not None and len(batch):
            batch = batch[keep(batch)]
        chosen = np.vstack([chosen, batch])
        if len(chosen) >= count:
            return chosen[:count]
    raise RuntimeError(f'cannot find {count} usable uniform points')


def make_benchmark_instance(num_targets: int, num_candidates: int, seed: int = 0,
                            num_obstacles: int = 3, sampling: str = 'uniform',
                            max_distance_m: float = MAX_DISTANCE_M,
                            min_angle_rad: float = MIN_ANGLE_RAD,
                            model: str = 'constrained',
                            max_uncertainty: float | None = None) -> Instance:
    """
    Return a seeded instance with exactly the requested numbers of targets and candidates.

    The defaults are the paper's setting (constrained model, D* = 0.4 m, α* = π/4); the
    obstacles depend on ``seed`` only, so instances of different sizes with the same seed share
    the room.  ``sampling`` is ``'uniform'`` or ``'grid'`` (see the module notes).

    """
    if sampling not in SAMPLINGS:
        raise ValueError(f'unknown sampling {sampling!r}; expected one of {SAMPLINGS}')
    sample = uniform_with_count if sampling == 'uniform' else grid_with_count
    obstacles = benchmark_obstacles(seed, num_obstacles)
    workspace = Workspace.from_coordinates(_UNIT_SQUARE, obstacles)
    rng = np.random.default_rng([seed, num_targets, num_candidates])
    candidates = sample(workspace, num_candidates, rng)

    def build(targets: np.ndarray) -> Instance:
        return make_instance(boundary=_UNIT_SQUARE, obstacles=obstacles, targets=targets,
                             candidates=candidates, model=model,
                             max_uncertainty=max_uncertainty, min_angle_rad=min_angle_rad,
                             max_distance_m=max_distance_m,
                             name=f'bench_{sampling}_{num_targets}x{num_candidates}_seed{seed}',
                             limits=_LIMITS)

    def coverable(points: np.ndarray) -> np.ndarray:
        return build_coverage(build(points)).coverable_targets()

    return build(sample(workspace, num_targets, rng, keep=coverable))


def with_field_of_view(instance: Instance, field_of_view_rad: float) -> Instance:
    """Return ``instance`` with cameras of that field of view [rad] (0: omnidirectional)."""
    data = instance_to_dict(instance)
    data['field_of_view'] = float(field_of_view_rad)
    return instance_from_dict(data)


def warm_up_instance(field_of_view_rad: float = 0.0) -> Instance:
    """
    Return the tiny room (12 targets, 16 candidates, seed 0) an untimed warm-up solves.

    The first exact solve of a process pays one-off costs (lazy imports, the first HiGHS
    call): about 0.1 s at paper size, as much as the solve itself.  A benchmark solves this
    room first, with the cameras it is about to time, and times only what follows.

    """
    tiny = make_benchmark_instance(12, 16, 0)
    return tiny if field_of_view_rad == 0.0 else with_field_of_view(tiny, field_of_view_rad)


def describe(instances: Sequence[Instance]) -> str:
    """Return a one-line-per-instance summary (name, sizes, obstacles)."""
    return '\n'.join(f'{i.name}: {i.num_targets} targets, {i.num_candidates} candidates, '
                     f'{len(i.workspace.obstacles)} obstacles' for i in instances)


def timed_coverage(num_targets: int, num_candidates: int, seed: int, sampling: str
                   ) -> Tuple[Instance, Coverage, float, MemoryWindow]:
    """
    Generate a benchmark instance, then build its coverage inside a started MemoryWindow.

    Returns (instance, coverage, seconds the coverage took, the window, still open): the
    instance generator's own peak stays out of the window.
    """
    instance = make_benchmark_instance(num_targets, num_candidates, seed, sampling=sampling)
    memory = MemoryWindow().start()
    started = time.perf_counter()
    coverage = build_coverage(instance)
    return instance, coverage, time.perf_counter() - started, memory
