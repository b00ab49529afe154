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
``sensor-placement``: plan and check camera placements from instance files, without ROS.

Usage::

    sensor-placement solve INSTANCE [--algorithm auto|exact|greedy|constant_factor]
                           [--solver NAME] [--time-limit S] [--threads N] [--json]
                           [--output PLACEMENT.json] [--plot OUT.png] [--quiet]
    sensor-placement evaluate INSTANCE PLACEMENT [--json] [--plot OUT.png] [--quiet]
    sensor-placement deploy INSTANCE PLACEMENT --output DEPLOYMENT.json [--frame-id FRAME]
                            [--bearing-stddev RAD] [--allow-uncovered] [--json] [--quiet]

``INSTANCE`` is a JSON/YAML instance file (format: :mod:`sensor_placement_ros.core.instance`).
``solve`` runs :func:`sensor_placement_ros.core.placement.solve` and prints a summary (or, with
``--json``, one JSON object on stdout); ``--output`` writes the placement as JSON, which
``evaluate`` reads back.  ``PLACEMENT`` may also be a JSON/YAML list of ``[x, y]`` positions
[m], a list of ``{x, y}`` / ``{id, x, y}`` mappings, or a mapping with such a ``sensors`` list
(a ``SensorArray`` printed by the operator's ``echo`` works too).

``deploy`` turns a surveyed network (cameras already mounted, their positions measured, each
with its own id such as ``door_left``) into the deployment file that ``placement_node`` loads
at start-up with its ``deployment_file`` parameter, so robots can localize against it without
a ``compute_placement``.  It checks the placement as ``evaluate`` does and refuses one that
leaves targets uncovered (exit 5) unless ``--allow-uncovered``, and a ``constant_factor``
placement (planned in the open plane, exit 2).  Ids from the file are kept (``cam_NN`` where a
row has none); ``--bearing-stddev`` is the 1-sigma bearing noise of every camera [rad]
(default: the one value the file's cameras carry, as a SensorArray echo does, else 0.01).

An output path (``--output``, ``--plot``) that names an input file, or both options one
file, is refused before anything is written (exit 2).

Progress messages go to stderr unless ``--quiet``.  Output into a pipe whose reader is gone
(``| head -1``), or into a closed descriptor, is dropped and the exit code stays the
command's.  Every failure prints one line on stderr and exits non-zero:

====  ===================================================================================
code  meaning
====  ===================================================================================
0     success (``evaluate``: every target has a valid pair)
1     internal error (a solver failed, or a bug), or stdout cannot be written (a full disk)
2     invalid input: bad arguments, unreadable or malformed file, bad polygon, bad value
3     infeasible: some targets cannot be covered by any pair of candidates
4     too large: the instance exceeds a size limit, or an input file does (16 MiB, 4
      million values: see :data:`sensor_placement_ros.core.instance.MAX_FILE_BYTES`)
5     ``evaluate``: the placement leaves targets uncovered; ``deploy``: refused for that
130   interrupted (Ctrl-C)
====  ===================================================================================
"""

if __name__ == '__main__':
    # python -m sensor_placement_ros.cli: as the installed command, through entry_points,
    # which takes Ctrl-C over while this module imports numpy, shapely and the core.
    import sys
    from sensor_placement_ros import entry_points
    sys.exit(entry_points.cli())

import argparse
import contextlib
import json
import math
import os
from pathlib import Path
import signal
import sys
import time
from typing import Any, Callable, Dict, Iterator, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from .core.coverage import check_placement, PlacementCheck, verification_grid
from .core.deployment import Deployment, FORMAT_NAME as DEPLOYMENT_FORMAT
from .core.deployment import MAX_SENSORS as MAX_PLACEMENT_SENSORS
from .core.errors import (DeploymentFileError, InvalidRequestError, NotCoveredError,
                          SensorPlacementError, TooLargeError)
from .core.files import write_atomically, write_to_stream
from .core.instance import Instance, load_instance, read_document
from .core.naming import frame_id_problem, sensor_id
from .core.placement import ALGORITHMS, PlacementResult, solve
from .core.values import real_number, shown
from .usage import EXIT_USAGE, OneLineParser, say as _say

__all__ = ['main', 'build_parser', 'result_to_dict', 'check_to_dict', 'read_placement',
           'uncertainty_unit_text', 'exit_code', 'EXIT_OK', 'EXIT_INTERNAL',
           'EXIT_INVALID', 'EXIT_INFEASIBLE', 'EXIT_TOO_LARGE', 'EXIT_NOT_COVERED',
           'EXIT_INTERRUPTED']

PROGRAM = 'sensor-placement'

EXIT_OK = 0
EXIT_INTERNAL = 1
EXIT_INVALID = EXIT_USAGE   # (2)
EXIT_INFEASIBLE = 3
EXIT_TOO_LARGE = 4
EXIT_NOT_COVERED = 5
EXIT_INTERRUPTED = 130

_EXIT_BY_CODE = {'invalid_request': EXIT_INVALID, 'infeasible': EXIT_INFEASIBLE,
                 'too_large': EXIT_TOO_LARGE, 'not_covered': EXIT_NOT_COVERED}


def exit_code(error: SensorPlacementError) -> int:
    """Return the process exit code for a core error (see the module table)."""
    return _EXIT_BY_CODE.get(getattr(error, 'code', ''), EXIT_INTERNAL)


#: What each exit code means, as ``--help`` lists them (the module table in full).
_EXIT_MEANINGS = {
    EXIT_OK: 'success',
    EXIT_INTERNAL: 'internal error (a solver failed, or a bug), or stdout cannot be written',
    EXIT_INVALID: 'invalid input: bad arguments, unreadable or malformed file, bad value',
    EXIT_INFEASIBLE: 'infeasible: some targets cannot be covered by any pair of candidates',
    EXIT_TOO_LARGE: 'too large: the instance or an input file exceeds a size limit',
    EXIT_NOT_COVERED: 'the placement leaves targets without a valid pair',
    EXIT_INTERRUPTED: 'interrupted (Ctrl-C)',
}

#: The exit codes of each command, with the meanings that differ from _EXIT_MEANINGS.
_COMMAND_EXITS = {
    None: (tuple(_EXIT_MEANINGS), {
        EXIT_OK: 'success (evaluate: every target has a valid pair)',
        EXIT_NOT_COVERED: 'evaluate: the placement leaves targets uncovered; deploy: '
                          'refused for that'}),
    'solve': ((EXIT_OK, EXIT_INTERNAL, EXIT_INVALID, EXIT_INFEASIBLE, EXIT_TOO_LARGE,
               EXIT_INTERRUPTED), {}),
    'evaluate': ((EXIT_OK, EXIT_INTERNAL, EXIT_INVALID, EXIT_TOO_LARGE, EXIT_NOT_COVERED,
                  EXIT_INTERRUPTED), {EXIT_OK: 'success: every target has a valid pair'}),
    'deploy': ((EXIT_OK, EXIT_INTERNAL, EXIT_INVALID, EXIT_TOO_LARGE, EXIT_NOT_COVERED,
                EXIT_INTERRUPTED),
               {EXIT_OK: 'success: the deployment file is written',
                EXIT_NOT_COVERED: 'refused: targets without a valid pair (see '
                                  '--allow-uncovered)'}),
}


def _exit_epilog(command: Optional[str]) -> str:
    """Return the ``--help`` epilog of ``command`` (None: the program): its exit codes."""
    codes, meanings = _COMMAND_EXITS[command]
    lines = ['exit codes (every failure is one line on stderr):']
    lines += [f'  {code:<4} {meanings.get(code, _EXIT_MEANINGS[code])}' for code in codes]
    lines.append('Output into a pipe whose reader is gone (| head -1) is dropped; the exit '
                 'code stays the same.')
    return '\n'.join(lines)


class _HelpFormatter(argparse.HelpFormatter):
    """Fill each line of a description or epilog on its own; keep indented lines as they are."""

    def _fill_text(self, text: str, width: int, indent: str) -> str:
        return '\n'.join(indent + line if line.startswith(' ') else
                         super(_HelpFormatter, self)._fill_text(line, width, indent)
                         for line in text.splitlines())


def _positive(text: str, units: str, what: str, unit: str) -> float:
    """Parse a positive, finite number of ``units``; the errors name ``what`` and ``unit``."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'{text!r} is not a number of {units}') from None
    if not (math.isfinite(value) and value > 0.0):
        raise argparse.ArgumentTypeError(f'{text!r}: the {what} must be > 0 {unit} and finite')
    return value


def _seconds(text: str) -> float:
    """Parse a positive, finite number of seconds (argparse type)."""
    return _positive(text, 'seconds', 'time limit', 's')


def _radians(text: str) -> float:
    """Parse a positive, finite bearing standard deviation in radians (argparse type)."""
    return _positive(text, 'radians', 'bearing standard deviation', 'rad')


def _frame_id(text: str) -> str:
    """Parse a tf2 frame id: no leading '/', no white space (argparse type)."""
    problem = frame_id_problem(text)
    if problem:
        raise argparse.ArgumentTypeError(f'frame id {problem}')
    return text


def _threads(text: str) -> int:
    """Parse a thread count in [1, MAX_THREADS] (argparse type)."""
    from sensor_placement_ros.core.placement.exact import MAX_THREADS
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'{text!r} is not a whole number of threads') from None
    if not 1 <= value <= MAX_THREADS:
        raise argparse.ArgumentTypeError(f'{text!r}: threads must be in [1, {MAX_THREADS}]')
    return value


def _output_path(text: str) -> str:
    """Parse an output file path: not empty (argparse type)."""
    if not text:
        raise argparse.ArgumentTypeError('the path is empty')
    return text


def build_parser() -> argparse.ArgumentParser:
    """Return the argument parser of ``sensor-placement``."""
    parser = OneLineParser(prog=PROGRAM, description='Plan and check camera placements for '
                           'triangulation-based localization (no ROS needed).',
                           epilog=_exit_epilog(None), formatter_class=_HelpFormatter)
    commands = parser.add_subparsers(dest='command', metavar='COMMAND',
                                     parser_class=OneLineParser)
    commands.required = True
    solve_parser = commands.add_parser(
        'solve', help='compute a placement for an instance file',
        description='Compute a placement for an instance file and print a summary.',
        epilog=_exit_epilog('solve'), formatter_class=_HelpFormatter)
    solve_parser.add_argument('instance', metavar='INSTANCE',
                              help='instance file (JSON or YAML)')
    solve_parser.add_argument('--algorithm', choices=ALGORITHMS, default='auto',
                              help='placement algorithm (default: auto = exact ILP within '
                              'the time limit, warm-started by the fast greedy mode)')
    solve_parser.add_argument('--solver', default='auto',
                              help='ILP back-end for exact/auto: auto, bc (the '
                              'branch-and-cut auto picks), highs, cbc, cpsat, as installed '
                              '(default: auto)')
    solve_parser.add_argument('--time-limit', type=_seconds, default=60.0, metavar='S',
                              help='time limit for the whole solve [s] (default: 60)')
    solve_parser.add_argument('--threads', type=_threads, default=None, metavar='N',
                              help='threads of the exact tree search of the bc solver '
                              '(what auto picks; not for greedy, constant_factor or the MIP '
                              'back-ends; default: the cores this process may use, at most '
                              '2, from 150 candidates up)')
    solve_parser.add_argument('--output', type=_output_path, metavar='PLACEMENT.json',
                              help='write the placement (JSON, readable by evaluate)')
    _add_common(solve_parser)
    evaluate_parser = _placement_command(
        commands, 'evaluate', 'check a given placement against an instance',
        'Check a placement: list the targets without a valid pair, report the worst-case '
        'uncertainty on the targets and on a finer verification grid.',
        'placement file: the JSON of solve --output, or a JSON/YAML list of [x, y] positions '
        '[m]')
    _add_common(evaluate_parser)
    deploy_parser = _placement_command(
        commands, 'deploy', 'write the deployment file of a surveyed network',
        'Check a surveyed placement (cameras mounted, positions measured, their own ids kept) '
        'like evaluate and write it as the deployment file placement_node loads at start-up '
        '(-p deployment_file:=DEPLOYMENT.json).',
        'placement file: a JSON/YAML list of {id, x, y} (or [x, y]) positions [m], or the '
        'JSON of solve --output')
    deploy_parser.add_argument('--output', required=True, type=_output_path,
                               metavar='DEPLOYMENT.json',
                               help='the deployment file to write (atomically, with a .bak '
                               'copy)')
    deploy_parser.add_argument('--frame-id', type=_frame_id, default=None, metavar='FRAME',
                               help='tf2 frame of the positions (default: the header.frame_id '
                               'of a SensorArray file, else map)')
    deploy_parser.add_argument('--bearing-stddev', type=_radians, default=None,
                               metavar='RAD', help='1-sigma bearing noise of every camera '
                               '[rad] (default: the bearing_stddev the file gives its cameras, '
                               'as a SensorArray echo does, else 0.01)')
    deploy_parser.add_argument('--allow-uncovered', action='store_true',
                               help='deploy even when targets have no valid pair (warns)')
    _add_common(deploy_parser, plot=False)
    return parser


def _placement_command(commands: Any, name: str, summary: str, description: str,
                       placement_help: str) -> argparse.ArgumentParser:
    """Add a subcommand that takes INSTANCE and PLACEMENT; return its parser."""
    parser = commands.add_parser(name, help=summary, description=description,
                                 epilog=_exit_epilog(name), formatter_class=_HelpFormatter)
    parser.add_argument('instance', metavar='INSTANCE', help='instance file (JSON or YAML)')
    parser.add_argument('placement', metavar='PLACEMENT', help=placement_help)
    return parser


def _add_common(parser: argparse.ArgumentParser, plot: bool = True) -> None:
    parser.add_argument('--json', action='store_true',
                        help='print one machine-readable JSON object instead of the summary')
    if plot:
        parser.add_argument('--plot', type=_output_path, metavar='OUT.png',
                            help='write a PNG: uncertainty heat map and best-pair regions')
    parser.add_argument('--quiet', action='store_true', help='no progress messages on stderr')


def _finite_or_none(value: float) -> Optional[float]:
    return float(value) if value is not None and math.isfinite(value) else None


def _sensor_rows(sensors: np.ndarray, ids: Optional[Sequence[str]] = None,
                 headings_rad: Optional[np.ndarray] = None) -> List[Dict]:
    ids = [sensor_id(k) for k in range(len(sensors))] if ids is None else list(ids)
    rows = [{'id': name, 'x': float(x), 'y': float(y)} for name, (x, y) in zip(ids, sensors)]
    if headings_rad is not None:
        for row, heading in zip(rows, np.asarray(headings_rad, dtype=float)):
            row['heading'] = None if math.isnan(heading) else float(heading)
    return rows


def check_to_dict(check: PlacementCheck, instance: Instance) -> Dict[str, Any]:
    """
    Return the checker's verdict as JSON-ready values (inf becomes None).

    ``min_angle_achieved`` is None when no target has a valid pair: the checker's 0 there is
    the minimum over no pair at all, not a pair whose rays meet at 0 rad.
    """
    uncovered = check.uncovered_targets
    any_covered = len(uncovered) < instance.num_targets
    return {
        'valid': bool(check.valid),
        'max_uncertainty': _finite_or_none(check.max_uncertainty),
        'verification_max_uncertainty': _finite_or_none(check.verification_max_uncertainty),
        'verification_worst_uncertainty': _finite_or_none(check.verification_worst_uncertainty),
        'verification_points': int(check.verification_points),
        'verification_uncovered': int(check.verification_uncovered),
        'verification_no_pair': int(check.verification_no_pair),
        'verification_above_threshold': int(check.verification_above_threshold),
        'verification_spacing': _finite_or_none(check.verification_spacing_m),
        'verification_planning_spacing': _finite_or_none(
            check.verification_planning_spacing_m),
        'verification_coarsened': bool(check.verification_coarsened),
        'min_angle_achieved': float(check.min_angle_achieved_rad) if any_covered else None,
        'num_uncovered_targets': int(len(uncovered)),
        'uncovered_targets': [{'index': int(k), 'x': float(instance.targets[k, 0]),
                               'y': float(instance.targets[k, 1])} for k in uncovered],
    }


def result_to_dict(instance: Instance, result: PlacementResult) -> Dict[str, Any]:
    """
    Return a solve result as one JSON-ready mapping (the ``--json`` and ``--output`` format).

    Keys: ``status``, ``algorithm``, ``solver``, ``sensors`` ([{id, x, y}], plus ``heading``
    [rad] and the top-level ``field_of_view`` for directional cameras), ``num_sensors``,
    ``lower_bound``, ``gap`` (fraction), ``max_uncertainty`` (U on the targets, model units),
    ``verification_worst_uncertainty`` (the worst U on the verification grid where a pair
    exists, above U* too), ``verification_max_uncertainty`` (the same over the grid points
    covered under U*), ``verification_points``, ``verification_uncovered`` (=
    ``verification_no_pair`` + ``verification_above_threshold``), ``verification_spacing``
    and ``verification_planning_spacing`` [m], ``verification_coarsened``,
    ``min_angle_achieved`` [rad] (None when no target has a valid pair), ``solve_time`` [s]
    and the instance's size and model.
    Non-finite numbers are written as null.

    """
    data: Dict[str, Any] = {
        'instance': instance.name,
        'model': instance.model.name,
        'num_targets': int(instance.num_targets),
        'num_candidates': int(instance.num_candidates),
        'status': result.status,
        'algorithm': result.algorithm,
        'solver': result.solver,
        'formulation': result.formulation,
        'sensors': _sensor_rows(result.sensors, headings_rad=result.headings_rad),
        'num_sensors': int(result.num_sensors),
        'lower_bound': int(result.lower_bound),
        'gap': float(result.gap),
        'solve_time': float(result.solve_time_s),
        'message': result.message,
    }
    if instance.directional:
        data['field_of_view'] = float(instance.field_of_view_rad)
    if result.candidate_indices is not None:
        data['candidate_indices'] = [int(k) for k in result.candidate_indices]
    if 'guaranteed_uncertainty' in result.details:
        # constant_factor: checked against its guarantee alpha * U* (walls do not occlude).
        data['guaranteed_uncertainty'] = float(result.details['guaranteed_uncertainty'])
    if result.check is not None:
        data.update(check_to_dict(result.check, instance))
    else:
        data['max_uncertainty'] = None
    return data


def _angle(entry: Mapping[str, Any], key: str, index: int) -> float:
    """Return ``entry[key]`` [rad], NaN when it is missing or null."""
    if entry.get(key) is None:
        return math.nan
    value = real_number(entry[key], InvalidRequestError,
                        f'sensor {index}: {key} must be a number [rad] or null')
    if math.isinf(value):
        raise InvalidRequestError(f'sensor {index}: {key} must be finite')
    return value


def _position(entry: Any, index: int) -> Tuple[Optional[str], float, float, float, float]:
    """Return (id or None, x, y, heading, field of view; NaN if not given) of one entry."""
    name = None
    heading = field_of_view = math.nan
    if isinstance(entry, Mapping):
        name = entry.get('id')
        if name is not None and not isinstance(name, str):
            # YAML reads 01 as 1, 010 as 8 (octal), yes as True and 1:30 as 90: a
            # renamed camera would answer robots under another id.
            raise InvalidRequestError(
                f'sensor {index}: id must be a string, got {name!r} '
                f'({type(name).__name__}); quote it in YAML (id: "01")')
        heading = _angle(entry, 'heading', index)
        field_of_view = _angle(entry, 'field_of_view', index)
        if field_of_view <= 0.0:
            raise InvalidRequestError(f'sensor {index}: field_of_view must be > 0 rad (2*pi: '
                                      f'omnidirectional), got {field_of_view:g}')
        point = entry.get('position', entry)
        if not isinstance(point, Mapping) or 'x' not in point or 'y' not in point:
            raise InvalidRequestError(f'sensor {index}: expected x and y (or position: {{x, y}})')
        values = (point['x'], point['y'])
    elif isinstance(entry, (list, tuple)) and len(entry) == 2:
        values = entry
    elif isinstance(entry, (list, tuple)) and len(entry) == 3:
        # A third value was dropped unread, whatever it was ("x" too); a heading in it was
        # then reported missing.
        raise InvalidRequestError(f'sensor {index}: expected [x, y], got three values '
                                  f'{shown(entry)}; a heading [rad] is given as '
                                  f'{{x, y, heading}}')
    else:
        raise InvalidRequestError(f'sensor {index}: expected [x, y] or {{x, y}}, got {entry!r}')
    message = f'sensor {index}: coordinates must be numbers'
    x, y = (real_number(v, InvalidRequestError, message) for v in values)
    if not (math.isfinite(x) and math.isfinite(y)):
        raise InvalidRequestError(f'sensor {index}: coordinates must be finite')
    return name, x, y, heading, field_of_view


def read_placement(path: str | Path) -> Tuple[np.ndarray, List[str], Dict[str, Any],
                                              Optional[np.ndarray], np.ndarray]:
    """
    Read a placement file.

    Return (positions (K, 2) [m], ids, the file's other keys, headings, fields of view):
    ``headings`` (K,) [rad] are the entries' ``heading`` values (NaN where an entry has none
    or null), None when no entry has one; ``fields of view`` (K,) [rad] their
    ``field_of_view`` values, NaN where not given.

    Accepts the JSON of ``solve --output``, a list of ``[x, y]``, a list of ``{x, y}`` or
    ``{id, x, y}`` / ``{id, position: {x, y}}``, or a mapping with such a ``sensors`` list,
    such as a SensorArray as ``ros2 topic echo`` prints it (with its ``---`` line: a YAML
    stream of one message).  Missing ids are generated (``cam_00``, ...).  When an entry has
    a ``bearing_stddev`` [rad], the other keys hold ``sensor_bearing_stddevs`` (one per entry,
    None where absent).

    """
    data = read_document(path, 'placement file',
                         ' (messages); keep one (ros2 topic echo --once prints one)')
    path = Path(path)
    extra: Dict[str, Any] = {}
    if isinstance(data, Mapping) and data.get('format') == DEPLOYMENT_FORMAT:
        raise InvalidRequestError(
            f'{path} is a deployment file (placement_node loads it); a placement is the JSON of '
            f'solve --output, a list of positions or a SensorArray echo (placement_operator '
            f'echo --once)')
    if isinstance(data, Mapping):
        if 'sensors' not in data:
            raise InvalidRequestError(f'{path}: a placement mapping needs a sensors list')
        extra = {key: value for key, value in data.items() if key != 'sensors'}
        data = data['sensors']
    if not isinstance(data, list) or not data:
        raise InvalidRequestError(f'{path}: expected a non-empty list of sensor positions')
    if len(data) > MAX_PLACEMENT_SENSORS:
        raise TooLargeError(f'{path}: {len(data)} sensors are more than the '
                            f'{MAX_PLACEMENT_SENSORS} a placement may have')
    rows = [_position(entry, index) for index, entry in enumerate(data)]
    noise = [entry.get('bearing_stddev') if isinstance(entry, Mapping) else None
             for entry in data]
    if any(value is not None for value in noise):
        extra['sensor_bearing_stddevs'] = [
            None if value is None else real_number(
                value, InvalidRequestError, f'sensor {index}: bearing_stddev must be a number')
            for index, value in enumerate(noise)]
    ids = [name if name is not None else sensor_id(k) for k, (name, *_) in enumerate(rows)]
    if len(set(ids)) != len(ids):
        raise InvalidRequestError(f'{path}: sensor ids must be unique')
    positions = np.array([row[1:3] for row in rows], dtype=float)
    headings = np.array([row[3] for row in rows], dtype=float)
    fields = np.array([row[4] for row in rows], dtype=float)
    return (positions, ids, extra, (None if np.all(np.isnan(headings)) else headings),
            fields)


def _open_plane(instance: Instance, sensors: np.ndarray, max_uncertainty: float) -> Instance:
    """
    Return the constant-factor algorithm's evaluation model, as the dispatcher checks it.

    No walls, cameras anywhere in the plane, U* replaced by the guarantee alpha * U*.

    """
    from .core.placement import open_plane_instance
    return open_plane_instance(instance, sensors, max_uncertainty)


def uncertainty_unit_text(instance: Instance) -> str:
    """
    Return the unit of U as text output writes it: 'm^2' for gdop and constrained, else ''.

    '' means dimensionless for range and unknown for a user's model (its U is whatever the
    user's function returns: metres in the README's example); the model says which
    (``UncertaintyModel.unit``), as for the pictures
    (:func:`sensor_placement_ros.plotting.uncertainty_unit`).
    """
    return instance.model.unit or ''


def _format_u(value: Optional[float], instance: Instance, digits: str = '.4g') -> str:
    """Return ``value`` with the unit of U (see :func:`uncertainty_unit_text`)."""
    if value is None or not math.isfinite(value):
        return 'n/a (uncovered points)'
    unit = uncertainty_unit_text(instance)
    return f'{value:{digits}} {unit}' if unit else f'{value:{digits}}'


def _thresholds(instance: Instance) -> str:
    parts = [f'model {instance.model.name}']
    if math.isfinite(instance.max_uncertainty):
        parts.append(f'U* = {_format_u(instance.max_uncertainty, instance, "g")}')
    if instance.min_angle_rad > 0.0:
        parts.append(f'min angle {math.degrees(instance.min_angle_rad):.4g} deg')
    if math.isfinite(instance.max_distance_m):
        parts.append(f'max distance {instance.max_distance_m:g} m')
    return ', '.join(parts)


def _instance_lines(instance: Instance) -> List[str]:
    min_x, min_y, max_x, max_y = instance.workspace.bounds
    name = instance.name or '(unnamed)'
    view = f'cameras see {math.degrees(instance.field_of_view_rad):.4g} deg'
    cameras = ''
    if instance.fixed_headings:
        cameras = f' (each at its fixed heading; {view})'
    elif instance.directional:
        cameras = (f' ({len(instance.candidate_locations)} locations x '
                   f'{instance.num_headings} headings; {view})')
    return [f'Instance     {name}: {max_x - min_x:g} m x {max_y - min_y:g} m, '
            f'{len(instance.workspace.obstacles)} obstacles, {instance.num_targets} targets, '
            f'{instance.num_candidates} candidates{cameras}',
            f'Constraints  {_thresholds(instance)}']


def _check_lines(data: Mapping[str, Any], instance: Instance) -> List[str]:
    worst = data['verification_worst_uncertainty']
    worst = 'n/a (no point has a valid pair)' if worst is None else _format_u(worst, instance)
    spacing = data.get('verification_spacing')
    grid = '' if spacing is None else f'{spacing:.4g} m, '
    # A constant_factor placement is judged against its guarantee alpha * U*, not U*.
    guarantee = data.get('guaranteed_uncertainty')
    threshold = 'U*' if guarantee is None else \
        f'the guaranteed {_format_u(guarantee, instance)} (alpha * U*)'
    lines = [f'Worst-case U  on the {instance.num_targets} targets: '
             f'{_format_u(data["max_uncertainty"], instance)}',
             f'              on the verification grid ({grid}{data["verification_points"]} '
             f'points) where a pair exists: {worst}',
             f'              {data["verification_uncovered"]} grid points uncovered: '
             f'{data["verification_no_pair"]} without a valid pair, '
             f'{data["verification_above_threshold"]} above {threshold}']
    if data.get('verification_coarsened'):
        factor = data['verification_planning_spacing'] / spacing
        lines.append(f'              (the grid is only {factor:.3g}x finer than the planning '
                     f'grid of {data["verification_planning_spacing"]:.4g} m: its point '
                     f'limit or the float resolution of the coordinates capped it)')
    if data['num_uncovered_targets'] == 0:
        lines.append(f'Min angle     {math.degrees(data["min_angle_achieved"]):.4g} deg achieved '
                     f'by the best pairs')
    return lines


def _sensor_table(rows: Sequence[Mapping[str, Any]]) -> List[str]:
    width = max([len(row['id']) for row in rows] + [2])
    if any(row.get('heading') is not None for row in rows):
        lines = [f'  {"id":<{width}}  {"x [m]":>9}  {"y [m]":>9}  {"heading [deg]":>13}']
        lines += [f'  {row["id"]:<{width}}  {row["x"]:9.3f}  {row["y"]:9.3f}  '
                  f'{math.degrees(row["heading"]):13.1f}' for row in rows]
        return lines
    lines = [f'  {"id":<{width}}  {"x [m]":>9}  {"y [m]":>9}']
    lines += [f'  {row["id"]:<{width}}  {row["x"]:9.3f}  {row["y"]:9.3f}' for row in rows]
    return lines


def _uncovered_lines(data: Mapping[str, Any], limit: int = 20) -> List[str]:
    rows = data['uncovered_targets']
    if not rows:
        return []
    lines = [f'Uncovered    {len(rows)} targets have no valid pair:']
    lines += [f'  target {row["index"]:>5}  ({row["x"]:.3f}, {row["y"]:.3f}) m'
              for row in rows[:limit]]
    if len(rows) > limit:
        lines.append(f'  ... and {len(rows) - limit} more (see --json)')
    return lines


def _solve_summary(instance: Instance, data: Mapping[str, Any]) -> str:
    solver = f', solver {data["solver"]}' if data.get('solver') else ''
    formulation = f', formulation {data["formulation"]}' if data.get('formulation') else ''
    gap = f'{100.0 * data["gap"]:.1f} %'
    lines = _instance_lines(instance) + [
        f'Algorithm    {data["algorithm"]}{solver}{formulation}',
        f'Status       {data["status"]}: {data["num_sensors"]} sensors, lower bound '
        f'{data["lower_bound"]}, gap {gap}',
        f'Sensors      {data["num_sensors"]}']
    lines += _sensor_table(data['sensors'])
    lines += _check_lines(data, instance)
    lines += _uncovered_lines(data)
    lines.append(f'Solve time   {data["solve_time"]:.3f} s')
    if data.get('message'):
        lines.append(f'Note         {data["message"]}')
    return '\n'.join(lines)


def _print(text: str) -> None:
    """
    Print the command's output on stdout; it is dropped if nobody reads it (``| head -1``).

    Any other failure to write it (a full disk) is a SensorPlacementError (exit 1).
    """
    try:
        write_to_stream(sys.stdout, text + '\n')
    except OSError as error:
        raise SensorPlacementError(f'cannot write to stdout: {error.strerror or error}') from None


def _flush_stdout() -> None:
    """Flush ``sys.stdout`` before descriptor 1 changes (a full disk shows in :func:`_print`)."""
    try:
        write_to_stream(sys.stdout, '')
    except OSError:
        pass


def _progress(quiet: bool) -> Optional[Callable[[str], None]]:
    if quiet:
        return None
    started = time.monotonic()

    def report(message: str) -> None:
        _say(f'{PROGRAM} [{time.monotonic() - started:7.1f} s] {message}')

    return report


class _Deferred:
    """
    A progress line held back until the solver reports, or until :meth:`flush`.

    A request the solver refuses at once (infeasible targets, an algorithm that does not fit
    the instance) then gets its one error line on stderr and nothing before it.
    """

    def __init__(self, progress: Optional[Callable[[str], None]], line: str) -> None:
        self.progress = progress
        self.line: Optional[str] = line

    def flush(self) -> None:
        """Print the held line, if it is still held."""
        if self.progress is not None and self.line is not None:
            self.progress(self.line)
        self.line = None

    def report(self, message: str) -> None:
        """Print the held line, then ``message``."""
        self.flush()
        if self.progress is not None:
            self.progress(message)


@contextlib.contextmanager
def _native_stdout_to_stderr(quiet: bool) -> Iterator[None]:
    """
    Send what solver libraries write to file descriptor 1 to stderr (/dev/null if quiet).

    HiGHS and CBC print their logs and banners from C code, past ``sys.stdout``; stdout must
    hold only the summary or the JSON.

    """
    _flush_stdout()
    try:
        saved = os.dup(1)
    except OSError:     # no usable file descriptor 1 (embedded use): leave it alone
        yield
        return
    try:
        target = os.dup(2) if not quiet else None
    except OSError:     # no file descriptor 2
        target = None
    if target is None:
        target = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(target, 1)
        yield
    finally:
        _flush_stdout()
        os.dup2(saved, 1)
        os.close(saved)
        os.close(target)


def _write_json(path: str, data: Mapping[str, Any]) -> None:
    """Write ``data`` to ``path`` atomically: a failed write leaves an older file as it was."""
    target = Path(path)
    try:
        write_atomically(target, (json.dumps(data, indent=2) + '\n').encode('utf-8'))
    except OSError as error:
        raise InvalidRequestError(f'cannot write {target}: {error.strerror}') from None


def _plot(path: str, instance: Instance, sensors: np.ndarray, ids: Sequence[str],
          evaluation_instance: Optional[Instance], progress,
          headings_rad: Optional[np.ndarray] = None) -> None:
    from .plotting import plot_overview
    if progress is not None:
        progress(f'drawing {path}')
    try:
        plot_overview(instance, sensors, path, sensor_ids=ids,
                      evaluation_instance=evaluation_instance, headings_rad=headings_rad)
    except OSError as error:
        raise InvalidRequestError(f'cannot write {path}: {error.strerror or error}') from None


def _refuse_unwritable(*paths: Optional[str]) -> None:
    """
    Raise InvalidRequestError for an output path that cannot be written, before any work.

    Refused: a directory, a file that may not be written, a path below a file, and one whose
    nearest existing directory may not be written (missing directories are created when the
    file is written, so nothing is created here).  They were found after the solve, which
    was lost with its time.
    """
    for path in paths:
        if not path:
            continue
        target = Path(path).absolute()
        if target.is_dir():
            raise InvalidRequestError(f'cannot write {path}: it is a directory')
        if os.path.exists(target):
            if not os.access(target, os.W_OK):
                raise InvalidRequestError(f'cannot write {path}: permission denied')
            continue
        ancestor = target.parent
        while not os.path.exists(ancestor) and ancestor != ancestor.parent:
            ancestor = ancestor.parent
        if not ancestor.is_dir():
            raise InvalidRequestError(f'cannot write {path}: {ancestor} is not a directory')
        if not os.access(ancestor, os.W_OK | os.X_OK):
            raise InvalidRequestError(f'cannot write {path}: permission denied in {ancestor}')


def _same_file(first: str, second: str) -> bool:
    """Return whether two paths name one existing file (links and ../ included)."""
    try:
        return os.path.samefile(first, second)
    except (OSError, ValueError):
        return False


def _refuse_overwriting(outputs: Mapping[str, Optional[str]],
                        inputs: Mapping[str, str]) -> None:
    """
    Raise InvalidRequestError when an output path names an input file or another output.

    ``outputs`` and ``inputs`` map an option or argument name to its path (outputs: None
    when not given).  Writing the placement over INSTANCE destroyed the instance file.
    """
    given = [(name, path) for name, path in outputs.items() if path]
    for index, (name, path) in enumerate(given):
        for what, source in inputs.items():
            if _same_file(path, source):
                raise InvalidRequestError(f'{name} {path} is the {what} file; it would be '
                                          f'overwritten: write to another file')
        for other, other_path in given[index + 1:]:
            if os.path.abspath(path) == os.path.abspath(other_path) or \
                    _same_file(path, other_path):
                raise InvalidRequestError(f'{name} and {other} name one file ({path}); give '
                                          f'them different paths')


def _refuse_ignored_options(args: argparse.Namespace) -> None:
    """Raise InvalidRequestError for a --solver or --threads the chosen algorithm ignores."""
    if args.algorithm in ('greedy', 'constant_factor'):
        for option, value, default in (('--solver', args.solver, 'auto'),
                                       ('--threads', args.threads, None)):
            if value != default:
                raise InvalidRequestError(f'{option} is for --algorithm exact or auto; '
                                          f'{args.algorithm} runs no ILP solver')
    if args.threads is not None and args.solver not in ('auto', 'bc'):
        raise InvalidRequestError(f'--threads is for the bc solver (what auto picks); '
                                  f'{args.solver} does not take it')


def _run_solve(args: argparse.Namespace) -> int:
    _refuse_ignored_options(args)
    progress = _progress(args.quiet)
    instance = load_instance(args.instance)
    if args.solver != 'auto':
        # Checked before any progress line, so that a typo gets one line on stderr.
        from .core.placement.exact import available_solvers
        if args.solver not in available_solvers():
            raise InvalidRequestError(f'solver {args.solver!r} is not available; installed: '
                                      f'{", ".join(available_solvers())}')
    _refuse_unwritable(args.output, args.plot)
    _refuse_overwriting({'--output': args.output, '--plot': args.plot},
                        {'instance': args.instance})
    header = _Deferred(progress, f'{args.instance}: {instance.num_targets} targets, '
                       f'{instance.num_candidates} candidates; solving with {args.algorithm} '
                       f'(time limit {args.time_limit:g} s)')
    with _native_stdout_to_stderr(quiet=args.quiet):
        result = solve(instance, algorithm=args.algorithm, solver=args.solver,
                       threads=args.threads, time_limit_s=args.time_limit,
                       progress=header.report if progress is not None else None)
    if _INTERRUPTS['seen']:
        # A library swallowed the KeyboardInterrupt (HiGHS did in its log callback, and
        # returned its incumbent, before exact.py ran it in a thread of its own): Ctrl-C
        # still ends the command with exit 130.
        raise KeyboardInterrupt
    header.flush()
    data = result_to_dict(instance, result)
    if args.output:
        _write_json(args.output, data)
        if progress is not None:
            progress(f'placement written to {args.output}')
    if args.plot:
        open_plane = _open_plane(instance, result.sensors, data['guaranteed_uncertainty']) \
            if 'guaranteed_uncertainty' in data else None
        _plot(args.plot, instance, result.sensors, [row['id'] for row in data['sensors']],
              open_plane, progress, result.headings_rad)
    _print(json.dumps(data, indent=2) if args.json else _solve_summary(instance, data))
    return EXIT_OK


def _check_placement_file(args: argparse.Namespace, progress: Optional[Callable[[str], None]],
                          open_plane_allowed: bool = True
                          ) -> Tuple[Instance, np.ndarray, List[str], Optional[Instance],
                                     Dict[str, Any], Optional[np.ndarray]]:
    """
    Read ``args.instance`` and ``args.placement`` and check the placement (evaluate, deploy).

    Return (instance, positions (K, 2) [m], ids, the open-plane model of a constant_factor
    placement or None, the verdict as JSON-ready data, with the file's ``header.frame_id``
    as ``frame_id``, None if it has none, the cameras' headings for a directional instance
    or None).  ``open_plane_allowed`` False refuses a constant_factor placement
    (InvalidRequestError).

    """
    instance = load_instance(args.instance)
    sensors, ids, extra, headings, fields = read_placement(args.placement)
    headings = _placement_headings(args, instance, ids, extra, headings, fields, progress)
    open_plane = extra.get('algorithm') == 'constant_factor'
    model_instance = instance
    if open_plane and not open_plane_allowed:
        raise InvalidRequestError(
            f'{args.placement} is a constant_factor placement, planned in the open plane '
            f'(cameras anywhere, walls do not occlude); {args.command} takes a surveyed '
            f'network, checked in the workspace of {args.instance}')
    if open_plane and instance.model.name != 'gdop':
        raise InvalidRequestError(
            f'{args.placement} is a constant_factor placement, which is defined for the gdop '
            f'model only; {args.instance} uses {instance.model.name}')
    if open_plane:
        model_instance = _open_plane(instance, sensors, _guarantee(args, instance, extra))
    if progress is not None:
        progress(f'checking {len(sensors)} sensors against {instance.num_targets} targets'
                 + (f' (open plane as for constant_factor: walls do not occlude, U <= '
                    f'{model_instance.max_uncertainty:g})' if open_plane else ''))
    outside = np.flatnonzero(~model_instance.workspace.contains(sensors))
    if len(outside) and progress is not None:
        progress(f'{len(outside)} sensors lie outside the free space and see nothing: '
                 f'{", ".join(ids[k] for k in outside[:10])}')
    check = check_placement(model_instance, sensors,
                            fine_points=verification_grid(instance), headings_rad=headings)
    data = {'instance': instance.name, 'model': instance.model.name,
            'num_targets': int(instance.num_targets),
            'sensors': _sensor_rows(sensors, ids, headings_rad=headings),
            'num_sensors': int(len(sensors)),
            'sensors_outside_free_space': [ids[k] for k in outside]}
    if open_plane:
        data['guaranteed_uncertainty'] = float(model_instance.max_uncertainty)
    data.update(check_to_dict(check, instance))
    data['frame_id'] = _file_frame_id(extra, args.placement)
    data['sensor_bearing_stddevs'] = extra.get('sensor_bearing_stddevs')
    return instance, sensors, ids, (model_instance if open_plane else None), data, headings


def _guarantee(args: argparse.Namespace, instance: Instance, extra: Mapping[str, Any]) -> float:
    """
    Return the U bound a constant_factor placement file is checked against.

    Its ``guaranteed_uncertainty`` (alpha * U*, as ``solve`` writes it), else U*.  A value
    that is not a finite number > 0 is refused: true was read as 1, and -5 or "abc" were
    replaced by U* without a word.
    """
    value = extra.get('guaranteed_uncertainty')
    if value is None:
        return float(instance.max_uncertainty)
    message = (f'{args.placement}: guaranteed_uncertainty (the constant_factor bound alpha * '
               f'U*) must be a number > 0 and finite, got {shown(value)}')
    number = real_number(value, InvalidRequestError, message)
    if not (math.isfinite(number) and number > 0.0):
        raise InvalidRequestError(message)
    return number


def _placement_headings(args: argparse.Namespace, instance: Instance, ids: Sequence[str],
                        extra: Mapping[str, Any], headings: Optional[np.ndarray],
                        fields: np.ndarray, progress: Optional[Callable[[str], None]]
                        ) -> Optional[np.ndarray]:
    """
    Return the headings to check a placement file with (None: omnidirectional cameras).

    A field of view in the file (per sensor, or the top-level one ``solve`` writes) must be
    the instance's: a placement of other cameras is refused, as is a directional camera
    (a heading and a field of view below 2 pi) for an instance of omnidirectional ones.
    A directional instance needs every sensor's heading; headings without a field of view,
    for omnidirectional cameras, are ignored (with a progress line).
    """
    given = fields.copy()
    top = extra.get('field_of_view')
    if top is not None:
        value = real_number(top, InvalidRequestError, f'{args.placement}: field_of_view must '
                            f'be a number [rad], got {shown(top)}')
        if not (math.isfinite(value) and value > 0.0):
            raise InvalidRequestError(f'{args.placement}: field_of_view must be > 0 rad and '
                                      f'finite (2*pi: omnidirectional), got {shown(top)}')
        given = np.where(np.isnan(given), value, given)
    full = 2.0 * math.pi
    expected = instance.field_of_view_rad
    # A sensor's field of view of 2 pi or more, or a null heading, is omnidirectional.
    for k in np.flatnonzero(~np.isnan(given)):
        value = min(float(given[k]), full)
        if instance.directional and abs(value - expected) > 1e-9 * full:
            raise InvalidRequestError(
                f'{args.placement}: {ids[k]} has a field_of_view of {value:.4g} rad, the '
                f'cameras of {args.instance} {expected:.4g} rad')
        if not instance.directional and value < full and headings is not None \
                and not math.isnan(headings[k]):
            raise InvalidRequestError(
                f'{args.placement}: {ids[k]} is a directional camera ({value:.4g} rad), '
                f'{args.instance} has omnidirectional ones; give the instance that '
                f'field_of_view')
    if not instance.directional:
        if headings is not None and progress is not None:
            progress(f'{args.instance} has omnidirectional cameras: the headings of '
                     f'{args.placement} are ignored')
        return None
    missing = [ids[k] for k in range(len(ids)) if headings is None or np.isnan(headings[k])]
    if missing:
        raise InvalidRequestError(
            f'{args.instance} has cameras with a field_of_view of '
            f'{instance.field_of_view_rad:.4g} rad; every sensor of {args.placement} needs a '
            f'heading [rad] (missing: {", ".join(missing[:5])})')
    return headings


def _file_frame_id(extra: Mapping[str, Any], placement: str) -> Optional[str]:
    """
    Return the ``header.frame_id`` of a placement file (a SensorArray echo), or None.

    None also for a null or empty one; a header that is not a mapping, or a frame_id that is
    not a string, is refused (deploy used map in their place without a word).
    """
    header = extra.get('header')
    if header is None:
        return None
    if not isinstance(header, Mapping):
        raise InvalidRequestError(f'{placement}: header must be a mapping with a frame_id, as '
                                  f'in a SensorArray echo, got {shown(header)}')
    frame = header.get('frame_id')
    if frame is not None and not isinstance(frame, str):
        raise InvalidRequestError(f'{placement}: header.frame_id must be a string, got '
                                  f'{shown(frame)}; quote it in YAML')
    return frame or None


def _deploy_frame_id(args: argparse.Namespace, file_frame: Optional[str]) -> str:
    """Return the frame a deploy uses: --frame-id, else the file's, else map; check both."""
    if file_frame is not None and frame_id_problem(file_frame):
        raise InvalidRequestError(f'{args.placement}: header.frame_id '
                                  f'{frame_id_problem(file_frame)}')
    if args.frame_id is not None and file_frame is not None and args.frame_id != file_frame:
        raise InvalidRequestError(f'--frame-id {args.frame_id} differs from the frame of '
                                  f'{args.placement} ({file_frame}); the positions are in '
                                  f'{file_frame}')
    return args.frame_id or file_frame or 'map'


def _evaluation_lines(placement: str, instance: Instance, data: Mapping[str, Any]) -> List[str]:
    """Return the summary lines of a checked placement (evaluate, deploy)."""
    verdict = ('VALID: every target has a valid pair' if data['valid'] else
               f'NOT VALID: {data["num_uncovered_targets"]} of {instance.num_targets} '
               f'targets have no valid pair')
    lines = _instance_lines(instance) + [f'Placement    {placement}: {data["num_sensors"]} '
                                         f'sensors', f'Verdict      {verdict}']
    return lines + _check_lines(data, instance) + _uncovered_lines(data)


def _run_evaluate(args: argparse.Namespace) -> int:
    progress = _progress(args.quiet)
    _refuse_unwritable(args.plot)
    _refuse_overwriting({'--plot': args.plot},
                        {'instance': args.instance, 'placement': args.placement})
    instance, sensors, ids, open_plane, data, headings = _check_placement_file(args, progress)
    data.pop('sensor_bearing_stddevs')      # deploy's business
    if args.plot:
        _plot(args.plot, instance, sensors, ids, open_plane, progress, headings)
    if args.json:
        _print(json.dumps(data, indent=2))
    else:
        _print('\n'.join(_evaluation_lines(args.placement, instance, data)))
    return EXIT_OK if data['valid'] else EXIT_NOT_COVERED


class _Held:
    """
    Progress lines held back until :meth:`flush` (a refused deploy prints its error alone).

    Calling it holds a line; :meth:`flush` prints the held lines, then ``extra``.
    """

    def __init__(self, progress: Optional[Callable[[str], None]]) -> None:
        self.progress = progress
        self.lines: List[str] = []

    def __call__(self, message: str) -> None:
        """Hold ``message``."""
        self.lines.append(message)

    def flush(self, *extra: str) -> None:
        """Print the held lines and then ``extra`` (nothing when quiet)."""
        if self.progress is not None:
            for line in [*self.lines, *extra]:
                self.progress(line)
        self.lines = []


#: deploy's bearing noise [rad] when neither --bearing-stddev nor the file gives one.
DEFAULT_BEARING_STDDEV_RAD = 0.01


def _deploy_bearing_stddev(args: argparse.Namespace,
                           in_file: Optional[Sequence[Optional[float]]]) -> float:
    """
    Return the one bearing noise [rad] deploy gives every camera.

    ``--bearing-stddev``, else the value the file's cameras carry (a SensorArray echo), else
    the default; refused when the file's cameras carry several values or another value than
    the option (a deployment has one per network here, and re-deploying an echo must not
    change its noise silently).

    """
    values = sorted({value for value in in_file or () if value is not None})
    if any(not (math.isfinite(value) and value > 0.0) for value in values):
        raise InvalidRequestError('bearing_stddev values in the placement file must be > 0 '
                                  'rad and finite')
    if len(values) > 1:
        raise InvalidRequestError(
            f'the placement file gives its cameras {len(values)} different bearing_stddev '
            f'values ({values[0]:g} ... {values[-1]:g} rad); deploy gives every camera one: '
            f'edit the file or pass --bearing-stddev')
    if args.bearing_stddev is None:
        return float(values[0]) if values else DEFAULT_BEARING_STDDEV_RAD
    if values and abs(values[0] - args.bearing_stddev) > 1e-12 * values[0]:
        raise InvalidRequestError(
            f'the placement file gives its cameras bearing_stddev {values[0]:g} rad, '
            f'--bearing-stddev is {args.bearing_stddev:g}; drop the option to keep the '
            f"file's value")
    return float(args.bearing_stddev)


def _run_deploy(args: argparse.Namespace) -> int:
    held = _Held(_progress(args.quiet))
    _refuse_unwritable(args.output)
    # (the .bak copy is written too: it must not be an input either)
    _refuse_overwriting({'--output': args.output, '--output .bak copy': args.output + '.bak'},
                        {'instance': args.instance, 'placement': args.placement})
    instance, sensors, ids, _, data, headings = _check_placement_file(
        args, held, open_plane_allowed=False)
    frame_id = _deploy_frame_id(args, data['frame_id'])
    uncovered = data['num_uncovered_targets']
    if uncovered and not args.allow_uncovered:
        raise NotCoveredError(
            f'{uncovered} of {instance.num_targets} targets are uncovered (no valid pair of '
            f'sensors); {args.output} not written; --allow-uncovered deploys anyway')
    achieved = data['max_uncertainty']     # None: a target without a valid pair, U(S, W) = inf
    stddev = _deploy_bearing_stddev(args, data.pop('sensor_bearing_stddevs', None))
    deployment = Deployment.from_placement(
        instance, sensors, max_uncertainty=math.inf if achieved is None else achieved,
        bearing_stddev_rad=stddev, frame_id=frame_id, stamp_s=time.time(),
        algorithm='surveyed', status='surveyed', ids=ids, headings_rad=headings)
    try:
        warning = deployment.save(args.output)
    except (OSError, DeploymentFileError) as error:
        raise InvalidRequestError(str(error)) from None
    if uncovered:
        held(f'warning: {uncovered} of {instance.num_targets} targets are uncovered; '
             f'deployed anyway (--allow-uncovered)')
    if warning:
        held(f'warning: {warning}')
    held.flush(f'deployment written to {args.output} (network_id {deployment.network_id})')
    data.update({'network_id': deployment.network_id, 'output': str(args.output),
                 'frame_id': deployment.frame_id, 'bearing_stddev': stddev})
    if args.json:
        _print(json.dumps(data, indent=2))
    else:
        lines = _evaluation_lines(args.placement, instance, data)
        lines += [f'Network      network_id {deployment.network_id}, frame {deployment.frame_id}, '
                  f'bearing stddev {stddev:g} rad']
        lines += _sensor_table(data['sensors'])
        lines.append(f'Written      {args.output} (start the node with -p '
                     f'deployment_file:={Path(args.output).resolve()})')
        _print('\n'.join(lines))
    return EXIT_OK


_COMMANDS = {'solve': _run_solve, 'evaluate': _run_evaluate, 'deploy': _run_deploy}

#: Whether SIGINT arrived during this run of :func:`main` (see :func:`_on_interrupt`).
_INTERRUPTS = {'seen': False}


def _on_interrupt(signum: int, frame: Any) -> None:
    """Note SIGINT, then raise KeyboardInterrupt as Python's own handler does."""
    _INTERRUPTS['seen'] = True
    raise KeyboardInterrupt


@contextlib.contextmanager
def _noting_interrupts() -> Iterator[None]:
    """Install :func:`_on_interrupt` while a command runs, where Python's handler is set."""
    _INTERRUPTS['seen'] = False
    try:
        replaced = signal.getsignal(signal.SIGINT) is signal.default_int_handler
        if replaced:
            signal.signal(signal.SIGINT, _on_interrupt)
    except ValueError:      # not the main thread (embedded use): leave SIGINT alone
        replaced = False
    try:
        yield
    finally:
        if replaced:
            signal.signal(signal.SIGINT, signal.default_int_handler)


def _fill_closed_standard_descriptors() -> None:
    """
    Open /dev/null on descriptors 0, 1 and 2 where they are closed (``>&-``, ``2>&-``).

    Otherwise the next file opened takes the number: the copy of stdout that
    :func:`_native_stdout_to_stderr` keeps became descriptor 2 and was handed to HiGHS as
    stderr, so its banner went to stdout, and a solver's file could take descriptor 1 or 2
    and receive another library's log lines.
    """
    for descriptor in (0, 1, 2):
        try:
            os.fstat(descriptor)
        except OSError:
            null = os.open(os.devnull, os.O_RDWR)
            if null != descriptor:
                os.dup2(null, descriptor)
                os.close(null)


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run ``sensor-placement``; return the exit code (see the module table)."""
    _fill_closed_standard_descriptors()
    args = build_parser().parse_args(argv)
    try:
        with _noting_interrupts():
            return _COMMANDS[args.command](args)
    except SensorPlacementError as error:
        _say(f'{PROGRAM}: error: {_one_line(error)}')
        return exit_code(error)
    except KeyboardInterrupt:
        _say(f'{PROGRAM}: interrupted')
        return EXIT_INTERRUPTED
    except Exception as error:  # the promise: one line on stderr, never a traceback
        _say(f'{PROGRAM}: internal error: {type(error).__name__}: {_one_line(error)}')
        return EXIT_INTERNAL


def _one_line(error: Exception) -> str:
    """Return the message of ``error`` on one line (its class name if it has none)."""
    return ' '.join(str(error).split()) or type(error).__name__
