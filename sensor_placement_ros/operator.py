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
``placement_operator``: call placement_node's services and watch its network without ros2cli.

::

    placement_operator compute config/default_workspace.yaml [--algorithm greedy]
                               [--no-deploy] [--time-limit 10.0] [--frame-id map]
    placement_operator plan config/default_workspace.yaml [the options of compute] [--quiet]
    placement_operator localize --ids cam_00 cam_03 --bearings 0.1 2.3 [--stddevs 0.01 0.01]
    placement_operator assign 4.0 2.5
    placement_operator echo [--once] [--timeout 10.0]
    placement_operator --namespace floor1 echo --once
    placement_operator status
    placement_operator status --ros-args -r __ns:=/floor1

``--namespace``, ``--node-name`` and ``--timeout`` go before the command or after it (given
after it, they win).  Responses and messages are printed as YAML the way ``ros2 topic echo``
prints them (field names in order, nested, ``---`` after each message).  The exit code is 0
on success, 1 when the service answered with a failure (one line on stderr: the RESULT_* name
and the message) or stdout cannot be written (a full disk),
3 when the service or the topic did not answer in time or its node went away before it
answered (it stopped, crashed or restarted: a second after it exits, about 20 s after a
SIGKILL, when DDS gives it up), 2 for a usage error (an invalid
``--namespace``, ``--node-name``, ``--topic``, ``--ros-args`` or ``ROS_DOMAIN_ID`` too, and
an environment rcl cannot start in, such as a ``ROS_STATIC_PEERS`` host that does not resolve),
130 when Ctrl-C stops a command before its answer (143 for SIGTERM, 129 for SIGHUP; ``echo``
stops with 0).
``plan`` sends the same request as a ``plan_placement`` goal: its feedback (stage, elapsed
time, the solver's progress) goes to stderr line by line unless ``--quiet``, Ctrl-C (SIGTERM,
SIGHUP unless ignored as under nohup) cancels the goal (the node stops the solve and deploys
nothing) and the result is printed as compute's response is; a canceled goal exits 1 with
RESULT_CANCELED, and so does any goal the server did not end SUCCEEDED, whatever its result
says.  A goal the node takes only after ``--timeout`` is canceled when it does
(exit 3).  ROS arguments
after ``--ros-args`` apply (``-r __ns:=/floor1`` as ``--namespace floor1``, remaps, ...).
``compute`` waits three times the solver time limit plus 60 s for the answer: ``--time-limit``,
else the node's ``time_limit`` parameter (30 s when it cannot be read).  ``status``
prints the node's next statuses on ``/diagnostics`` (network, planner, queries, parameters)
and exits 0 when all are OK, 1 when one is WARN or ERROR (one stderr line each), 3 when none
arrive.
"""

if __name__ == '__main__':
    # python -m sensor_placement_ros.operator: a Ctrl-C while this module imports yaml (and
    # the rest) is the one line and exit 130 of one in main's imports (entry_points' guard).
    import sys
    from sensor_placement_ros import entry_points
    sys.exit(entry_points.operator())

import argparse
import contextlib
import math
import os
import signal
import sys
from typing import Any, Callable, Iterator, List, Optional, Sequence, Set, Tuple, Union
import warnings

import yaml

from .core.files import reader_gone, write_to_stream
from .usage import EXIT_USAGE, OneLineParser, say as _say

__all__ = ['main', 'build_parser']

EXIT_OK = 0
EXIT_FAILED = 1
# EXIT_USAGE = 2 (from .usage)
EXIT_TIMEOUT = 3
#: A command other than echo interrupted by Ctrl-C (128 + SIGINT, as shells report it); by
#: SIGTERM or SIGHUP it is 128 + that signal's number (143, 129).
EXIT_INTERRUPTED = 130


class _Timeout(Exception):
    """A service or topic did not answer in time."""


#: How long the server of a request must be missing from the ROS graph before the request is
#: given up [s] (a node that exits is missing within a second; one that is SIGKILLed only
#: once DDS's participant lease runs out, 20 s with Fast DDS).
SERVER_GONE_S = 1.0
#: How often a wait looks at the ROS graph for the server [s].
SERVER_CHECK_S = 0.5


class _ServerWatch:
    """
    Tell whether the server a request went to is gone: stopped, crashed, or restarted.

    ``is_ready``: the client's ``service_is_ready`` (or the action client's
    ``server_is_ready``); ``service``: the fully qualified name of the service whose reply is
    awaited.  A restarted node is ready again at once, but its reply writer is another one:
    the writers of ``rr<service>Reply`` (the mangled name of the DDS middlewares) when the
    request was sent are remembered, and the server counts as gone once none of them is
    left.  Where that topic is not in the graph, readiness alone decides.
    """

    def __init__(self, node: Any, is_ready: Any, service: str, gone_message: str) -> None:
        import time
        self._node = node
        self._is_ready = is_ready
        self._topic = f'rr{service}Reply'
        self.gone_message = gone_message
        self._writers = self._reply_writers()
        self._missing_since: Optional[float] = None
        self._next_check = time.monotonic() + SERVER_CHECK_S

    def _reply_writers(self) -> set:
        try:
            return {bytes(info.endpoint_gid) for info in
                    self._node.get_publishers_info_by_topic(self._topic, no_mangle=True)}
        except Exception:  # noqa: B902 - a middleware without this topic: readiness only
            return set()

    def check(self) -> None:
        """Raise _Timeout with ``gone_message`` once the server was gone SERVER_GONE_S."""
        import time
        now = time.monotonic()
        if now < self._next_check:
            return
        self._next_check = now + SERVER_CHECK_S
        if self._is_ready() and (not self._writers or self._writers & self._reply_writers()):
            self._missing_since = None
        elif self._missing_since is None:
            self._missing_since = now
        elif now - self._missing_since >= SERVER_GONE_S:
            raise _Timeout(self.gone_message)


def build_parser() -> argparse.ArgumentParser:
    """Return the command-line parser."""
    parser = OneLineParser(
        prog='placement_operator',
        description='Call placement_node (compute_placement, localize, get_assignment) and '
                    'print its deployed network, without ros2cli.')
    _add_common_arguments(parser, {'namespace': '', 'node_name': 'placement_node',
                                   'timeout': None})
    # The same options after the command (echo --once --timeout 5): given there, they win.
    common = argparse.ArgumentParser(add_help=False)
    _add_common_arguments(common, {})
    commands = parser.add_subparsers(dest='command', required=True, parser_class=OneLineParser)
    compute = commands.add_parser('compute', parents=[common],
                                  help='compute (and deploy) a placement for an instance file')
    _add_placement_arguments(compute)
    plan = commands.add_parser('plan', parents=[common],
                               help='compute (and deploy) a placement as a plan_placement '
                                    'goal: feedback, Ctrl-C cancels')
    _add_placement_arguments(plan)
    plan.add_argument('--quiet', action='store_true', help='do not print the feedback')
    localize = commands.add_parser('localize', parents=[common],
                                   help='triangulate from bearings')
    localize.add_argument('--ids', nargs='+', required=True, help='sensor ids, e.g. cam_00')
    localize.add_argument('--bearings', nargs='+', type=float, required=True,
                          help='bearing of each ray sensor -> robot [rad]')
    localize.add_argument('--stddevs', nargs='*', type=float, default=[],
                          help='1-sigma noise of each bearing [rad] (default: per sensor)')
    localize.add_argument('--frame-id', default='', help='frame of the bearings (default: '
                                                         'the network frame)')
    localize.add_argument('--camera-frames', action='store_true',
                          help="each bearing is from its camera's heading (the x axis of its "
                               "frame on /tf_static), not from the network frame's x axis")
    localize.add_argument('--network-id', default='',
                          help='network_id the ids come from (default: any network)')
    assign = commands.add_parser('assign', parents=[common],
                                 help='which sensor pair serves a position best')
    assign.add_argument('x', type=float, help='x [m]')
    assign.add_argument('y', type=float, help='y [m]')
    assign.add_argument('--frame-id', default='', help='frame of the position')
    assign.add_argument('--network-id', default='',
                        help='network_id the caller knows (default: any network)')
    echo = commands.add_parser('echo', parents=[common],
                               help='print the deployed network (deployed_sensors)')
    echo.add_argument('--once', action='store_true', help='print one message and exit')
    echo.add_argument('--topic', default='deployed_sensors',
                      help='deployed_sensors (default) or placement_markers')
    commands.add_parser('status', parents=[common],
                        help='print the statuses of the node on /diagnostics (exit 1 when '
                             'one is not OK)')
    return parser


def _add_common_arguments(parser: argparse.ArgumentParser, defaults: dict) -> None:
    """
    Add --namespace, --node-name and --timeout, with ``defaults`` (by destination).

    Without a default an option is left out of the result unless given (so that, given
    after the command, it replaces the value given or defaulted before it).
    """
    def default(key: str) -> Any:
        return defaults.get(key, argparse.SUPPRESS)

    parser.add_argument('--namespace', default=default('namespace'),
                        help='namespace of the placement_node (e.g. floor1); default: none')
    parser.add_argument('--node-name', default=default('node_name'),
                        help='name of the placement_node, relative to --namespace or '
                             'absolute (default: placement_node); its '
                             'time_limit sets how long compute waits, status reads its '
                             'statuses')
    parser.add_argument('--timeout', type=_seconds, default=default('timeout'),
                        help='seconds to wait for the service or the first message '
                             '(default: 10, echo without --once: for ever; compute also '
                             'waits for its time limit; echo: 0 waits for ever, and only '
                             'the first message is awaited)')


def _seconds(text: str, finite: bool = False) -> float:
    """Return ``--timeout``'s value: seconds >= 0, not NaN (inf: no limit, unless ``finite``)."""
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not value >= 0.0 or (finite and math.isinf(value)):
        raise argparse.ArgumentTypeError(
            f'must be a {"finite " if finite else ""}number of seconds >= 0'
            f'{" (0: the node parameter)" if finite else ""}, got {text!r}')
    return value


