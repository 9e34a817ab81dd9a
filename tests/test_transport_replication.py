"""Graph replication over the in-process bus: deltas, late joiners, gaps, restarts, no echo."""

from __future__ import annotations

import json

import numpy as np
import pytest

from cogarch.knowledge_graph.graph import KnowledgeGraph
from cogarch.knowledge_graph.transforms import Transform
from cogarch.runtime import Runtime
from cogarch.transport.bus import InProcessBus, InProcessNetwork, TransportError, key_matches
from cogarch.transport.graph_replication import GraphPublisher, GraphReplica, GraphReplication


def graph_state(graph: KnowledgeGraph) -> dict:
    """Everything a replica must reproduce, in comparable form."""
    return {
        "nodes": {n: graph.node(n) for n in graph.nodes()},
        "arcs": sorted(graph.arcs()),
        "tfs": sorted((p, c, np.round(t.matrix, 12).tolist(), s)
                      for p, c, t, s in graph.transforms()),
    }


def populate(graph: KnowledgeGraph) -> None:
    graph.add_node("robot", "robot", battery=0.9)
    graph.add_node("kitchen", "waypoint")
    graph.add_arc("robot", "kitchen", "robot_at")
    graph.set_transform("map", "odom", Transform.from_2d(1.0, 2.0, 0.3), stamp=1.5)
    graph.set_transform("odom", "base_link", Transform.from_xyz_rpy((0.5, 0, 0.1), (0, 0, 1.0)))
    graph.add_node("person_1", "person", mood="negative", velocity=[0.1, -0.2],
                   mood_probabilities={"negative": 0.8, "neutral": 0.2, "positive": 0.0})
    graph.set_transform("map", "person_1", Transform.from_2d(3.0, 1.0, 0.0), stamp=2.0)


@pytest.fixture()
def network() -> InProcessNetwork:
    return InProcessNetwork()


def test_key_expressions_match_like_zenoh() -> None:
    assert key_matches("a/*/c", "a/b/c")
    assert not key_matches("a/*", "a/b/c")
    assert key_matches("a/**", "a/b/c") and key_matches("a/**", "a")
    assert key_matches("cogarch/process/*", "cogarch/process/p1")


def test_replica_started_first_follows_every_change(network: InProcessNetwork) -> None:
    owner_graph, mirror = KnowledgeGraph(), KnowledgeGraph()
    publisher = GraphPublisher(InProcessBus("owner", network), owner_graph, "robot")
    replica = GraphReplica(InProcessBus("mirror", network), mirror, "robot")
    populate(owner_graph)
    assert replica.wait_for(publisher.seq, timeout=1.0)
    assert graph_state(mirror) == graph_state(owner_graph)
    owner_graph.add_node("person_2", "person", velocity=np.array([0.5, 0.25]), seen=np.int64(3))
    replica.wait_for(publisher.seq, timeout=1.0)
    assert mirror.node("person_2") == {"type": "person", "velocity": [0.5, 0.25], "seen": 3}
    owner_graph.remove_node("person_2")
    assert mirror.pose2d("base_link") == pytest.approx(owner_graph.pose2d("base_link"))

    owner_graph.update_node("person_1", mood="positive")
    owner_graph.remove_arc("robot", "kitchen", "robot_at")
    owner_graph.remove_node("person_1")
    replica.wait_for(publisher.seq, timeout=1.0)
    assert graph_state(mirror) == graph_state(owner_graph)
    assert replica.feed.duplicates == 0 and replica.feed.gaps == 0 and not replica.errors


def test_late_joiner_gets_snapshot_then_later_deltas_without_gap_or_duplicate(
        network: InProcessNetwork) -> None:
    owner_graph, mirror = KnowledgeGraph(), KnowledgeGraph()
    owner_bus, mirror_bus = InProcessBus("owner", network), InProcessBus("mirror", network)
    publisher = GraphPublisher(owner_bus, owner_graph, "robot")
    populate(owner_graph)
    seen: list[int] = []
    mirror_bus.subscribe("cogarch/feed/graph/robot/delta",
                         lambda key, payload: seen.append(json.loads(payload)["s"]))
    replica = GraphReplica(mirror_bus, mirror, "robot")
    assert replica.wait_synced(timeout=1.0)
    assert replica.seq == publisher.seq  # the snapshot holds every change so far
    for i in range(5):
        owner_graph.update_node("robot", battery=0.8 - i / 10)
    assert replica.wait_for(publisher.seq, timeout=1.0)
    assert graph_state(mirror) == graph_state(owner_graph)
    assert seen == list(range(publisher.seq - 4, publisher.seq + 1))
    assert replica.feed.snapshots == 1 and replica.feed.duplicates == 0


class HoldingBus(InProcessBus):
    """An owner bus that keeps snapshot queries until ``release()``: a slow network."""

    def __init__(self, *args, **kwargs) -> None:
        self.held: list = []
        super().__init__(*args, **kwargs)

    def serve(self, key_expr, handler):
        def hold(request):
            self.held.append((handler, request))
        return super().serve(key_expr, hold)

    def release(self) -> None:
        while self.held:
            handler, request = self.held.pop(0)
            handler(request)


