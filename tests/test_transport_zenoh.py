"""Two processes on zenoh loopback: late joiner, kill -9, hang, restart and reconnect."""

from __future__ import annotations

import json
import os
import queue
import random
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest

pytest.importorskip("zenoh")

from cogarch.components import Component  # noqa: E402
from cogarch.knowledge_graph.graph import KnowledgeGraph  # noqa: E402
from cogarch.runtime import Runtime  # noqa: E402
from cogarch.transport.bus import TransportError, process_token_expr  # noqa: E402
from cogarch.transport.graph_replication import GraphPublisher, GraphReplica  # noqa: E402
from cogarch.transport.remote_activation import RemoteComponent, serve_activations  # noqa: E402
from cogarch.transport.zenoh_session import (ZenohBus, ZenohSettings, loopback,  # noqa: E402
                                             pick_free_port)
from cogarch.errors import ConfigError  # noqa: E402

PEER = Path(__file__).parent / "data" / "transport_peer.py"
sys.path.insert(0, str(PEER.parent))
from transport_peer import change_randomly, graph_state  # noqa: E402


class Peer:
    """The other process: its JSON lines are read on demand."""

    def __init__(self, *args: object) -> None:
        self.process = subprocess.Popen(
            [sys.executable, str(PEER), *map(str, args)], stdin=subprocess.PIPE,
            stdout=subprocess.PIPE, text=True, bufsize=1)
        self.lines: list[dict] = []
        self._queue: queue.Queue[str] = queue.Queue()
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self) -> None:
        for line in self.process.stdout:  # type: ignore[union-attr]
            self._queue.put(line)

    def expect(self, event: str, timeout: float = 10.0, **fields: object) -> dict:
        deadline = time.monotonic() + timeout
        while True:
            try:
                line = self._queue.get(timeout=max(0.0, deadline - time.monotonic()))
            except queue.Empty:
                raise AssertionError(f"peer never said {event} {fields}; said {self.lines}") \
                    from None
            message = json.loads(line)
            self.lines.append(message)
            if message.get("event") == event and all(message.get(k) == v
                                                     for k, v in fields.items()):
                return message

    def send(self, line: str) -> None:
        self.process.stdin.write(line + "\n")  # type: ignore[union-attr]
        self.process.stdin.flush()  # type: ignore[union-attr]

    def kill(self) -> None:
        if self.process.poll() is None:
            os.kill(self.process.pid, signal.SIGKILL)
        self.process.wait(5)


@contextmanager
def peer(*args: object) -> Iterator[Peer]:
    p = Peer(*args)
    try:
        yield p
    finally:
        if p.process.poll() is None:
            p.process.send_signal(signal.SIGCONT)
        p.kill()


def run_until(runtime: Runtime, condition: Callable[[], bool], timeout: float) -> float:
    """Tick ``runtime`` (simulated clock) in real time until ``condition()``; seconds it took."""
    started = time.monotonic()
    while not condition():
        if time.monotonic() - started > timeout:
            raise AssertionError(f"condition not met within {timeout} s")
        runtime.run(duration=0.02)
        time.sleep(0.005)
    return time.monotonic() - started


class PeopleTracker(Component):
    name = "people_tracker"


def test_late_joiner_across_processes_matches_the_owner_exactly() -> None:
    port = pick_free_port()
    with peer("owner", port, "run-1") as owner:
        owner.expect("ready")
        owner.send("burst 300")
        before = owner.expect("done")
        owner.send("stream")  # the replica joins while the graph keeps changing
        owner.expect("streaming")
        with ZenohBus("mirror", connect=[loopback(port)]) as bus:
            mirror = KnowledgeGraph()
            replica = GraphReplica(bus, mirror, "robot")
            assert replica.wait_synced(timeout=10.0)
            joined_at = replica.feed.snapshot_seq
            time.sleep(0.1)
            owner.send("stop")
            final = owner.expect("done")
            assert replica.wait_for(final["seq"], timeout=10.0)
            assert json.loads(json.dumps(graph_state(mirror))) == final["state"]
            assert before["seq"] < joined_at < final["seq"]
            assert replica.feed.gaps == 0 and not replica.errors


def _buffered_at_most() -> int:
    """Bytes the kernel can buffer on one loopback TCP connection (send + receive side)."""
    total = 0
    for name in ("tcp_wmem", "tcp_rmem"):
        try:
            total += int(Path(f"/proc/sys/net/ipv4/{name}").read_text().split()[2])
        except (OSError, ValueError, IndexError):
            total += 32 * 2 ** 20  # not Linux: a generous guess
    return total


