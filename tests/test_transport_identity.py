"""Who may write: forged deltas and snapshots, restarted and duplicate writers, bounded queues.

Each test is a problem found on the first transport (issue 18), replayed on the in-process
bus. The forgeries copy the real writer's header off the wire, as a peer on the network could.
"""

from __future__ import annotations

import json
import logging
import time

import pytest

from cogarch.components import Component
from cogarch.knowledge_graph.graph import KnowledgeGraph
from cogarch.runtime import Runtime
from cogarch.sim.adapter import make_sim_runtime
from cogarch.sim.scenario import parse_scenario
from cogarch.transport.bus import InProcessBus, InProcessNetwork
from cogarch.transport.graph_replication import GraphPublisher, GraphReplica
from cogarch.transport.remote_activation import RemoteComponent, serve_activations
from cogarch.transport.remote_robot import RobotFeed, command_key

DELTA = "cogarch/feed/graph/robot/delta"


@pytest.fixture()
def network() -> InProcessNetwork:
    return InProcessNetwork()


class Wire:
    """What a peer on the network sees of the graph feed: the last delta, as JSON."""

    def __init__(self, bus: InProcessBus) -> None:
        self.last: dict | None = None
        self._handle = bus.subscribe(DELTA, self._seen)

    def close(self) -> None:
        self._handle.close()

    def _seen(self, key: str, payload: bytes) -> None:
        self.last = json.loads(payload)

    def forged(self, seq_ahead: int, change: dict) -> bytes:
        """The last delta's header, numbered ``seq_ahead`` after it, carrying ``change``."""
        assert self.last is not None
        message = dict(self.last, s=self.last["s"] + seq_ahead, c=change)
        return json.dumps(message).encode()


def owner_and_replica(network: InProcessNetwork):
    graph, mirror = KnowledgeGraph(), KnowledgeGraph()
    publisher = GraphPublisher(InProcessBus("owner", network), graph, "robot")
    replica = GraphReplica(InProcessBus("mirror", network), mirror, "robot")
    graph.add_node("robot", "robot", battery=0.9)
    assert replica.wait_for(publisher.seq, timeout=1.0)
    return graph, mirror, publisher, replica


def test_a_forged_delta_is_caught_when_the_real_one_arrives_and_the_replica_heals(
        network: InProcessNetwork) -> None:
    attacker = InProcessBus("attacker", network)
    wire = Wire(attacker)
    graph, mirror, publisher, replica = owner_and_replica(network)
    attacker.publish(DELTA, wire.forged(1, {"k": "node", "id": "robot",
                                            "a": {"type": "robot", "battery": 0.0}}))
    graph.update_node("robot", battery=0.8)   # the real delta with that number
    assert replica.wait_for(publisher.seq, timeout=1.0)
    assert mirror.node("robot")["battery"] == 0.8
    assert replica.feed.collisions == 1 and replica.feed.snapshots == 2


def test_a_forged_snapshot_does_not_take_over_the_replica(network: InProcessNetwork) -> None:
    attacker = InProcessBus("attacker", network)
    wire = Wire(attacker)
    graph = KnowledgeGraph()
    GraphPublisher(InProcessBus("owner", network), graph, "robot")
    graph.add_node("robot", "robot", battery=0.9)
    forged_state = {"nodes": {"robot": {"type": "robot", "battery": 0.0},
                              "intruder": {"type": "person"}}, "refs": {}, "arcs": [], "tfs": []}

    def answer(request) -> None:
        header = {k: v for k, v in wire.last.items() if k != "c"}
        request.reply(json.dumps(dict(header, s=header["s"] + 10, p="owner",
                                      state=forged_state)).encode())
        request.finish()

    forger = attacker.serve("cogarch/feed/graph/robot/snapshot", answer)
    mirror = KnowledgeGraph()
    replica = GraphReplica(InProcessBus("mirror", network), mirror, "robot")
    replica.poll()
    assert not mirror.has_node("intruder")
    assert not replica.synced and replica.feed.collisions >= 1  # it says so, never "synced"
    forger.close()  # the forger goes: the next query gets the one true answer
    assert replica.wait_synced(timeout=2.0)
    assert mirror.node("robot")["battery"] == 0.9 and not mirror.has_node("intruder")


def test_a_forged_delta_far_ahead_causes_one_resync_not_a_storm(
        network: InProcessNetwork) -> None:
    attacker = InProcessBus("attacker", network)
    wire = Wire(attacker)
    graph, mirror, publisher, replica = owner_and_replica(network)
    attacker.publish(DELTA, wire.forged(1000, {"k": "node", "id": "x", "a": {"type": "t"}}))
    deadline = time.monotonic() + 0.6
    while time.monotonic() < deadline:
        replica.poll()
        publisher.feed.announce()
        time.sleep(0.01)
    assert replica.synced and replica.feed.snapshots == 2  # the first, and one resync
    assert not mirror.has_node("x")
    graph.update_node("robot", battery=0.5)
    assert replica.wait_for(publisher.seq, timeout=1.0)
    assert mirror.node("robot")["battery"] == 0.5


