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
Test helpers for placement_node: start it as a process, call it from a spinning client.

:func:`placement_node` runs ``python -m sensor_placement_ros.node`` with the shipped
parameter file in the session's isolated domain (``ros_helpers``) and waits for its ready
line.  :class:`NodeClient` owns a private rclpy context whose executor spins in a background
thread, so a test can have several calls in flight at once (a localize during a solve).
"""

import contextlib
import os
import threading
import time
from typing import Any, Callable, Dict, Iterator, List, Sequence

from diagnostic_msgs.msg import DiagnosticArray
import rclpy
from rclpy.context import Context
from rclpy.executors import ExternalShutdownException, ShutdownException, SingleThreadedExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from ros_helpers import DOMAIN_ID, REPO_ROOT, ros_process, RosProcess
from sensor_placement_interfaces.srv import Localize
from sensor_placement_ros.shutdown import is_shutdown_error
from tf2_msgs.msg import TFMessage

#: The parameter file the package ships.
CONFIG = os.path.join(REPO_ROOT, 'config', 'placement_node.yaml')

#: A 10 m x 10 m room with a 2 m x 2 m pillar in the middle (an instance-file mapping).
ROOM = [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]]
PILLAR = [[4.0, 4.0], [6.0, 4.0], [6.0, 6.0], [4.0, 6.0]]
SMALL_INSTANCE = {'boundary': ROOM, 'obstacles': [PILLAR], 'target_spacing': 1.0,
                  'candidate_spacing': 2.0, 'model': 'gdop', 'max_uncertainty': 60.0}

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)


def lose_ctrl_c(context: Context) -> None:
    """
    Do what Ctrl-C does to ``context`` when rclpy's KeyboardInterrupt gets lost.

    SIGINT shuts the context down; the interrupt lands in a destructor and is lost, and the
    executor's next wait set fails with this RCLError (see sensor_placement_ros.shutdown).
    """
    rclpy.shutdown(context=context)     # what rclpy's SIGINT handler does
    raise rclpy_implementation.RCLError('failed to initialize wait set: the given context is '
                                        'not valid')


@contextlib.contextmanager
def in_process_node(deployment_file: str, namespace: str) -> Iterator[Any]:
    """Run a PlacementNode in this process, in a context of its own, without diagnostics."""
    from rclpy.parameter import Parameter
    from sensor_placement_ros.node import PlacementNode
    context = Context()
    rclpy.init(context=context, domain_id=DOMAIN_ID)
    node = PlacementNode(context=context, namespace=namespace, parameter_overrides=[
        Parameter('deployment_file', value=deployment_file),
        Parameter('diagnostics_period', value=0.0)])
    try:
        yield node
    finally:
        node.destroy_node()
        rclpy.try_shutdown(context=context)


@contextlib.contextmanager
def placement_node(deployment_file: str, *parameters: str, namespace: str = '',
                   timeout_s: float = 60.0, params_file: str = CONFIG) -> Iterator[RosProcess]:
    """Run placement_node with ``params_file`` and ``-p name:=value`` ``parameters``."""
    args = ['-m', 'sensor_placement_ros.node', '--ros-args', '--params-file', params_file,
            '-p', f'deployment_file:={deployment_file}']
    for parameter in parameters:
        args += ['-p', parameter]
    if namespace:
        args += ['-r', f'__ns:={namespace}']
    with ros_process(args) as process:
        process.wait_for_line('placement_node ready', timeout_s=timeout_s)
        yield process


class NodeClient:
    """A client node in a private context, spun by a background thread."""

    def __init__(self, name: str = 'placement_test_client', namespace: str = '') -> None:
        self.context = Context()
        rclpy.init(context=self.context, domain_id=DOMAIN_ID)
        self.node = rclpy.create_node(f'{name}_{os.getpid()}', namespace=namespace or None,
                                      context=self.context)
        # One thread is enough for many calls in flight (each waits on its own future) and
        # costs far less CPU than a MultiThreadedExecutor on the shared 2-core machine.
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self._closing = threading.Event()
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()
        self._clients: Dict[Any, Any] = {}
        self._lock = threading.Lock()

    def _spin(self) -> None:
        """Spin until close(), through subscriptions that another thread destroys."""
        while self.context.ok() and not self._closing.is_set():
            try:
                self.executor.spin_once(timeout_sec=0.1)
            except rclpy_implementation.InvalidHandle:
                # first_message() destroys its subscription from the test's thread; a wait
                # set being built at that moment meets the destroyed handle (rclpy raises
                # "cannot use Destroyable because destruction was requested" and, in
                # Executor.spin, ends the thread: every later call timed out).  The next
                # round no longer holds it.
                continue
            except (ExternalShutdownException, ShutdownException):
                return
            except rclpy_implementation.RCLError as error:
                if self._closing.is_set() or is_shutdown_error(error, self.context):
                    return
                raise

    def client(self, service_type: Any, name: str) -> Any:
        """Return a (cached) client of ``name``."""
        with self._lock:
            key = (service_type, name)
            if key not in self._clients:
                self._clients[key] = self.node.create_client(service_type, name)
            return self._clients[key]

    def call_async(self, service_type: Any, name: str, request: Any,
                   timeout_s: float = 30.0):
        """Start a call; return (future, event set when it is done)."""
        client = self.client(service_type, name)
        if not client.wait_for_service(timeout_sec=timeout_s):
            raise AssertionError(f'service {name} not available within {timeout_s} s')
        done = threading.Event()
        future = client.call_async(request)
        future.add_done_callback(lambda _: done.set())
        return future, done

    def call(self, service_type: Any, name: str, request: Any, timeout_s: float = 30.0) -> Any:
        """Call a service and return its response (AssertionError on timeout)."""
        future, done = self.call_async(service_type, name, request, timeout_s)
        if not done.wait(timeout_s):
            future.cancel()
            raise AssertionError(f'no answer from {name} within {timeout_s} s')
        return future.result()

    def first_message(self, message_type: Any, topic: str, timeout_s: float = 15.0,
                      qos: QoSProfile = LATCHED) -> Any:
        """Subscribe now (a late joiner) and return the first message received."""
        received: List[Any] = []
        arrived = threading.Event()

        def on_message(message: Any) -> None:
            received.append(message)
            arrived.set()

        subscription = self.node.create_subscription(message_type, topic, on_message, qos)
        try:
            if not arrived.wait(timeout_s):
                raise AssertionError(f'no message on {topic} within {timeout_s} s')
            return received[0]
        finally:
            self.node.destroy_subscription(subscription)

    def diagnostic_status(self, name: str, timeout_s: float = 15.0,
                          accept: Callable[[Any], bool] = lambda status: True) -> Any:
        """
        Return the first status called ``name`` on /diagnostics that ``accept`` takes.

        Other nodes of the session's domain publish there too, so statuses are picked by
        name (``placement_node: network``, ...).
        """
        found: List[Any] = []
        arrived = threading.Event()

        def on_message(message: Any) -> None:
            for status in message.status:
                if status.name == name and not arrived.is_set() and accept(status):
                    found.append(status)
                    arrived.set()

        subscription = self.node.create_subscription(DiagnosticArray, '/diagnostics',
                                                     on_message, 10)
        try:
            if not arrived.wait(timeout_s):
                raise AssertionError(f'no status {name!r} accepted on /diagnostics within '
                                     f'{timeout_s} s')
            return found[0]
        finally:
            self.node.destroy_subscription(subscription)

    def static_frames(self, done: Callable[[Dict[str, Any]], bool],
                      timeout_s: float = 15.0) -> Dict[str, Any]:
        """
        Return {child frame: TransformStamped} of a late subscriber to /tf_static.

        Every node of the domain that publishes static transforms delivers its last message
        (transient local), so the frames of all of them are merged, as a tf2 buffer does,
        until ``done(frames)`` holds (AssertionError after ``timeout_s``).
        """
        frames: Dict[str, Any] = {}
        lock = threading.Lock()
        ready = threading.Event()

        def on_message(message: Any) -> None:
            with lock:
                for transform in message.transforms:
                    frames[transform.child_frame_id] = transform
                if done(frames):
                    ready.set()

        subscription = self.node.create_subscription(TFMessage, '/tf_static', on_message,
                                                     LATCHED)
        try:
            if not ready.wait(timeout_s):
                raise AssertionError(f'/tf_static frames within {timeout_s} s: '
                                     f'{sorted(frames)}')
            with lock:
                return dict(frames)
        finally:
            self.node.destroy_subscription(subscription)

    def no_message(self, message_type: Any, topic: str, wait_s: float = 2.0) -> bool:
        """Return True when a late subscriber gets nothing on ``topic`` within ``wait_s``."""
        try:
            self.first_message(message_type, topic, timeout_s=wait_s)
        except AssertionError:
            return True
        return False

    def close(self) -> None:
        """Stop spinning and shut the context down."""
        self._closing.set()
        self.executor.shutdown(timeout_sec=5.0)
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)
        self._thread.join(timeout=5.0)


def solver_pid(node_pid: int) -> int:
    """Return the process id of the node's solver process (its one spawn child)."""
    found = []
    for task in os.listdir(f'/proc/{node_pid}/task'):
        with open(f'/proc/{node_pid}/task/{task}/children', encoding='ascii') as stream:
            for child in stream.read().split():
                with open(f'/proc/{child}/cmdline', 'rb') as command:
                    if b'multiprocessing.spawn' in command.read():
                        found.append(int(child))
    assert len(found) == 1, found
    return found[0]


def timed(function, *args: Any, **kwargs: Any):
    """Return (result, elapsed wall-clock seconds) of a call."""
    started = time.perf_counter()
    result = function(*args, **kwargs)
    return result, time.perf_counter() - started


def status_values(status: Any) -> Dict[str, str]:
    """Return {key: value} of a DiagnosticStatus."""
    return {pair.key: pair.value for pair in status.values}


def sensor_positions(sensor_array: Any) -> Dict[str, tuple]:
    """Return {id: (x, y)} of a SensorArray."""
    return {s.id: (s.position.x, s.position.y) for s in sensor_array.sensors}


def ids_of(sensor_array: Any) -> Sequence[str]:
    """Return the ids of a SensorArray in order."""
    return [s.id for s in sensor_array.sensors]


def localize_request(ids: Sequence[str], bearings: Sequence[float],
                     stddevs: Sequence[float] = (), frame_id: str = '') -> Any:
    """Return a Localize request: bearings [rad] (and their std devs [rad]) of the ids."""
    request = Localize.Request()
    request.header.frame_id = frame_id
    request.sensor_ids = list(ids)
    request.bearings = [float(b) for b in bearings]
    request.bearing_stddevs = [float(s) for s in stddevs]
    return request
