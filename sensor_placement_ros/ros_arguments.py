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
What is wrong with a process's ROS arguments or ROS_DOMAIN_ID, on one line.

rcl refuses a ``--ros-args`` rule it cannot parse (``-p name:=`` with the value lost to shell
quoting, ``-r x``, a params file that does not exist) and an unknown ROS argument with an
exception whose text runs on to rcl's source locations, or with a traceback from
``rclpy.init``; Fast DDS stops on a domain id above MAX_DOMAIN_ID with port errors only.
placement_node and placement_operator report each as one line and exit 2.
"""

import re
from typing import Mapping, Optional

from rclpy.impl.implementation_singleton import rclpy_implementation

__all__ = ['MAX_DOMAIN_ID', 'arguments_problem', 'domain_problem', 'rcl_message']

#: Largest ROS_DOMAIN_ID the DDS ports allow (Fast DDS refuses the next ones' ports).
MAX_DOMAIN_ID = 232
#: The white space C's ``isspace`` knows, which ``strtoul`` skips before a number.
_C_SPACE = ' \t\n\v\f\r'


def domain_problem(environment: Mapping[str, str]) -> Optional[str]:
    """
    Return the usage error of an invalid ROS_DOMAIN_ID in ``environment``, else None.

    Unset or empty is the default domain.  Only a decimal number from 0 to MAX_DOMAIN_ID
    without leading zeros is let through, with white space round it where rcl takes it
    (not after a 0).  rcl reads the value with C's ``strtoul`` in base 0: ``010`` is octal,
    domain 8, without a word; ``08`` and ``'0 '`` are RCLErrors; -1 is the default domain 0.
    A non-number is refused with a traceback, and Fast DDS stops on an id above
    MAX_DOMAIN_ID (exit 1, its port errors only): each is one line here.
    """
    text = environment.get('ROS_DOMAIN_ID', '')
    if not text:
        return None
    number = text.strip(_C_SPACE)
    octal = len(number) > 1 and number.startswith('0')
    if number.isascii() and number.isdigit() and not octal and int(number) <= MAX_DOMAIN_ID \
            and not (number == '0' and text != text.rstrip(_C_SPACE)):
        return None
    return (f'environment variable ROS_DOMAIN_ID {text!r}: must be an integer from 0 to '
            f'{MAX_DOMAIN_ID}' + (' without leading zeros (rcl reads 010 as octal: domain 8)'
                                  if octal and number.isascii() and number.isdigit() else ''))


def rcl_message(error: BaseException) -> str:
    """
    Return the first sentence of an rcl error, without rcl's source locations.

    "failed to initialize rcl: Couldn't parse remap rule: '-r x'. Error: ..., at
    /project/src/rcl/arguments.c:380" gives "failed to initialize rcl: Couldn't parse remap
    rule: '-r x'".
    """
    return re.split(r'\. Error:|, at /', ' '.join(str(error).split()))[0]


def arguments_problem(error: BaseException) -> Optional[str]:
    """
    Return the one-line message of rcl's refusal of the ROS arguments, else None.

    ``error`` is what ``rclpy.init`` or ``rclpy.utilities.remove_ros_args`` raised: an
    unknown ROS argument ("unknown ROS arguments: ['--bogus']") or an RCLError (a rule rcl
    cannot parse, a bad ROS_DOMAIN_ID); anything else gives None.
    """
    if isinstance(error, rclpy_implementation.UnknownROSArgsError):
        return f'unknown ROS arguments: {error}'
    if isinstance(error, rclpy_implementation.RCLError):
        return rcl_message(error)
    return None