def test_deltas_published_while_the_snapshot_is_in_flight_are_held_and_replayed(
        network: InProcessNetwork) -> None:
    owner_graph, mirror = KnowledgeGraph(), KnowledgeGraph()
    owner_bus = HoldingBus("owner", network)
    publisher = GraphPublisher(owner_bus, owner_graph, "robot")
    populate(owner_graph)
    replica = GraphReplica(InProcessBus("mirror", network), mirror, "robot")
    owner_graph.update_node("robot", battery=0.5)      # arrive before the snapshot: held
    owner_graph.add_node("door", "door", open=False)
    owner_bus.release()                                # the snapshot already holds both
    owner_graph.update_node("door", open=True)
    assert replica.wait_for(publisher.seq, timeout=1.0)
    assert graph_state(mirror) == graph_state(owner_graph)
    assert replica.feed.duplicates == 2 and replica.feed.snapshots == 1


def test_a_lost_delta_triggers_a_fresh_snapshot(network: InProcessNetwork) -> None:
    owner_graph, mirror = KnowledgeGraph(), KnowledgeGraph()
    publisher = GraphPublisher(InProcessBus("owner", network), owner_graph, "robot")
    replica = GraphReplica(InProcessBus("mirror", network), mirror, "robot")
    populate(owner_graph)
    replica.wait_for(publisher.seq, timeout=1.0)
    publisher.feed.seq += 1  # as if one delta had been lost on the way
    owner_graph.update_node("robot", battery=0.1)
    assert replica.wait_for(publisher.seq, timeout=1.0)
    assert replica.feed.gaps == 1 and replica.feed.snapshots == 2
    assert graph_state(mirror) == graph_state(owner_graph)


class LossyBus(InProcessBus):
    """An owner bus that loses the next delta it publishes."""

    lose_next = False

    def publish(self, key: str, payload: bytes) -> None:
        if self.lose_next and key.endswith("/delta"):
            self.lose_next = False
            return
        super().publish(key, payload)


def test_a_lost_last_delta_is_noticed_from_the_owners_announcement(
        network: InProcessNetwork) -> None:
    owner_graph, mirror = KnowledgeGraph(), KnowledgeGraph()
    owner_bus = LossyBus("owner", network)
    publisher = GraphPublisher(owner_bus, owner_graph, "robot")
    replica = GraphReplica(InProcessBus("mirror", network), mirror, "robot")
    populate(owner_graph)
    replica.wait_for(publisher.seq, timeout=1.0)
    owner_bus.lose_next = True
    owner_graph.update_node("robot", battery=0.05)  # lost, and nothing comes after it
    replica.poll()
    assert mirror.node("robot")["battery"] == 0.9
    publisher.feed.announce()  # what the owner's feed does every 0.5 s
    assert replica.wait_synced(timeout=1.0)
    assert mirror.node("robot")["battery"] == 0.05 and replica.feed.gaps == 1


def test_restarted_owner_replaces_what_the_previous_run_published(network: InProcessNetwork) -> None:
    mirror = KnowledgeGraph()
    mirror.add_node("local_only", "note")
    first = KnowledgeGraph()
    bus = InProcessBus("owner", network)
    GraphPublisher(bus, first, "robot")
    replica = GraphReplica(InProcessBus("mirror", network), mirror, "robot")
    populate(first)
    replica.poll()
    assert mirror.has_node("person_1")
    bus.close()  # the owner dies
    second = KnowledgeGraph()
    second.add_node("robot", "robot", battery=0.2)
    second.set_transform("map", "odom", Transform.from_2d(0.0, 0.0, 0.0))
    GraphPublisher(InProcessBus("owner", network), second, "robot")
    assert replica.wait_synced(timeout=1.0)
    assert not mirror.has_node("person_1") and not mirror.has_node("kitchen")
    assert mirror.has_node("local_only")
    assert mirror.node("robot")["battery"] == 0.2
    assert mirror.pose2d("odom") == pytest.approx((0.0, 0.0, 0.0))


def test_two_processes_share_one_graph_without_echo(network: InProcessNetwork) -> None:
    main, tracker = KnowledgeGraph(), KnowledgeGraph()
    main_bus, tracker_bus = InProcessBus("main", network), InProcessBus("tracker", network)
    main_pub = GraphPublisher(main_bus, main, "main")
    tracker_pub = GraphPublisher(tracker_bus, tracker, "tracker")
    into_tracker = GraphReplica(tracker_bus, tracker, "main")
    into_main = GraphReplica(main_bus, main, "tracker")
    main.set_transform("map", "base_link", Transform.from_2d(1.0, 0.0, 0.0))
    into_tracker.wait_for(main_pub.seq, 1.0)
    tracker.add_node("person_1", "person", mood="neutral")
    tracker.set_transform("map", "person_1", Transform.from_2d(2.0, 0.0, 0.0))
    into_main.wait_for(tracker_pub.seq, 1.0)
    assert main.lookup_transform("base_link", "person_1").to_2d() == pytest.approx((1.0, 0, 0))
    # What the tracker mirrored from main is not sent back, and 'map' went only as a reference.
    assert main_pub.seq == 3 and tracker_pub.seq == 3  # main: map, base_link, tf; tracker: +ref
    assert not into_main.errors and not into_tracker.errors