def _blocked_ns() -> int:
    """A clock of the time this thread spent blocked (asleep, waiting on a lock or a queue).

    Wall time less the time on a CPU and the time waiting for one (Linux's
    /proc/thread-self/schedstat), so a loaded machine does not inflate it; wall time where
    that file is missing.
    """
    wall = time.monotonic_ns()
    try:
        on_cpu, waiting = Path("/proc/thread-self/schedstat").read_text().split()[:2]
    except (OSError, ValueError):
        return wall
    return wall - int(on_cpu) - int(waiting)


def test_a_frozen_follower_neither_stalls_the_owner_nor_misses_changes() -> None:
    # Long leases: however long the writing takes on this machine, the frozen follower is not
    # dropped for its silence, so the owner writes to a peer that stands still all along.
    # Nothing below waits a fixed time: each step waits for a condition (a guard only).
    lease = 120.0
    port = pick_free_port()
    graph = KnowledgeGraph()
    graph.add_node("robot", "robot")
    with ZenohBus("owner", listen=[loopback(port)], lease=lease) as bus, \
            peer("follower", port, lease) as mirror:
        lost: list[str] = []
        bus.watch_tokens(process_token_expr("follower"), lambda key: None, lost.append)
        publisher = GraphPublisher(bus, graph, "robot")
        mirror.expect("synced", timeout=120.0)
        mirror.process.send_signal(signal.SIGSTOP)
        rng = random.Random(7)
        i, sent, worst = 0, 0, 0
        # Twice what the socket buffers hold, plus 32 MB for zenoh's queues: it cannot all be
        # buffered for the stopped process, however fast or slowly this machine runs.
        volume = 2 * _buffered_at_most() + 32 * 2 ** 20
        while sent < volume:
            i += 1
            started = _blocked_ns()
            change_randomly(graph, rng, i)
            graph.update_node("robot", log="x" * 100_000, i=i)
            worst = max(worst, _blocked_ns() - started)
            sent += 100_000
        assert not lost  # the follower was frozen all along, never dropped for its silence
        # Blocking congestion control would have held one put for zenoh's whole block wait
        # (5 s; what is measured here leaves out time spent running or waiting for a CPU).
        block_wait_ns = int(bus.settings.to_config().get_json(
            "transport/link/tx/queue/congestion_control/block/wait_before_close")) * 1000
        assert worst < block_wait_ns / 2, worst  # zenoh dropped for the frozen peer instead
        mirror.process.send_signal(signal.SIGCONT)
        mirror.send(f"state {publisher.seq}")
        reported = mirror.expect("state", timeout=150.0)
        assert reported["seq"] == publisher.seq
        assert reported["state"] == json.loads(json.dumps(graph_state(graph)))
        assert reported["snapshots"] >= 2  # deltas were dropped, and a snapshot made up for them


def test_restarted_owner_is_followed_again() -> None:
    port = pick_free_port()
    with ZenohBus("mirror", connect=[loopback(port)]) as bus:
        mirror = KnowledgeGraph()
        replica = GraphReplica(bus, mirror, "robot")
        with peer("owner", port, "run-1") as first:
            first.expect("ready")
            first.send("burst 200")
            state = first.expect("done")
            assert replica.wait_for(state["seq"], timeout=10.0)
            assert mirror.node("robot")["run"] == "run-1"
        with peer("owner", port, "run-2") as second:   # same port, new run
            second.expect("ready")
            second.send("burst 50")
            state = second.expect("done")
            deadline = time.monotonic() + 10.0
            while time.monotonic() < deadline and (
                    mirror.node("robot")["run"] != "run-2" or replica.seq != state["seq"]):
                replica.wait_for(state["seq"], timeout=0.2)
            assert json.loads(json.dumps(graph_state(mirror))) == state["state"]
            assert replica.feed.snapshots >= 2


@contextmanager
def hosting(lease: float) -> Iterator[tuple[Runtime, object, int]]:
    port = pick_free_port()
    runtime = Runtime()
    runtime.add(PeopleTracker())
    with ZenohBus("tracker", listen=[loopback(port)], lease=lease) as bus:
        host = serve_activations(runtime, bus, lease=lease)
        yield runtime, host, port


