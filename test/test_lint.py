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
ament_flake8 and ament_pep257 with their Jazzy default configurations, plus license headers.

The checkers run as subprocesses from an empty working directory: ament_flake8 walks its
working directory looking for AMENT_IGNORE markers, which in the repository root would mean
walking all of ``.venv``.

"""

import glob
import os
import subprocess
import sys

import pytest

REPO_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CHECKED_DIRS = ('sensor_placement_ros', 'test', 'benchmarks', 'scripts', 'launch')
LICENSE_LINES = [
    '# Copyright 2026 The sensor_placement_ros authors',
    '#',
    '# Licensed under the Apache License, Version 2.0 (the "License");',
]


def _python_files() -> list:
    files = [os.path.join(REPO_ROOT, 'setup.py')]
    for directory in CHECKED_DIRS:
        files += glob.glob(os.path.join(REPO_ROOT, directory, '**', '*.py'), recursive=True)
    return sorted(files)


def _run_checker(tool: str, paths: list, cwd: str) -> subprocess.CompletedProcess:
    script = os.path.join(os.path.dirname(sys.executable), tool)
    return subprocess.run(
        [sys.executable, script, *paths], cwd=cwd, stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT, text=True, timeout=300)


def _problems(output: str) -> str:
    """Keep the lines that name a file (the findings), drop the 'checking ...' chatter."""
    lines = [line for line in output.splitlines()
             if line.startswith(REPO_ROOT) or line.startswith('  ')]
    return '\n'.join(lines) or output


@pytest.mark.parametrize('tool', ['ament_flake8', 'ament_pep257'])
def test_ament_linter(tool, tmp_path):
    result = _run_checker(tool, _python_files(), cwd=str(tmp_path))
    assert result.returncode == 0, f'{tool} found problems:\n{_problems(result.stdout)}'


def test_flake8_uses_the_jazzy_configuration(tmp_path):
    """The checker really runs its plugins: a file breaking the Jazzy rules is reported."""
    bad = tmp_path / 'bad.py'
    bad.write_text('import os, sys\nx = "double quotes"\nid = 1\n' + '#' * 100 + '\n')
    result = _run_checker('ament_flake8', [str(bad)], cwd=str(tmp_path))
    assert result.returncode == 1
    for code in ('E401', 'Q000', 'A001', 'E501', 'F401'):
        assert code in result.stdout, result.stdout


def test_pep257_uses_the_jazzy_configuration(tmp_path):
    """D213 is on (summary on the second line), D212 is off."""
    bad = tmp_path / 'bad.py'
    bad.write_text('"""Summary.\n\nMore.\n"""\n')
    result = _run_checker('ament_pep257', [str(bad)], cwd=str(tmp_path))
    assert result.returncode == 1
    assert 'D213' in result.stdout and 'D212' not in result.stdout, result.stdout


def test_every_python_file_has_the_license_header():
    missing = []
    for path in _python_files():
        with open(path, encoding='utf-8') as handle:
            text = handle.read()
        lines = text.splitlines()
        if lines and lines[0].startswith('#!'):
            lines = lines[1:]
        if text.strip() and lines[:len(LICENSE_LINES)] != LICENSE_LINES:
            missing.append(os.path.relpath(path, REPO_ROOT))
    assert not missing, 'missing the license header:\n' + '\n'.join(missing)