def test_an_attribute_that_is_not_json_is_reported_naming_node_and_attribute(
        network: InProcessNetwork) -> None:
    graph = KnowledgeGraph()
    GraphPublisher(InProcessBus("owner", network), graph, "robot")
    with pytest.raises(TransportError, match=r"node 'x' attribute\(s\) \['handle'\]"):
        graph.add_node("x", "thing", ok=1, handle=object())


def test_graph_replication_component_mirrors_inside_a_runtime(network: InProcessNetwork) -> None:
    owner = Runtime()
    follower = Runtime()
    owner.add(GraphReplication(InProcessBus("owner", network), publish_as="robot"))
    follower.add(GraphReplication(InProcessBus("follower", network), follow=["robot"]))
    owner.activate("graph_replication")
    follower.activate("graph_replication")
    owner.graph.add_node("kitchen", "waypoint")
    follower.run(max_ticks=1)
    assert follower.graph.has_node("kitchen")
    with pytest.raises(ValueError, match="publish_as, follow"):
        GraphReplication(InProcessBus("x", network))


def test_missing_dist_extra_is_a_clear_error(monkeypatch: pytest.MonkeyPatch) -> None:
    import sys

    from cogarch.transport.zenoh_session import ZenohBus

    monkeypatch.setitem(sys.modules, "zenoh", None)  # as if eclipse-zenoh were not installed
    with pytest.raises(TransportError, match=r"pip install 'cogarch\[dist\]'"):
        ZenohBus("anyone")


def test_include_publishes_only_the_chosen_events_with_the_nodes_they_need(
        network: InProcessNetwork) -> None:
    owner_graph, mirror = KnowledgeGraph(), KnowledgeGraph()

    def people_only(event) -> bool:
        if event.element == "node":
            return event.kind == "remove" or event.attrs.get("type") == "person"
        return event.element == "transform" and event.target.startswith("person")

    publisher = GraphPublisher(InProcessBus("tracker", network), owner_graph, "people",
                               include=people_only)
    replica = GraphReplica(InProcessBus("main", network), mirror, "people")
    populate(owner_graph)
    replica.wait_for(publisher.seq, timeout=1.0)
    assert sorted(mirror.nodes()) == ["map", "person_1"]  # map came as a reference
    assert mirror.pose2d("person_1") == pytest.approx((3.0, 1.0, 0.0))


def test_a_replica_applying_on_arrival_needs_no_poll_and_keeps_checking(
        network: InProcessNetwork) -> None:
    owner_graph, mirror = KnowledgeGraph(), KnowledgeGraph()
    populate(owner_graph)
    publisher = GraphPublisher(InProcessBus("owner", network), owner_graph, "robot")
    bus = InProcessBus("mirror", network)
    replica = GraphReplica(bus, mirror, "robot", apply_on_arrival=True)
    assert replica.synced and graph_state(mirror) == graph_state(owner_graph)  # no poll
    for i in range(50):
        owner_graph.update_node("person_1", seen=i)
        assert mirror.node("person_1")["seen"] == i  # in the graph when publish returns
    with publisher.batch():
        owner_graph.add_node("person_2", "person", mood="neutral")
        owner_graph.add_arc("person_2", "kitchen", "near")
    assert mirror.has_arc("person_2", "kitchen", "near")
    # A bad change is still refused before it touches the graph.
    bus.publish("cogarch/feed/graph/robot/delta", json.dumps(
        {"w": publisher.feed.run, "s": publisher.seq + 1,
         "c": {"k": "node", "id": "x" * 300, "a": {"type": "person"}}}).encode())
    assert not mirror.has_node("x" * 300) and replica.feed.dropped["invalid change"] == 1
    assert replica.poll() == 0


def test_a_large_snapshot_is_loaded_with_the_collector_paused_and_it_resumes(
        network: InProcessNetwork) -> None:
    import gc

    owner_graph, mirror = KnowledgeGraph(), KnowledgeGraph()
    owner_graph.add_nodes({f"person_{i}": {"type": "person", "confidence": 0.5,
                                           "velocity": [0.0, 0.0]} for i in range(5000)})
    GraphPublisher(InProcessBus("owner", network), owner_graph, "robot")
    paused: list[bool] = []
    mirror.subscribe(lambda event: paused.append(gc.isenabled()) if len(paused) < 1 else None)
    replica = GraphReplica(InProcessBus("mirror", network), mirror, "robot")
    assert replica.wait_synced(2.0)
    assert len(mirror) == 5000 and mirror.node("person_7")["velocity"] == [0.0, 0.0]
    assert paused == [False] and gc.isenabled()
