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
Tests from the review of ``sensor-placement``: its standard streams, outputs and options.

Each runs the real ``python -m sensor_placement_ros.cli`` where the process's descriptors,
exit code or stderr are what is checked, else :func:`sensor_placement_ros.cli.main`.
"""

import json
import os
from pathlib import Path
import subprocess
import sys

import pytest
from sensor_placement_ros import cli

REPO = Path(__file__).resolve().parents[1]
DEFAULT_WORKSPACE = REPO / 'config' / 'default_workspace.yaml'
COMMAND = [sys.executable, '-m', 'sensor_placement_ros.cli']


def _write(path: Path, data) -> Path:
    path.write_text(json.dumps(data), encoding='utf-8')
    return path


def _big_room(tmp_path: Path) -> Path:
    """Return an instance of 9,604 targets: two cameras leave them all uncovered."""
    return _write(tmp_path / 'big.json', {
        'boundary': [[0, 0], [60, 0], [60, 40], [0, 40]], 'target_spacing': 0.5,
        'candidate_spacing': 5.0, 'model': 'gdop', 'max_uncertainty': 4.0})


def _run(*args, **options) -> subprocess.CompletedProcess:
    streams = {'stdout': subprocess.PIPE, 'stderr': subprocess.PIPE}
    streams.update(options)
    return subprocess.run(COMMAND + [str(a) for a in args], text=True, timeout=300, cwd=REPO,
                          **streams)


def test_stdout_whose_reader_is_gone_keeps_the_exit_code_and_prints_no_error(tmp_path):
    # evaluate --json | head -1 on 650 kB of output: 'internal error: BrokenPipeError', exit 1.
    room, placement = _big_room(tmp_path), _write(tmp_path / 'two.json', [[1, 1], [2, 2]])
    process = subprocess.Popen(COMMAND + ['evaluate', str(room), str(placement), '--json',
                                          '--quiet'],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=REPO)
    assert process.stdout.readline() == b'{\n'
    process.stdout.close()          # more than a pipe's 64 kB are still to come
    code = process.wait(timeout=300)
    assert process.stderr.read() == b''
    assert code == cli.EXIT_NOT_COVERED


def test_stderr_whose_reader_is_gone_does_not_end_the_command():
    # solve ... 2>&1 >out | head -1: the first progress line raised BrokenPipeError, exit 1.
    process = subprocess.Popen(COMMAND + ['solve', str(DEFAULT_WORKSPACE), '--algorithm',
                                          'greedy'],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=REPO)
    process.stderr.close()          # before the first progress line (imports take longer)
    out, _ = process.communicate(timeout=300)
    assert process.returncode == cli.EXIT_OK
    assert out.startswith(b'Instance     default_office_floor')


def test_a_closed_stdout_is_no_internal_error():
    # solve ... >&-: 'internal error: AttributeError: 'NoneType' object has no attribute
    # 'flush'', exit 1.
    process = _run('solve', DEFAULT_WORKSPACE, '--algorithm', 'greedy', '--quiet',
                   preexec_fn=lambda: os.close(1))
    assert process.returncode == cli.EXIT_OK, process.stderr
    assert process.stderr == ''


@pytest.mark.skipif(not os.path.exists('/dev/full'), reason='needs /dev/full')
def test_a_stdout_that_cannot_be_written_is_named():
    # It was 'internal error: OSError: [Errno 28] No space left on device'.
    with open('/dev/full', 'w') as full:
        process = _run('solve', DEFAULT_WORKSPACE, '--algorithm', 'greedy', '--quiet',
                       stdout=full)
    assert process.returncode == cli.EXIT_INTERNAL
    assert process.stderr.splitlines() == [
        'sensor-placement: error: cannot write to stdout: No space left on device']


def test_a_closed_stderr_sends_no_solver_log_to_stdout():
    # solve ... 2>&-: the saved copy of stdout took descriptor 2 and HiGHS, given it as
    # stderr, wrote its banner into the summary.
    from sensor_placement_ros.core.placement.exact import available_solvers
    if 'highs' not in available_solvers():
        pytest.skip('needs highspy')
    process = _run('solve', DEFAULT_WORKSPACE, '--algorithm', 'exact', '--solver', 'highs',
                   preexec_fn=lambda: os.close(2))
    assert process.returncode == cli.EXIT_OK
    assert process.stdout.startswith('Instance     default_office_floor')
    assert 'HiGHS' not in process.stdout


@pytest.mark.parametrize('command, codes', [
    ([], (0, 1, 2, 3, 4, 5, 130)),
    (['solve'], (0, 1, 2, 3, 4, 130)),
    (['evaluate'], (0, 1, 2, 4, 5, 130)),
    (['deploy'], (0, 1, 2, 4, 5, 130)),
])
def test_help_lists_the_exit_codes_of_each_command(capsys, command, codes):
    # The exit codes were documented in the module docstring only, not in --help.
    with pytest.raises(SystemExit) as exit_info:
        cli.main(command + ['--help'])
    assert exit_info.value.code == 0
    out = capsys.readouterr().out
    table = out[out.index('exit codes'):].splitlines()[1:]
    listed = tuple(int(line.split()[0]) for line in table if line.startswith('  '))
    assert listed == codes
    assert 'closed' in out or 'reader is gone' in out


def test_the_module_table_names_every_exit_code():
    constants = {value for name, value in vars(cli).items() if name.startswith('EXIT_')}
    table = [line.split()[0] for line in cli.__doc__.splitlines()
             if line[:1].isdigit()]
    assert {int(code) for code in table} == constants


def _one_error_line(err: str, *fragments: str) -> None:
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith('sensor-placement: error: '), err
    for fragment in fragments:
        assert fragment in lines[0], err


def _main(capsys, *args) -> tuple:
    code = cli.main([str(a) for a in args])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def _placement(tmp_path: Path) -> Path:
    return _write(tmp_path / 'placement.json', [[0, 0], [20, 0], [20, 12], [0, 12]])


@pytest.mark.parametrize('command', [
    ['solve', DEFAULT_WORKSPACE, '--output'],
    ['solve', DEFAULT_WORKSPACE, '--plot'],
    ['evaluate', DEFAULT_WORKSPACE, 'PLACEMENT', '--plot'],
    ['deploy', DEFAULT_WORKSPACE, 'PLACEMENT', '--allow-uncovered', '--output'],
])
def test_an_output_below_a_file_is_refused_before_the_work(tmp_path, capsys, command):
    # It was found once the solve (up to its whole time limit) or the check had run, after
    # their progress lines; deploy named it 'File exists'.
    placement = _placement(tmp_path)
    args = [placement if arg == 'PLACEMENT' else arg for arg in command]
    code, out, err = _main(capsys, *args, placement / 'sub' / 'out.json')
    assert code == cli.EXIT_INVALID and out == ''
    _one_error_line(err, 'cannot write', f'{placement} is not a directory')


def _access_as_owner(path, mode, **_):
    """os.access as the owner of ``path`` (not root) sees it: by its owner permission bits."""
    if not os.path.exists(path):
        return False
    owner = (os.stat(path).st_mode >> 6) & 0o7
    need = (4 if mode & os.R_OK else 0) | (2 if mode & os.W_OK else 0) | \
        (1 if mode & os.X_OK else 0)
    return owner & need == need


def test_an_output_in_a_directory_that_may_not_be_written_is_refused_before_the_solve(
        tmp_path, capsys, monkeypatch):
    locked = tmp_path / 'locked'
    locked.mkdir()
    locked.chmod(0o555)
    if os.geteuid() == 0:   # root may write anywhere: ask as the directory's owner would
        monkeypatch.setattr(os, 'access', _access_as_owner)
    try:
        code, out, err = _main(capsys, 'solve', DEFAULT_WORKSPACE, '--output',
                               locked / 'new' / 'placement.json')
    finally:
        locked.chmod(0o755)
    assert code == cli.EXIT_INVALID and out == ''
    _one_error_line(err, 'permission denied', str(locked))


def test_outputs_in_missing_directories_are_still_written(tmp_path, capsys):
    placement = _placement(tmp_path)
    target = tmp_path / 'a' / 'b' / 'placement.png'
    code, _, _ = _main(capsys, 'evaluate', DEFAULT_WORKSPACE, placement, '--quiet', '--plot',
                       target)
    assert code == cli.EXIT_NOT_COVERED     # (four corners of a floor with walls)
    assert target.read_bytes().startswith(b'\x89PNG')


@pytest.mark.parametrize('args, fragment', [
    (['--algorithm', 'greedy', '--solver', 'bc'], '--solver is for --algorithm exact or auto'),
    (['--algorithm', 'constant_factor', '--threads', '2'],
     '--threads is for --algorithm exact or auto'),
    (['--algorithm', 'exact', '--solver', 'highs', '--threads', '2'],
     '--threads is for the bc solver'),
])
def test_options_the_algorithm_would_ignore_are_refused(capsys, args, fragment):
    # They were ignored without a word: greedy with --solver highs, HiGHS with --threads 2.
    code, out, err = _main(capsys, 'solve', DEFAULT_WORKSPACE, *args)
    assert code == cli.EXIT_INVALID and out == ''
    _one_error_line(err, fragment)


def test_threads_are_taken_with_the_solver_auto_picks(capsys):
    code, out, _ = _main(capsys, 'solve', DEFAULT_WORKSPACE, '--solver', 'bc', '--threads',
                         '2', '--quiet', '--json')
    assert code == cli.EXIT_OK and json.loads(out)['solver'] == 'bc'


@pytest.mark.parametrize('option, value', [('--time-limit', '1e400'), ('--time-limit', 'inf'),
                                           ('--bearing-stddev', 'inf')])
def test_an_infinite_number_is_refused_as_not_finite(capsys, option, value):
    # '1e400: the time limit must be > 0 s' (it is > 0).
    command = (['solve', DEFAULT_WORKSPACE] if option == '--time-limit' else
               ['deploy', DEFAULT_WORKSPACE, 'p.json', '--output', 'd.json'])
    with pytest.raises(SystemExit) as exit_info:
        cli.main([str(a) for a in command] + [option, value])
    assert exit_info.value.code == cli.EXIT_INVALID
    assert 'and finite' in capsys.readouterr().err


def test_an_internal_error_with_a_message_of_several_lines_is_one_line(capsys, monkeypatch):
    # A library's multi-line message was printed as it was: several lines on stderr.
    def failing_solve(*args, **kwargs):
        raise RuntimeError('the back end failed:\n  line two\n  line three')

    monkeypatch.setattr(cli, 'solve', failing_solve)
    code, out, err = _main(capsys, 'solve', DEFAULT_WORKSPACE, '--quiet')
    assert code == cli.EXIT_INTERNAL and out == ''
    assert err.splitlines() == ['sensor-placement: internal error: RuntimeError: the back end '
                                'failed: line two line three']


@pytest.mark.parametrize('row', [[1.0, 2.0, 'x'], [1.0, 2.0, 0.5]])
def test_a_row_of_three_values_is_refused_not_cut_to_two(tmp_path, capsys, row):
    # [x, y, anything] was read as [x, y]: a heading given there was dropped unread.
    placement = _write(tmp_path / 'placement.json', [row, [3.0, 4.0]])
    code, out, err = _main(capsys, 'evaluate', DEFAULT_WORKSPACE, placement, '--quiet')
    assert code == cli.EXIT_INVALID and out == ''
    _one_error_line(err, 'sensor 0: expected [x, y], got three values', '{x, y, heading}')


@pytest.mark.parametrize('frame, hint', [('/map', " (use 'map')"), ('//a/b', " (use 'a/b')"),
                                         ('/', ''), ('/ map', '')])
def test_a_leading_slash_is_answered_with_a_usable_frame_id_or_none(frame, hint):
    # '/' was told to use '' and '/ map' to use ' map', neither a frame id.
    from sensor_placement_ros.core.naming import frame_id_problem
    assert frame_id_problem(frame) == f'{frame!r} starts with "/"; tf2 frame ids have none{hint}'


def test_deploy_frame_id_slash_gets_no_empty_suggestion(capsys):
    with pytest.raises(SystemExit) as exit_info:
        cli.main(['deploy', str(DEFAULT_WORKSPACE), 'p.json', '--output', 'd.json',
                  '--frame-id', '/'])
    assert exit_info.value.code == cli.EXIT_INVALID
    err = capsys.readouterr().err
    assert 'starts with "/"' in err and "use ''" not in err


@pytest.mark.parametrize('name, hint', [('/door', " (use 'door')"), ('/', '')])
def test_a_sensor_id_with_a_leading_slash_is_answered_with_a_usable_id_or_none(name, hint):
    # '/' was told to use '', which is no sensor id either.
    from sensor_placement_ros.core.naming import sensor_id_problem
    assert sensor_id_problem(name).endswith(f'id without one{hint}')


@pytest.mark.parametrize('value', ['true', '-5.0', '0.0', '"abc"', '1e999'])
def test_a_bad_constant_factor_guarantee_in_a_placement_file_is_refused(tmp_path, capsys, value):
    # true was read as 1 and -5, 0 or 'abc' replaced by U* without a word.
    room = _write(tmp_path / 'room.json', {
        'boundary': [[0, 0], [10, 0], [10, 10], [0, 10]], 'target_spacing': 2.0,
        'candidate_spacing': 2.5, 'model': 'gdop', 'max_uncertainty': 20.0})
    placement = tmp_path / 'cf.json'
    placement.write_text('{"algorithm": "constant_factor", "sensors": [[1, 1], [9, 1], [5, 9]], '
                         f'"guaranteed_uncertainty": {value}}}', encoding='utf-8')
    code, out, err = _main(capsys, 'evaluate', room, placement, '--quiet')
    assert code == cli.EXIT_INVALID and out == ''
    _one_error_line(err, 'guaranteed_uncertainty', 'must be a number > 0 and finite')


def test_deploy_refuses_a_backup_copy_that_would_overwrite_the_placement(tmp_path, capsys):
    # deploy ... net.json.bak --output net.json wrote the deployment's .bak copy over the
    # surveyed placement file it had read.
    placement = tmp_path / 'net.json.bak'
    text = json.dumps([[0, 0], [20, 0], [20, 12], [0, 12]])
    placement.write_text(text, encoding='utf-8')
    code, out, err = _main(capsys, 'deploy', DEFAULT_WORKSPACE, placement, '--allow-uncovered',
                           '--output', tmp_path / 'net.json')
    assert code == cli.EXIT_INVALID and out == ''
    _one_error_line(err, '--output .bak copy', 'is the placement file')
    assert placement.read_text(encoding='utf-8') == text
    assert not (tmp_path / 'net.json').exists()


def _limit_file_size_to(max_bytes: int):
    """Return a preexec_fn: files grow to at most ``max_bytes`` (EFBIG beyond, as a full disk)."""
    import resource
    import signal

    def limit() -> None:
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)     # EFBIG instead of a killed process
        resource.setrlimit(resource.RLIMIT_FSIZE, (max_bytes, max_bytes))
    return limit


def test_a_placement_that_cannot_be_written_in_full_leaves_the_old_file(tmp_path):
    # solve --output truncated the old file and wrote what fitted: a full disk left half a
    # JSON document where a good placement had been.  Now the old file stays as it was.
    room = _write(tmp_path / 'room.json', {
        'boundary': [[0, 0], [4, 0], [4, 4], [0, 4]], 'target_spacing': 1.0,
        'candidate_spacing': 2.0, 'model': 'range', 'max_uncertainty': 2.0})
    output = tmp_path / 'placement.json'
    old = json.dumps({'sensors': [[0.0, 0.0]], 'note': 'a placement of an earlier run'})
    output.write_text(old, encoding='utf-8')
    written = _run('solve', room, '--output', output, '--quiet')
    assert written.returncode == 0, written.stderr
    size = len(output.read_bytes())
    assert size > len(old) + 100
    output.write_text(old, encoding='utf-8')
    process = _run('solve', room, '--output', output, '--quiet',
                   preexec_fn=_limit_file_size_to(size - 100))
    assert process.returncode == 2      # an output that cannot be written, as before the solve
    _one_error_line(process.stderr, f'cannot write {output}', 'File too large')
    assert output.read_text(encoding='utf-8') == old
    assert sorted(p.name for p in tmp_path.iterdir()) == ['placement.json', 'room.json']
