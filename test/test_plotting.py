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
Tests of the pictures: the raster behind them, the region colouring and the PNG files.

The raster is checked against hand-computed GDOP values and a brute-force best pair.
"""

import math
import struct

import matplotlib.image
import numpy as np
import pytest

from sensor_placement_ros import plotting
from sensor_placement_ros.core.errors import InvalidRequestError
from sensor_placement_ros.core.instance import load_instance, make_instance

SQUARE = [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]]
PILLAR = [[4.0, 4.0], [6.0, 4.0], [6.0, 6.0], [4.0, 6.0]]
PNG_SIGNATURE = b'\x89PNG\r\n\x1a\n'


def _square(obstacles=(), model='gdop', u_star=1e4, **kwargs):
    return make_instance(SQUARE, obstacles, target_spacing_m=2.0, candidate_spacing_m=5.0,
                         model=model, max_uncertainty=u_star, **kwargs)


def _png_size(path) -> tuple:
    """Return (width, height) from the IHDR chunk after checking the PNG signature."""
    data = path.read_bytes()
    assert data[:8] == PNG_SIGNATURE
    assert data[12:16] == b'IHDR'
    return struct.unpack('>II', data[16:24])


def _assert_picture(path, min_width=400, min_height=250) -> None:
    """Assert that the file is a decodable PNG of a sensible size, not one flat colour."""
    assert path.is_file() and path.stat().st_size > 10_000
    width, height = _png_size(path)
    assert width >= min_width and height >= min_height
    pixels = matplotlib.image.imread(path)
    assert pixels.shape[:2] == (height, width)
    assert float(pixels[..., :3].std()) > 0.05


def test_raster_matches_the_gdop_formula_by_hand():
    # Two cameras on the bottom corners: every cell's best pair is (0, 1) with
    # U = d_a d_b / |sin angle| (paper Eq. 1); at the centre (5, 5) that is 50 / 1 = 50 m^2.
    instance = make_instance(SQUARE, targets=[[5.0, 5.0], [2.0, 8.0]],
                             candidates=[[0.0, 0.0], [10.0, 0.0]], model='gdop',
                             max_uncertainty=1e4)
    sensors = np.array([[0.0, 0.0], [10.0, 0.0]])
    raster = plotting.rasterize_placement(instance, sensors, resolution=20)
    assert raster.uncertainty.shape == (20, 20)
    assert raster.extent == (0.0, 10.0, 0.0, 10.0)
    assert raster.cell_m == pytest.approx(0.5)
    assert raster.pairs.tolist() == [[0, 1]]
    assert np.all(raster.pair_label == 0)
    xs = (np.arange(20) + 0.5) * 0.5
    grid_x, grid_y = np.meshgrid(xs, xs)
    to_a = np.stack([-grid_x, -grid_y], axis=-1)
    to_b = np.stack([10.0 - grid_x, -grid_y], axis=-1)
    cross = np.abs(to_a[..., 0] * to_b[..., 1] - to_a[..., 1] * to_b[..., 0])
    product = np.hypot(to_a[..., 0], to_a[..., 1]) * np.hypot(to_b[..., 0], to_b[..., 1])
    expected = product / (cross / product)   # d_a d_b / |sin|, |sin| = |cross| / (d_a d_b)
    np.testing.assert_allclose(raster.uncertainty, expected, rtol=1e-12)
    # Cell (row 9, col 9) has its centre at (4.75, 4.75): U = |w-a| |w-b| / |sin|.
    a, b = math.hypot(4.75, 4.75), math.hypot(5.25, 4.75)
    sine = abs(-4.75 * -4.75 - (-4.75) * 5.25) / (a * b)
    assert raster.uncertainty[9, 9] == pytest.approx(a * b / sine)
    assert raster.max_uncertainty == pytest.approx(float(expected.max()))
    # Targets: (5, 5) has U = 50 * 1 / 1 = 50; (2, 8) has d_a^2 = 68, d_b^2 = 128 and
    # |cross((-2, -8), (8, -8))| = 80, so U = 68 * 128 / 80 = 108.8 m^2, the worst case.
    assert raster.target_uncovered == 0
    assert raster.target_max_uncertainty == pytest.approx(108.8)


def test_raster_marks_obstacles_and_uncovered_cells():
    # A 2 m pillar in the middle: its 4 x 4 cells are outside the free space (NaN); cells in
    # its shadow, seen by one camera only, have no valid pair (inf).
    instance = _square([PILLAR])
    sensors = np.array([[0.0, 0.0], [10.0, 0.0]])
    raster = plotting.rasterize_placement(instance, sensors, resolution=20)
    assert np.all(np.isnan(raster.uncertainty[8:12, 8:12]))
    assert int((~raster.free).sum()) == 16
    # Cell centre (5.25, 2.25), below the pillar, sees both cameras.
    assert np.isfinite(raster.uncertainty[4, 10])
    # Cell centre (5.25, 7.25), above it: the ray to (0, 0) crosses x = 4 at y = 5.52, inside
    # the pillar; the ray to (10, 0) passes above it (y = 6.11 at x = 6).  One camera only.
    assert raster.uncovered[14, 10]
    assert raster.pair_label[14, 10] == -1
    assert np.all(raster.pair_label[raster.free & ~raster.uncovered] == 0)


def test_region_labels_are_the_brute_force_best_pair():
    instance = _square()
    # Irregular positions: no cell centre is collinear with two cameras, no ties.
    sensors = np.array([[0.3, 0.1], [9.7, 0.6], [9.2, 9.9], [1.1, 8.7]])
    raster = plotting.rasterize_placement(instance, sensors, resolution=25)
    xs = (np.arange(25) + 0.5) * 0.4
    grid_x, grid_y = np.meshgrid(xs, xs)
    points = np.stack([grid_x, grid_y], axis=-1)
    values = []
    pairs = [(i, j) for i in range(4) for j in range(i + 1, 4)]
    for i, j in pairs:
        to_a, to_b = sensors[i] - points, sensors[j] - points
        cross = np.abs(to_a[..., 0] * to_b[..., 1] - to_a[..., 1] * to_b[..., 0])
        product = np.hypot(to_a[..., 0], to_a[..., 1]) * np.hypot(to_b[..., 0], to_b[..., 1])
        values.append(product * product / cross)
    values = np.stack(values)
    best = np.array(pairs)[np.argmin(values, axis=0)]
    labelled = raster.pairs[raster.pair_label]
    np.testing.assert_array_equal(labelled, best)
    np.testing.assert_allclose(raster.uncertainty, values.min(axis=0), rtol=1e-12)
    assert len(raster.pairs) >= 3


def test_neighbouring_regions_get_different_colours():
    instance = load_instance('config/default_workspace.yaml')
    sensors = instance.candidates[::3]
    raster = plotting.rasterize_placement(instance, sensors, resolution=80)
    colour = plotting._region_colours(raster)
    label = raster.pair_label
    assert len(raster.pairs) > len(plotting._REGION_COLOURS)
    for a, b in ((label[:, :-1], label[:, 1:]), (label[:-1, :], label[1:, :])):
        border = (a >= 0) & (b >= 0) & (a != b)
        assert border.any()
        assert np.all(colour[a[border]] != colour[b[border]])


def test_units_follow_the_model():
    assert plotting.uncertainty_unit(_square()) == 'm²'
    assert plotting.uncertainty_unit(_square(model='constrained', u_star=0.0,
                                             min_angle_rad=0.5)) == 'm²'
    assert plotting.uncertainty_unit(_square(model='range', u_star=2.0)) == '–'


def test_plot_placement_writes_a_png_with_path_and_fixes(tmp_path):
    instance = load_instance('config/default_workspace.yaml')
    sensors = instance.candidates[::4]
    path = np.array([[1.0, 1.0], [6.0, 4.0], [9.0, 9.0], [18.0, 10.0]])
    written = plotting.plot_placement(instance, sensors, tmp_path / 'sub' / 'heat.png',
                                      robot_path=path, fixes=path + 0.05, resolution=60)
    assert written == tmp_path / 'sub' / 'heat.png'
    _assert_picture(written)


def test_plot_assignment_regions_and_overview_write_pngs(tmp_path):
    instance = _square([PILLAR])
    sensors = np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]])
    regions = plotting.plot_assignment_regions(instance, sensors, tmp_path / 'regions.png',
                                               title='four corners', resolution=50)
    _assert_picture(regions)
    overview = plotting.plot_overview(instance, sensors, tmp_path / 'overview.png',
                                      sensor_ids=['a', 'b', 'c', 'd'], resolution=50)
    _assert_picture(overview)
    assert _png_size(overview)[1] > _png_size(regions)[1] * 1.5   # two panels stacked


def test_plot_with_a_single_sensor_shows_everything_uncovered(tmp_path):
    instance = _square()
    raster = plotting.rasterize_placement(instance, np.array([[5.0, 5.0]]), resolution=10)
    assert np.all(raster.uncovered) and len(raster.pairs) == 0
    assert math.isnan(raster.max_uncertainty)
    _assert_picture(plotting.plot_placement(instance, np.array([[5.0, 5.0]]),
                                            tmp_path / 'one.png', resolution=10))


def test_sensor_ids_must_match_the_sensors(tmp_path):
    with pytest.raises(InvalidRequestError, match='2 sensor ids for 3 sensors'):
        plotting.plot_placement(_square(), np.zeros((3, 2)) + 1.0, tmp_path / 'x.png',
                                sensor_ids=['a', 'b'], resolution=10)


# ----------------------------------------------------------------------------- what is drawn

ROOM = [[0.0, 0.0], [10.0, 0.0], [10.0, 8.0], [0.0, 8.0]]
ROOM_PILLAR = [[4.0, 3.0], [6.0, 3.0], [6.0, 5.0], [4.0, 5.0]]
ROOM_SENSORS = np.array([[1.0, 3.0], [3.0, 7.0], [5.0, 1.0], [7.0, 7.0], [9.0, 3.0]])
# The default floor's optimal 15 cameras (what the demo deploys).
DEFAULT_SENSORS = np.array([
    [0.0, 0.0], [0.0, 12.0], [3.75, 6.0], [6.25, 1.0], [6.25, 11.0], [8.75, 8.5], [11.25, 1.0],
    [11.25, 6.0], [13.75, 3.5], [13.75, 8.5], [16.25, 1.0], [16.25, 3.5], [16.25, 11.0],
    [18.75, 3.5], [18.75, 8.5]])


@pytest.fixture
def figures(monkeypatch):
    """Record every figure the plotting functions save."""
    saved = []
    save = plotting._save

    def recording(fig, path):
        saved.append(fig)
        return save(fig, path)

    monkeypatch.setattr(plotting, '_save', recording)
    return saved


def _rgb(colour) -> np.ndarray:
    return np.asarray(matplotlib.colors.to_rgb(colour))


def _pixel(fig, ax, x, y) -> np.ndarray:
    """Return the RGB [0, 1] of the canvas pixel drawn at data point (x, y)."""
    fig.canvas.draw()
    buffer = np.asarray(fig.canvas.buffer_rgba())
    px, py = ax.transData.transform((x, y))
    return buffer[int(buffer.shape[0] - py), int(px), :3] / 255.0


def test_heat_map_draws_path_fixes_sensors_and_uncovered_cells(tmp_path, figures):
    instance = _square([PILLAR])
    sensors = np.array([[0.0, 0.0], [10.0, 0.0]])
    path = np.array([[1.0, 2.0], [3.0, 2.0], [8.0, 3.0], [9.0, 8.0]])
    fixes = np.array([[1.1, 2.1], [7.9, 2.9], [8.8, 7.7]])
    plotting.plot_placement(instance, sensors, tmp_path / 'heat.png', robot_path=path,
                            fixes=fixes, sensor_ids=['left', 'right'], resolution=20)
    ax = figures[0].axes[0]
    raster = plotting.rasterize_placement(instance, sensors, resolution=20)
    # The path: one line of the path colour through exactly the given vertices.
    lines = [line for line in ax.lines
             if np.allclose(_rgb(line.get_color()), _rgb(plotting._PATH_COLOUR))]
    assert len(lines) == 1
    np.testing.assert_allclose(lines[0].get_xydata(), path)
    # Fixes and sensors: scatter collections at exactly those points.
    offsets = [np.asarray(c.get_offsets()) for c in ax.collections]
    fix_layers = [c for c, o in zip(ax.collections, offsets)
                  if o.shape == fixes.shape and np.allclose(o, fixes)]
    assert len(fix_layers) == 2                     # white halo, then the cross
    assert np.allclose(fix_layers[1].get_edgecolor()[0][:3], _rgb(plotting._FIX_COLOUR))
    assert sum(o.shape == sensors.shape and np.allclose(o, sensors) for o in offsets) == 2
    names = {text.get_text(): text.xy for text in ax.texts if hasattr(text, 'xy')}
    assert names == {'left': (0.0, 0.0), 'right': (10.0, 0.0)}
    # Uncovered cells: an image of the uncovered colour exactly where the raster says.
    masks = [image for image in ax.images
             if np.allclose(image.get_cmap()(0.5)[:3], _rgb(plotting._UNCOVERED_COLOUR))]
    assert len(masks) == 1
    np.testing.assert_array_equal(~np.ma.getmaskarray(masks[0].get_array())
                                  & np.isfinite(masks[0].get_array().filled(np.nan)),
                                  raster.uncovered)
    # Pixels: red at cell (row 14, col 10), centre (5.25, 7.25), which no pair covers; the
    # path colour on the path's middle segment.
    assert raster.uncovered[14, 10]
    assert np.allclose(_pixel(figures[0], ax, 5.25, 7.25), _rgb(plotting._UNCOVERED_COLOUR),
                       atol=0.02)
    assert np.allclose(_pixel(figures[0], ax, 5.5, 2.5), _rgb(plotting._PATH_COLOUR),
                       atol=0.08)


def test_fixes_stand_apart_from_the_uncovered_red_and_the_path():
    # They had been #d62728 on #e8474c cells (RGB distance 0.13).
    fix = _rgb(plotting._FIX_COLOUR)
    for other in (plotting._UNCOVERED_COLOUR, plotting._PATH_COLOUR):
        assert np.linalg.norm(fix - _rgb(other)) > 0.8


def test_u_star_is_marked_on_the_colour_bar(tmp_path, figures):
    # Every covered cell has U <= U* = 200 m^2, so the bar must reach up to U* to show it.
    instance = _square([PILLAR], u_star=200.0)
    sensors = np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]])
    raster = plotting.rasterize_placement(instance, sensors, resolution=30)
    assert raster.max_uncertainty < 200.0
    plotting.plot_placement(instance, sensors, tmp_path / 'heat.png', resolution=30)
    ax = figures[0].axes[0]
    (bar,) = ax.child_axes
    marks = [line for line in bar.lines if np.allclose(line.get_ydata(), 200.0)]
    assert len(marks) == 2                                   # white under black dashes
    assert [text.get_text() for text in bar.texts] == [' U*']
    assert bar.get_ylim()[1] == pytest.approx(200.0)


def test_plots_refuse_points_that_are_not_xy_rows(tmp_path):
    instance = _square()
    good = np.array([[1.0, 1.0], [9.0, 1.0]])
    with pytest.raises(InvalidRequestError, match=r'sensors: .*\(K, 2\).*\(2, 3\)'):
        plotting.plot_placement(instance, np.ones((2, 3)), tmp_path / 'x.png', resolution=10)
    with pytest.raises(InvalidRequestError, match='sensors'):
        plotting.rasterize_placement(instance, np.ones((3, 3)), resolution=10)
    with pytest.raises(InvalidRequestError, match='robot_path'):
        plotting.plot_assignment_regions(instance, good, tmp_path / 'x.png',
                                         robot_path=np.ones((4, 3)), resolution=10)
    with pytest.raises(InvalidRequestError, match='fixes'):
        plotting.plot_overview(instance, good, tmp_path / 'x.png', fixes=np.ones((3, 3)),
                               resolution=10)
    with pytest.raises(InvalidRequestError, match='sensors'):
        plotting.plot_overview(instance, [[1.0, np.nan], [9.0, 1.0]], tmp_path / 'x.png',
                               resolution=10)
    assert not (tmp_path / 'x.png').exists()


def test_a_custom_model_has_no_unit_unless_the_caller_names_one(tmp_path, figures):
    from sensor_placement_ros.core.models import make_model, MODELS
    scaled = make_model('scaled_gdop', lambda a, b, w: 0.5 * MODELS['gdop'](a, b, w))
    instance = make_instance(SQUARE, target_spacing_m=2.0, candidate_spacing_m=5.0,
                             model=scaled, max_uncertainty=1e4)
    assert plotting.uncertainty_unit(instance) == ''
    assert plotting.uncertainty_unit(instance, 'px²') == 'px²'
    assert plotting.uncertainty_unit(_square(), 'dB') == 'dB'
    sensors = np.array([[0.0, 0.0], [10.0, 0.0]])
    plotting.plot_placement(instance, sensors, tmp_path / 'a.png', resolution=10)
    plotting.plot_placement(instance, sensors, tmp_path / 'b.png', resolution=10, unit='px²')
    labels = [fig.axes[0].child_axes[0].get_ylabel() for fig in figures]
    assert labels == ['best-pair uncertainty U (log scale)',
                      'best-pair uncertainty U [px²] (log scale)']
    assert 'm²' not in figures[0].axes[0].get_title()


def _pieces(label: np.ndarray) -> np.ndarray:
    """Label 4-connected pieces of equal pair labels by min propagation (-1: no pair)."""
    piece = np.where(label >= 0, np.arange(label.size).reshape(label.shape), -1)
    big = label.size
    while True:
        value = np.where(piece >= 0, piece, big)
        best = value.copy()
        for axis, step in ((0, 1), (0, -1), (1, 1), (1, -1)):
            shifted = np.roll(value, step, axis=axis)
            same = np.roll(label, step, axis=axis) == label
            edge = [slice(None)] * 2
            edge[axis] = 0 if step == 1 else -1
            same[tuple(edge)] = False                 # no wrapping round
            best = np.where(same, np.minimum(best, shifted), best)
        best = np.where(piece >= 0, best, -1)
        if np.array_equal(best, piece):
            return piece
        piece = best


def _region_labels(ax) -> list:
    return [text for text in ax.texts if '·' in text.get_text()]


def _check_region_labels(instance, sensors, figures, tmp_path, resolution):
    plotting.plot_assignment_regions(instance, sensors, tmp_path / 'regions.png',
                                     resolution=resolution)
    fig = figures[-1]
    ax = fig.axes[0]
    raster = plotting.rasterize_placement(instance, sensors, resolution=resolution)
    piece = _pieces(raster.pair_label)
    np.testing.assert_array_equal(piece >= 0, raster.pair_label >= 0)
    rows, cols = piece.shape
    min_x, max_x, min_y, max_y = raster.extent
    labels = _region_labels(ax)
    labelled = {}
    for text in labels:
        x, y = text.get_position()
        cell = (int((y - min_y) / (max_y - min_y) * rows),
                int((x - min_x) / (max_x - min_x) * cols))
        i, j = raster.pairs[raster.pair_label[cell]]
        assert text.get_text() == f'{i:02d}·{j:02d}'            # the pair of its cell
        assert piece[cell] not in labelled                      # one label per piece
        labelled[piece[cell]] = text
    # Drawn boxes: region labels overlap neither each other nor a camera's label.
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    boxes = [text.get_window_extent(renderer) for text in labels]
    cameras = [text.get_window_extent(renderer) for text in ax.texts
               if text.get_text().startswith('cam_')]
    assert len(cameras) == len(sensors)
    for k, box in enumerate(boxes):
        assert not any(box.overlaps(other) for other in boxes[k + 1:] + cameras)
    return raster, piece, labelled


def test_every_piece_of_a_split_region_is_labelled(tmp_path, figures):
    # Five cameras round a pillar: 9 pairs in 24 pieces (each pair in 2 or 3 pieces).
    instance = make_instance(ROOM, [ROOM_PILLAR], target_spacing_m=1.0, candidate_spacing_m=2.0,
                             model='gdop', max_uncertainty=20.0)
    raster, piece, labelled = _check_region_labels(instance, ROOM_SENSORS, figures, tmp_path,
                                                   resolution=120)
    sizes = np.bincount(piece[piece >= 0])
    big = set(np.flatnonzero(sizes >= 12).tolist())
    assert len(raster.pairs) == 9 and len(big) >= 20
    assert big <= set(labelled)


def test_region_labels_on_the_default_floor_clear_the_cameras(tmp_path, figures):
    instance = load_instance('config/default_workspace.yaml')
    raster, piece, labelled = _check_region_labels(instance, DEFAULT_SENSORS, figures, tmp_path,
                                                   resolution=220)
    sizes = np.bincount(piece[piece >= 0])
    covered = sizes.sum()
    minimum = max(12, int(0.0015 * piece.size))
    unlabelled = sum(sizes[k] for k in np.flatnonzero(sizes >= minimum) if k not in labelled)
    assert len(labelled) >= 50
    assert unlabelled < 0.05 * covered      # pieces whose every spot was taken (old: 39 %)


def test_pieces_match_the_plotting_components():
    instance = make_instance(ROOM, [ROOM_PILLAR], target_spacing_m=1.0, candidate_spacing_m=2.0,
                             model='gdop', max_uncertainty=20.0)
    raster = plotting.rasterize_placement(instance, ROOM_SENSORS, resolution=60)
    ours = plotting._region_pieces(raster)
    theirs = _pieces(raster.pair_label)
    # The same partition (labels may differ): a one-to-one map between the two labellings.
    pairs = np.unique(np.column_stack([ours[ours >= 0], theirs[theirs >= 0]]), axis=0)
    assert len(pairs) == len(np.unique(pairs[:, 0])) == len(np.unique(pairs[:, 1])) >= 20
    np.testing.assert_array_equal(ours < 0, theirs < 0)


def test_region_colours_spread_over_the_palette():
    instance = make_instance(ROOM, [ROOM_PILLAR], target_spacing_m=1.0, candidate_spacing_m=2.0,
                             model='gdop', max_uncertainty=20.0)
    raster = plotting.rasterize_placement(instance, ROOM_SENSORS, resolution=120)
    colour = plotting._region_colours(raster)
    assert len(set(colour.tolist())) == len(raster.pairs) == 9     # fewer pairs than colours
    raster = plotting.rasterize_placement(load_instance('config/default_workspace.yaml'),
                                          DEFAULT_SENSORS, resolution=220)
    colour = plotting._region_colours(raster)
    counts = np.bincount(colour, minlength=len(plotting._REGION_COLOURS))
    assert len(raster.pairs) == 39 and counts.min() >= 1 and counts.max() <= 4


def test_a_model_whose_u_is_zero_somewhere_is_drawn_on_a_linear_scale(tmp_path, figures):
    # make_model allows U >= 0; a U of 0 had made LogNorm(vmin=0) raise 'Invalid vmin or
    # vmax' from the colour bar, so no picture at all.
    from sensor_placement_ros.core.models import make_model, MODELS

    def right_half_free(a, b, w):
        return np.where(np.asarray(w)[..., 0] > 5.0, 0.0, MODELS['gdop'](a, b, w))

    instance = make_instance(SQUARE, target_spacing_m=2.0, candidate_spacing_m=5.0,
                             model=make_model('right_half_free', right_half_free),
                             max_uncertainty=300.0)
    sensors = np.array([[0.0, 0.0], [10.0, 0.0]])
    plotting.plot_placement(instance, sensors, tmp_path / 'zero.png', resolution=20)
    raster = plotting.rasterize_placement(instance, sensors, resolution=20)
    assert np.all(raster.uncertainty[:, 10:] == 0.0) and np.all(raster.uncertainty[:, :10] > 0)
    ax = figures[0].axes[0]
    (heat,) = [image for image in ax.images if image.get_cmap().name == 'viridis']
    assert type(heat.norm) is matplotlib.colors.Normalize
    assert raster.max_uncertainty < 300.0
    assert (heat.norm.vmin, heat.norm.vmax) == (0.0, 300.0)     # up to U*, marked there
    (bar,) = ax.child_axes
    assert bar.get_ylabel() == 'best-pair uncertainty U (linear scale)'
    assert [text.get_text() for text in bar.texts] == [' U*']
    # A cell where U = 0 has the colour map's lowest colour.
    np.testing.assert_allclose(_pixel(figures[0], ax, 7.25, 5.25),
                               matplotlib.colormaps['viridis'](0.0)[:3], atol=0.02)
    # Every cell 0: still a picture, the bar from 0 up to U*.

    def free(a, b, w):
        return np.zeros(np.broadcast_shapes(np.shape(a), np.shape(b), np.shape(w))[:-1])

    flat = make_instance(SQUARE, target_spacing_m=2.0, candidate_spacing_m=5.0,
                         model=make_model('free', free), max_uncertainty=2.0)
    _assert_picture(plotting.plot_placement(flat, sensors, tmp_path / 'flat.png', resolution=20),
                    min_height=200)
    (heat,) = [image for image in figures[1].axes[0].images
               if image.get_cmap().name == 'viridis']
    assert (heat.norm.vmin, heat.norm.vmax) == (0.0, 2.0)
    # A positive U keeps the log scale.
    plotting.plot_placement(_square(), sensors, tmp_path / 'gdop.png', resolution=20)
    assert figures[2].axes[0].child_axes[0].get_ylabel() == \
        'best-pair uncertainty U [m²] (log scale)'


def test_directional_cameras_are_drawn_with_their_fields_of_view(tmp_path, figures):
    # Four corner cameras of 90 degrees facing into the room: one wedge each, centred on the
    # camera, from heading - 45 to heading + 45 degrees, 5 % of the room's size long.
    from matplotlib.patches import Wedge
    headings = np.array([math.pi / 4.0, 3.0 * math.pi / 4.0, -3.0 * math.pi / 4.0,
                         -math.pi / 4.0])
    instance = make_instance(SQUARE, targets=[[x, y] for x in (2.0, 5.0, 8.0)
                                              for y in (2.0, 5.0, 8.0)],
                             candidates=SQUARE, model='constrained', min_angle_rad=math.pi / 6,
                             max_distance_m=15.0, max_uncertainty=0.0,
                             field_of_view_rad=math.pi / 2.0, candidate_headings_rad=headings)
    sensors = np.array(SQUARE)
    plotting.plot_placement(instance, sensors, tmp_path / 'views.png', resolution=20,
                            headings_rad=headings)
    wedges = [p for p in figures[0].axes[0].patches if isinstance(p, Wedge)]
    assert len(wedges) == 4
    for wedge, (x, y), heading in zip(wedges, sensors, np.degrees(headings)):
        assert wedge.center == (x, y) and wedge.r == pytest.approx(0.5)
        assert (wedge.theta1, wedge.theta2) == (pytest.approx(heading - 45.0),
                                                pytest.approx(heading + 45.0))
    # Omnidirectional cameras have none.
    plotting.plot_placement(_square(), sensors, tmp_path / 'omni.png', resolution=20)
    assert not [p for p in figures[1].axes[0].patches if isinstance(p, Wedge)]