def _time_limit(text: str) -> float:
    """Return ``--time-limit``'s value: a finite number of seconds >= 0 (0: the node's)."""
    return _seconds(text, finite=True)


def _add_placement_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the arguments of compute and plan."""
    parser.add_argument('instance_file', help='instance file, YAML or JSON (see the README)')
    parser.add_argument('--algorithm', default='',
                        help='auto, exact, greedy or constant_factor (default: node parameter)')
    parser.add_argument('--time-limit', type=_time_limit, default=0.0,
                        help='solver time limit [s] (default: the node parameter)')
    parser.add_argument('--no-deploy', action='store_true',
                        help='only report the placement; keep the deployed network')
    parser.add_argument('--frame-id', default='', help='frame of the instance (default: '
                                                       'the node frame_id)')


#: DiagnosticStatus levels by their byte value.
_LEVELS = {0: 'OK', 1: 'WARN', 2: 'ERROR', 3: 'STALE'}


class _Operator:
    """A private rclpy context with one node, for one command."""

    def __init__(self, namespace: str, command_line: Sequence[str] = ('placement_operator',),
                 ros_signal_handlers: bool = True) -> None:
        """
        ``command_line``: all of it; rcl takes its ``--ros-args ...`` (remaps, __ns, ...).

        ``ros_signal_handlers`` False leaves Ctrl-C to Python (KeyboardInterrupt) with the
        context still usable, so that ``plan`` can cancel its goal.
        """
        import rclpy
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.signals import SignalHandlerOptions
        self._rclpy = rclpy
        self.context = Context()
        rclpy.init(args=list(command_line), context=self.context,
                   signal_handler_options=None if ros_signal_handlers
                   else SignalHandlerOptions.NO)
        try:
            with warnings.catch_warnings():
                # (a node rcl cannot create also warns that its rosout publisher cannot be
                # finalized: noise next to the RCLError, which main reports)
                warnings.simplefilter('ignore', RuntimeWarning)
                self.node = rclpy.create_node('placement_operator',
                                              namespace=namespace or None,
                                              context=self.context)
        except BaseException:
            rclpy.try_shutdown(context=self.context)   # (a name rcl refuses, say)
            raise
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        self._rclpy.try_shutdown(context=self.context)

    def node_time_limit(self, node_name: str, timeout_s: float) -> float:
        """Return the node's time_limit parameter [s] (ASSUMED_TIME_LIMIT_S if unreadable)."""
        from rcl_interfaces.srv import GetParameters
        try:
            response = self.call(GetParameters, f'{node_name}/get_parameters',
                                 GetParameters.Request(names=['time_limit']),
                                 min(timeout_s, 5.0), min(timeout_s, 5.0))
            value = float(response.values[0].double_value)
        except (_Timeout, IndexError):
            return ASSUMED_TIME_LIMIT_S
        return value if math.isfinite(value) and value > 0.0 else ASSUMED_TIME_LIMIT_S

    def spin_until(self, future: Any, timeout_s: float,
                   watch: Optional[_ServerWatch] = None) -> bool:
        """
        Spin until ``future`` is done or ``timeout_s`` passed (in short rounds, for Ctrl-C).

        A Ctrl-C that _INTERRUPTS holds is raised here, between two rounds, and so is the
        _Timeout of a ``watch`` whose server is gone.
        """
        import time
        deadline = time.monotonic() + timeout_s
        _INTERRUPTS.check()
        while not future.done() and time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=min(0.1, max(0.0, deadline - time.monotonic())))
            _INTERRUPTS.check()
            if watch is not None and not future.done():
                watch.check()
        return future.done()

    def call(self, service_type: Any, name: str, request: Any, timeout_s: float,
             answer_timeout_s: Union[float, Callable[[], float]]) -> Any:
        """
        Call service ``name``: wait ``timeout_s`` for it, then ``answer_timeout_s`` for the answer.

        ``answer_timeout_s`` may be a function, called once the service is there.
        """
        client = self.node.create_client(service_type, name)
        full_name = self.node.resolve_service_name(name)
        if not client.wait_for_service(timeout_sec=timeout_s):
            raise _Timeout(f'service {full_name} is not available after {timeout_s:g} s' +
                           _unmatched(_server_types(self.node, full_name), service_type,
                                      _NOT_RUNNING))
        if callable(answer_timeout_s):
            answer_timeout_s = answer_timeout_s()
        future = client.call_async(request)
        watch = _ServerWatch(self.node, client.service_is_ready, full_name,
                             f'service {full_name} went away before it answered (the node '
                             f'stopped or restarted?)')
        if not self.spin_until(future, answer_timeout_s, watch):
            future.cancel()
            raise _Timeout(f'service {full_name} gave no answer within '
                           f'{answer_timeout_s:g} s')
        return future.result()


