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
scripts/setup.sh refuses a bad ``PYTHON`` with one clear line, before it touches anything.

The script runs from a copy in a temporary repository (it works on the repository it lies
in), so the project's own ``.venv`` is never touched; a bad ``PYTHON`` stops it before it
installs or builds anything.
"""

import os
from pathlib import Path
import shutil
import subprocess
import sys

import pytest

REPO = Path(__file__).resolve().parents[1]


def _repository_copy(tmp_path: Path, with_venv: bool) -> Path:
    """Return a repository holding scripts/setup.sh and, if asked, a working .venv python."""
    root = tmp_path / 'repo'
    (root / 'scripts').mkdir(parents=True)
    shutil.copy(REPO / 'scripts' / 'setup.sh', root / 'scripts' / 'setup.sh')
    if with_venv:
        python = root / '.venv' / 'bin' / 'python'
        python.parent.mkdir(parents=True)
        python.write_text(f'#!/bin/sh\nexec {sys.executable} "$@"\n', encoding='utf-8')
        python.chmod(0o755)
    return root


def _run_setup(root: Path, python: str) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHON=python)
    return subprocess.run(['bash', str(root / 'scripts' / 'setup.sh')], cwd=str(root), env=env,
                          stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                          stderr=subprocess.PIPE, text=True, timeout=60)


@pytest.mark.parametrize('python', ['/nonexistent/python3', 'python3.99', '/bin/true'])
@pytest.mark.parametrize('with_venv', [True, False], ids=['venv', 'no-venv'])
def test_a_bad_python_is_refused_with_one_clear_line(tmp_path, python, with_venv):
    # With a .venv present, a PYTHON that does not exist ended the script with bash's own
    # 'No such file or directory' (exit 127); /bin/true, which exits 0 to anything, passed
    # for a working Python ('.venv uses Python 3.11 but PYTHON is ', or, without a .venv,
    # 'could not create a virtual environment with pip (install python-venv)').
    root = _repository_copy(tmp_path, with_venv)
    before = sorted(path.relative_to(root) for path in root.rglob('*'))
    result = _run_setup(root, python)
    assert result.returncode == 1, result.stderr
    assert result.stderr.strip().splitlines() == [
        f'[setup] error: PYTHON={python} is not a working Python 3.10-3.13'], result.stderr
    assert sorted(path.relative_to(root) for path in root.rglob('*')) == before