def test_a_delta_from_a_future_run_is_ignored(network: InProcessNetwork) -> None:
    attacker = InProcessBus("attacker", network)
    wire = Wire(attacker)
    graph, mirror, publisher, replica = owner_and_replica(network)
    message = json.loads(wire.forged(5, {"k": "node", "id": "x", "a": {"type": "t"}}))
    if "e" in message:  # the first transport's epoch: [wall clock ns, random]
        message["e"] = [message["e"][0] + 10 ** 12, "f" * 12]
    if "w" in message:
        message["w"] = "f" * 16
    attacker.publish(DELTA, json.dumps(message).encode())
    replica.poll()
    graph.update_node("robot", battery=0.4)
    assert replica.wait_for(publisher.seq, timeout=1.0)
    assert mirror.node("robot")["battery"] == 0.4 and not mirror.has_node("x")
    assert replica.feed.snapshots == 1
    assert replica.feed.dropped["delta from a writer not followed"] == 1


def test_a_writer_restarted_with_its_clock_behind_is_followed(
        network: InProcessNetwork, monkeypatch: pytest.MonkeyPatch) -> None:
    graph, mirror, publisher, replica = owner_and_replica(network)
    publisher.feed.bus.close()  # the writer's process dies
    publisher.close()
    behind = time.time_ns() - 60 * 10 ** 9
    monkeypatch.setattr(time, "time_ns", lambda: behind)  # its host's clock: a minute behind
    second = KnowledgeGraph()
    second.add_node("robot", "robot", battery=0.3)
    restarted = GraphPublisher(InProcessBus("owner", network), second, "robot")
    second.update_node("robot", battery=0.2)
    assert replica.wait_for(restarted.seq, timeout=1.0)
    assert mirror.node("robot")["battery"] == 0.2
    assert replica.feed.writer == restarted.feed.run and replica.health == "synced"


class HoldingBus(InProcessBus):
    """An owner bus that keeps snapshot queries until ``release()``: a slow network."""

    def __init__(self, *args, **kwargs) -> None:
        self.held: list = []
        super().__init__(*args, **kwargs)

    def serve(self, key_expr, handler):
        return super().serve(key_expr, lambda request: self.held.append((handler, request)))

    def release(self) -> None:
        while self.held:
            handler, request = self.held.pop(0)
            handler(request)


def test_waiting_deltas_are_bounded_and_overflow_resyncs_once(network: InProcessNetwork) -> None:
    graph = KnowledgeGraph()
    owner_bus = HoldingBus("owner", network)
    publisher = GraphPublisher(owner_bus, graph, "robot")
    mirror = KnowledgeGraph()
    replica = GraphReplica(InProcessBus("mirror", network), mirror, "robot", max_pending=50)
    graph.add_node("robot", "robot", battery=1.0)
    for i in range(500):  # the snapshot is slow to come: deltas pile up
        graph.update_node("robot", battery=i / 1000)
    assert len(replica.feed._held) <= 50 and replica.feed.overflows >= 1
    owner_bus.release()
    assert replica.wait_for(publisher.seq, timeout=1.0)
    assert mirror.node("robot")["battery"] == 0.499


def test_two_writers_of_one_name_are_a_conflict_not_a_silent_switch(
        network: InProcessNetwork, caplog: pytest.LogCaptureFixture) -> None:
    graph, mirror, publisher, replica = owner_and_replica(network)
    other_graph = KnowledgeGraph()
    other_bus = InProcessBus("intruder", network)
    with caplog.at_level(logging.WARNING):
        other = GraphPublisher(other_bus, other_graph, "robot")
    other_graph.add_node("robot", "robot", battery=0.01)
    replica.poll()
    assert replica.health == "conflict" and not replica.synced
    assert "'owner'" in replica.conflict and "'intruder'" in replica.conflict
    assert any(publisher.feed.run in r.message and other.feed.run in r.message
               for r in caplog.records)
    assert mirror.node("robot")["battery"] == 0.9  # still the first writer's graph
    graph.update_node("robot", battery=0.7)
    replica.poll()
    assert mirror.node("robot")["battery"] == 0.7
    publisher.feed.bus.close()  # the first writer leaves: the other is now the only one
    publisher.close()
    other_graph.update_node("robot", battery=0.02)
    assert replica.wait_for(other.seq, timeout=1.0)
    assert replica.health == "synced" and replica.owner_alive
    assert mirror.node("robot")["battery"] == 0.02


