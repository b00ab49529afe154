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
The one-line errors of the package's commands: usage errors (exit code 2), and :func:`say`.

``sensor-placement``, ``placement_operator`` and the demo parse their options with
:class:`OneLineParser`; argparse's own ``error`` prints the whole usage text before its line.
"""

import argparse
import sys

from .core.files import write_to_stream

__all__ = ['EXIT_USAGE', 'OneLineParser', 'say']

#: The exit code of a usage error (argparse's, and every command's of this package).
EXIT_USAGE = 2


class OneLineParser(argparse.ArgumentParser):
    """An ArgumentParser whose usage errors are one line on stderr and exit code 2."""

    def error(self, message: str) -> None:
        """Print '<prog>: error: <message> (see --help)' and exit with EXIT_USAGE."""
        self.exit(EXIT_USAGE, f'{self.prog}: error: {message} (see --help)\n')


def say(line: str) -> None:
    """
    Print one line on stderr.

    A stderr whose reader is gone, or that cannot be written (a full disk), loses the line,
    not the command's exit code.
    """
    try:
        write_to_stream(sys.stderr, line + '\n')
    except OSError:
        pass
