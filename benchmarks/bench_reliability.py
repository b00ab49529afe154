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
Benchmark: placement_node under a long fuzz run and under 20 robots while a solve runs.

(a) Fuzz: ``test/fuzz_requests.run_fuzz`` with 2,000 requests (quick: 500) against one node
process, every answer checked (result constant, success, message, time limit); the counts
per service and result.

(b) Load: 20 robot processes, each its own ROS node, call ``get_assignment`` and
``localize`` at 10 Hz each (open loop: a tick sends both calls without waiting for earlier
answers) for 60 s (quick: 10 s), walking circles in the tests' 10 m room, while the node
computes long placements (the 24 m x 16 m hall, exact, ``deploy: false``) back to back.  A
reply later than :data:`TIMEOUT_S` counts as timed out, one that has not arrived
:data:`GRACE_S` after the run as lost.  Latency percentiles are over the replies that arrived.

Everything runs in an isolated DDS domain, localhost only, and stops by itself.
``python benchmarks/bench_reliability.py [--quick]`` prints a markdown report; :func:`run`
returns the figures.
"""

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import threading
import time
from typing import Any, Dict, List, Optional

REPO_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TEST_DIR = os.path.join(REPO_ROOT, 'test')
if TEST_DIR not in sys.path:
    sys.path.insert(0, TEST_DIR)      # the tests' helpers: node_client, fuzz_requests

#: A reply later than this counts as timed out [s].
TIMEOUT_S = 1.0
#: After the last call a robot waits this long for outstanding replies; one that has not
#: arrived by then counts as lost [s].
GRACE_S = 10.0
ROBOTS = 20
RATE_HZ = 10.0
#: The robots must all have printed ``robot ready`` this long after the first was started
#: (each waits up to 60 s for the services and 60 s for the network, then gives up) [s].
ROBOT_START_TIMEOUT_S = 180.0
NAMESPACE = 'reliability'


def _percentiles(values: List[float]) -> Dict[str, Optional[float]]:
    if not values:
        return {'p50_ms': None, 'p90_ms': None, 'p99_ms': None, 'max_ms': None}
    ordered = sorted(values)

    def at(fraction: float) -> float:
        return 1e3 * ordered[min(len(ordered) - 1, int(math.ceil(fraction * len(ordered))) - 1)]
    return {'p50_ms': at(0.50), 'p90_ms': at(0.90), 'p99_ms': at(0.99),
            'max_ms': 1e3 * ordered[-1]}


def _cpu_s(pid: int) -> float:
    """Return the CPU time [s] process ``pid`` has used (all its threads), 0 if it is gone."""
    try:
        with open(f'/proc/{pid}/stat', encoding='ascii') as stream:
            fields = stream.read().rsplit(')', 1)[1].split()
    except OSError:
        return 0.0
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


def _children(pid: int) -> List[int]:
    """Return the ids of the live child processes of ``pid`` (Linux /proc)."""
    children: List[int] = []
    try:
        for task in os.listdir(f'/proc/{pid}/task'):
            with open(f'/proc/{pid}/task/{task}/children', encoding='ascii') as stream:
                children.extend(int(child) for child in stream.read().split())
    except OSError:
        pass
    return children


def _cpu_during(pid: int, start_at: float, duration_s: float, out: Dict[str, float]) -> None:
    """Fill ``out`` with the CPU cores [s/s] ``pid`` and its children used in the window."""
    time.sleep(max(0.0, start_at - time.time()))
    node0 = _cpu_s(pid)
    children0 = {child: _cpu_s(child) for child in _children(pid)}
    time.sleep(duration_s)
    out['node_cores'] = (_cpu_s(pid) - node0) / duration_s
    out['solver_cores'] = sum(_cpu_s(child) - children0.get(child, 0.0)
                              for child in _children(pid)) / duration_s


# ----------------------------------------------------------------------------- one robot

class _ReplyLoop:
    """
    Take the replies of a robot's service clients in a background thread, cheaply.

    A ROS 2 service writes every reply to every client of that service (each client drops
    the replies to others; ros2/rmw_fastrtps#559, ros2/rclcpp#2397), so each of the 20
    robots receives all 400 replies a second.  An rclpy executor wakes for each one and spends
    about 0.2 ms of Python on it (three wait-set passes for a reply it then discards): the
    robots alone would use 1.5 of the machine's 2 cores.  Robots are the load generator
    here, not what is measured, so this loop waits on the clients with one reused rcl wait
    set and hands each reply to its future (``Client.get_pending_request``, as rclpy's
    executors do); on this machine that is about a third of the CPU.  Requests are sent
    with the normal ``Client.call_async``.

    """

    def __init__(self, context: Any, clients: List[Any]) -> None:
        """Serve ``clients`` (rclpy clients of one node in ``context``) until stop()."""
        self._context = context
        self._clients = list(clients)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name='replies', daemon=True)
        self._thread.start()

    def _run(self) -> None:
        from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy

        clients = self._clients
        with self._context.handle:
            wait_set = _rclpy.WaitSet(0, 0, 0, len(clients), 0, 0, self._context.handle)
        by_pointer = {client.handle.pointer: client for client in clients}
        while not self._stop.is_set():
            wait_set.clear_entities()
            for client in clients:
                wait_set.add_client(client.handle)
            wait_set.wait(100_000_000)                     # [ns]; then check for stop
            for pointer in wait_set.get_ready_entities('client'):
                client = by_pointer[pointer]
                header, response = client.handle.take_response(client.srv_type.Response)
                if header is None:                          # a reply to another robot
                    continue
                try:
                    future = client.get_pending_request(header.request_id.sequence_number)
                except KeyError:
                    continue
                future.set_result(response)               # runs its done callbacks here

    def stop(self) -> None:
        """Stop the thread (within 0.1 s)."""
        self._stop.set()
        self._thread.join(timeout=1.0)


def robot(index: int, duration_s: float, rate_hz: float) -> None:
    """
    Run one robot: a node calling get_assignment + localize at ``rate_hz`` for ``duration_s``.

    Prints ``robot ready`` once it has the network, waits for a start time (Unix seconds) on
    stdin, runs, and prints one JSON line with its samples and the CPU time it used.  A
    SingleThreadedExecutor spins while the robot starts (the latched network); during the
    run a :class:`_ReplyLoop` takes the replies and the main thread sends on a fixed
    schedule.

    """
    import rclpy
    from rclpy.context import Context
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from sensor_placement_interfaces.msg import SensorArray
    from sensor_placement_interfaces.srv import GetAssignment, Localize

    context = Context()
    rclpy.init(context=context, domain_id=int(os.environ['ROS_DOMAIN_ID']))
    # A lean node: a robot's localization client needs no parameter services.
    node = rclpy.create_node(f'robot_{index:02d}', namespace=NAMESPACE, context=context,
                             start_parameter_services=False)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    spinner = threading.Thread(target=executor.spin, daemon=True)
    spinner.start()
    latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
    got = threading.Event()
    network: Dict[str, Any] = {}

    def on_network(message: Any) -> None:
        network.update({s.id: (s.position.x, s.position.y) for s in message.sensors})
        got.set()
    subscription = node.create_subscription(SensorArray, 'deployed_sensors', on_network,
                                            latched)
    # Open loop: up to rate x timeout calls per service in flight; the default client QoS
    # keeps only the last 10 replies, so a burst of late replies would overwrite each other.
    replies = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
    assign_client = node.create_client(GetAssignment, 'get_assignment', qos_profile=replies)
    localize_client = node.create_client(Localize, 'localize', qos_profile=replies)
    for client in (assign_client, localize_client):
        assert client.wait_for_service(timeout_sec=60.0), 'service not available'
    assert got.wait(60.0), 'no deployed network'
    executor.remove_node(node)
    executor.shutdown(timeout_sec=5.0)
    spinner.join(timeout=5.0)
    node.destroy_subscription(subscription)
    replies_loop = _ReplyLoop(context, [assign_client, localize_client])
    print('robot ready', flush=True)
    start_at = float(sys.stdin.readline())
    lock = threading.Lock()
    samples: Dict[str, List[Any]] = {'get_assignment': [], 'localize': []}
    sent = {'get_assignment': 0, 'localize': 0}
    pair = ['cam_00', 'cam_01']

    def record(service: str, started: float, future: Any) -> None:
        latency = time.monotonic() - started
        try:
            response = future.result()
            outcome = int(response.result)
        except Exception:  # noqa: B902 - a cancelled or failed call is counted, not raised
            response, outcome = None, -1
        with lock:
            samples[service].append((latency, outcome))
            if service == 'get_assignment' and response is not None and response.success:
                pair[:] = list(response.sensor_ids)

    phase = 2.0 * math.pi * index / ROBOTS
    while time.time() < start_at:
        time.sleep(min(0.01, max(0.0, start_at - time.time())))
    cpu_start = time.process_time()
    origin = time.monotonic()
    for tick in range(int(duration_s * rate_hz)):
        target = origin + tick / rate_hz
        delay = target - time.monotonic()
        if delay > 0:
            time.sleep(delay)
        angle = phase + 0.05 * tick
        x, y = 5.0 + 3.0 * math.cos(angle), 5.0 + 3.0 * math.sin(angle)
        query = GetAssignment.Request()
        query.position.x, query.position.y = x, y
        with lock:
            ids = list(pair)
        fix = Localize.Request(sensor_ids=ids, bearings=[
            math.atan2(y - network[i][1], x - network[i][0]) if i in network else 0.0
            for i in ids])
        for service, client, request in (('get_assignment', assign_client, query),
                                         ('localize', localize_client, fix)):
            started = time.monotonic()
            future = client.call_async(request)
            future.add_done_callback(
                lambda f, s=service, t=started: record(s, t, f))
            sent[service] += 1
    deadline = time.monotonic() + GRACE_S
    while time.monotonic() < deadline:
        with lock:
            if all(len(samples[s]) >= sent[s] for s in sent):
                break
        time.sleep(0.05)
    cpu_s = time.process_time() - cpu_start
    replies_loop.stop()
    with lock:
        print(json.dumps({'sent': sent, 'samples': samples, 'cpu_s': cpu_s}), flush=True)
    # Destroy the DDS participant (else its shared-memory segments stay in /dev/shm), then
    # leave at once without the interpreter's teardown.
    try:
        node.destroy_node()
        rclpy.try_shutdown(context=context)
    finally:
        os._exit(0)


# ----------------------------------------------------------------------------- the runs

def _fuzz(client: Any, deployment_path: str, count: int) -> Dict[str, Any]:
    from fuzz_requests import run_fuzz, SERVICE_TYPES

    report = run_fuzz(client, deployment_path, count, seed=20260815)
    names = {}
    for service, service_type in SERVICE_TYPES.items():
        for name in dir(service_type.Response):
            if name.startswith('RESULT_'):
                names[(service, getattr(service_type.Response, name))] = name[7:].lower()
    rows = [{'service': service, 'result': names.get((service, result), str(result)),
             'requests': n} for (service, result), n in sorted(report.counts.items())]
    return {'requests': report.count, 'wrong_answers': len(report.problems),
            'first_problems': report.problems[:5], 'valid_deploys': report.replaced,
            'generated_classes': len(report.labels), 'wall_s': round(report.wall_s, 1),
            'slowest_answer_s': {k: round(v, 3) for k, v in report.slowest_s.items()},
            'rows': rows}


def _wait_ready(process: subprocess.Popen, deadline: float) -> None:
    """
    Wait until a robot prints ``robot ready``; raise RuntimeError at EOF or at ``deadline``.

    Fast DDS may log to stdout first (e.g. a shared-memory port still locked by a process
    that died; it falls back to another port): the lines before are skipped.  They are read
    in a thread that stops at the ready line (the rest is the robot's result), so a robot
    that hangs silently cannot block the run past the deadline.
    """
    lines: List[str] = []
    ready = threading.Event()

    def read() -> None:
        for line in process.stdout:
            lines.append(line)
            if 'robot ready' in line:
                ready.set()
                return
        ready.set()     # EOF: the robot exited
    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    reader.join(max(0.0, deadline - time.monotonic()))
    if not (ready.is_set() and lines and 'robot ready' in lines[-1]):
        why = 'exited' if ready.is_set() else f'was silent for {ROBOT_START_TIMEOUT_S:g} s'
        raise RuntimeError(f'a robot did not start (it {why}): {"".join(lines)!r}')


def _load(client: Any, duration_s: float, solve: bool = True,
          node_pid: Optional[int] = None) -> Dict[str, Any]:
    from fuzz_requests import compute_request
    from sensor_placement_interfaces.srv import ComputePlacement

    hall = {'boundary': [[0.0, 0.0], [24.0, 0.0], [24.0, 16.0], [0.0, 16.0]],
            'obstacles': [[[6.0, 5.0], [7.0, 5.0], [7.0, 11.0], [6.0, 11.0]],
                          [[16.0, 5.0], [17.0, 5.0], [17.0, 11.0], [16.0, 11.0]]],
            'target_spacing': 0.5, 'candidate_spacing': 1.0, 'model': 'gdop',
            'max_uncertainty': 40.0}
    robots: List[subprocess.Popen] = []
    try:
        # Started inside the try: robots run in their own sessions (Ctrl-C does not reach
        # them), so those already started must be stopped if a later start fails.
        for k in range(ROBOTS):
            robots.append(subprocess.Popen(
                [sys.executable, os.path.abspath(__file__), '--robot', str(k), '--duration',
                 str(duration_s)], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True,
                env=dict(os.environ), start_new_session=True))
        deadline = time.monotonic() + ROBOT_START_TIMEOUT_S
        for process in robots:
            _wait_ready(process, deadline)
        stop = threading.Event()
        solves: List[Dict[str, Any]] = []

        def solve_loop() -> None:
            while not stop.is_set():
                started = time.time()
                response = client.call(
                    ComputePlacement, 'compute_placement',
                    compute_request(hall, algorithm='exact', time_limit=duration_s + 5.0),
                    timeout_s=3.0 * duration_s + 60.0)
                solves.append({'result': int(response.result), 'start': started,
                               'end': time.time()})
        solver = threading.Thread(target=solve_loop, daemon=True)
        if solve:
            solver.start()
            time.sleep(1.0)                               # the solve is running
        start_at = time.time() + 1.0
        cpu: Dict[str, float] = {}
        meter = threading.Thread(target=_cpu_during,
                                 args=(node_pid, start_at, duration_s, cpu), daemon=True)
        if node_pid is not None:
            meter.start()
        for process in robots:
            process.stdin.write(f'{start_at}\n')
            process.stdin.flush()
        outputs = [process.communicate(timeout=duration_s + 60.0)[0] for process in robots]
        if node_pid is not None:
            meter.join(timeout=10.0)
        stop.set()
        if solve:
            solver.join(timeout=3.0 * duration_s + 60.0)
        window = (start_at, start_at + duration_s)
        solving_s = sum(max(0.0, min(s['end'], window[1]) - max(s['start'], window[0]))
                        for s in solves)
    finally:
        for process in robots:
            if process.poll() is None:
                process.kill()
                process.wait()
    result: Dict[str, Any] = {'robots': ROBOTS, 'rate_hz_per_service': RATE_HZ,
                              'duration_s': duration_s, 'timeout_s': TIMEOUT_S,
                              'solves_during_load': len(solves),
                              'solve_results': sorted({s['result'] for s in solves}),
                              'window_fraction_solving': round(solving_s / duration_s, 3),
                              'rows': []}
    last_lines = [json.loads(text.strip().splitlines()[-1]) for text in outputs]
    result['cpu_cores'] = {
        'node': round(cpu.get('node_cores', math.nan), 3),
        'solver': round(cpu.get('solver_cores', math.nan), 3),
        'robots': round(sum(data.get('cpu_s', 0.0) for data in last_lines) / duration_s, 3)}
    for service in ('get_assignment', 'localize'):
        sent, latencies, outcomes = 0, [], {}
        for text in outputs:
            data = json.loads(text.strip().splitlines()[-1])
            sent += data['sent'][service]
            for latency, outcome in data['samples'][service]:
                latencies.append(latency)
                outcomes[outcome] = outcomes.get(outcome, 0) + 1
        row = {'service': service, 'sent': sent, 'replies': len(latencies),
               'lost': sent - len(latencies),
               'timed_out': sum(1 for v in latencies if v > TIMEOUT_S),
               'success': outcomes.get(0, 0)}
        row.update({k: None if v is None else round(v, 2)
                    for k, v in _percentiles(latencies).items()})
        row['results'] = ', '.join(f'{k}: {v}' for k, v in sorted(outcomes.items()))
        result['rows'].append(row)
    return result


def run(quick: bool = False, fuzz_count: Optional[int] = None,
        load_s: Optional[float] = None, solve: bool = True) -> Dict[str, Any]:
    """Run the fuzz and the load benchmark; return the figures (see the module docstring)."""
    if fuzz_count is None:
        fuzz_count = 500 if quick else 2000
    if load_s is None:
        load_s = 10.0 if quick else 60.0
    import ros_helpers

    with tempfile.TemporaryDirectory(prefix='bench_reliability_') as directory:
        ros_helpers.apply_isolation(os.environ, os.path.join(directory, 'ros'))
        from fuzz_requests import compute_request, TINY
        from node_client import NodeClient, placement_node, SMALL_INSTANCE
        from sensor_placement_interfaces.srv import ComputePlacement

        path = os.path.join(directory, 'deployment.json')
        with placement_node(path, namespace='/' + NAMESPACE) as node:
            client = NodeClient('bench_reliability', namespace=NAMESPACE)
            try:
                first = client.call(ComputePlacement, 'compute_placement',
                                    compute_request(TINY, deploy=True), timeout_s=60.0)
                assert first.success, first.message
                fuzz = _fuzz(client, path, fuzz_count)
                room = client.call(ComputePlacement, 'compute_placement',
                                   compute_request(SMALL_INSTANCE, deploy=True),
                                   timeout_s=60.0)
                assert room.success, room.message
                load = _load(client, load_s, solve, node.popen.pid)
                # The same robots with the node idle (no solve), for comparison.
                idle = _load(client, min(load_s, 10.0), solve=False,
                             node_pid=node.popen.pid) if solve else None
            finally:
                client.close()
            alive = node.popen.poll() is None
            exit_code = node.popen.poll()
            output = node.output
            node.interrupt()
    result = {'fuzz': fuzz, 'load': load, 'load_without_solve': idle,
              'node_alive_after': alive, 'quick': quick}
    if not alive:
        result['node_exit_code'] = exit_code
        result['node_output_tail'] = output[-3000:]
    return result


def markdown(result: Dict[str, Any]) -> str:
    """Render :func:`run`'s figures as markdown."""
    fuzz = result['fuzz']
    lines = [f'**Fuzz**: {fuzz["requests"]} requests ({fuzz["generated_classes"]} generated '
             f'classes, {fuzz["valid_deploys"]} valid deploys) in {fuzz["wall_s"]} s; '
             f'{fuzz["wrong_answers"]} wrong answers; slowest answer per service '
             f'{fuzz["slowest_answer_s"]} s; node alive after: {result["node_alive_after"]}.',
             '', '| service | result | requests |', '|---|---|---:|']
    lines += [f'| {r["service"]} | {r["result"]} | {r["requests"]} |' for r in fuzz['rows']]
    for key, title in (('load', 'while the node solved'),
                       ('load_without_solve', 'with the node idle (no solve)')):
        load = result.get(key)
        if not load:
            continue
        during = ''
        if load['solves_during_load']:
            during = (f' ({load["solves_during_load"]} exact solves of the 24 m x 16 m hall '
                      f'back to back, a solve running {100 * load["window_fraction_solving"]:.0f}'
                      f' % of the window)')
        lines += ['', f'**Load {title}**: {load["robots"]} robot nodes x '
                  f'{load["rate_hz_per_service"]:g} Hz x (get_assignment + localize) for '
                  f'{load["duration_s"]:g} s{during}; timed out = reply after '
                  f'{load["timeout_s"]:g} s. CPU used in the window [cores]: node '
                  f'{load["cpu_cores"]["node"]}, solver {load["cpu_cores"]["solver"]}, the 20 '
                  f'robots {load["cpu_cores"]["robots"]}.', '',
                  '| service | sent | replies | lost | timed out | success | p50 ms | p90 ms | '
                  'p99 ms | max ms |', '|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|']
        lines += [f'| {r["service"]} | {r["sent"]} | {r["replies"]} | {r["lost"]} | '
                  f'{r["timed_out"]} | {r["success"]} | {r["p50_ms"]} | {r["p90_ms"]} | '
                  f'{r["p99_ms"]} | {r["max_ms"]} |' for r in load['rows']]
        lines += ['', 'Result constants of the replies (-1 = no response object): ' + '; '.join(
            f'{r["service"]} {{{r["results"]}}}' for r in load['rows']) + '.']
    if not result['node_alive_after']:
        lines += ['', f'**The node died** (exit code {result.get("node_exit_code")}); the end '
                  'of its output:', '', '```', result.get('node_output_tail', ''), '```']
    return '\n'.join(lines)


def main() -> None:
    """Command line: the full run, ``--quick``, or one robot (used internally)."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--quick', action='store_true', help='500 requests, 10 s of load')
    parser.add_argument('--robot', type=int, default=None, help=argparse.SUPPRESS)
    parser.add_argument('--duration', type=float, default=60.0, help=argparse.SUPPRESS)
    arguments = parser.parse_args()
    if arguments.robot is not None:
        robot(arguments.robot, arguments.duration, RATE_HZ)
        return
    print(markdown(run(quick=arguments.quick)))


if __name__ == '__main__':
    main()