#: The likely cause of a missing service or action, for its error line.
_NOT_RUNNING = ' (is placement_node running, in this ROS_DOMAIN_ID and namespace?)'


def _unmatched(types: Set[str], interface: Any, otherwise: str) -> str:
    """
    Return the end of the line of a service, action or topic that did not answer: why.

    ``types``: those of its servers (publishers) in the ROS graph.  Servers of other types
    only (a program of another package under placement_node's names) never match this
    client, so they are named; else ``otherwise``, the likely cause.
    """
    package, kind = interface.__module__.split('.')[:2]
    expected = f'{package}/{kind}/{interface.__name__}'
    if not types or expected in types:
        return otherwise
    return f': it is a {", ".join(sorted(types))} there, not a {expected} (another program ' \
           f'under that name?)'


def _server_types(node: Any, name: str, action: bool = False) -> Set[str]:
    """Return the types of the servers of service (or action) ``name`` in the ROS graph."""
    from rclpy.action import get_action_server_names_and_types_by_node
    types: Set[str] = set()
    for node_name, namespace in node.get_node_names_and_namespaces():
        try:
            found = get_action_server_names_and_types_by_node(node, node_name, namespace) \
                if action else node.get_service_names_and_types_by_node(node_name, namespace)
        except Exception:  # noqa: B902 - a node gone since the listing: none of its types
            continue
        types.update(kind for server, kinds in found if server == name for kind in kinds)
    return types


