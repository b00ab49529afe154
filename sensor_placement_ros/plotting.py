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
  of the free space (log colour scale, a linear one when a custom model's U is 0 somewhere;
  m^2 for ``gdop``/``constrained``, dimensionless for ``range``, no unit for a custom model
  unless the caller names one), with uncovered points in red and a finite U* marked on the
  colour bar.  The planning guarantee holds on the targets; the map is sampled finer, so it
  also shows what happens between them.
- :func:`plot_assignment_regions`: which pair assign(w, S) localises each point (the paper's
  Fig. 6, 8 and 9 in kind).  Each pair has one colour of an 18-colour palette; pairs whose
  regions share a border get different colours, and the palette is spread (each pair takes
  the least-used colour its neighbours leave free), so pairs apart from each other may share
  one.  Each connected piece of a region of at least MIN_LABEL_CELLS cells (and 0.15 % of the
  map) is labelled with its pair, at its innermost cell whose label stays clear of the
  cameras, their labels and the other region labels; a piece with no such cell stays
  unlabelled.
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
from .core.values import xy_rows

__all__ = ['plot_placement', 'plot_assignment_regions', 'plot_overview', 'uncertainty_unit',
           'PlacementRaster', 'rasterize_placement', 'connected_components']

#: Default number of raster cells along the longer side of the workspace.
DEFAULT_RESOLUTION = 220
#: Upper limit on evaluated raster cells (keeps a plot under a few seconds).
MAX_CELLS = 120_000

_OBSTACLE_FACE = '0.55'
_OBSTACLE_EDGE = '0.25'
_UNCOVERED_COLOUR = '#e8474c'
#: Robot path (orange over a white casing) and position fixes (black crosses, white halo):
#: neither is close to the uncovered red, nor to each other.
_PATH_COLOUR = '#ff7f0e'
_FIX_COLOUR = 'black'
#: Smallest connected piece of an assignment region that gets a label [cells].
MIN_LABEL_CELLS = 12
_HEAT_CMAP = 'viridis'
# 18 categorical colours: tab20 without its reds (red marks uncovered points), saturated first.
_REGION_COLOURS = [matplotlib.colormaps['tab20'](k) for k in
                   (0, 2, 4, 8, 10, 12, 14, 16, 18, 1, 3, 5, 9, 11, 13, 15, 17, 19)]


#: How the pictures write a model's unit of U (UncertaintyModel.unit; '' is dimensionless).
_UNIT_LABELS = {'m^2': 'm²', '': '–'}


def uncertainty_unit(instance: Instance, unit: Optional[str] = None) -> str:
    """
    Return the unit of U: ``unit`` when given, else the model's (``UncertaintyModel.unit``).

    'm²' for gdop and constrained, '–' (dimensionless) for range, '' (none known) for a custom
    model.
    """
    if unit is not None:
        return str(unit)
    model_unit = instance.model.unit
    return '' if model_unit is None else _UNIT_LABELS.get(model_unit, model_unit)


def _format_u(value: float, unit: str) -> str:
    if not math.isfinite(value):
        return 'n/a'
    return f'{value:.3g}' if unit in ('', '–') else f'{value:.3g} {unit}'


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
    cameras' headings of a directional placement (None: omnidirectional), drawn as wedges;
    ``unit`` the unit of U (see :func:`uncertainty_unit`).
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
    unit: str = ''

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
                        headings_rad: Optional[np.ndarray] = None,
                        unit: Optional[str] = None) -> PlacementRaster:
    """
    Evaluate assign(w, S) and its U on ``resolution`` cells along the workspace's longer side.

    ``evaluation_instance`` (default ``instance``) supplies visibility and the model; pass an
    obstacle-free open-plane instance for placements whose cameras stand outside the workspace
    (the constant-factor algorithm).  Cells are restricted to ``instance``'s free space.
    ``headings_rad``: the cameras' headings for a directional instance; ``unit``: the unit of
    U (default: the model's, see :func:`uncertainty_unit`).  ``sensors`` must be (K, 2) [m]
    (anything else is an InvalidRequestError, never reshaped).

    """
    sensors = xy_rows(sensors, InvalidRequestError, 'sensors')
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
                           field_of_view_rad=model_instance.field_of_view_rad,
                           unit=uncertainty_unit(model_instance, unit))


def connected_components(count: int, heads: np.ndarray, tails: np.ndarray) -> np.ndarray:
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


