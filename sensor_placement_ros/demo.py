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
The end-to-end demo behind ``make demo``: plan, deploy and use a camera network over ROS 2.

``python -m sensor_placement_ros.demo [--steps N] [--workspace FILE] [--output DIR] [--quick]``

1. starts ``placement_node`` as a child process, discovery limited to this machine, in the
   DDS domain ``--domain-id`` names, else ``$ROS_DOMAIN_ID``, else one of its own (both
   0..101), logs and its deployment file in a temporary directory;
2. calls ``/compute_placement`` with the workspace file (default: the built-in office floor,
   ``config/default_workspace.yaml``) and ``deploy: true``;
3. prints the deployed network received on ``/deployed_sensors`` the way
   ``ros2 topic echo --full-length`` prints it;
4. drives a simulated robot along a path through every part of the workspace; at each step it
   asks ``/get_assignment`` for the best camera pair, simulates the two cameras' bearings with
   Gaussian noise of each camera's ``bearing_stddev`` and calls ``/localize``;
5. prints at each step the position error next to the reported covariance's RMS radius
   sqrt(trace Sigma), NEES = e^T Sigma^-1 e and its square root (the error in sigmas, the
   Mahalanobis distance), and in summary the RMS error, predicted RMS, mean NEES and the
   fraction of fixes within 1, 2 and 3 sigma, against the chi-square(2) values 39.3 %,
   86.5 %, 98.9 %;
6. writes the placement picture with the robot path and its fixes, the echo and the table to
   the output directory (default ``demo_output/`` in the repository);
