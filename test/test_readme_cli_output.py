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
The README's sample output of ``sensor-placement solve`` on the built-in floor plan is true.

The block had gone stale without a word (a worst U of 68.33 m^2 on the verification grid and
53 uncovered points, where the CLI printed 84.69 and 56 after the checker's grid changed).
Every line must be the CLI's own, except the solve time and the sensor rows the README leaves
out ("...").
"""

from pathlib import Path
import subprocess
import sys

REPO = Path(__file__).resolve().parents[1]
INTRO = 'On the built-in floor plan this prints (the sensor table shortened here):'


def _readme_block() -> list:
    """Return the lines of the text block after the README's INTRO line."""
    text = (REPO / 'README.md').read_text(encoding='utf-8')
    after = text.split(INTRO, 1)[1]
    return after.split('```text\n', 1)[1].split('```', 1)[0].splitlines()


def test_the_readme_quotes_what_solve_prints_on_the_built_in_floor_plan():
    said = _readme_block()
    run = subprocess.run([sys.executable, '-m', 'sensor_placement_ros.cli', 'solve',
                          'config/default_workspace.yaml'], capture_output=True, text=True,
                         timeout=300, cwd=REPO)
    assert run.returncode == 0, run.stderr
    printed = run.stdout.splitlines()
    assert printed[0] == said[0] and said[0].startswith('Instance '), (printed, said)
    skipped = said.index('  ...')
    # The rows before the '...' open the table, the rows after it close it.
    head, tail = said[:skipped], said[skipped + 1:]
    assert printed[:len(head)] == head, (printed, said)
    table_end = next(index for index, line in enumerate(printed)
                     if line.startswith('Worst-case U'))
    closing = [line for line in tail if not line.startswith('Solve time')]
    rows_after = [line for line in closing if line.startswith('  cam_')]
    assert printed[table_end - len(rows_after):table_end] == rows_after, (printed, said)
    rest = [line for line in printed[table_end:] if not line.startswith('Solve time')]
    assert rest == closing[len(rows_after):], (printed, said)
