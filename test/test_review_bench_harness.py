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

"""The benchmark harness, second review: warm-ups, whole result files, verdicts, children."""

import os
import sys

REPO_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
if REPO_ROOT not in sys.path:
    sys.path.insert(0, REPO_ROOT)

from benchmarks import bench_directional  # noqa: E402


def test_directional_times_no_first_solve_of_a_field_of_view(monkeypatch) -> None:
    """Each field of view solves the tiny warm-up room, untimed, before its timed rooms."""
    real_solve = bench_directional.solve
    solved = []

    def recording_solve(instance, **kwargs):
        solved.append((instance.name, round(instance.field_of_view_rad, 6)))
        return real_solve(instance, **kwargs)
    monkeypatch.setattr(bench_directional, 'solve', recording_solve)
    monkeypatch.setattr(bench_directional, 'QUICK_SEEDS', range(1))
    result = bench_directional.run(quick=True)
    assert len(result['rows']) == len(bench_directional.FIELDS_OF_VIEW_RAD)
    first_of_each = {}
    for name, field_of_view in solved:
        first_of_each.setdefault(field_of_view, name)
    assert len(first_of_each) == 3
    assert set(first_of_each.values()) == {'bench_uniform_12x16_seed0'}, solved
    assert [name for name, _ in solved].count('bench_uniform_65x80_seed0') == 3
