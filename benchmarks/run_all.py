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
Run every benchmark of the scaling study and write one report: ``make bench``.

``python benchmarks/run_all.py [--quick] [--only NAME ...] [--output DIR]``

Each ``benchmarks/bench_*.py`` that defines ``run()`` is imported by its file path and run in
turn (one at a time: the figures are timings).  ``run`` gets ``quick=True`` with ``--quick``
when it takes a ``quick`` argument.  Its returned mapping is rendered with the module's
``markdown(result) -> str`` when it has one, else generically: scalars as a two-column table,
every list of row mappings as a table of its own.  A benchmark that fails is reported with
its error, and the others still run; one whose result has rows carrying an ``error`` (a
failed instance) is reported as ``errors``, and either makes the exit code 1.

Written to ``benchmarks/results/`` (or ``--output``):

- ``latest.md``: the machine (CPU model, cores, RAM, OS, Python, package versions, commit),
  then one section per benchmark;
- ``latest.json``: every benchmark's raw result (and error, if any);
- ``scaling.png``: every table of rows that has a size column (``num_targets``, ``targets``,
  ...) with at least two sizes and timing columns (names ending in ``_s``, ``_ms``, ``_us``;
  not limits such as ``time_limit_s``), log-log, one panel per table, one line per timing
  column and per combination of the string-valued columns (solver, formulation, algorithm,
  ...; not outcome columns such as ``status`` or ``case``); repeats at one size (seeds) are
  drawn as their median, a series at one size as a lone marker, and a row that stopped
  short (``status`` other than optimal, e.g. at its time limit) as a cross, not a timing.
"""

import argparse
import datetime
import importlib.metadata
import importlib.util
import inspect
import io
import json
import math
import os
from pathlib import Path
import platform
import statistics
import subprocess
import sys
import time
import traceback
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple

BENCH_DIR = Path(__file__).resolve().parent
REPO_DIR = BENCH_DIR.parent
if str(REPO_DIR) not in sys.path:
    sys.path.insert(0, str(REPO_DIR))   # so that benchmarks import benchmarks.instances

from benchmarks.isolation import write_atomic  # noqa: E402

#: Distributions whose versions the report lists (those installed).
PACKAGES = ('numpy', 'shapely', 'PuLP', 'highspy', 'ortools', 'matplotlib', 'PyYAML',
            'ros-jazzy-rclpy', 'sensor_placement_ros')
#: Column names that give an instance's size, in order of preference.
SIZE_COLUMNS = ('num_targets', 'targets', 'n_targets', 'size', 'num_pairs', 'pairs',
                'batch_size', 'n')
TIME_SUFFIXES = ('_s', '_ms', '_us', '_ns', '_seconds')
#: String columns that describe a row's outcome, not a variant: they do not split a series.
OUTCOME_COLUMNS = ('status', 'case', 'error', 'failed', 'paper_status', 'message')
#: Statuses of a completed measurement; any other (``feasible``: stopped at the time limit)
#: is drawn as a distinct marker.
DONE_STATUSES = ('optimal', 'ok')

__all__ = ['discover', 'run_benchmark', 'machine_info', 'render_markdown', 'plot_scaling',
           'main']


def discover(only: Sequence[str] = ()) -> List[Path]:
    """Return the benchmark files (``bench_*.py``), optionally only those named in ``only``."""
    files = sorted(BENCH_DIR.glob('bench_*.py'))
    if only:
        wanted = {name.removeprefix('bench_').removesuffix('.py') for name in only}
        files = [f for f in files if f.stem.removeprefix('bench_') in wanted]
    return files


def _load(path: Path):
    spec = importlib.util.spec_from_file_location(f'benchmarks.{path.stem}', path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


def row_errors(result: Any) -> int:
    """Return how many rows of a result (in any of its row tables) carry an ``error``."""
    return sum(1 for _, rows in _row_lists(result) for row in rows if 'error' in row)


def entry_status(entry: Mapping[str, Any]) -> str:
    """Return a benchmark's state: ``error: ...``, ``skipped: ...``, ``errors: ...``, ``ok``."""
    if 'error' in entry:
        return 'error: ' + entry['error']
    if 'skipped' in entry:
        return 'skipped: ' + entry['skipped']
    if entry.get('row_errors'):
        count = entry['row_errors']
        return f'errors: {count} row{"s" if count > 1 else ""} failed'
    return 'ok'