7. stops the node (SIGINT, then SIGTERM, then SIGKILL to its process group) whatever happened:
   an error, Ctrl-C (exit code 130), SIGTERM or SIGHUP (128 + the signal's number).

``--quick`` uses coarser grids (2 m targets, 3 m candidates), fewer steps and a coarser
picture, for CI.  Bad options are one line on stderr (exit code 2) before anything starts.
Needs rclpy and the interface package, not ros2cli.
"""

import argparse
import csv
import heapq
import math
import os
from pathlib import Path
import signal
import subprocess
import sys
import tempfile
import threading
import time
from typing import Any, Dict, List, Optional, Sequence

import numpy as np

__all__ = ['main', 'build_parser', 'robot_path', 'robot_tour', 'resample', 'nees', 'summarize',
           'default_workspace_file', 'SIGMA_PROBABILITIES']

#: P(NEES <= k^2) for a 2-D Gaussian error, k = 1, 2, 3: 1 - exp(-k^2 / 2).
SIGMA_PROBABILITIES = tuple(1.0 - math.exp(-0.5 * k * k) for k in (1, 2, 3))

_PACKAGE_DIR = Path(__file__).resolve().parent
_REPO_DIR = _PACKAGE_DIR.parent
_NODE_READY_TIMEOUT_S = 30.0


def default_workspace_file() -> Path:
    """Return the built-in default workspace: the repository's copy, else the installed one."""
    in_repo = _REPO_DIR / 'config' / 'default_workspace.yaml'
    if in_repo.is_file():
        return in_repo
    from ament_index_python.packages import get_package_share_directory
    return Path(get_package_share_directory('sensor_placement_ros')) / 'config' \
        / 'default_workspace.yaml'


def _default_output() -> Path:
    if (_REPO_DIR / 'setup.py').is_file() and (_REPO_DIR / 'package.xml').is_file():
        return _REPO_DIR / 'demo_output'
    return Path.cwd() / 'demo_output'


#: Largest accepted --time-limit [s] (one day).
MAX_TIME_LIMIT_S = 86400.0
#: Most robot path steps accepted: each is two service calls (a few ms) and a table row.
MAX_STEPS = 100_000
#: Largest DDS domain id accepted: 0..101 are the ids whose ports never clash on Linux.
MAX_DOMAIN_ID = 101


def _integer(text: str, low: int, high: Optional[int] = None) -> int:
    try:
        value = int(text, 10)
    except ValueError:
        raise argparse.ArgumentTypeError(f'{text!r} is not an integer') from None
    if value < low or (high is not None and value > high):
        bounds = f'at least {low}' if high is None else f'an integer from {low} to {high}'
        raise argparse.ArgumentTypeError(f'{text!r}: must be {bounds}')
    return value


def _steps(text: str) -> int:
    return _integer(text, 2, MAX_STEPS)


def _seed(text: str) -> int:
    return _integer(text, 0)


def _domain_id(text: str) -> int:
    return _integer(text, 0, MAX_DOMAIN_ID)


def _time_limit(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'{text!r} is not a number of seconds') from None
    if not (math.isfinite(value) and 0.0 < value <= MAX_TIME_LIMIT_S):
        raise argparse.ArgumentTypeError(f'{text!r}: must be > 0 and at most '
                                         f'{MAX_TIME_LIMIT_S:g} s')
    return value


def build_parser() -> argparse.ArgumentParser:
    """Return the demo's argument parser (usage errors: one line on stderr, exit code 2)."""
    from .usage import OneLineParser
    from .core.placement import ALGORITHMS
    parser = OneLineParser(
        prog='python -m sensor_placement_ros.demo',
        description='Plan a camera network with placement_node, deploy it and localize a '
        'simulated robot through its services.')
    parser.add_argument('--steps', type=_steps, default=None, metavar='N',
                        help=f'robot path steps, 2-{MAX_STEPS} (default: 40, or 8 with '
                        f'--quick)')
    parser.add_argument('--workspace', type=Path, default=None, metavar='FILE',
                        help='instance file (default: the built-in office floor)')
    parser.add_argument('--output', type=Path, default=None, metavar='DIR',
                        help='where to write the picture, echo and table (default: '
                        'demo_output/ in the repository)')
    parser.add_argument('--quick', action='store_true',
                        help='coarser grids, fewer steps, coarser picture (for CI)')
    parser.add_argument('--algorithm', default='auto', choices=ALGORITHMS,
                        help='placement algorithm sent to the node (default: auto)')
    parser.add_argument('--time-limit', type=_time_limit, default=60.0, metavar='S',
                        help='solver time limit sent to the node, 0 < S <= 86400 [s] '
                        '(default: 60)')
    parser.add_argument('--seed', type=_seed, default=0, metavar='N',
                        help='bearing-noise seed, >= 0 (default: 0)')
    parser.add_argument('--domain-id', type=_domain_id, default=None, metavar='N',
                        help=f'ROS_DOMAIN_ID of the demo graph, 0-{MAX_DOMAIN_ID} (default: '
                        f'$ROS_DOMAIN_ID when set, else 1 + pid %% 100)')
    return parser


def _environment_domain() -> Optional[int]:
    """Return $ROS_DOMAIN_ID (None when unset or empty); raise ValueError if it is invalid."""
    text = os.environ.get('ROS_DOMAIN_ID', '').strip()
    if not text:
        return None
    try:
        return _domain_id(text)
    except argparse.ArgumentTypeError as error:
        raise ValueError(f'environment variable ROS_DOMAIN_ID: {error}') from None


# ----------------------------------------------------------------------------- robot path

#: The robot path's grid has at most this many nodes (coarser spacing for large floors).
MAX_PATH_NODES = 40_000
# Half of the 8 grid-neighbour offsets (row, column); each edge is linked both ways.
_OFFSETS = np.array([[0, 1], [1, 0], [1, 1], [1, -1]])


def _inner_free_space(workspace, clearance_m: float):
    """Return the free space shrunk so that every point of it is >= clearance_m from a wall."""
    import shapely
    # A negative buffer rounds reflex corners with chords, which lie inside the circle.  GEOS
    # gives an arc the nearest whole number of segments of pi / 32 (16 per quarter circle), so
    # a segment spans up to 1.5 x pi / 32 (none below 0.5 x: one chord across): buffering by
    # 1 / cos(1.5 x pi / 64) more keeps even those chords at clearance_m.
    inner = workspace.free_space.buffer(-clearance_m / math.cos(1.5 * math.pi / 64.0),
                                        quad_segs=16)
    shapely.prepare(inner)
    return inner


def _lattice_graph(inner, spacing_m: float) -> tuple:
    """
    Return the nodes and edges of the square grid of ``spacing_m`` inside ``inner``.

    Nodes (N, 2) [m] are the lattice points covered by ``inner``; edges link each node to its
    8 grid neighbours where the whole segment lies in ``inner``: (E,) heads, (E,) tails and
    (E,) lengths [m], each edge once.
    """
    import shapely
    min_x, min_y, max_x, max_y = inner.bounds
    cols = int(math.floor((max_x - min_x) / spacing_m)) + 1
    rows = int(math.floor((max_y - min_y) / spacing_m)) + 1
    first = np.array([0.5 * (min_x + max_x - (cols - 1) * spacing_m),
                      0.5 * (min_y + max_y - (rows - 1) * spacing_m)])
    row, col = np.divmod(np.arange(rows * cols), cols)
    xy = first + spacing_m * np.column_stack([col, row])
    keep = shapely.contains_xy(inner, xy[:, 0], xy[:, 1])
    index = np.full(rows * cols, -1, dtype=np.int64)
    index[keep] = np.arange(int(keep.sum()))
    index = index.reshape(rows, cols)
    heads, tails, lengths = [], [], []
    for d_row, d_col in _OFFSETS.tolist():
        source = index[:rows - d_row, max(0, -d_col):cols - max(0, d_col)]
        target = index[d_row:, max(0, d_col):cols - max(0, -d_col)]
        both = (source >= 0) & (target >= 0)
        heads.append(source[both])
        tails.append(target[both])
        lengths.append(np.full(int(both.sum()), spacing_m * math.hypot(d_row, d_col)))
    heads, tails, lengths = map(np.concatenate, (heads, tails, lengths))
    nodes = xy[keep]
    segments = shapely.linestrings(np.stack([nodes[heads], nodes[tails]], axis=1))
    inside = shapely.covers(inner, segments)
    return nodes, heads[inside], tails[inside], lengths[inside]


def _neighbour_lists(count: int, heads: np.ndarray, tails: np.ndarray,
                     lengths: np.ndarray) -> List[list]:
    """Return per node the list of (neighbour, length) pairs of an undirected edge list."""
    a = np.concatenate([heads, tails])
    b = np.concatenate([tails, heads])
    length = np.concatenate([lengths, lengths])
    order = np.argsort(a, kind='stable')
    bounds = np.searchsorted(a[order], np.arange(count + 1))
    pairs = list(zip(b[order].tolist(), length[order].tolist()))
    return [pairs[bounds[k]:bounds[k + 1]] for k in range(count)]


def _dijkstra(neighbours: List[list], source: int) -> tuple:
    """Return (distance, previous) arrays of the shortest paths from ``source``."""
    count = len(neighbours)
    distance = [math.inf] * count
    previous = [-1] * count
    distance[source] = 0.0
    queue = [(0.0, source)]
    while queue:
        d, node = heapq.heappop(queue)
        if d > distance[node]:
            continue
        for neighbour, length in neighbours[node]:
            candidate = d + length
            if candidate < distance[neighbour]:
                distance[neighbour] = candidate
                previous[neighbour] = node
                heapq.heappush(queue, (candidate, neighbour))
    return np.array(distance), np.array(previous, dtype=np.int64)


def _route(previous: np.ndarray, target: int) -> List[int]:
    route = [target]
    while previous[route[-1]] >= 0:
        route.append(int(previous[route[-1]]))
    return route[::-1]


def _default_clearance(instance) -> float:
    min_x, min_y, max_x, max_y = instance.workspace.bounds
    return min(0.4, 0.03 * max(max_x - min_x, max_y - min_y))


def robot_tour(instance, clearance_m: Optional[float] = None, waypoints: int = 9) -> np.ndarray:
    """
    Return the vertices (N, 2) [m] of a collision-free tour of the workspace.

    A square grid over the free space shrunk by ``clearance_m`` (default: 0.4 m, or 3 % of the
    workspace's size for small ones) links each node to its 8 grid neighbours where the whole
    segment stays in the shrunk free space, so every point of the tour, not only its grid
    nodes, is at least ``clearance_m`` from every wall.  The spacing is the finest of the
    target spacing, 1 m and half the clearance, coarsened to at most MAX_PATH_NODES nodes.
    ``waypoints`` spread-out nodes of the largest connected part (farthest-point sampling) are
    visited in nearest-neighbour order along shortest paths.

    """
    from .core.errors import InvalidRequestError
    from .plotting import connected_components
    if clearance_m is None:
        clearance_m = _default_clearance(instance)
    if not (math.isfinite(clearance_m) and clearance_m >= 0.0):
        raise InvalidRequestError(f'clearance_m must be a finite number >= 0, got '
                                  f'{clearance_m!r}')
    inner = _inner_free_space(instance.workspace, clearance_m)
    if inner.is_empty:
        raise InvalidRequestError(f'the workspace is too small for a robot path '
                                  f'{clearance_m:g} m from every wall')
    spacing = instance.target_spacing_m or math.sqrt(instance.workspace.area_m2
                                                     / max(1, instance.num_targets))
    spacing = min(spacing, 1.0, 0.5 * clearance_m) if clearance_m > 0.0 \
        else min(spacing, 1.0)
    min_x, min_y, max_x, max_y = inner.bounds
    spacing = max(spacing, math.sqrt((max_x - min_x + spacing) * (max_y - min_y + spacing)
                                     / MAX_PATH_NODES))
    points, heads, tails, lengths = _lattice_graph(inner, spacing)
    if len(points) < 2 or len(heads) == 0:
        raise InvalidRequestError(f'the workspace is too small for a robot path '
                                  f'{clearance_m:g} m from every wall')
    part = connected_components(len(points), heads, tails)
    nodes = np.flatnonzero(part == int(np.argmax(np.bincount(part))))
    neighbours = _neighbour_lists(len(points), heads, tails, lengths)
    first = int(nodes[np.argmin(points[nodes, 0] + points[nodes, 1])])
    chosen = [first]
    trees = {first: _dijkstra(neighbours, first)}
    nearest = trees[first][0][nodes]
    while len(chosen) < min(waypoints, len(nodes)):
        following = int(nodes[int(np.argmax(nearest))])
        chosen.append(following)
        trees[following] = _dijkstra(neighbours, following)
        nearest = np.minimum(nearest, trees[following][0][nodes])
    order = [chosen[0]]
    remaining = set(chosen[1:])
    while remaining:
        here = trees[order[-1]][0]
        following = min(remaining, key=lambda node: here[node])
        order.append(following)
        remaining.remove(following)
    route = [order[0]]
    for a, b in zip(order[:-1], order[1:]):
        route.extend(_route(trees[a][1], b)[1:])
    return points[route]


def resample(vertices: np.ndarray, steps: int) -> np.ndarray:
    """Return ``steps`` positions at equal arc length along the polyline ``vertices`` (N, 2)."""
    vertices = np.asarray(vertices, dtype=float).reshape(-1, 2)
    lengths = np.hypot(*np.diff(vertices, axis=0).T)
    along = np.concatenate([[0.0], np.cumsum(lengths)])
    samples = np.linspace(0.0, along[-1], max(2, int(steps)))
    return np.column_stack([np.interp(samples, along, vertices[:, 0]),
                            np.interp(samples, along, vertices[:, 1])])


def robot_path(instance, steps: int, clearance_m: Optional[float] = None,
               waypoints: int = 9) -> np.ndarray:
    """
    Return ``steps`` positions [m] at equal arc length along :func:`robot_tour`.

    Every position is at least ``clearance_m`` from every wall (see :func:`robot_tour`).

    """
    return resample(robot_tour(instance, clearance_m, waypoints), steps)


# ----------------------------------------------------------------------------- statistics

def nees(error: np.ndarray, covariance: np.ndarray) -> float:
    """Return the normalised estimation error squared e^T Sigma^-1 e of a 2-D fix."""
    return float(error @ np.linalg.solve(covariance, error))


def summarize(errors: np.ndarray, covariances: np.ndarray) -> Dict[str, float]:
    """
    Summarise fixes: RMS error [m], predicted RMS sqrt(mean trace Sigma) [m], NEES statistics.

    ``mean_rms_radius_m`` is the mean of sqrt(trace Sigma) (the covariance's RMS radius, not a
    1-sigma of any direction); ``mean_mahalanobis`` the mean of sqrt(NEES), the error in
    sigmas (sqrt(pi / 2) = 1.25 for an honest 2-D covariance).

    ``errors`` (N, 2) [m] estimate minus truth; ``covariances`` (N, 2, 2) [m^2] as reported.
    ``within_k_sigma`` is the fraction with NEES <= k^2 (expected: SIGMA_PROBABILITIES).

    """
    errors = np.asarray(errors, dtype=float).reshape(-1, 2)
    covariances = np.asarray(covariances, dtype=float).reshape(-1, 2, 2)
    if len(errors) == 0:
        return {'count': 0}
    values = np.array([nees(e, c) for e, c in zip(errors, covariances)])
    summary = {
        'count': len(errors),
        'rms_error_m': float(np.sqrt(np.mean(np.sum(errors ** 2, axis=1)))),
        'max_error_m': float(np.max(np.hypot(errors[:, 0], errors[:, 1]))),
        'predicted_rms_m': float(np.sqrt(np.mean(np.trace(covariances, axis1=1, axis2=2)))),
        'mean_rms_radius_m': float(np.mean(np.sqrt(np.trace(covariances, axis1=1,
                                                            axis2=2)))),
        'mean_mahalanobis': float(np.mean(np.sqrt(values))),
        'mean_nees': float(np.mean(values)),
    }
    for k in (1, 2, 3):
        summary[f'within_{k}_sigma'] = float(np.mean(values <= k * k))
    return summary


# ----------------------------------------------------------------------------- ROS plumbing

#: Longest single wait of the demo's executor [s]: how soon a Ctrl-C or the node's exit is seen
#: (a signal is handled only once the middleware's wait returns).
_WAIT_SLICE_S = 0.2


class _Graph:
    """
    The demo's side of the ROS graph: one node in a private context, three clients.

    Every wait is cut into slices of _WAIT_SLICE_S: between two, a Ctrl-C is raised and the
    node process (``node_process``, when given) is checked, so that neither waits for the
    answer's timeout.
    """

    def __init__(self, node_process: Optional[subprocess.Popen] = None) -> None:
        import rclpy
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
        from sensor_placement_interfaces.msg import SensorArray
        from sensor_placement_interfaces.srv import ComputePlacement, GetAssignment, Localize
        self._rclpy = rclpy
        self.node_process = node_process
        self.context = Context()
        rclpy.init(args=[], context=self.context)
        self.node = rclpy.create_node('placement_demo', context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.compute = self.node.create_client(ComputePlacement, 'compute_placement')
        self.assign = self.node.create_client(GetAssignment, 'get_assignment')
        self.localize = self.node.create_client(Localize, 'localize')
        self.networks: List[Any] = []
        latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self.node.create_subscription(SensorArray, 'deployed_sensors', self.networks.append,
                                      latched)

    def _check_node(self, waiting_for: str) -> None:
        process = self.node_process
        if process is not None and process.poll() is not None:
            raise RuntimeError(f'placement_node exited with code {process.returncode} '
                               f'{waiting_for}')

    def wait_for_services(self, timeout_s: float) -> None:
        deadline = time.monotonic() + timeout_s
        for client in (self.compute, self.assign, self.localize):
            while not client.wait_for_service(timeout_sec=_WAIT_SLICE_S):
                self._check_node('before its services came up')
                if time.monotonic() > deadline:
                    raise RuntimeError(f'service {client.srv_name} did not come up within '
                                       f'{timeout_s:g} s')

    def call(self, client: Any, request: Any, timeout_s: float) -> Any:
        future = client.call_async(request)
        deadline = time.monotonic() + timeout_s
        try:
            while not future.done():
                self._check_node(f'before {client.srv_name} answered')
                left = deadline - time.monotonic()
                if left <= 0.0:
                    raise RuntimeError(f'{client.srv_name} gave no answer within '
                                       f'{timeout_s:g} s')
                self.executor.spin_until_future_complete(future,
                                                         timeout_sec=min(_WAIT_SLICE_S, left))
        finally:
            if not future.done():
                future.cancel()
        return future.result()

    def wait_for_network(self, num_sensors: int, timeout_s: float) -> Any:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            matching = [m for m in self.networks if len(m.sensors) == num_sensors]
            if matching:
                return matching[-1]
            self._check_node('before it published the network')
            self.executor.spin_once(timeout_sec=0.1)
        raise RuntimeError(f'no network of {num_sensors} sensors on '
                           f'/deployed_sensors within {timeout_s:g} s')

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        self._rclpy.try_shutdown(context=self.context)


def _start_node(work_dir: Path, log_path: Path) -> subprocess.Popen:
    arguments = [sys.executable, '-m', 'sensor_placement_ros.node', '--ros-args',
                 '-p', f'deployment_file:={work_dir / "deployment.json"}']
    log = open(log_path, 'w', encoding='utf-8')
    try:
        return subprocess.Popen(arguments, stdin=subprocess.DEVNULL, stdout=log,
                                stderr=subprocess.STDOUT, env=dict(os.environ),
                                start_new_session=True)
    finally:
        log.close()


def _stop_node(process: Optional[subprocess.Popen]) -> None:
    """
    Stop the node: SIGINT (a clean shutdown), then SIGTERM, then SIGKILL to its group.

    An exception during the waits (a second Ctrl-C) goes straight to the SIGKILL, then on.

    """
    if process is None:
        return
    try:
        for action, wait_s in ((lambda: process.send_signal(signal.SIGINT), 10.0),
                               (process.terminate, 5.0)):
            if process.poll() is not None:
                break
            action()
            try:
                process.wait(timeout=wait_s)
            except subprocess.TimeoutExpired:
                continue
    finally:
        try:
            os.killpg(process.pid, signal.SIGKILL)   # its solver worker, if anything is left
        except (ProcessLookupError, PermissionError):
            pass
        if process.poll() is None:
            process.kill()
        process.wait()


def _isolate(domain_id: Optional[int], work_dir: Path) -> int:
    """Put this process (and the node it starts) in a private, localhost-only ROS graph."""
    for name in ('ROS_LOCALHOST_ONLY', 'ROS_STATIC_PEERS', 'ROS_DISCOVERY_SERVER'):
        os.environ.pop(name, None)
    if domain_id is None:
        domain_id = _environment_domain()
    try:
        domain = 1 + os.getpid() % 100 if domain_id is None else _domain_id(str(domain_id))
    except argparse.ArgumentTypeError as error:
        raise ValueError(f'domain id {error}') from None
    os.environ['ROS_DOMAIN_ID'] = str(domain)
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    os.environ['ROS_HOME'] = str(work_dir)
    os.environ['ROS_LOG_DIR'] = str(work_dir / 'log')
    os.environ['PYTHONUNBUFFERED'] = '1'
    os.environ.setdefault('MPLCONFIGDIR', str(work_dir / 'matplotlib'))
    return domain


# ----------------------------------------------------------------------------- the demo

def _load_workspace(path: Path, quick: bool) -> Dict[str, Any]:
    """Read and validate the instance file; ``quick`` coarsens its generated grids."""
    from .core.errors import InvalidRequestError
    from .core.instance import check_instance_format, instance_from_dict, read_document
    # Read and checked as sensor-placement and placement_operator read instance files (a key
    # given twice, a boolean for a number, ... are refused), not with a plain YAML load.
    data = read_document(path, 'workspace file', '; an instance file holds one mapping')
    if not isinstance(data, dict):
        raise InvalidRequestError(f'{path} is not an instance file')
    try:
        check_instance_format(data)
    except InvalidRequestError as error:
        raise InvalidRequestError(f'{path}: {error}') from None
    if quick and not data.get('targets') and not data.get('candidates'):
        instance = instance_from_dict(data)      # the file's own values, validated first
        data = dict(data, target_spacing=max(2.0, instance.target_spacing_m or 0.0),
                    candidate_spacing=max(3.0, instance.candidate_spacing_m or 0.0))
    return data


def _print_table(rows: List[Dict[str, Any]], out, unit: str = '') -> None:
    """Print one line per step; ``unit`` is U's, 'm^2' or '' (none), as the CLI writes it."""
    u = f'U [{unit.strip()}]' if unit.strip() else 'U'
    header = (f'{"step":>4}  {"true x":>7} {"true y":>7}  {"pair":<15}  {"fix x":>7} '
              f'{"fix y":>7}  {"error [m]":>9}  {"RMS radius [m]":>14}  {"NEES":>6}  '
              f'{"sqrt(NEES)":>10}  {u:>7}')
    print(header, file=out)
    print('-' * len(header), file=out)
    for row in rows:
        start = f'{row["step"]:>4}  {row["true_x"]:7.2f} {row["true_y"]:7.2f}  '
        if row['fix_x'] is None:
            print(f'{start}{row["pair"]:<15}  {row["note"]}', file=out)
            continue
        print(f'{start}{row["pair"]:<15}  {row["fix_x"]:7.3f} {row["fix_y"]:7.3f}  '
              f'{row["error_m"]:9.4f}  {row["rms_radius_m"]:14.4f}  {row["nees"]:6.2f}  '
              f'{row["mahalanobis"]:10.2f}  {row["uncertainty"]:7.3g}', file=out)


def _print_summary(summary: Dict[str, float], steps: int, out) -> None:
    print(f'\nLocalized {summary.get("count", 0)} of {steps} steps.', file=out)
    if not summary.get('count'):
        return
    expected = [100.0 * p for p in SIGMA_PROBABILITIES]
    lines = [
        ('RMS position error', f'{summary["rms_error_m"]:.4f} m'),
        ('predicted RMS, sqrt(mean trace Sigma)', f'{summary["predicted_rms_m"]:.4f} m'),
        ('mean RMS radius, sqrt(trace Sigma)', f'{summary["mean_rms_radius_m"]:.4f} m'),
        ('largest error', f'{summary["max_error_m"]:.4f} m'),
        ('mean NEES (expected 2.0)', f'{summary["mean_nees"]:.2f}'),
        ('mean sqrt(NEES), error in sigmas (expected 1.25)',
         f'{summary["mean_mahalanobis"]:.2f}'),
        ('within 1 sigma (NEES <= 1)', f'{100 * summary["within_1_sigma"]:5.1f} %  '
         f'(expected {expected[0]:.1f} %)'),
        ('within 2 sigma (NEES <= 4)', f'{100 * summary["within_2_sigma"]:5.1f} %  '
         f'(expected {expected[1]:.1f} %)'),
        ('within 3 sigma (NEES <= 9)', f'{100 * summary["within_3_sigma"]:5.1f} %  '
         f'(expected {expected[2]:.1f} %)'),
    ]
    width = max(len(name) for name, _ in lines)
    for name, value in lines:
        print(f'  {name:<{width}}  {value}', file=out)


def _drive(graph: _Graph, network: Any, path: np.ndarray, rng: np.random.Generator,
           timeout_s: float) -> List[Dict[str, Any]]:
    from sensor_placement_interfaces.srv import GetAssignment, Localize
    sensors = {s.id: s for s in network.sensors}
    rows = []
    for step, (x, y) in enumerate(path):
        row: Dict[str, Any] = {'step': step, 'true_x': float(x), 'true_y': float(y),
                               'pair': '-', 'fix_x': None, 'fix_y': None, 'note': ''}
        rows.append(row)
        request = GetAssignment.Request()
        request.header.frame_id = network.header.frame_id
        request.network_id = network.network_id     # refused, not misread, after a redeploy
        request.position.x, request.position.y = float(x), float(y)
        assignment = graph.call(graph.assign, request, timeout_s)
        if not assignment.success:
            row['note'] = f'get_assignment: {assignment.message}'
            continue
        ids = list(assignment.sensor_ids)
        row['pair'] = ' + '.join(ids)
        bearings = []
        for name in ids:
            sensor = sensors[name]
            true_bearing = math.atan2(y - sensor.position.y, x - sensor.position.x)
            noisy = true_bearing + rng.normal(0.0, sensor.bearing_stddev)
            bearings.append(math.atan2(math.sin(noisy), math.cos(noisy)))
        request = Localize.Request()
        request.header.frame_id = network.header.frame_id
        request.network_id = network.network_id
        request.sensor_ids = ids
        request.bearings = bearings
        fix = graph.call(graph.localize, request, timeout_s)
        if not fix.success:
            row['note'] = f'localize: {fix.message}'
            continue
        position = fix.pose.pose.pose.position
        c = fix.pose.pose.covariance
        covariance = np.array([[c[0], c[1]], [c[6], c[7]]])
        error = np.array([position.x - x, position.y - y])
        row.update(fix_x=position.x, fix_y=position.y, error_m=float(np.hypot(*error)),
                   rms_radius_m=float(math.sqrt(np.trace(covariance))),
                   nees=nees(error, covariance), uncertainty=float(fix.uncertainty),
                   error=error, covariance=covariance)
        row['mahalanobis'] = math.sqrt(max(0.0, row['nees']))
    return rows


def _write_outputs(output: Path, echo: str, rows: List[Dict[str, Any]]) -> None:
    (output / 'deployed_sensors.yaml').write_text(echo, encoding='utf-8')
    with open(output / 'localization.csv', 'w', newline='', encoding='utf-8') as stream:
        writer = csv.writer(stream)
        writer.writerow(['step', 'true_x_m', 'true_y_m', 'pair', 'fix_x_m', 'fix_y_m',
                         'error_m', 'rms_radius_m', 'nees', 'mahalanobis', 'uncertainty',
                         'note'])
        for row in rows:
            writer.writerow([row['step'], row['true_x'], row['true_y'], row['pair'],
                             row['fix_x'], row['fix_y'], row.get('error_m'),
                             row.get('rms_radius_m'), row.get('nees'),
                             row.get('mahalanobis'), row.get('uncertainty'),
                             row['note']])


def _output_directory(output: Path) -> Path:
    """Create the output directory; raise ValueError naming it if it cannot be one."""
    if output.exists() and not output.is_dir():
        # mkdir said '[Errno 17] File exists' of a file (or /dev/null) given as --output.
        raise ValueError(f'--output {output} is not a directory')
    try:
        output.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise ValueError(f'cannot create the --output directory {output}: '
                         f'{error.strerror or error}') from None
    return output


def _evaluation_instance(deployment_file: Path, network: Any):
    """
    Return the model the node's network answers with, for the picture; None: the instance's.

    A constant_factor network is planned and served in the open plane (walls do not occlude,
    U* scaled by its guarantee): the picture of it in the walled instance showed the targets
    the node covers as uncovered.  Read from the node's deployment file, which must hold the
    network received on /deployed_sensors.
    """
    from .core.deployment import load_deployment
    deployment = load_deployment(deployment_file, fallback=False)
    if deployment is None or deployment.network_id != network.network_id:
        raise RuntimeError(f'{deployment_file} does not hold the deployed network '
                           f'{network.network_id}')
    return deployment.instance if deployment.open_plane else None


def run(args: argparse.Namespace, out=None) -> int:
    """Run the demo with parsed arguments, printing to ``out`` (stdout); return the exit code."""
    out = sys.stdout if out is None else out
    from .cli import uncertainty_unit_text
    from .conversions import instance_dict_to_request, message_to_yaml
    from .core.instance import instance_from_dict
    from .conversions import result_name
    from .plotting import plot_placement
    from .shutdown import is_shutdown_error
    from sensor_placement_interfaces.srv import ComputePlacement
    steps = args.steps if args.steps is not None else (8 if args.quick else 40)
    if not 2 <= steps <= MAX_STEPS:
        raise ValueError(f'--steps must be from 2 to {MAX_STEPS}')
    if not (math.isfinite(args.time_limit) and 0.0 < args.time_limit <= MAX_TIME_LIMIT_S):
        raise ValueError(f'--time-limit must be > 0 and at most {MAX_TIME_LIMIT_S:g} s')
    workspace_file = args.workspace or default_workspace_file()
    output = _output_directory(args.output or _default_output())
    data = _load_workspace(workspace_file, args.quick)
    instance = instance_from_dict(data)
    unit = uncertainty_unit_text(instance)      # of U: 'm^2', or '' (dimensionless range)
    with tempfile.TemporaryDirectory(prefix='sensor_placement_demo_') as work:
        work_dir = Path(work)
        domain = _isolate(args.domain_id, work_dir)
        node_log = output / 'placement_node.log'
        print(f'== Starting placement_node (ROS_DOMAIN_ID={domain}, localhost only; log: '
              f'{node_log})', file=out, flush=True)
        process = graph = None
        try:
            process = _start_node(work_dir, node_log)
            print(f'   node pid {process.pid}', file=out, flush=True)
            graph = _Graph(process)
            graph.wait_for_services(_NODE_READY_TIMEOUT_S)
            print(f'\n== /compute_placement: {workspace_file.name}'
                  f'{" (quick: coarser grids)" if args.quick else ""}, {instance.num_targets} '
                  f'targets, {instance.num_candidates} candidates, algorithm {args.algorithm}, '
                  f'deploy: true', file=out, flush=True)
            request = instance_dict_to_request(data, algorithm=args.algorithm,
                                               time_limit_s=args.time_limit, deploy=True)
            started = time.monotonic()
            response = graph.call(graph.compute, request, 3.0 * args.time_limit + 60.0)
            print(f'   {result_name(ComputePlacement, response.result)} after '
                  f'{time.monotonic() - started:.1f} s: {response.message}', file=out)
            if not response.success:
                print(f'demo: compute_placement failed: {response.message}', file=sys.stderr)
                return 1
            print(f'   {len(response.placement.sensors)} cameras, lower bound '
                  f'{response.lower_bound}, worst-case U on the targets '
                  f'{response.max_uncertainty:.4g}{" " + unit if unit else ""}, solve time '
                  f'{response.solve_time:.2f} s', file=out)
            network = graph.wait_for_network(len(response.placement.sensors), 10.0)
            echo = message_to_yaml(network) + '---\n'
            print('\n== The deployed network, as `ros2 topic echo --full-length '
                  '/deployed_sensors` shows it:', file=out)
            out.write(echo)
            tour = robot_tour(instance)      # computed once: the steps and the drawn line
            path = resample(tour, steps)
            print(f'\n== Driving a simulated robot along {len(path)} steps: /get_assignment, '
                  f'noisy bearings (sigma = the bearing_stddev of each camera), /localize',
                  file=out, flush=True)
            rows = _drive(graph, network, path, np.random.default_rng(args.seed), 30.0)
            evaluation = _evaluation_instance(work_dir / 'deployment.json', network)
        except Exception as error:
            if graph is not None and is_shutdown_error(error, graph.context):
                raise KeyboardInterrupt from error   # Ctrl-C whose interrupt rclpy lost
            raise
        finally:
            try:
                if graph is not None:
                    graph.close()
            finally:
                _stop_node(process)
        print(f'   placement_node stopped (exit code {process.returncode})', file=out)
    print('', file=out)
    _print_table(rows, out, unit)
    located = [row for row in rows if row['fix_x'] is not None]
    summary = summarize(np.array([row['error'] for row in located]).reshape(-1, 2),
                        np.array([row['covariance'] for row in located]).reshape(-1, 2, 2))
    _print_summary(summary, len(rows), out)
    _write_outputs(output, echo, rows)
    picture = output / 'demo_placement.png'
    sensors = np.array([[s.position.x, s.position.y] for s in network.sensors])
    fixes = np.array([[row['fix_x'], row['fix_y']] for row in located]).reshape(-1, 2)
    headings = np.array([s.heading for s in network.sensors]) if instance.directional else None
    plot_placement(instance, sensors, picture, robot_path=tour, fixes=fixes,
                   sensor_ids=[s.id for s in network.sensors], headings_rad=headings,
                   resolution=90 if args.quick else 220, evaluation_instance=evaluation)
    print(f'\n== Wrote {picture}, {output / "deployed_sensors.yaml"} and '
          f'{output / "localization.csv"}', file=out)
    return 0 if located else 1


class _Terminated(KeyboardInterrupt):
    """SIGTERM or SIGHUP, raised in the main thread so that the node is stopped as on Ctrl-C."""

    def __init__(self, signum: int) -> None:
        super().__init__(signum)
        self.signum = signum


def _raise_terminated(signum: int, frame: Any) -> None:
    raise _Terminated(signum)


#: Signals that end the demo like Ctrl-C (their default action would leave the node, which
#: runs in a session of its own, running).
_TERMINATING_SIGNALS = (signal.SIGTERM, signal.SIGHUP)


def main(argv: Optional[Sequence[str]] = None) -> int:
    """
    Run the demo; return the exit code (0 when the network was deployed and used).

    Ctrl-C is 130; SIGTERM and SIGHUP stop the node too and are 128 + the signal's number.

    """
    parser = build_parser()
    args = parser.parse_args(argv)
    from .core.errors import SensorPlacementError
    if args.domain_id is None:
        try:
            args.domain_id = _environment_domain()
        except ValueError as error:
            parser.error(str(error))
    previous = {}
    if threading.current_thread() is threading.main_thread():
        previous = {signum: signal.signal(signum, _raise_terminated)
                    for signum in _TERMINATING_SIGNALS}
    try:
        return run(args)
    except KeyboardInterrupt as interrupt:
        signum = interrupt.signum if isinstance(interrupt, _Terminated) else signal.SIGINT
        what = 'interrupted' if signum == signal.SIGINT else \
            f'terminated by {signal.Signals(signum).name}'
        print(f'demo: {what}; the node was stopped', file=sys.stderr)
        return 128 + signum
    except (SensorPlacementError, RuntimeError, ValueError, OSError) as error:
        print(f'demo: error: {error}', file=sys.stderr)
        return 1
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)


if __name__ == '__main__':
    sys.exit(main())