def _draw_robot(ax, robot_path: np.ndarray, fixes: np.ndarray) -> list:
    handles = []
    if len(robot_path):
        ax.plot(robot_path[:, 0], robot_path[:, 1], color='white', linewidth=3.2, zorder=5,
                alpha=0.9)
        ax.plot(robot_path[:, 0], robot_path[:, 1], color=_PATH_COLOUR, linewidth=1.6,
                zorder=5.1, label='robot path')
        handles.append(Line2D([], [], color=_PATH_COLOUR, linewidth=1.6, label='robot path'))
    if len(fixes):
        ax.scatter(fixes[:, 0], fixes[:, 1], s=30, marker='x', color='white', linewidth=2.8,
                   zorder=5.5)
        ax.scatter(fixes[:, 0], fixes[:, 1], s=22, marker='x', color=_FIX_COLOUR,
                   linewidth=1.3, zorder=5.6, label='triangulated fixes')
        handles.append(Line2D([], [], color=_FIX_COLOUR, marker='x', linestyle='none',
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
    unit = raster.unit
    u_star = instance.max_uncertainty
    if finite.size:
        low, high = float(finite.min()), float(finite.max())
        # A custom model may give U = 0, which a log scale cannot show: then it is linear.
        log = low > 0.0
        if not high > low * 1.0001:
            low, high = (low / 1.5, high * 1.5) if log else (0.0, max(1.0, 1.5 * high))
        if math.isfinite(u_star) and u_star > 0.0:
            # Covered cells have U <= U*, so the map's own maximum never reaches U*.
            high = max(high, u_star)
        norm = colors.LogNorm(vmin=low, vmax=high) if log else \
            colors.Normalize(vmin=low, vmax=high)
        image = ax.imshow(values, origin='lower', extent=raster.extent,
                          interpolation='nearest', cmap=_HEAT_CMAP, norm=norm, zorder=0)
        bar = fig.colorbar(image, cax=ax.inset_axes((1.02, 0.0, 0.022, 1.0)))
        scale = 'log scale' if log else 'linear scale'
        bar.set_label(f'best-pair uncertainty U [{unit}] ({scale})' if unit else
                      f'best-pair uncertainty U ({scale})')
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
                          f'{_format_u(raster.target_max_uncertainty, raster.unit)}')
        title = (f'{len(sensors)} sensors — {on_targets}; worst covered U on the map '
                 f'{_format_u(raster.max_uncertainty, raster.unit)}')
    ax.set_title(title, fontsize=11)
    _legend(ax, handles)


def _neighbour_cells(label: np.ndarray) -> tuple:
    """Return the flat indices (a, b) of 4-neighbour cell pairs, both >= 0 in ``label``."""
    rows, cols = label.shape
    index = np.arange(rows * cols).reshape(rows, cols)
    a = np.concatenate([index[:, :-1].ravel(), index[:-1, :].ravel()])
    b = np.concatenate([index[:, 1:].ravel(), index[1:, :].ravel()])
    flat = label.ravel()
    keep = (flat[a] >= 0) & (flat[b] >= 0)
    return a[keep], b[keep]


def _region_colours(raster: PlacementRaster) -> np.ndarray:
    """
    Return a palette index per pair: pairs whose regions share a border differ.

    Regions are coloured largest first, each with the least-used colour that none of its
    coloured neighbours has, so the palette is spread (with at most 18 pairs, every pair
    gets its own colour).
    """
    label = raster.pair_label
    count = len(raster.pairs)
    a, b = _neighbour_cells(label)
    flat = label.ravel()
    touching = flat[a] != flat[b]
    edges = np.unique(np.sort(np.column_stack([flat[a][touching], flat[b][touching]]), axis=1),
                      axis=0)
    neighbours = [[] for _ in range(count)]
    for i, j in edges.tolist():
        neighbours[i].append(j)
        neighbours[j].append(i)
    sizes = np.bincount(flat[flat >= 0], minlength=count)
    choice = np.full(count, -1, dtype=np.int64)
    palette = len(_REGION_COLOURS)
    used = np.zeros(palette, dtype=np.int64)
    for region in np.argsort(-sizes, kind='stable').tolist():
        taken = choice[neighbours[region]]
        load = used.astype(float)
        load[taken[taken >= 0]] = np.inf
        if not np.isfinite(load).any():
            load = used.astype(float)           # every colour taken by a neighbour
        choice[region] = int(np.argmin(load))   # least used, lowest index first
        used[choice[region]] += 1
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
        span = max(raster.extent[1] - raster.extent[0], raster.extent[3] - raster.extent[2])
        _label_regions(ax, raster, names, _sensor_boxes(instance, sensors, span))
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


def _region_pieces(raster: PlacementRaster) -> np.ndarray:
    """Return a label per cell: its connected piece of one pair's region (-1: none)."""
    label = raster.pair_label
    a, b = _neighbour_cells(label)
    flat = label.ravel()
    same = flat[a] == flat[b]
    piece = connected_components(flat.size, a[same], b[same])
    return np.where(flat >= 0, piece, -1).reshape(label.shape)


def _depth(piece: np.ndarray) -> np.ndarray:
    """Return per cell how many 4-neighbour erosions of its piece it survives (0: none)."""
    depth = np.zeros(piece.shape, dtype=np.int64)
    alive = piece >= 0
    while alive.any():
        depth[alive] += 1
        inner = alive.copy()
        inner[0, :] = inner[-1, :] = False
        inner[:, 0] = inner[:, -1] = False
        for shifted in ((slice(None, -2), slice(1, -1)), (slice(2, None), slice(1, -1)),
                        (slice(1, -1), slice(None, -2)), (slice(1, -1), slice(2, None))):
            core = (slice(1, -1), slice(1, -1))
            inner[core] &= alive[shifted] & (piece[shifted] == piece[core])
        alive = inner
    return depth


def _sensor_boxes(instance: Instance, sensors: np.ndarray, span: float) -> np.ndarray:
    """Return (K, 4) boxes (centre x, y, half width, half height) [m] of cameras + labels."""
    if not len(sensors):
        return np.zeros((0, 4))
    min_x, min_y, max_x, max_y = instance.workspace.bounds
    centre = np.array([0.5 * (min_x + max_x), 0.5 * (min_y + max_y)])
    directions = _label_directions(sensors, centre, 0.06 * span)
    # A camera label is about 0.07 x 0.025 of the map, 9 points off the marker.
    half = np.array([0.04, 0.017]) * span
    centres = sensors + directions * half * 1.2
    marker = np.column_stack([sensors, np.full((len(sensors), 2), 0.015 * span)])
    labels = np.column_stack([centres, np.repeat(half[None], len(sensors), axis=0)])
    return np.vstack([marker, labels])


def _label_regions(ax, raster: PlacementRaster, names: list,
                   avoid: Optional[np.ndarray] = None) -> list:
    """
    Write 'a·b' on each connected piece of a region of at least MIN_LABEL_CELLS cells.

    The label goes to the piece's innermost cell (most erosions survived, then nearest the
    piece's centroid) whose label box stays clear of ``avoid`` (boxes: centre x, y, half
    width, half height [m]) and of the labels already written; returns the labels' boxes.
    """
    label = raster.pair_label
    rows, cols = label.shape
    piece = _region_pieces(raster)
    flat = piece.ravel()
    cells = np.flatnonzero(flat >= 0)
    if not cells.size:
        return []
    depth = _depth(piece).ravel()
    min_x, max_x, min_y, max_y = raster.extent
    cell_x, cell_y = (max_x - min_x) / cols, (max_y - min_y) / rows
    minimum_cells = max(MIN_LABEL_CELLS, int(0.0015 * rows * cols))
    # A label is about 0.06 x 0.03 of the map wide and high.
    span = max(max_x - min_x, max_y - min_y)
    half = np.array([0.03, 0.016]) * span
    order = np.argsort(flat[cells], kind='stable')
    cells = cells[order]
    starts = np.flatnonzero(np.concatenate([[True], flat[cells][1:] != flat[cells][:-1]]))
    ends = np.append(starts[1:], len(cells))
    boxes = [np.zeros((0, 4)) if avoid is None
             else np.asarray(avoid, dtype=float).reshape(-1, 4)]
    placed = []
    for k in np.argsort(-(ends - starts), kind='stable').tolist():
        if ends[k] - starts[k] < minimum_cells:
            break
        members = cells[starts[k]:ends[k]]
        row, col = np.divmod(members, cols)
        x = min_x + (col + 0.5) * cell_x
        y = min_y + (row + 0.5) * cell_y
        taken = np.vstack(boxes)
        clear = np.all((np.abs(x[:, None] - taken[None, :, 0]) >= half[0] + taken[None, :, 2])
                       | (np.abs(y[:, None] - taken[None, :, 1]) >= half[1] + taken[None, :, 3]),
                       axis=1)
        if not clear.any():
            continue
        centroid = np.array([x.mean(), y.mean()])
        off_centre = np.hypot(x - centroid[0], y - centroid[1])
        score = np.where(clear, depth[members] * 1e6 - off_centre, -np.inf)
        best = int(np.argmax(score))
        i, j = raster.pairs[label.ravel()[members[best]]]
        ax.text(x[best], y[best], f'{_short_id(names[i])}·{_short_id(names[j])}',
                fontsize=6.5, ha='center', va='center', zorder=3.6,
                bbox={'boxstyle': 'round,pad=0.12', 'facecolor': 'white',
                      'edgecolor': 'none', 'alpha': 0.65})
        box = np.array([[x[best], y[best], half[0], half[1]]])
        boxes.append(box)
        placed.append(box[0])
    return placed


def _save(fig, path) -> Path:
    path = Path(path)
    if path.parent and not path.parent.exists():
        path.parent.mkdir(parents=True, exist_ok=True)
    FigureCanvasAgg(fig)
    fig.savefig(path, format='png', dpi=130, bbox_inches='tight', pad_inches=0.15)
    return path


def _checked_points(sensors, robot_path, fixes) -> tuple:
    """Return sensors, robot path and fixes as (K, 2) arrays [m]; raise InvalidRequestError."""
    return (xy_rows(sensors, InvalidRequestError, 'sensors'),
            xy_rows([] if robot_path is None else robot_path, InvalidRequestError,
                    'robot_path'),
            xy_rows([] if fixes is None else fixes, InvalidRequestError, 'fixes'))


def _plot_raster(draw, instance: Instance, sensors: np.ndarray, path, title: Optional[str],
                 robot_path: Optional[np.ndarray], fixes: Optional[np.ndarray],
                 sensor_ids: Optional[Sequence[str]], show_targets: bool, resolution: int,
                 evaluation_instance: Optional[Instance],
                 headings_rad: Optional[np.ndarray] = None, unit: Optional[str] = None) -> Path:
    """Rasterize the placement, draw it on one axes with ``draw`` and write the PNG."""
    sensors, robot_path, fixes = _checked_points(sensors, robot_path, fixes)
    names = _sensor_ids(sensors, sensor_ids)
    raster = rasterize_placement(instance, sensors, resolution, evaluation_instance,
                                 headings_rad, unit)
    fig = Figure(figsize=_figure_size(instance, sensors), layout='constrained')
    ax = fig.subplots()
    draw(fig, ax, instance, sensors, names, raster, title, show_targets, robot_path, fixes)
    return _save(fig, path)


def plot_placement(instance: Instance, sensors: np.ndarray, path, title: Optional[str] = None,
                   robot_path: Optional[np.ndarray] = None, fixes: Optional[np.ndarray] = None,
                   sensor_ids: Optional[Sequence[str]] = None, show_targets: bool = True,
                   resolution: int = DEFAULT_RESOLUTION,
                   evaluation_instance: Optional[Instance] = None,
                   headings_rad: Optional[np.ndarray] = None,
                   unit: Optional[str] = None) -> Path:
    """
    Write a PNG of the placement over a heat map of the achieved best-pair uncertainty.

    ``sensors`` (K, 2) [m]; ``robot_path`` (N, 2) [m] is drawn as a line and ``fixes`` (M, 2)
    [m] as crosses (other shapes are an InvalidRequestError); ``headings_rad`` (K,) the
    cameras' headings for a directional instance; ``unit`` the unit of U on the colour bar
    (default: the model's, none for a custom model).  Returns the path written.

    """
    return _plot_raster(_draw_heat, instance, sensors, path, title, robot_path, fixes, sensor_ids,
                        show_targets, resolution, evaluation_instance, headings_rad, unit)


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
    Write a PNG of the best-pair assignment regions assign(w, S).

    Each pair has one palette colour, different from those of the pairs whose regions share
    a border with its own; each connected piece of a region big enough is labelled with its
    pair's id numbers (``03·07`` = cam_03 and cam_07) where the label stays clear of the
    cameras and other labels (see the module's notes); ``headings_rad`` as for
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
                  headings_rad: Optional[np.ndarray] = None,
                  unit: Optional[str] = None) -> Path:
    """
    Write one PNG with both pictures: the heat map on top, the assignment regions below.

    ``title`` (optional) goes above both panels; ``headings_rad``: the cameras' headings for
    a directional instance; ``unit`` as for :func:`plot_placement`.  Returns the path written.

    """
    sensors, robot_path, fixes = _checked_points(sensors, robot_path, fixes)
    names = _sensor_ids(sensors, sensor_ids)
    raster = rasterize_placement(instance, sensors, resolution, evaluation_instance,
                                 headings_rad, unit)
    fig = Figure(figsize=_figure_size(instance, sensors, panels=2), layout='constrained')
    top, bottom = fig.subplots(2, 1)
    _draw_heat(fig, top, instance, sensors, names, raster, None, True, robot_path, fixes)
    _draw_regions(fig, bottom, instance, sensors, names, raster, None, False, robot_path,
                  fixes)
    if title:
        fig.suptitle(title, fontsize=12)
    return _save(fig, path)
