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
The README's "From Python" example runs and prints what the README says it prints.

The example's block is taken from README.md as it stands and run in a fresh interpreter; the
printed status line must be the one the README quotes, and the checker's counts and worst U
must be the ones its prose gives (a change in the planners' choice among equal placements
had changed them without a word: 16.62 and '14 of 1,220' became 14.14 and none).
"""

import itertools
from pathlib import Path
import re
import subprocess
import sys

import numpy as np

from sensor_placement_ros.core.coverage import build_coverage
from sensor_placement_ros.core.placement import solve

REPO = Path(__file__).resolve().parents[1]


def _example_and_prose() -> tuple:
    """Return (the python block after '### From Python', the text after it to the next ###)."""
    text = (REPO / 'README.md').read_text(encoding='utf-8')
    section = text.split('\n### From Python\n', 1)[1].split('\n### ', 1)[0]
    _, block = section.split('```python\n', 1)
    code, prose = block.split('```\n', 1)
    return code, prose


def test_the_from_python_example_prints_what_the_readme_says():
    code, prose = _example_and_prose()
    result = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                            timeout=300, cwd=REPO)
    assert result.returncode == 0, result.stderr
    status_line, check_line = result.stdout.strip().splitlines()[-2:]
    prose = ' '.join(prose.split())     # line breaks of the Markdown source as spaces
    assert f'this prints `{status_line}`' in prose, (status_line, prose[:300])
    counts = re.search(r'(\d+) of (\d+) points uncovered .* worst U where a pair exists = '
                       r'([0-9.]+)', check_line)
    assert counts, check_line
    uncovered, total, worst = int(counts.group(1)), int(counts.group(2)), counts.group(3)
    said = 'none of' if uncovered == 0 else f'{uncovered} of'
    assert f'{said} the {total:,} points' in prose, (check_line, prose[:400])
    assert f'where a pair exists is {worst};' in prose, (check_line, prose[:400])


def test_the_example_has_one_optimal_placement_so_its_printed_line_is_the_only_answer():
    # The README's line holds under any numpy (1.26's rounding had led the solver to another of
    # 70 four-camera optima at U* = 20) only if the optimum is unique: every 3-subset fails,
    # exactly one 4-subset covers every target, and it is the one the example prints.
    code, _ = _example_and_prose()
    setup = code.split('\nresult = solve(', 1)[0]
    namespace: dict = {}
    exec(compile(setup, 'README.md', 'exec'), namespace)
    instance = namespace['instance']
    coverage = build_coverage(instance)
    count = len(instance.candidates)
    first, second = np.triu_indices(count, 1)
    valid = np.zeros((len(instance.targets), count, count), dtype=bool)
    valid[:, first, second] = coverage.pair_valid(
        np.arange(len(instance.targets))[:, None], first[None, :], second[None, :])
    valid |= valid.transpose(0, 2, 1)

    def covering(size: int) -> list:
        return [subset for subset in itertools.combinations(range(count), size)
                if valid[:, subset][:, :, subset].any(axis=(1, 2)).all()]

    assert covering(3) == []
    only = covering(4)
    assert len(only) == 1, only
    result = solve(instance, algorithm='auto', time_limit_s=30.0)
    assert sorted(result.candidate_indices.tolist()) == list(only[0])