def test_kill_9_of_the_activator_process_releases_its_activations_at_once() -> None:
    with hosting(lease=2.0) as (runtime, host, port), peer("activator", port, 2.0) as main:
        run_until(runtime, lambda: runtime.is_active("people_tracker"), timeout=10.0)
        (activator,) = runtime.activators("people_tracker")
        assert activator.startswith("remote:main@") and activator.endswith("/people_tracker")
        main.kill()
        took = run_until(runtime, lambda: not runtime.is_active("people_tracker"), timeout=5.0)
        assert took < 1.0  # the liveliness token goes with the TCP link, well before the lease
        assert "left the network" in host.releases[0].reason


def test_a_frozen_activator_process_is_released_within_the_lease() -> None:
    lease = 1.0
    with hosting(lease=lease) as (runtime, host, port), peer("activator", port, lease) as main:
        run_until(runtime, lambda: runtime.is_active("people_tracker"), timeout=10.0)
        main.process.send_signal(signal.SIGSTOP)
        took = run_until(runtime, lambda: not runtime.is_active("people_tracker"), timeout=5.0)
        assert took <= lease + 1.0  # zenoh's default lease would be 10 s


@pytest.mark.slow
def test_stand_in_reports_a_killed_host_and_reactivates_when_it_restarts() -> None:
    port = pick_free_port()
    runtime = Runtime()
    with ZenohBus("main", connect=[loopback(port)]) as bus:
        proxy = runtime.add(RemoteComponent("people_tracker", host="tracker", bus=bus))
        with peer("host", port, 2.0) as tracker:
            tracker.expect("ready")
            runtime.activate("people_tracker")
            run_until(runtime, lambda: proxy.remote_state == "active", timeout=10.0)
            tracker.expect("activated", component="people_tracker")
            tracker.kill()
            run_until(runtime, lambda: proxy.link == "lost", timeout=5.0)
            assert proxy.active and "left the network" in proxy.link_events[-1][2]
        with peer("host", port, 2.0) as tracker:   # restarted on the same port
            tracker.expect("ready")
            run_until(runtime, lambda: proxy.link == "up" or proxy.failed, timeout=10.0)
            assert proxy.active and proxy.remote_state == "active"
            assert [kind for _, kind, _ in proxy.link_events] == ["lost", "restored"]
            tracker.expect("activated", component="people_tracker")


@pytest.mark.slow
def test_activation_is_restored_when_a_partition_heals() -> None:
    port = pick_free_port()
    runtime = Runtime()
    with ZenohBus("main", connect=[loopback(port)], lease=1.0) as bus:
        proxy = runtime.add(RemoteComponent("people_tracker", host="tracker", bus=bus,
                                            request_timeout=5.0))
        with peer("host", port, 1.0) as tracker:
            tracker.expect("ready")
            runtime.activate("people_tracker")
            run_until(runtime, lambda: proxy.link == "up", timeout=10.0)
            tracker.process.send_signal(signal.SIGSTOP)  # cut off: silent past the lease
            run_until(runtime, lambda: proxy.link == "lost", timeout=5.0)
            tracker.process.send_signal(signal.SIGCONT)  # the partition heals
            run_until(runtime, lambda: proxy.link == "up" or proxy.failed, timeout=15.0)
            assert proxy.active and proxy.remote_state == "active"
            assert [kind for _, kind, _ in proxy.link_events] == ["lost", "restored"]
            time.sleep(0.5)
            runtime.run(duration=0.2)  # a late 'released' of the old grant changes nothing
            assert proxy.active and proxy.link == "up"


def test_settings_are_validated_and_default_to_loopback() -> None:
    settings = ZenohSettings()
    assert settings.listen == ["tcp/127.0.0.1:0"] and not settings.multicast_scouting
    config = settings.to_config()
    assert json.loads(config.get_json("scouting/multicast/enabled")) is False
    with pytest.raises(ConfigError, match="listen.*not a zenoh locator"):
        ZenohSettings(listen=["127.0.0.1:7447"])
    with pytest.raises(ConfigError, match="lease"):
        ZenohSettings(lease=0)


def test_a_port_in_use_is_a_clear_error() -> None:
    port = pick_free_port()
    with ZenohBus("first", listen=[loopback(port)]):
        with pytest.raises(TransportError, match="cannot open a zenoh session listening on"):
            ZenohBus("second", listen=[loopback(port)])


def test_interpreter_exits_with_a_live_callback_subscriber_left_open() -> None:
    script = ("from cogarch.transport.zenoh_session import ZenohBus\n"
              "bus = ZenohBus('forgetful')\n"
              "bus.subscribe('x/**', lambda k, p: None)\n"
              "bus.watch_tokens('cogarch/process/*', print, print)\n")
    result = subprocess.run([sys.executable, "-c", script], timeout=15, capture_output=True)
    assert result.returncode == 0, result.stderr
