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

"""The one parser of the package's commands: a usage error is one stderr line, exit 2."""

import pytest
from sensor_placement_ros import cli, demo, operator
from sensor_placement_ros.usage import EXIT_USAGE, OneLineParser


def test_a_usage_error_is_one_line_and_exit_code_2(capsys):
    parser = OneLineParser(prog='tool')
    parser.add_argument('--count', type=int)
    with pytest.raises(SystemExit) as stopped:
        parser.parse_args(['--count', 'x'])
    assert stopped.value.code == EXIT_USAGE == 2
    assert capsys.readouterr().err == \
        "tool: error: argument --count: invalid int value: 'x' (see --help)\n"


@pytest.mark.parametrize('build', [cli.build_parser, operator.build_parser, demo.build_parser])
def test_the_commands_and_their_subcommands_use_it(build, capsys):
    parser = build()
    assert isinstance(parser, OneLineParser)
    with pytest.raises(SystemExit) as stopped:
        parser.parse_args(['--no-such-option'])
    assert stopped.value.code == 2
    assert len(capsys.readouterr().err.splitlines()) == 1
    assert cli.EXIT_INVALID == EXIT_USAGE and operator.EXIT_USAGE == EXIT_USAGE