def _publisher_types(node: Any, topic: str) -> Set[str]:
    """Return the types of the publishers of ``topic`` in the ROS graph."""
    return {info.topic_type for info in node.get_publishers_info_by_topic(topic)}


#: The solver time limit [s] compute assumes when the node's time_limit cannot be read.
ASSUMED_TIME_LIMIT_S = 30.0


class _Unwritable(Exception):
    """Stdout cannot be written (a full disk): one line on stderr, exit 1."""


def _emit(text: str) -> bool:
    """
    Write ``text`` to stdout and flush it.

    Return False when its reader is gone (a closed pipe: ``| head`` has read enough, or a
    ``| tee`` ended by the same Ctrl-C): the stream then goes to /dev/null, so that the
    command carries on (plan still cancels its goal) and nothing fails at exit.  Any other
    failure to write (a full disk) is an :class:`_Unwritable`.  Lines on stderr go through
    :func:`usage.say <sensor_placement_ros.usage.say>`, which the same failure only silences.
    """
    try:
        return write_to_stream(sys.stdout, text)
    except OSError as error:
        raise _Unwritable(f'cannot write to stdout: {error.strerror or error}') from None


def _print_response(response: Any) -> None:
    from sensor_placement_ros.conversions import message_to_yaml
    _emit(message_to_yaml(response) + '---\n')


def _report(service_type: Any, what: str, response: Any) -> int:
    from sensor_placement_ros.conversions import result_name
    _print_response(response)
    if response.success:
        return EXIT_OK
    _say(f'{what} failed: {result_name(service_type, response.result)}: {response.message}')
    return EXIT_FAILED


def _placement_request(args: argparse.Namespace) -> Optional[Any]:
    """
    Return the ComputePlacement request of compute/plan (None: one line on stderr).

    The file is read and its format checked as ``sensor-placement`` checks it (a key given
    twice, a boolean for a number, an explicit candidate listed twice, ... are refused), so
    that a file the CLI refuses is not deployed; its model set-up may rely on the node's.
    """
    from sensor_placement_ros.conversions import instance_dict_to_request
    from sensor_placement_ros.core.errors import SensorPlacementError
    from sensor_placement_ros.core.instance import check_instance_format, read_document
    try:
        data = read_document(args.instance_file, 'instance file',
                             '; an instance file holds one mapping')
        check_instance_format(data)     # the model and the node's limits: the node's
        request = instance_dict_to_request(data, algorithm=args.algorithm,
                                           time_limit_s=args.time_limit,
                                           deploy=not args.no_deploy, frame_id=args.frame_id)
    except SensorPlacementError as error:
        message = ' '.join(str(error).split())
        if args.instance_file not in message:
            message = f'{args.instance_file}: {message}'
        _say(message)
        return None
    if isinstance(data, dict) and data.get('include_boundary_vertices') is False:
        _say('warning: include_boundary_vertices: false cannot be sent over the service; '
             'the node adds the boundary corners to generated targets')
    return request


def _answer_timeout(operator: _Operator, args: argparse.Namespace, timeout_s: float) -> float:
    """Return how long compute/plan wait for the answer: 3 x the time limit + 60 s."""
    time_limit = args.time_limit if args.time_limit > 0.0 else \
        operator.node_time_limit(args.node_name, timeout_s)
    return 3.0 * time_limit + 60.0


def _compute(operator: _Operator, args: argparse.Namespace, timeout_s: float) -> int:
    from sensor_placement_interfaces.srv import ComputePlacement
    request = _placement_request(args)
    if request is None:
        return EXIT_FAILED
    # (the node's time limit is read once the service is there: --timeout is the whole wait)
    response = operator.call(ComputePlacement, 'compute_placement', request, timeout_s,
                             lambda: _answer_timeout(operator, args, timeout_s))
    return _report(ComputePlacement, 'compute_placement', response)


#: How long plan waits for the result of a goal it canceled [s].
CANCEL_WAIT_S = 30.0


