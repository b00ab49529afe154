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
Pictures of placements: the uncertainty heat map and the best-pair assignment regions.

Both pictures show the workspace (boundary, obstacles filled grey), the sensors with their ids
and, optionally, the planning targets, a robot path and its position fixes:

- :func:`plot_placement`: the achieved best-pair uncertainty min U(s_i, s_j, w) at every point
  of the free space (log colour scale; m^2 for ``gdop``/``constrained``, dimensionless for
  ``range``), with uncovered points in red.  The planning guarantee holds on the targets; the
  map is sampled finer, so it also shows what happens between them.
- :func:`plot_assignment_regions`: which pair assign(w, S) localises each point, one colour per
  pair (the paper's Fig. 6, 8 and 9 in kind), each region labelled with its pair.
- :func:`plot_overview`: both panels in one PNG (what ``sensor-placement solve --plot`` writes).

Figures are drawn on matplotlib's Agg canvas without pyplot: no window, no global backend
state, safe in a node's worker thread.  Files are written as PNG.
"""

from dataclasses import dataclass
import math
from pathlib import Path
from typing import Optional, Sequence

import matplotlib
from matplotlib import colors
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch, Polygon as PolygonPatch, Wedge
import numpy as np

from .core.coverage import evaluate_placement
from .core.errors import InvalidRequestError
from .core.instance import Instance
from .core.naming import sensor_id

__all__ = ['plot_placement', 'plot_assignment_regions', 'plot_overview', 'uncertainty_unit',
           'PlacementRaster', 'rasterize_placement']

#: Default number of raster cells along the longer side of the workspace.
DEFAULT_RESOLUTION = 220
#: Upper limit on evaluated raster cells (keeps a plot under a few seconds).
MAX_CELLS = 120_000

_OBSTACLE_FACE = '0.55'
_OBSTACLE_EDGE = '0.25'
_UNCOVERED_COLOUR = '#e8474c'
_HEAT_CMAP = 'viridis'
# 18 categorical colours: tab20 without its reds (red marks uncovered points), saturated first.
_REGION_COLOURS = [matplotlib.colormaps['tab20'](k) for k in
                   (0, 2, 4, 8, 10, 12, 14, 16, 18, 1, 3, 5, 9, 11, 13, 15, 17, 19)]


def uncertainty_unit(instance: Instance) -> str:
    """Return the unit of U for the instance's model: 'm²' (gdop, constrained) or '–' (range)."""
    return '–' if instance.model.name == 'range' else 'm²'


def _format_u(value: float, instance: Instance) -> str:
    if not math.isfinite(value):
        return 'n/a'
    unit = uncertainty_unit(instance)
    return f'{value:.3g}' if unit == '–' else f'{value:.3g} {unit}'


@dataclass
class PlacementRaster:
    """
    A placement evaluated on a regular raster of cell centres over the workspace.

    ``uncertainty`` and ``pair_label`` are (rows, cols) images, row 0 at the bottom:
    ``uncertainty`` is the best-pair U (NaN outside the free space, inf where uncovered);
    ``pair_label`` indexes ``pairs`` (-1 outside the free space or uncovered).
    ``extent`` is (min_x, max_x, min_y, max_y) [m] for ``imshow``;
    ``target_max_uncertainty`` is U(S, W) on the planning targets (inf if one is uncovered),
    ``target_uncovered`` the number of targets without a valid pair; ``headings_rad`` the
    cameras' headings of a directional placement (None: omnidirectional), drawn as wedges.
    """

    uncertainty: np.ndarray
    pair_label: np.ndarray
    pairs: np.ndarray
    extent: tuple
    cell_m: float
    target_max_uncertainty: float
    target_uncovered: int
    headings_rad: Optional[np.ndarray] = None
    field_of_view_rad: float = 2.0 * math.pi

    @property
    def free(self) -> np.ndarray:
        """Return the mask of cells in the free space."""
        return ~np.isnan(self.uncertainty)

    @property
    def uncovered(self) -> np.ndarray:
        """Return the mask of free cells without a valid pair."""
        return np.isinf(self.uncertainty)

    @property
    def max_uncertainty(self) -> float:
        """Return the worst covered U on the raster (NaN when nothing is covered)."""
        covered = self.uncertainty[np.isfinite(self.uncertainty)]
        return float(covered.max()) if covered.size else math.nan


def rasterize_placement(instance: Instance, sensors: np.ndarray,
                        resolution: int = DEFAULT_RESOLUTION,
                        evaluation_instance: Optional[Instance] = None,
                        headings_rad: Optional[np.ndarray] = None) -> PlacementRaster:
    """
    Evaluate assign(w, S) and its U on ``resolution`` cells along the workspace's longer side.

    ``evaluation_instance`` (default ``instance``) supplies visibility and the model; pass an
    obstacle-free open-plane instance for placements whose cameras stand outside the workspace
    (the constant-factor algorithm).  Cells are restricted to ``instance``'s free space.
    ``headings_rad``: the cameras' headings for a directional instance.

    """
    sensors = np.asarray(sensors, dtype=float).reshape(-1, 2)
    min_x, min_y, max_x, max_y = instance.workspace.bounds
    width, height = max_x - min_x, max_y - min_y
    cell = max(width, height) / max(8, int(resolution))
    cell = max(cell, math.sqrt(width * height / MAX_CELLS))
    cols = max(1, int(math.ceil(width / cell)))
    rows = max(1, int(math.ceil(height / cell)))
    xs = min_x + (np.arange(cols) + 0.5) * width / cols
    ys = min_y + (np.arange(rows) + 0.5) * height / rows
    grid_x, grid_y = np.meshgrid(xs, ys)
    centres = np.column_stack([grid_x.ravel(), grid_y.ravel()])
    inside = instance.workspace.contains(centres)
    uncertainty = np.full(len(centres), np.nan)
    label = np.full(len(centres), -1, dtype=np.int64)
    pairs = np.zeros((0, 2), dtype=np.int64)
    model_instance = evaluation_instance or instance
    on_targets = evaluate_placement(model_instance, sensors, instance.targets,
                                    headings_rad=headings_rad)
    evaluation = evaluate_placement(model_instance, sensors, centres[inside],
                                    headings_rad=headings_rad)
    uncertainty[inside] = evaluation.uncertainty
    covered = evaluation.covered
    if covered.any():
        keys = evaluation.best_pair[covered, 0] * max(1, len(sensors)) \
            + evaluation.best_pair[covered, 1]
        unique, inverse = np.unique(keys, return_inverse=True)
        pairs = np.column_stack([unique // len(sensors), unique % len(sensors)])
        inside_index = np.flatnonzero(inside)
        label[inside_index[covered]] = inverse
    return PlacementRaster(uncertainty=uncertainty.reshape(rows, cols),
                           pair_label=label.reshape(rows, cols), pairs=pairs,
                           extent=(min_x, max_x, min_y, max_y), cell_m=width / cols,
                           target_max_uncertainty=on_targets.max_uncertainty,
                           target_uncovered=int((~on_targets.covered).sum()),
                           headings_rad=None if headings_rad is None or not
                           model_instance.directional else np.asarray(headings_rad, dtype=float),
                           field_of_view_rad=model_instance.field_of_view_rad)


def _components(count: int, heads: np.ndarray, tails: np.ndarray) -> np.ndarray:
    """
    Return a component label (its smallest node) per node of an undirected graph.

    ``heads``/``tails`` are the (E,) end nodes of the edges.  Vectorised hooking and pointer
    jumping: each round hooks every root onto the smallest root it has an edge to, then
    compresses the trees; a handful of rounds on grids, no per-node Python loop.
    """
    parent = np.arange(count)
    heads = np.asarray(heads, dtype=np.int64)
    tails = np.asarray(tails, dtype=np.int64)
    while True:
        a, b = parent[heads], parent[tails]
        differ = a != b
        if not differ.any():
            return parent
        low, high = np.minimum(a[differ], b[differ]), np.maximum(a[differ], b[differ])
        order = np.lexsort((low, high))
        high, low = high[order], low[order]
        first = np.concatenate([[True], high[1:] != high[:-1]])
        parent[high[first]] = np.minimum(parent[high[first]], low[first])
        while True:
            jumped = parent[parent]
            if np.array_equal(jumped, parent):
                break
            parent = jumped


def _sensor_ids(sensors: np.ndarray, sensor_ids: Optional[Sequence[str]]) -> list:
    if sensor_ids is None:
        return [sensor_id(k) for k in range(len(sensors))]
    if len(sensor_ids) != len(sensors):
        raise InvalidRequestError(f'{len(sensor_ids)} sensor ids for {len(sensors)} sensors')
    return [str(name) for name in sensor_ids]


def _short_id(name: str) -> str:
    return name[4:] if name.startswith('cam_') else name


def _figure_size(instance: Instance, sensors: np.ndarray, panels: int = 1) -> tuple:
    min_x, min_y, max_x, max_y = instance.workspace.bounds
    if len(sensors):
        min_x, min_y = np.minimum([min_x, min_y], sensors.min(axis=0))
        max_x, max_y = np.maximum([max_x, max_y], sensors.max(axis=0))
    aspect = (max_y - min_y) / max(max_x - min_x, 1e-9)
    width = 11.0
    map_height = min(max(width * 0.78 * aspect, 3.0), 12.0)
    return width, panels * (map_height + 1.3)


def _draw_workspace(ax, instance: Instance, show_targets: bool) -> None:
    boundary = np.asarray(instance.workspace.boundary.exterior.coords)
    # Under the raster: cells outside the free space (inside obstacles) read as obstacle.
    ax.add_patch(PolygonPatch(boundary, closed=True, facecolor=_OBSTACLE_FACE,
                              edgecolor='none', zorder=-1))
    ax.plot(boundary[:, 0], boundary[:, 1], color='black', linewidth=1.6, zorder=4)
    for obstacle in instance.workspace.obstacles:
        ax.add_patch(PolygonPatch(np.asarray(obstacle.exterior.coords), closed=True,
                                  facecolor=_OBSTACLE_FACE, edgecolor=_OBSTACLE_EDGE,
                                  linewidth=0.6, zorder=3))
    if show_targets:
        ax.scatter(instance.targets[:, 0], instance.targets[:, 1], s=3, c='white',
                   edgecolors='none', alpha=0.55, zorder=3.5)
    ax.set_aspect('equal')
    ax.set_xlabel('x [m]')
    ax.set_ylabel('y [m]')


def _label_directions(sensors: np.ndarray, centre: np.ndarray, crowded_m: float) -> np.ndarray:
    """Return a unit label offset per sensor: away from a close neighbour, else inward."""
    directions = centre[None, :] - sensors
    if len(sensors) > 1:
        gap = sensors[:, None, :] - sensors[None, :, :]
        distance = np.hypot(gap[..., 0], gap[..., 1])
        np.fill_diagonal(distance, np.inf)
        nearest = np.argmin(distance, axis=1)
        crowded = distance[np.arange(len(sensors)), nearest] < crowded_m
        directions[crowded] = gap[np.flatnonzero(crowded), nearest[crowded]]
    norm = np.hypot(directions[:, 0], directions[:, 1])
    directions[norm == 0.0] = (1.0, 1.0)
    norm = np.hypot(directions[:, 0], directions[:, 1])
    return directions / norm[:, None]


def _draw_views(ax, instance: Instance, sensors: np.ndarray, raster: PlacementRaster) -> None:
    """Draw each directional camera's field of view as a translucent wedge."""
    if raster.headings_rad is None:
        return
    min_x, min_y, max_x, max_y = instance.workspace.bounds
    radius = 0.05 * max(max_x - min_x, max_y - min_y)
    half = math.degrees(0.5 * raster.field_of_view_rad)
    for (x, y), heading in zip(sensors, raster.headings_rad):
        if math.isfinite(heading):
            ax.add_patch(Wedge((x, y), radius, math.degrees(heading) - half,
                               math.degrees(heading) + half, facecolor='white', alpha=0.55,
                               edgecolor='black', linewidth=0.6, zorder=5))


def _draw_sensors(ax, instance: Instance, sensors: np.ndarray, names: list) -> None:
    ax.scatter(sensors[:, 0], sensors[:, 1], s=70, marker='o', facecolor='white',
               edgecolor='black', linewidth=1.4, zorder=6)
    ax.scatter(sensors[:, 0], sensors[:, 1], s=10, marker='o', color='black', zorder=7)
    min_x, min_y, max_x, max_y = instance.workspace.bounds
    centre = np.array([0.5 * (min_x + max_x), 0.5 * (min_y + max_y)])
    crowded_m = 0.06 * max(max_x - min_x, max_y - min_y)
    for (x, y), name, (dx, dy) in zip(sensors, names,
                                      _label_directions(sensors, centre, crowded_m)):
        ax.annotate(name, (x, y), xytext=(9 * dx, 9 * dy), textcoords='offset points',
                    fontsize=7, zorder=8, ha='left' if dx > 0.35 else
                    ('right' if dx < -0.35 else 'center'),
                    va='bottom' if dy > 0.35 else ('top' if dy < -0.35 else 'center'),
                    bbox={'boxstyle': 'round,pad=0.15', 'facecolor': 'white',
                          'edgecolor': 'none', 'alpha': 0.8})


def _set_limits(ax, instance: Instance, sensors: np.ndarray, extra: Sequence = ()) -> None:
    min_x, min_y, max_x, max_y = instance.workspace.bounds
    points = [np.array([[min_x, min_y], [max_x, max_y]]), sensors.reshape(-1, 2)]
    points.extend(np.asarray(e, dtype=float).reshape(-1, 2) for e in extra if e is not None)
    everything = np.vstack(points)
    low, high = everything.min(axis=0), everything.max(axis=0)
    margin = 0.03 * float(max(high - low)) + 0.1
    ax.set_xlim(low[0] - margin, high[0] + margin)
    ax.set_ylim(low[1] - margin, high[1] + margin)


def _draw_robot(ax, robot_path: Optional[np.ndarray], fixes: Optional[np.ndarray]) -> list:
    handles = []
    if robot_path is not None and len(robot_path):
        path = np.asarray(robot_path, dtype=float).reshape(-1, 2)
        ax.plot(path[:, 0], path[:, 1], color='white', linewidth=3.2, zorder=5, alpha=0.9)
        ax.plot(path[:, 0], path[:, 1], color='#ff7f0e', linewidth=1.6, zorder=5.1)
        handles.append(Line2D([], [], color='#ff7f0e', linewidth=1.6, label='robot path'))
    if fixes is not None and len(fixes):
        points = np.asarray(fixes, dtype=float).reshape(-1, 2)
        ax.scatter(points[:, 0], points[:, 1], s=22, marker='x', color='#d62728',
                   linewidth=1.3, zorder=5.5)
        handles.append(Line2D([], [], color='#d62728', marker='x', linestyle='none',
                              label='triangulated fixes'))
    return handles


def _common_handles(instance: Instance, show_targets: bool, uncovered: bool) -> list:
    handles = [Line2D([], [], marker='o', markerfacecolor='white', markeredgecolor='black',
                      linestyle='none', markersize=8, label='sensors'),
               Patch(facecolor=_OBSTACLE_FACE, edgecolor=_OBSTACLE_EDGE, label='obstacles')]
    if show_targets:
        handles.append(Line2D([], [], marker='o', markerfacecolor='white',
                              markeredgecolor='0.4', linestyle='none', markersize=3,
                              label=f'targets ({instance.num_targets})'))
    if uncovered:
        handles.append(Patch(facecolor=_UNCOVERED_COLOUR, label='no valid pair'))
    return handles


def _legend(ax, handles: list) -> None:
    # Below the x label, a fixed distance (in font sizes) whatever the axes' height.
    ax.legend(handles=handles, loc='upper left', bbox_to_anchor=(0.0, 0.0), fontsize=8,
              ncol=min(len(handles), 6), frameon=False, borderaxespad=4.2)


def _draw_uncovered(ax, raster: PlacementRaster) -> bool:
    if not raster.uncovered.any():
        return False
    mask = np.where(raster.uncovered, 1.0, np.nan)
    ax.imshow(mask, origin='lower', extent=raster.extent, interpolation='nearest',
              cmap=colors.ListedColormap([_UNCOVERED_COLOUR]), vmin=0.0, vmax=1.0, zorder=1)
    return True


def _draw_heat(fig, ax, instance: Instance, sensors: np.ndarray, names: list,
               raster: PlacementRaster, title: Optional[str], show_targets: bool,
               robot_path, fixes) -> None:
    values = np.where(np.isfinite(raster.uncertainty), raster.uncertainty, np.nan)
    finite = values[np.isfinite(values)]
    unit = uncertainty_unit(instance)
    if finite.size:
        low, high = float(finite.min()), float(finite.max())
        if not high > low * 1.0001:
            low, high = low / 1.5, high * 1.5
        image = ax.imshow(values, origin='lower', extent=raster.extent,
                          interpolation='nearest', cmap=_HEAT_CMAP,
                          norm=colors.LogNorm(vmin=low, vmax=high), zorder=0)
        bar = fig.colorbar(image, cax=ax.inset_axes((1.02, 0.0, 0.022, 1.0)))
        bar.set_label(f'best-pair uncertainty U [{unit}] (log scale)')
        u_star = instance.max_uncertainty
        if math.isfinite(u_star) and low <= u_star <= high:
            bar.ax.axhline(u_star, color='white', linewidth=2.0)
            bar.ax.axhline(u_star, color='black', linewidth=1.0, linestyle='--')
            bar.ax.text(1.05, u_star, ' U*', transform=bar.ax.get_yaxis_transform(),
                        va='center', fontsize=8)
    uncovered = _draw_uncovered(ax, raster)
    _draw_workspace(ax, instance, show_targets)
    handles = _common_handles(instance, show_targets, uncovered)
    handles += _draw_robot(ax, robot_path, fixes)
    _draw_views(ax, instance, sensors, raster)
    _draw_sensors(ax, instance, sensors, names)
    _set_limits(ax, instance, sensors, (robot_path, fixes))
    if title is None:
        if raster.target_uncovered:
            on_targets = (f'{raster.target_uncovered} of {instance.num_targets} targets '
                          f'uncovered')
        else:
            on_targets = (f'worst-case U on targets '
                          f'{_format_u(raster.target_max_uncertainty, instance)}')
        title = (f'{len(sensors)} sensors — {on_targets}; worst covered U on the map '
                 f'{_format_u(raster.max_uncertainty, instance)}')
    ax.set_title(title, fontsize=11)
    _legend(ax, handles)


def _region_colours(raster: PlacementRaster) -> np.ndarray:
    """Colour regions greedily so that regions sharing a border get different colours."""
    label = raster.pair_label
    count = len(raster.pairs)
    edges = set()
    for a, b in ((label[:, :-1], label[:, 1:]), (label[:-1, :], label[1:, :])):
        touching = (a >= 0) & (b >= 0) & (a != b)
        if touching.any():
            pairs = np.unique(np.sort(np.column_stack([a[touching], b[touching]]), axis=1),
                              axis=0)
            edges.update(map(tuple, pairs.tolist()))
    neighbours = [set() for _ in range(count)]
    for a, b in edges:
        neighbours[a].add(b)
        neighbours[b].add(a)
    sizes = np.bincount(label[label >= 0], minlength=count)
    choice = np.full(count, -1, dtype=np.int64)
    palette = len(_REGION_COLOURS)
    for region in np.argsort(-sizes, kind='stable'):
        taken = {choice[n] for n in neighbours[region] if choice[n] >= 0}
        free = [c for c in range(palette) if c not in taken]
        choice[region] = free[0] if free else int(region) % palette
    return choice


def _draw_regions(fig, ax, instance: Instance, sensors: np.ndarray, names: list,
                  raster: PlacementRaster, title: Optional[str], show_targets: bool,
                  robot_path, fixes) -> None:
    count = len(raster.pairs)
    if count:
        choice = _region_colours(raster)
        image = np.where(raster.pair_label >= 0, choice[np.maximum(raster.pair_label, 0)],
                         np.nan)
        ax.imshow(image, origin='lower', extent=raster.extent, interpolation='nearest',
                  cmap=colors.ListedColormap(_REGION_COLOURS), vmin=-0.5,
                  vmax=len(_REGION_COLOURS) - 0.5, alpha=0.85, zorder=0)
        _label_regions(ax, raster, names)
    uncovered = _draw_uncovered(ax, raster)
    _draw_workspace(ax, instance, show_targets)
    handles = _common_handles(instance, show_targets, uncovered)
    handles.append(Patch(facecolor=_REGION_COLOURS[0], edgecolor='none',
                         label='region of one pair (a·b = cam_a, cam_b)'))
    handles += _draw_robot(ax, robot_path, fixes)
    _draw_views(ax, instance, sensors, raster)
    _draw_sensors(ax, instance, sensors, names)
    _set_limits(ax, instance, sensors, (robot_path, fixes))
    if title is None:
        title = (f'Best-pair assignment assign(w, S): {count} pairs of {len(sensors)} '
                 f'sensors in use')
    ax.set_title(title, fontsize=11)
    _legend(ax, handles)


def _label_regions(ax, raster: PlacementRaster, names: list) -> None:
    """Write 'a·b' on each region big enough, at its cell closest to the region's centroid."""
    label = raster.pair_label
    rows, cols = label.shape
    flat = label.ravel()
    order = np.argsort(flat, kind='stable')
    sorted_labels = flat[order]
    starts = np.searchsorted(sorted_labels, np.arange(len(raster.pairs)))
    ends = np.searchsorted(sorted_labels, np.arange(len(raster.pairs)), side='right')
    min_x, max_x, min_y, max_y = raster.extent
    cell_x, cell_y = (max_x - min_x) / cols, (max_y - min_y) / rows
    minimum_cells = max(12, int(0.0015 * rows * cols))
    # A label is about 0.06 x 0.03 of the map wide and high: skip those that would overlap.
    span = max(max_x - min_x, max_y - min_y)
    half_width, half_height = 0.03 * span, 0.016 * span
    placed = []
    for region in np.argsort(-(ends - starts), kind='stable'):
        start, end = starts[region], ends[region]
        if end - start < minimum_cells:
            break
        cells = order[start:end]
        row, col = np.divmod(cells, cols)
        centre = np.array([col.mean(), row.mean()])
        nearest = int(np.argmin((col - centre[0]) ** 2 + (row - centre[1]) ** 2))
        x = min_x + (col[nearest] + 0.5) * cell_x
        y = min_y + (row[nearest] + 0.5) * cell_y
        if any(abs(x - px) < 2 * half_width and abs(y - py) < 2 * half_height
               for px, py in placed):
            continue
        placed.append((x, y))
        i, j = raster.pairs[region]
        ax.text(x, y, f'{_short_id(names[i])}·{_short_id(names[j])}', fontsize=6.5,
                ha='center', va='center', zorder=3.6,
                bbox={'boxstyle': 'round,pad=0.12', 'facecolor': 'white',
                      'edgecolor': 'none', 'alpha': 0.65})


def _save(fig, path) -> Path:
    path = Path(path)
    if path.parent and not path.parent.exists():
        path.parent.mkdir(parents=True, exist_ok=True)
    FigureCanvasAgg(fig)
    fig.savefig(path, format='png', dpi=130, bbox_inches='tight', pad_inches=0.15)
    return path


def _plot_raster(draw, instance: Instance, sensors: np.ndarray, path, title: Optional[str],
                 robot_path: Optional[np.ndarray], fixes: Optional[np.ndarray],
                 sensor_ids: Optional[Sequence[str]], show_targets: bool, resolution: int,
                 evaluation_instance: Optional[Instance],
                 headings_rad: Optional[np.ndarray] = None) -> Path:
    """Rasterize the placement, draw it on one axes with ``draw`` and write the PNG."""
    sensors = np.asarray(sensors, dtype=float).reshape(-1, 2)
    names = _sensor_ids(sensors, sensor_ids)
    raster = rasterize_placement(instance, sensors, resolution, evaluation_instance,
                                 headings_rad)
    fig = Figure(figsize=_figure_size(instance, sensors), layout='constrained')
    ax = fig.subplots()
    draw(fig, ax, instance, sensors, names, raster, title, show_targets, robot_path, fixes)
    return _save(fig, path)


def plot_placement(instance: Instance, sensors: np.ndarray, path, title: Optional[str] = None,
                   robot_path: Optional[np.ndarray] = None, fixes: Optional[np.ndarray] = None,
                   sensor_ids: Optional[Sequence[str]] = None, show_targets: bool = True,
                   resolution: int = DEFAULT_RESOLUTION,
                   evaluation_instance: Optional[Instance] = None,
                   headings_rad: Optional[np.ndarray] = None) -> Path:
    """
    Write a PNG of the placement over a heat map of the achieved best-pair uncertainty.

    ``sensors`` (K, 2) [m]; ``robot_path`` (N, 2) [m] is drawn as a line and ``fixes`` (M, 2)
    [m] as crosses; ``headings_rad`` (K,) the cameras' headings for a directional instance.
    Returns the path written.

    """
    return _plot_raster(_draw_heat, instance, sensors, path, title, robot_path, fixes, sensor_ids,
                        show_targets, resolution, evaluation_instance, headings_rad)


def plot_assignment_regions(instance: Instance, sensors: np.ndarray, path,
                            title: Optional[str] = None,
                            robot_path: Optional[np.ndarray] = None,
                            fixes: Optional[np.ndarray] = None,
                            sensor_ids: Optional[Sequence[str]] = None,
                            show_targets: bool = False,
                            resolution: int = DEFAULT_RESOLUTION,
                            evaluation_instance: Optional[Instance] = None,
                            headings_rad: Optional[np.ndarray] = None) -> Path:
    """
    Write a PNG of the best-pair assignment regions: one colour per pair assign(w, S).

    Regions that share a border get different colours; each region big enough is labelled
    with its pair's id numbers (``03·07`` = cam_03 and cam_07); ``headings_rad`` as for
    :func:`plot_placement`.  Returns the path written.

    """
    return _plot_raster(_draw_regions, instance, sensors, path, title, robot_path, fixes,
                        sensor_ids, show_targets, resolution, evaluation_instance,
                        headings_rad)


def plot_overview(instance: Instance, sensors: np.ndarray, path, title: Optional[str] = None,
                  robot_path: Optional[np.ndarray] = None, fixes: Optional[np.ndarray] = None,
                  sensor_ids: Optional[Sequence[str]] = None,
                  resolution: int = DEFAULT_RESOLUTION,
                  evaluation_instance: Optional[Instance] = None,
                  headings_rad: Optional[np.ndarray] = None) -> Path:
    """
    Write one PNG with both pictures: the heat map on top, the assignment regions below.

    ``title`` (optional) goes above both panels; ``headings_rad``: the cameras' headings for
    a directional instance.  Returns the path written.

    """
    sensors = np.asarray(sensors, dtype=float).reshape(-1, 2)
    names = _sensor_ids(sensors, sensor_ids)
    raster = rasterize_placement(instance, sensors, resolution, evaluation_instance,
                                 headings_rad)
    fig = Figure(figsize=_figure_size(instance, sensors, panels=2), layout='constrained')
    top, bottom = fig.subplots(2, 1)
    _draw_heat(fig, top, instance, sensors, names, raster, None, True, robot_path, fixes)
    _draw_regions(fig, bottom, instance, sensors, names, raster, None, False, robot_path,
                  fixes)
    if title:
        fig.suptitle(title, fontsize=12)
    return _save(fig, path)