def run_benchmark(path: Path, quick: bool) -> Dict[str, Any]:
    """Import one benchmark, call its run(); return name, result, markdown, time or error."""
    entry: Dict[str, Any] = {'name': path.stem, 'file': str(path.relative_to(REPO_DIR))}
    started = time.monotonic()
    try:
        module = _load(path)
        entry['doc'] = (inspect.getdoc(module) or '').split('\n\n')[0].strip()
        run = getattr(module, 'run', None)
        if run is None:
            entry['skipped'] = 'no run() function'
            return entry
        parameters = inspect.signature(run).parameters
        result = run(quick=True) if quick and 'quick' in parameters else run()
        entry['result'] = result
        formatter = getattr(module, 'markdown', None)
        entry['markdown'] = formatter(result) if callable(formatter) \
            else render_markdown(result)
        errored = row_errors(result)
        if errored:
            entry['row_errors'] = errored
    except Exception as error:  # report the failure and go on with the next benchmark
        entry['error'] = f'{type(error).__name__}: {error}'
        entry['traceback'] = traceback.format_exc(limit=6)
    entry['elapsed_s'] = time.monotonic() - started
    return entry


# ----------------------------------------------------------------------------- the machine

def _cpu_model() -> str:
    try:
        with open('/proc/cpuinfo', encoding='utf-8') as stream:
            for line in stream:
                if line.lower().startswith('model name'):
                    return line.split(':', 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def _ram_gib() -> Optional[float]:
    try:
        with open('/proc/meminfo', encoding='utf-8') as stream:
            for line in stream:
                if line.startswith('MemTotal:'):
                    return int(line.split()[1]) / 1024 ** 2
    except OSError:
        pass
    return None


def _commit() -> str:
    try:
        described = subprocess.run(['git', 'describe', '--always', '--dirty'], cwd=REPO_DIR,
                                   capture_output=True, text=True, timeout=10)
        return described.stdout.strip() or 'unknown'
    except (OSError, subprocess.SubprocessError):
        return 'unknown'


def machine_info() -> Dict[str, str]:
    """Return the facts a timing needs next to it: CPU, cores, RAM, OS, Python, versions."""
    cores = os.cpu_count() or 0
    try:
        usable = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        usable = cores
    ram = _ram_gib()
    versions = []
    for name in PACKAGES:
        try:
            versions.append(f'{name} {importlib.metadata.version(name)}')
        except importlib.metadata.PackageNotFoundError:
            continue
    try:
        load = ', '.join(f'{value:.2f}' for value in os.getloadavg())
    except OSError:
        load = 'unknown'
    return {
        'CPU': _cpu_model(),
        'cores': f'{cores} logical' + (f' ({usable} usable)' if usable != cores else ''),
        'RAM': f'{ram:.1f} GiB' if ram is not None else 'unknown',
        'OS': platform.platform(),
        'Python': f'{platform.python_implementation()} {platform.python_version()}',
        'packages': ', '.join(versions),
        'load average (1, 5, 15 min) at the end': load,
        'commit': _commit(),
        'date': datetime.datetime.now(datetime.timezone.utc).strftime('%Y-%m-%d %H:%M UTC'),
    }


# ----------------------------------------------------------------------------- markdown

def _cell(value: Any) -> str:
    if value is None:
        return '—'
    if isinstance(value, bool):
        return 'yes' if value else 'no'
    if isinstance(value, int):
        return f'{value:,}' if abs(value) >= 10_000 else str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return 'n/a'
        if math.isinf(value):
            return 'inf' if value > 0 else '-inf'
        if value.is_integer() and abs(value) < 1e15:
            return _cell(int(value))
        if abs(value) >= 1e6 or abs(value) < 1e-3:
            return f'{value:.3e}'
        return f'{value:.4g}'
    if isinstance(value, (list, tuple)):
        return ', '.join(_cell(v) for v in value)
    return str(value).replace('|', '\\|').replace('\n', ' ')


def _is_rows(value: Any) -> bool:
    return isinstance(value, (list, tuple)) and bool(value) and all(
        isinstance(row, Mapping) for row in value)


def _rows_table(rows: Sequence[Mapping[str, Any]]) -> List[str]:
    columns: List[str] = []
    for row in rows:
        columns.extend(key for key in row if key not in columns)
    lines = ['| ' + ' | '.join(columns) + ' |', '|' + '---|' * len(columns)]
    lines += ['| ' + ' | '.join(_cell(row.get(c)) for c in columns) + ' |' for row in rows]
    return lines


def render_markdown(result: Any, level: int = 4) -> str:
    """Render a benchmark's result generically (scalars, then one table per row list)."""
    if _is_rows(result):
        return '\n'.join(_rows_table(result))
    if not isinstance(result, Mapping):
        return _cell(result)
    scalars = [(k, v) for k, v in result.items()
               if not isinstance(v, Mapping) and not _is_rows(v)]
    parts = []
    if scalars:
        parts.append('\n'.join(['| quantity | value |', '|---|---|']
                               + [f'| {k} | {_cell(v)} |' for k, v in scalars]))
    for key, value in result.items():
        if _is_rows(value):
            parts.append(f'{"#" * level} {key}\n\n' + '\n'.join(_rows_table(value)))
        elif isinstance(value, Mapping):
            parts.append(f'{"#" * level} {key}\n\n' + render_markdown(value, level + 1))
    return '\n\n'.join(parts)


def _report(entries: Sequence[Mapping[str, Any]], machine: Mapping[str, str], quick: bool,
            total_s: float) -> str:
    lines = ['# Benchmark results', '',
             f'Written by `python benchmarks/run_all.py{" --quick" if quick else ""}` '
             f'in {total_s:.0f} s{" (quick: reduced sizes)" if quick else ""}.', '',
             '## Machine', '', '| | |', '|---|---|']
    lines += [f'| {key} | {_cell(value)} |' for key, value in machine.items()]
    lines += ['', '## Summary', '', '| benchmark | status | time [s] |', '|---|---|---|']
    for entry in entries:
        status = entry_status(entry)
        lines.append(f'| {entry["name"]} | {_cell(status)} | '
                     f'{_cell(entry.get("elapsed_s"))} |')
    for entry in entries:
        lines += ['', f'## {entry["name"]}', '', f'`{entry["file"]}`'
                  + (f': {entry["doc"]}' if entry.get('doc') else ''), '']
        if 'error' in entry:
            lines += ['Failed:', '', '```', entry['traceback'].rstrip(), '```']
        elif 'skipped' in entry:
            lines.append(f'Skipped: {entry["skipped"]}.')
        else:
            lines.append(entry['markdown'].rstrip())
    return '\n'.join(lines) + '\n'


# ----------------------------------------------------------------------------- the plot

def _row_lists(result: Any, prefix: str = '') -> List[Tuple[str, List[Mapping[str, Any]]]]:
    found = []
    if _is_rows(result):
        found.append((prefix, list(result)))
    elif isinstance(result, Mapping):
        for key, value in result.items():
            found.extend(_row_lists(value, f'{prefix}/{key}' if prefix else str(key)))
    return found


def _number(value: Any) -> Optional[float]:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return None
    return float(value) if math.isfinite(value) and value > 0 else None


def _is_time_column(name: str) -> bool:
    """Tell a timing column (``solve_s``) from a setting that has a time unit (``limit_s``)."""
    return name.endswith(TIME_SUFFIXES) and 'limit' not in name and 'target' not in name


def _limited(row: Mapping[str, Any]) -> bool:
    """Tell a row whose run stopped short (a ``status`` other than optimal/ok)."""
    status = row.get('status')
    return isinstance(status, str) and status not in DONE_STATUSES


def _series(rows: Sequence[Mapping[str, Any]]):
    """
    Return (size column, [(label, xs, ys, time column, limited points)]) of a table, or None.

    Every measured point is kept: a series at one size only is a marker, not dropped (the
    table needs one series with two sizes to be a scaling panel at all).  ``limited`` lists
    the (size, time) points of rows that stopped short (e.g. at their time limit): their
    time is the limit's, not a timing, so they are drawn apart and left out of the median.
    """
    columns = [c for c in SIZE_COLUMNS if any(_number(r.get(c)) for r in rows)]
    if not columns:
        return None
    size = columns[0]
    times = sorted({k for r in rows for k, v in r.items()
                    if _is_time_column(k) and _number(v) is not None})
    if not times:
        return None
    variants = sorted({k for r in rows for k, v in r.items()
                       if isinstance(v, str) and k not in OUTCOME_COLUMNS})
    series: Dict[Tuple[str, str], List[Tuple[float, float, bool]]] = {}
    for row in rows:
        x = _number(row.get(size))
        if x is None:
            continue
        variant = ', '.join(str(row[k]) for k in variants if k in row)
        for column in times:
            y = _number(row.get(column))
            if y is not None:
                series.setdefault((variant, column), []).append((x, y, _limited(row)))
    lines = []
    for (variant, column), points in sorted(series.items()):
        by_size: Dict[float, List[float]] = {}
        for x, y, limited in points:
            if not limited:
                by_size.setdefault(x, []).append(y)
        xs = sorted(by_size)
        ys = [statistics.median(by_size[x]) for x in xs]   # repeats (seeds): the median
        stopped = sorted((x, y) for x, y, limited in points if limited)
        label = ', '.join(part for part in (variant, column) if part)
        lines.append((label, xs, ys, column, stopped))
    if not any(len({x for x, _, _ in points}) >= 2 for points in series.values()):
        return None     # one size only (e.g. rows that vary a threshold): no scaling panel
    return (size, lines) if lines else None


def plot_scaling(entries: Sequence[Mapping[str, Any]], path: Path) -> int:
    """Draw every size-vs-time table as a log-log panel; return the number of panels."""
    panels = []
    for entry in entries:
        for name, rows in _row_lists(entry.get('result')):
            found = _series(rows)
            if found:
                panels.append((f'{entry["name"]}' + (f': {name}' if name else ''), *found))
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    count = max(1, len(panels))
    columns = 1 if count == 1 else 2
    rows = math.ceil(count / columns)
    fig = Figure(figsize=(6.5 * columns, 4.3 * rows), layout='constrained')
    FigureCanvasAgg(fig)
    axes = fig.subplots(rows, columns, squeeze=False).ravel()
    for ax in axes[len(panels):]:
        ax.set_axis_off()
    if not panels:
        axes[0].text(0.5, 0.5, 'no benchmark reported a size-vs-time table',
                     ha='center', va='center')
    for ax, (title, size, lines) in zip(axes, panels):
        any_stopped = False
        for label, xs, ys, _, stopped in lines:
            color = None
            if xs:
                drawn, = ax.plot(xs, ys, marker='o', linewidth=1.4, markersize=4, label=label)
                color = drawn.get_color()
            if stopped:
                any_stopped = True
                ax.plot([x for x, _ in stopped], [y for _, y in stopped], linestyle='none',
                        marker='x', markersize=7, markeredgewidth=1.6, color=color,
                        label=None if xs else f'{label} (stopped short)')
        if any_stopped:
            ax.plot([], [], linestyle='none', marker='x', color='black',
                    label='×: stopped short (time limit; not a timing)')
        ax.set_xscale('log')
        ax.set_yscale('log')
        units = sorted({line[3].rsplit('_', 1)[-1] for line in lines})
        ax.set_xlabel(size.replace('_', ' '))
        ax.set_ylabel('time [' + ', '.join(units) + ']')
        ax.set_title(title, fontsize=10)
        ax.grid(True, which='both', alpha=0.3)
        if len(ax.get_legend_handles_labels()[1]) > 10:   # many series: beside the axes
            ax.legend(fontsize=5, ncol=2, loc='upper left', bbox_to_anchor=(1.01, 1.0))
        else:
            ax.legend(fontsize=7)
    fig.suptitle('sensor_placement_ros scaling study', fontsize=12)
    path.parent.mkdir(parents=True, exist_ok=True)
    image = io.BytesIO()
    fig.savefig(image, format='png', dpi=120)
    write_atomic(path, image.getvalue())
    return len(panels)


def _plain(value: Any) -> Any:
    """Make numpy scalars and arrays (and anything else) JSON-serialisable."""
    if hasattr(value, 'tolist'):
        return value.tolist()
    return str(value)


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run the benchmarks and write the report; exit 1 when any failed or has errored rows."""
    cores = os.cpu_count() or 1
    if hasattr(os, 'getloadavg') and os.getloadavg()[0] > 0.5 * cores:
        print(f'run_all: warning: load average {os.getloadavg()[0]:.1f} on {cores} cores; '
              f'timings will be slower than on a quiet machine', file=sys.stderr)
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0].strip())
    parser.add_argument('--quick', action='store_true',
                        help='reduced sizes (passes quick=True to run() where accepted)')
    parser.add_argument('--only', nargs='+', default=(), metavar='NAME',
                        help='run only these benchmarks (e.g. exact greedy)')
    parser.add_argument('--output', type=Path, default=BENCH_DIR / 'results', metavar='DIR',
                        help='where to write latest.md, latest.json and scaling.png')
    args = parser.parse_args(argv)
    known = [path.stem.removeprefix('bench_') for path in discover()]
    unknown = [name for name in args.only
               if name.removeprefix('bench_').removesuffix('.py') not in known]
    if unknown:     # a misspelt name would otherwise be skipped without a word
        parser.error(f'no benchmark named {", ".join(unknown)} (known: {", ".join(known)})')
    files = discover(args.only)
    if not files:
        print('run_all: no benchmarks found', file=sys.stderr)
        return 2
    started = time.monotonic()
    entries = []
    for path in files:
        print(f'run_all: {path.name} ...', file=sys.stderr, flush=True)
        entry = run_benchmark(path, args.quick)
        state = entry_status(entry)
        print(f'run_all: {path.name}: {state} ({entry.get("elapsed_s", 0.0):.1f} s)',
              file=sys.stderr, flush=True)
        entries.append(entry)
    report = _report(entries, machine_info(), args.quick, time.monotonic() - started)
    raw = [{key: value for key, value in entry.items() if key != 'markdown'}
           for entry in entries]
    raw_text = json.dumps(raw, indent=1, default=_plain) + '\n'
    # Both texts exist before either file is touched, and each file is replaced whole: a
    # crash or a full disk leaves the previous report, not half of the new one.
    args.output.mkdir(parents=True, exist_ok=True)
    write_atomic(args.output / 'latest.md', report)
    write_atomic(args.output / 'latest.json', raw_text)
    panels = plot_scaling(entries, args.output / 'scaling.png')
    print(f'run_all: wrote {args.output / "latest.md"}, latest.json and scaling.png '
          f'({panels} panels)', file=sys.stderr)
    failed = [entry['name'] for entry in entries
              if 'error' in entry or entry.get('row_errors')]
    if failed:
        print(f'run_all: failed or with errored rows: {", ".join(failed)}', file=sys.stderr)
    return 1 if failed else 0


if __name__ == '__main__':
    sys.exit(main())