def test_malformed_and_out_of_bounds_messages_are_dropped_and_counted(
        network: InProcessNetwork) -> None:
    attacker = InProcessBus("attacker", network)
    wire = Wire(attacker)
    graph, mirror, publisher, replica = owner_and_replica(network)
    bad = [b"not json", b"[1, 2]", json.dumps({"w": "short", "s": 1, "c": {}}).encode(),
           wire.forged(1, {"k": "tf", "p": "map", "c": "robot", "m": [float("nan")] * 16}),
           wire.forged(1, {"k": "node", "id": "x" * 1000, "a": {"type": "t"}}),
           wire.forged(1, {"k": "explode"})]
    wire.close()
    for payload in bad:
        attacker.publish(DELTA, payload)
    replica.poll()
    assert sum(replica.feed.dropped.values()) == len(bad)
    assert replica.synced and mirror.nodes() == graph.nodes()
    graph.update_node("robot", battery=0.6)
    assert replica.wait_for(publisher.seq, timeout=1.0)


class Tracker(Component):
    name = "people_tracker"


class SocialMove(Component):
    name = "social_move"
    dependencies = ("people_tracker",)

    def __init__(self) -> None:
        super().__init__()
        self.lost: list[str] = []
        self.restored: list[str] = []

    def on_dependency_lost(self, dependency: str, reason: str) -> None:
        self.lost.append(reason)

    def on_dependency_restored(self, dependency: str) -> None:
        self.restored.append(dependency)


def test_two_processes_with_one_id_hold_and_lose_their_activations_separately() -> None:
    network = InProcessNetwork()
    host = Runtime()
    host.add(Tracker())
    server = serve_activations(host, InProcessBus("tracker", network), lease=5.0)
    mains = []
    for _ in range(2):  # two hosts whose '<host>-<pid>' coincide
        runtime = Runtime()
        bus = InProcessBus("main", network)
        runtime.add(RemoteComponent("people_tracker", host="tracker", bus=bus))
        runtime.activate("people_tracker")
        mains.append((runtime, bus))
    for _ in range(3):
        host.run(duration=0.1)
        for runtime, _ in mains:
            runtime.run(duration=0.1)
    assert len(host.activators("people_tracker")) == 2
    assert server.conflicts and "called 'main'" in server.conflicts[0]
    mains[0][1].close()  # one of them is killed
    host.run(duration=0.1)
    assert host.activators("people_tracker") == [
        mains[1][0].component("people_tracker").activator]
    assert len(server.releases) == 1


def test_a_lost_host_is_reported_and_the_activation_restored_when_it_returns() -> None:
    network = InProcessNetwork()
    main = Runtime()
    proxy = main.add(RemoteComponent("people_tracker", host="tracker",
                                     bus=InProcessBus("main", network)))
    move = main.add(SocialMove())

    def start_host() -> tuple[Runtime, InProcessBus]:
        runtime = Runtime()
        runtime.add(Tracker())
        bus = InProcessBus("tracker", network)
        serve_activations(runtime, bus)
        return runtime, bus

    host, host_bus = start_host()
    main.activate("social_move")
    for _ in range(3):
        host.run(duration=0.1)
        main.run(duration=0.1)
    assert host.is_active("people_tracker") and proxy.link == "up"
    host_bus.close()  # the host process restarts (or the network splits)
    main.run(duration=0.1)
    assert proxy.active and proxy.link == "lost" and move.lost and not move.restored
    host, host_bus = start_host()
    for _ in range(3):
        host.run(duration=0.1)
        main.run(duration=0.1)
    assert host.is_active("people_tracker")  # activated again, nobody asked twice
    assert proxy.link == "up" and move.restored == ["people_tracker"]
    assert [kind for _, kind, _ in proxy.link_events] == ["lost", "restored"]


HALL = """
map:
  rooms: [[0, 0, 8, 3]]
robot:
  start: [1.0, 1.5, 0.0]
people: []
"""


def test_the_robot_obeys_only_its_controllers_and_commands_within_bounds() -> None:
    network = InProcessNetwork()
    runtime, world = make_sim_runtime(parse_scenario(HALL))
    feed = runtime.add(RobotFeed(InProcessBus("robot", network), controllers=["main"],
                                 max_linear=0.5))
    runtime.activate("robot_feed")
    stranger = InProcessBus("stranger", network)
    key = command_key("robot")
    for command in ({"op": "velocity", "linear": 0.3, "angular": 0.0},          # no sender
                    {"op": "velocity", "linear": 0.3, "angular": 0.0, "from": "stranger"},
                    {"op": "velocity", "linear": 9.0, "angular": 0.0, "from": "main"},
                    {"op": "velocity", "linear": "fast", "angular": 0.0, "from": "main"},
                    {"op": "self_destruct", "from": "main"}):
        stranger.publish(key, json.dumps(command).encode())
    stranger.publish(key, b"\xff not json")
    runtime.run(duration=1.0)
    assert world.robot.pose[0] == pytest.approx(1.0)
    assert sum(feed.refused.values()) == 6
    from cogarch.transport.remote_robot import RemoteRobot

    RemoteRobot(InProcessBus("main", network), "robot").send_velocity(0.3, 0.0)
    runtime.run(duration=1.0)
    assert world.robot.pose[0] > 1.05


