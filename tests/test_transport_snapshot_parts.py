"""Snapshots in bounded parts: reassembled into the writer's exact graph, forged or incomplete
parts never applied, a late joiner of a large graph identical to the writer's."""

from __future__ import annotations

import json

import numpy as np
import pytest

from cogarch.knowledge_graph.graph import KnowledgeGraph
from cogarch.knowledge_graph.transforms import Transform
from cogarch.transport import change_feed
from cogarch.transport.bus import InProcessBus, InProcessNetwork
from cogarch.transport.change_feed import merge_parts
from cogarch.transport.graph_replication import GraphPublisher, GraphReplica

SNAPSHOT = "cogarch/feed/graph/robot/snapshot"


def graph_state(graph: KnowledgeGraph) -> dict:
    return {
        "nodes": {n: graph.node(n) for n in graph.nodes()},
        "order": graph.nodes(),
        "arcs": sorted(graph.arcs()),
        "tfs": sorted((p, c, np.round(t.matrix, 12).tolist(), s)
                      for p, c, t, s in graph.transforms()),
    }


def big_graph(n: int) -> KnowledgeGraph:
    graph = KnowledgeGraph()
    for i in range(n):
        graph.add_node(f"person_{i}", "person", mood="neutral", confidence=0.5,
                       last_seen=i * 0.1, velocity=[0.0, float(i)], name=f"n{i}é")
    graph.add_node("robot", "robot", battery=0.9)
    graph.add_node("kitchen", "waypoint")
    graph.add_arc("robot", "kitchen", "robot_at")
    for i in range(0, n, 7):
        graph.add_arc(f"person_{i}", "kitchen", "person_at")
    graph.set_transform("map", "odom", Transform.from_2d(1.0, 2.0, 0.3), stamp=1.5)
    graph.set_transform("odom", "base_link", Transform.from_2d(0.5, 0.0, 1.0))
    return graph