def _plan(operator: _Operator, args: argparse.Namespace, timeout_s: float) -> int:
    """Send a plan_placement goal; print its feedback; Ctrl-C cancels it."""
    from rclpy.action import ActionClient
    from sensor_placement_interfaces.action import PlanPlacement
    from sensor_placement_ros.conversions import request_to_goal
    request = _placement_request(args)
    if request is None:
        return EXIT_FAILED
    client = ActionClient(operator.node, PlanPlacement, 'plan_placement')
    name = operator.node.resolve_service_name('plan_placement')   # (actions resolve alike)
    if not client.wait_for_server(timeout_sec=timeout_s):
        raise _Timeout(f'action {name} is not available after {timeout_s:g} s' +
                       _unmatched(_server_types(operator.node, name, action=True),
                                  PlanPlacement, _NOT_RUNNING))
    answer_timeout = _answer_timeout(operator, args, timeout_s)

    def on_feedback(message: Any) -> None:
        feedback = message.feedback
        if not args.quiet:
            _say(f'plan_placement [{feedback.elapsed_s:7.1f} s] {feedback.stage}: '
                 f'{feedback.message}')

    # From here on a Ctrl-C waits for the next round of a spin: raised inside rclpy (between
    # sending a request and filing its future, in the middle of handling a response) it
    # would lose the goal's acceptance or result, and with it the cancel.
    with _INTERRUPTS.holding():
        return _plan_goal(operator, client, request_to_goal(request), name, timeout_s,
                          answer_timeout, on_feedback)


def _plan_goal(operator: _Operator, client: Any, goal_message: Any, name: str,
               timeout_s: float, answer_timeout: float, on_feedback: Any) -> int:
    """Send the goal of plan, wait for its result; cancel it on Ctrl-C or a timeout."""
    goal = _Goal(operator, client.send_goal_async(goal_message, feedback_callback=on_feedback),
                 client, name)
    try:
        if not operator.spin_until(goal.sent, timeout_s):
            # The node may still take it: wait for its answer and cancel what it accepts,
            # so that a goal nobody waits for cannot run on and deploy.
            raise _Timeout(f'action {name} did not take the goal within {timeout_s:g} s; '
                           f'{_cancel_late_goal(operator, goal)}')
        if not goal.accepted():
            _say(_REJECTED)
            return EXIT_FAILED
        if not operator.spin_until(goal.result, answer_timeout, goal.watch):
            # Nobody waits for it any more: it must not run on and deploy.
            goal.cancel_and_wait()
            raise _Timeout(f'action {name} gave no result within {answer_timeout:g} s; '
                           f'{_cancel_outcome(goal.result)}')
    except KeyboardInterrupt as interrupt:
        _say(f'plan_placement: {_cause(interrupt)}, canceling the goal')
        try:
            if not (goal.sent.done() or operator.spin_until(goal.sent, CANCEL_WAIT_S)):
                raise _Timeout(f'action {name} did not take the goal within '
                               f'{CANCEL_WAIT_S:g} s; {_NOT_CANCELED}')
            if not goal.accepted():
                _say(_REJECTED)
                return EXIT_FAILED
            if not goal.cancel_and_wait():
                raise _Timeout(f'action {name} gave no result within {CANCEL_WAIT_S:g} s '
                               f'of the cancel')
        except KeyboardInterrupt:
            if goal.cancel_sent:
                _say('plan_placement: Ctrl-C again; the cancel was sent, its result not '
                     'awaited')
            else:
                _say(f'plan_placement: Ctrl-C again before the node took the goal; '
                     f'{_NOT_CANCELED}')
            return EXIT_FAILED
    return _report_goal(goal.result.result())


def _report_goal(response: Any) -> int:
    """
    Print a goal's result; exit 0 only when the goal SUCCEEDED and its result says success.

    The goal's status is the action server's verdict, so a goal it ABORTED or CANCELED fails
    whatever its result holds: placement_node's own have a failed result with its RESULT_*
    and message, which the stderr line gives as ``compute`` gives a refusal; for a result
    that says success, or has no message (rclpy aborts a goal whose execute callback raised
    with an empty result, whose ``result`` 0 reads RESULT_OPTIMAL), the line names the status.
    """
    from action_msgs.msg import GoalStatus
    from sensor_placement_interfaces.action import PlanPlacement
    from sensor_placement_ros.conversions import result_name
    result = response.result
    if response.status == GoalStatus.STATUS_SUCCEEDED or (not result.success and
                                                          result.message):
        return _report(PlanPlacement, 'plan_placement', result)
    _print_response(result)
    status = _status_name(response.status)
    if result.success:
        _say(f'plan_placement failed: the goal ended {status}, though its result says '
             f'success: {result_name(PlanPlacement, result.result)}: {result.message}')
    else:
        _say(f'plan_placement failed: the goal ended {status} with an empty result (the '
             f'action server failed?)')
    return EXIT_FAILED


def _status_name(status: int) -> str:
    """Return a GoalStatus value's name: ABORTED, CANCELED, ... (``status N`` if unknown)."""
    from action_msgs.msg import GoalStatus
    for name in dir(GoalStatus):
        if name.startswith('STATUS_') and getattr(GoalStatus, name) == status:
            return name[len('STATUS_'):]
    return f'status {status}'


_REJECTED = 'plan_placement failed: the goal was rejected'
#: What is true of a goal the node had not taken when plan gave up on it.
_NOT_CANCELED = 'no cancel could be sent: if the node takes it, it runs and may deploy'