# ----------------------------------------------------------------- batches (one message a tick)
class Deltas:
    """Every delta payload on the wire, decoded."""

    def __init__(self, bus: InProcessBus) -> None:
        self.messages: list[dict] = []
        self._handle = bus.subscribe(DELTA, lambda key, payload: self.messages.append(
            json.loads(payload)))


def test_a_batch_is_one_message_and_the_replica_applies_every_change_in_order(
        network: InProcessNetwork) -> None:
    wire = Deltas(InProcessBus("watcher", network))
    graph, mirror, publisher, replica = owner_and_replica(network)
    seen: list[int] = []
    mirror.subscribe(lambda event: seen.append(event.attrs["i"]) if event.node == "robot"
                     and event.kind == "update" and "i" in event.attrs else None)
    before = len(wire.messages)
    with publisher.batch():
        for i in range(300):
            graph.update_node("robot", i=i)
        with publisher.batch():          # nested: still the one batch
            graph.add_node("person_1", "person", mood="negative")
        assert len(wire.messages) == before  # nothing sent before the tick ends
    (message,) = wire.messages[before:]
    assert message["s"] == publisher.seq - 300 and len(message["b"]) == 301
    assert replica.wait_for(publisher.seq, timeout=1.0)
    assert seen == list(range(300))          # every change applied, one by one, in order
    assert mirror.node("person_1")["mood"] == "negative"
    assert replica.feed.gaps == 0 and replica.feed.snapshots == 1


def test_a_lost_batch_is_a_gap_and_one_resync(network: InProcessNetwork) -> None:
    graph, mirror, publisher, replica = owner_and_replica(network)
    publish = publisher.feed.bus.publish
    publisher.feed.bus.publish = lambda key, payload: None  # this batch is lost on the way
    with publisher.batch():
        for i in range(50):
            graph.update_node("robot", i=i)
    publisher.feed.bus.publish = publish
    publisher.feed.announce()                # the announcement reveals it
    assert replica.wait_for(publisher.seq, timeout=1.0)
    assert mirror.node("robot")["i"] == 49
    assert replica.feed.gaps == 1 and replica.feed.snapshots == 2


def test_an_announcement_during_an_open_batch_is_not_a_loss(network: InProcessNetwork) -> None:
    graph, mirror, publisher, replica = owner_and_replica(network)
    with publisher.batch():
        graph.update_node("robot", battery=0.5)
        publisher.feed.announce()            # the batch is not sent yet, not lost
        replica.poll()
    assert replica.wait_for(publisher.seq, timeout=1.0)
    assert replica.feed.gaps == 0 and replica.feed.snapshots == 1


def test_a_forged_batch_over_real_numbers_is_a_collision_and_heals(
        network: InProcessNetwork) -> None:
    attacker = InProcessBus("attacker", network)
    wire = Wire(attacker)
    graph, mirror, publisher, replica = owner_and_replica(network)
    with publisher.batch():
        for i in range(5):
            graph.update_node("robot", i=i)
    assert replica.wait_for(publisher.seq, timeout=1.0)
    header = {k: v for k, v in wire.last.items() if k not in ("c", "b")}
    forged = dict(header, s=publisher.seq - 2, b=[{"k": "node", "id": "robot",
                                                    "a": {"type": "robot", "i": -1}}] * 3)
    attacker.publish(DELTA, json.dumps(forged).encode())
    assert replica.wait_for(publisher.seq, timeout=1.0)
    assert replica.feed.collisions == 1 and mirror.node("robot")["i"] == 4


def test_a_batch_with_one_bad_change_is_dropped_whole(network: InProcessNetwork) -> None:
    attacker = InProcessBus("attacker", network)
    wire = Wire(attacker)
    graph, mirror, publisher, replica = owner_and_replica(network)
    good = {"k": "node", "id": "robot", "a": {"type": "robot", "battery": 0.1}}
    header = {k: v for k, v in wire.last.items() if k not in ("c", "b")}
    for bad in ([good, {"k": "node", "id": "x" * 1000, "a": {"type": "t"}}], [], good,
                [good] * 10_001):
        attacker.publish(DELTA, json.dumps(dict(header, s=header["s"] + 1, b=bad)).encode())
    replica.poll()
    assert mirror.node("robot")["battery"] == 0.9
    assert replica.feed.dropped["invalid change"] == 1
    assert replica.feed.dropped["malformed delta"] == 3