@pytest.fixture()
def small_parts(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(change_feed, "SNAPSHOT_PART_BYTES", 4096)


def test_the_parts_of_a_snapshot_make_the_writer_s_state(small_parts: None) -> None:
    graph = big_graph(500)
    publisher = GraphPublisher(InProcessBus("owner", InProcessNetwork()), graph, "robot")
    parts = publisher._snapshot_parts(4096)
    assert len(parts) > 10 and all(len(p) < 4096 + 200 for p in parts[:-1])
    assert merge_parts([json.loads(p) for p in parts]) == json.loads(publisher._snapshot())
    publisher.close()


def test_a_late_joiner_gets_the_snapshot_in_parts_and_an_identical_graph(
        small_parts: None) -> None:
    network = InProcessNetwork()
    graph = big_graph(2000)
    publisher = GraphPublisher(InProcessBus("owner", network), graph, "robot")
    replies: list[dict] = []
    observer = InProcessBus("observer", network)
    observer.query(SNAPSHOT, on_reply=lambda key, data: replies.append(json.loads(data)))
    assert len(replies) > 50 and {r["n"] for r in replies} == {len(replies)}
    assert sorted(r["i"] for r in replies) == list(range(len(replies)))
    mirror = KnowledgeGraph()
    replica = GraphReplica(InProcessBus("mirror", network), mirror, "robot")
    assert replica.wait_synced(timeout=5.0)
    assert graph_state(mirror) == graph_state(graph)
    graph.update_node("person_3", mood="negative")  # and it follows on from the snapshot
    assert replica.wait_for(publisher.seq, timeout=1.0)
    assert mirror.node("person_3")["mood"] == "negative"
    assert replica.feed.snapshots == 1 and replica.feed.abandoned == 0
    publisher.close()


def test_an_incomplete_snapshot_is_abandoned_never_applied(small_parts: None) -> None:
    network = InProcessNetwork()
    graph = big_graph(300)
    publisher = GraphPublisher(InProcessBus("owner", network), graph, "robot")
    real = publisher.feed._answer
    lossy = {"on": True}

    class DropsTheLastPart:
        def __init__(self, request) -> None:
            self._request, self._sent = request, []

        def reply(self, payload: bytes) -> None:
            self._sent.append(payload)

        def reply_error(self, message: str) -> None:
            self._request.reply_error(message)

        def finish(self) -> None:
            for payload in self._sent[:-1] if lossy["on"] else self._sent:
                self._request.reply(payload)
            self._request.finish()

    publisher.feed._answer = lambda request: real(DropsTheLastPart(request))  # type: ignore
    # The queryable holds the bound method: serve the wrapper under the same key instead.
    publisher.feed._handles[0].close()
    publisher.feed._handles[0] = publisher.feed.bus.serve(SNAPSHOT, publisher.feed._answer)
    mirror = KnowledgeGraph()
    replica = GraphReplica(InProcessBus("mirror", network), mirror, "robot",
                           retry_interval=0.0)
    replica.poll()
    assert len(mirror) == 0 and not replica.synced and replica.feed.abandoned >= 1
    lossy["on"] = False  # the next query gets every part
    assert replica.wait_synced(timeout=2.0)
    assert graph_state(mirror) == graph_state(graph)
    publisher.close()


def test_a_forged_part_is_a_collision_and_nothing_is_applied(small_parts: None) -> None:
    network = InProcessNetwork()
    graph = big_graph(300)
    publisher = GraphPublisher(InProcessBus("owner", network), graph, "robot")
    attacker = InProcessBus("attacker", network)
    seen: list[dict] = []
    attacker.query(SNAPSHOT, on_reply=lambda key, data: seen.append(json.loads(data)))

    def answer(request) -> None:  # the real header and part number, another content
        forged = dict(seen[1], state={"nodes": {"intruder": {"type": "person"}},
                                      "refs": {}, "arcs": [], "tfs": []})
        request.reply(json.dumps(forged).encode())
        request.finish()

    forger = attacker.serve(SNAPSHOT, answer)
    mirror = KnowledgeGraph()
    replica = GraphReplica(InProcessBus("mirror", network), mirror, "robot")
    replica.poll()
    assert not mirror.has_node("intruder") and not replica.synced
    assert replica.feed.collisions >= 1
    forger.close()
    assert replica.wait_synced(timeout=2.0)
    assert graph_state(mirror) == graph_state(graph) and not mirror.has_node("intruder")
    publisher.close()


def test_malformed_part_numbers_are_dropped_and_counted(small_parts: None) -> None:
    network = InProcessNetwork()
    graph = big_graph(10)
    publisher = GraphPublisher(InProcessBus("owner", network), graph, "robot")
    attacker = InProcessBus("attacker", network)
    seen: list[dict] = []
    attacker.query(SNAPSHOT, on_reply=lambda key, data: seen.append(json.loads(data)))

    def answer(request) -> None:
        for i, n in ((5, 2), (-1, 1), (0, 10 ** 9), ("0", 1)):
            request.reply(json.dumps(dict(seen[0], i=i, n=n)).encode())
        request.finish()

    forger = attacker.serve(SNAPSHOT, answer)
    mirror = KnowledgeGraph()
    replica = GraphReplica(InProcessBus("mirror", network), mirror, "robot")
    assert replica.wait_synced(timeout=2.0)  # the real parts still make the snapshot
    assert replica.feed.dropped["malformed snapshot"] == 4
    assert graph_state(mirror) == graph_state(graph)
    forger.close()
    publisher.close()


def test_parts_that_do_not_fit_together_are_refused() -> None:
    assert merge_parts([{"nodes": {"a": 1}, "arcs": [1]}, {"nodes": {"b": 2}, "arcs": [2]}]) \
        == {"nodes": {"a": 1, "b": 2}, "arcs": [1, 2]}
    with pytest.raises(ValueError, match="'nodes'"):
        merge_parts([{"nodes": {"a": 1}}, {"nodes": [1]}])


def test_the_collector_is_paused_for_a_large_snapshot_and_resumed_once_it_is_loaded(
        monkeypatch: pytest.MonkeyPatch) -> None:
    import gc

    monkeypatch.setattr(change_feed, "LARGE_SNAPSHOT", 1000)
    monkeypatch.setattr(change_feed, "SNAPSHOT_PART_BYTES", 4096)
    network = InProcessNetwork()
    graph = big_graph(300)
    publisher = GraphPublisher(InProcessBus("owner", network), graph, "robot")
    assert gc.isenabled()
    replica = GraphReplica(InProcessBus("mirror", network), KnowledgeGraph(), "robot")
    assert not gc.isenabled()  # the parts are in, the snapshot waits for poll: still paused
    assert replica.wait_synced(timeout=2.0) and graph_state(replica.graph) == graph_state(graph)
    assert gc.isenabled()
    closed = GraphReplica(InProcessBus("other", network), KnowledgeGraph(), "robot")
    closed.close()  # closed before loading: the pause ends with it
    assert gc.isenabled()
    publisher.close()