class _Goal:
    """The goal of plan: its request's future, then its handle and result future."""

    def __init__(self, operator: _Operator, sent: Any, client: Any, name: str) -> None:
        self.operator = operator
        self.sent = sent
        self.handle: Any = None
        self.result: Any = None
        self.cancel_sent = False
        self._client = client
        self._name = name
        #: Whether the server of the accepted goal is still there (see _ServerWatch).
        self.watch: Optional[_ServerWatch] = None

    def accepted(self) -> bool:
        """Return whether the node accepted the goal (it has answered); ask for the result."""
        if self.handle is None:
            handle = self.sent.result()
            if not handle.accepted:
                return False
            self.handle, self.result = handle, handle.get_result_async()
            self.watch = _ServerWatch(
                self.operator.node, self._client.server_is_ready,
                f'{self._name}/_action/get_result',
                f'action {self._name} went away before the goal ended (the node stopped or '
                f'restarted?)')
        return True

    def cancel_and_wait(self) -> bool:
        """Cancel the accepted goal; return whether its result came within CANCEL_WAIT_S."""
        if not self.cancel_sent:
            self.handle.cancel_goal_async()
            self.cancel_sent = True
        return self.result.done() or self.operator.spin_until(self.result, CANCEL_WAIT_S,
                                                              self.watch)


def _cancel_late_goal(operator: _Operator, goal: _Goal) -> str:
    """
    Wait CANCEL_WAIT_S for the answer to a goal request; cancel the goal if it is accepted.

    For a goal that was not taken in time.  Return what became of it, for the error line.
    """
    if not operator.spin_until(goal.sent, CANCEL_WAIT_S):
        return f'no answer came in {CANCEL_WAIT_S:g} s more either, so {_NOT_CANCELED}'
    if not goal.accepted():
        return 'the node rejected it later'
    goal.cancel_and_wait()
    return f'the node accepted it later and {_cancel_outcome(goal.result)}'


def _cancel_outcome(result: Any) -> str:
    """Say what became of a goal that was canceled, from its result future."""
    from action_msgs.msg import GoalStatus
    if not result.done():
        return f'a cancel was sent, but no result came within {CANCEL_WAIT_S:g} s of it'
    status = result.result().status
    if status == GoalStatus.STATUS_CANCELED:
        return 'the goal was canceled (nothing deployed)'
    if status == GoalStatus.STATUS_SUCCEEDED:
        return 'the cancel came too late: the goal succeeded'
    if status == GoalStatus.STATUS_ABORTED:
        return 'the goal was aborted'
    return f'the goal ended {_status_name(status)}'


def _localize(operator: _Operator, args: argparse.Namespace, timeout_s: float) -> int:
    from sensor_placement_interfaces.srv import Localize
    request = Localize.Request()
    request.header.frame_id = args.frame_id
    request.sensor_ids = list(args.ids)
    request.bearings = [float(b) for b in args.bearings]
    request.bearing_stddevs = [float(s) for s in args.stddevs]
    request.network_id = args.network_id
    request.bearings_in_camera_frames = bool(args.camera_frames)
    response = operator.call(Localize, 'localize', request, timeout_s, timeout_s)
    return _report(Localize, 'localize', response)


def _assign(operator: _Operator, args: argparse.Namespace, timeout_s: float) -> int:
    from sensor_placement_interfaces.srv import GetAssignment
    request = GetAssignment.Request()
    request.header.frame_id = args.frame_id
    request.position.x = float(args.x)
    request.position.y = float(args.y)
    request.network_id = args.network_id
    response = operator.call(GetAssignment, 'get_assignment', request, timeout_s, timeout_s)
    return _report(GetAssignment, 'get_assignment', response)


def _echo(operator: _Operator, args: argparse.Namespace, timeout_s: Optional[float]) -> int:
    from sensor_placement_interfaces.msg import SensorArray
    from sensor_placement_ros.conversions import message_to_yaml
    from visualization_msgs.msg import MarkerArray
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    message_type = MarkerArray if args.topic.strip('/').endswith('placement_markers') \
        else SensorArray
    qos = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
    received: List[Any] = []
    dropped: List[bool] = []     # a message's write found no reader

    def on_message(message: Any) -> None:
        received.append(message)
        if not _emit(message_to_yaml(message) + '---\n'):
            dropped.append(True)

    subscription = operator.node.create_subscription(message_type, args.topic, on_message, qos)
    if args.once and timeout_s is None:
        timeout_s = 10.0
    import time
    deadline = math.inf if timeout_s is None or timeout_s <= 0.0 \
        else time.monotonic() + timeout_s
    while not (args.once and received):
        # (| head has read enough: a stop, as Ctrl-C is; also seen between messages, which
        # may be minutes apart)
        if dropped or reader_gone(sys.stdout):
            return EXIT_OK
        remaining = deadline - time.monotonic()
        if remaining <= 0.0:
            if received:
                return EXIT_OK
            raise _Timeout(f'no message on {subscription.topic_name} within {timeout_s:g} s' +
                           _unmatched(_publisher_types(operator.node,
                                                       subscription.topic_name),
                                      message_type, ' (is a network deployed?)'))
        operator.executor.spin_once(timeout_sec=min(remaining, 0.2))
        if received and not args.once and timeout_s is not None and timeout_s > 0.0:
            deadline = math.inf    # the timeout only guards the first message
    return EXIT_OK


def _status(operator: _Operator, args: argparse.Namespace, timeout_s: float) -> int:
    """Print the node's next diagnostic statuses; exit 1 when one is not OK."""
    import time
    from diagnostic_msgs.msg import DiagnosticArray
    # Status names are fully qualified node names without the leading '/'; an absolute
    # --node-name (/floor1/placement_node) ignores the namespace, as service names do.
    namespace = '' if args.node_name.startswith('/') else operator.node.get_namespace()
    prefix = '/'.join(part for part in (*namespace.split('/'), *args.node_name.split('/'))
                      if part)
    found: List[Any] = []

    def on_message(message: Any) -> None:
        mine = [status for status in message.status if status.name.startswith(prefix + ': ')]
        if mine and not found:
            found.extend(mine)

    operator.node.create_subscription(DiagnosticArray, '/diagnostics', on_message, 10)
    deadline = time.monotonic() + timeout_s
    while not found:
        remaining = deadline - time.monotonic()
        if remaining <= 0.0:
            raise _Timeout(f'no status of {prefix} on /diagnostics within {timeout_s:g} s' +
                           _unmatched(_publisher_types(operator.node, '/diagnostics'),
                                      DiagnosticArray,
                                      ' (is placement_node running, with diagnostics_period '
                                      '> 0?)'))
        operator.executor.spin_once(timeout_sec=min(remaining, 0.2))
    code = EXIT_OK
    for status in found:
        level = _LEVELS.get(status.level[0] if isinstance(status.level, bytes)
                            else int(status.level), str(status.level))
        document = {'name': status.name, 'level': level, 'message': status.message,
                    'hardware_id': status.hardware_id,
                    'values': {pair.key: pair.value for pair in status.values}}
        _emit(yaml.safe_dump(document, sort_keys=False, allow_unicode=True, width=100) +
              '---\n')
        if level != 'OK':
            _say(f'status: {status.name}: {level}: {status.message}')
            code = EXIT_FAILED
    return code


def _cause(interrupt: BaseException) -> str:
    """Return what interrupted a command: 'Ctrl-C', or the signal that took its path."""
    return str(interrupt) or 'Ctrl-C'


def _interrupted(command: str, interrupt: Optional[BaseException] = None) -> int:
    """
    Return the exit code of an interrupt: echo's way to stop (0), else 128 + the signal.

    That is EXIT_INTERRUPTED (130) for Ctrl-C, 143 for SIGTERM and 129 for SIGHUP, as a
    shell reports a command the signal ended.
    """
    if command == 'echo':
        return EXIT_OK
    cause = 'Ctrl-C' if interrupt is None else _cause(interrupt)
    _say(f'placement_operator: {command}: interrupted ({cause}) before an answer came')
    return 128 + getattr(interrupt, 'number', signal.SIGINT)


class _SignalInterrupt(KeyboardInterrupt):
    """SIGTERM or SIGHUP, taking Ctrl-C's path; ``number`` is the signal's."""

    def __init__(self, number: int) -> None:
        super().__init__(f'signal {signal.Signals(number).name}')
        self.number = int(number)


class _Interrupts:
    """
    The handler of Ctrl-C, SIGTERM and SIGHUP: KeyboardInterrupt, at once or held.

    SIGTERM and SIGHUP raise it as Ctrl-C does (their name is its text).  While
    :meth:`holding`, an interrupt is kept until :meth:`check` raises it, which
    ``_Operator.spin_until`` does between its rounds.
    """

    def __init__(self) -> None:
        self._held: Optional[List[KeyboardInterrupt]] = None    # None: raise at once

    def handler(self, number: int, frame: Any) -> None:
        """Raise KeyboardInterrupt for signal ``number``, or hold it."""
        interrupt = KeyboardInterrupt() if number == signal.SIGINT else \
            _SignalInterrupt(number)
        if self._held is None:
            raise interrupt
        self._held.append(interrupt)

    @contextlib.contextmanager
    def holding(self) -> Iterator[None]:
        """Hold interrupts in the with-block (those still held at its end are dropped)."""
        previous, self._held = self._held, []
        try:
            yield
        finally:
            self._held = previous

    def check(self) -> None:
        """Raise the first interrupt held, if any."""
        if self._held:
            raise self._held.pop(0)


_INTERRUPTS = _Interrupts()


def _validation_message(error: BaseException) -> str:
    """Return rclpy's name validation message on one line, without its caret line."""
    return ' '.join(line.strip() for line in str(error).splitlines()
                    if line.strip() not in ('', '^'))


def _name_problem(args: argparse.Namespace) -> Optional[str]:
    """
    Return the usage error of an invalid --namespace, --node-name or --topic, else None.

    The names are checked as rcl checks them when it creates the node, a client or the
    subscription (a relative namespace is made absolute, a topic expanded).
    """
    import re
    from rclpy.exceptions import NameValidationException
    from rclpy.expand_topic_name import expand_topic_name
    from rclpy.validate_full_topic_name import validate_full_topic_name
    from rclpy.validate_namespace import validate_namespace
    from rclpy.validate_node_name import validate_node_name
    from rclpy.validate_topic_name import validate_topic_name

    def absolute(namespace: str) -> str:
        return namespace if namespace.startswith('/') else '/' + namespace

    def expanded(topic: str) -> None:
        validate_full_topic_name(expand_topic_name(topic, 'placement_operator', namespace))

    namespace = absolute(args.namespace)
    node_namespace, _, node_name = args.node_name.rpartition('/')
    checks: List[Tuple[str, Any, str]] = []    # (option, validator, the name it checks)
    if args.namespace:
        checks.append(('--namespace', validate_namespace, namespace))
    checks.append(('--node-name', validate_node_name, node_name))
    if node_namespace:
        checks.append(('--node-name', validate_namespace, absolute(node_namespace)))
    if args.command == 'echo':
        checks += [('--topic', validate_topic_name, args.topic), ('--topic', expanded, args.topic)]
    for option, validate, name in checks:
        try:
            validate(name)
        except NameValidationException as error:
            # 'Invalid namespace: namespace must not ...:' -> 'namespace must not ...'
            reason = re.match(r'Invalid [^:]*: (.*):$', str(error).splitlines()[0])
            given = getattr(args, option[2:].replace('-', '_'))
            detail = reason.group(1) if reason else _validation_message(error)
            return f'{option} {given!r}: {detail}'
    return None


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run one operator command; return (and exit with) its exit code."""
    try:
        # rclpy takes 0.1-0.3 s to import, before the Ctrl-C handlers below: a Ctrl-C then
        # is the one line of any other, not a KeyboardInterrupt traceback from rclpy.
        from rclpy.exceptions import NameValidationException
        from rclpy.impl.implementation_singleton import rclpy_implementation
        from rclpy.utilities import remove_ros_args
        from .ros_arguments import arguments_problem, domain_problem, rcl_message
    except KeyboardInterrupt:
        _say('placement_operator: interrupted (Ctrl-C)')
        return EXIT_INTERRUPTED
    command_line = list(sys.argv if argv is None else ['placement_operator', *argv])
    try:
        arguments = remove_ros_args(command_line)[1:]
    except (rclpy_implementation.RCLError, rclpy_implementation.UnknownROSArgsError) as error:
        # An unknown ROS argument, or a rule rcl cannot parse: its first sentence.
        _say(f'placement_operator: {arguments_problem(error)}')
        return EXIT_USAGE
    args = build_parser().parse_args(arguments)
    if args.command == 'localize' and len(args.ids) != len(args.bearings):
        _say(f'localize: {len(args.ids)} ids but {len(args.bearings)} bearings')
        return EXIT_USAGE
    problem = _name_problem(args) or domain_problem(os.environ)
    if problem is not None:
        _say(f'placement_operator: {problem}')
        return EXIT_USAGE
    timeout_s = 10.0 if args.timeout is None else args.timeout
    operator = None
    # SIGTERM (timeout, systemd, kill) and SIGHUP take Ctrl-C's path, so that plan cancels
    # its goal rather than leave it to deploy later (the caller's handlers come back after).
    # A signal the caller ignores stays ignored: under nohup a hang-up must not cancel.
    previous = {number: signal.signal(number, _INTERRUPTS.handler)
                for number in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)
                if signal.getsignal(number) != signal.SIG_IGN}
    try:
        # Ctrl-C is ours, not rclpy's (KeyboardInterrupt, see _Interrupts), so that a
        # command stops at once and plan can still cancel its goal.
        operator = _Operator(args.namespace, command_line, ros_signal_handlers=False)
        if args.command == 'compute':
            code = _compute(operator, args, timeout_s)
        elif args.command == 'plan':
            code = _plan(operator, args, timeout_s)
        elif args.command == 'localize':
            code = _localize(operator, args, timeout_s)
        elif args.command == 'assign':
            code = _assign(operator, args, timeout_s)
        elif args.command == 'status':
            code = _status(operator, args, timeout_s)
        else:
            code = _echo(operator, args, args.timeout)
    except _Timeout as error:
        _say(f'placement_operator: {error}')
        code = EXIT_TIMEOUT
    except _Unwritable as error:
        _say(f'placement_operator: {error}')
        code = EXIT_FAILED
    except KeyboardInterrupt as interrupt:
        code = _interrupted(args.command, interrupt)
    except NameValidationException as error:
        # A name _name_problem let through: a valid namespace too long for the service
        # names in it, say.
        _say(f'placement_operator: {_validation_message(error)}')
        code = EXIT_USAGE
    except RuntimeError as error:
        from .shutdown import is_shutdown_error
        if operator is None and isinstance(error, rclpy_implementation.RCLError):
            # rcl could not start: a ROS_STATIC_PEERS host that does not resolve, say.
            _say(f'placement_operator: ROS cannot start: {rcl_message(error).rstrip()}')
            code = EXIT_USAGE
        elif operator is not None and is_shutdown_error(error, operator.context):
            # A Ctrl-C whose KeyboardInterrupt was lost (see the shutdown module).
            code = _interrupted(args.command)
        else:
            raise
    finally:
        if operator is not None:
            operator.close()
        for number, handler in previous.items():
            signal.signal(number, handler)
    return code
