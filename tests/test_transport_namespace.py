"""Namespaces: two robots with the same component names on one network, and a watcher."""

from __future__ import annotations

import pytest

from cogarch.components import Component
from cogarch.knowledge_graph.graph import KnowledgeGraph
from cogarch.runtime import Runtime
from cogarch.transport.bus import InProcessBus, InProcessNetwork, TransportError
from cogarch.transport.graph_replication import GraphPublisher, GraphReplica
from cogarch.transport.namespace import Namespaced, namespace_prefix
from cogarch.transport.remote_activation import RemoteComponent, serve_activations


def test_two_robots_publish_the_same_graph_name_without_seeing_each_other() -> None:
    network = InProcessNetwork()
    graphs = {}
    for robot, battery in (("robot_a", 0.9), ("robot_b", 0.2)):
        graph = KnowledgeGraph()
        graph.add_node("robot", "robot", battery=battery)
        GraphPublisher(Namespaced(InProcessBus(robot, network), robot), graph, "robot")
        graphs[robot] = graph
    watcher = InProcessBus("watcher", network)
    mirrors = {robot: KnowledgeGraph() for robot in graphs}
    replicas = {robot: GraphReplica(Namespaced(watcher, robot), mirrors[robot], "robot")
                for robot in graphs}
    outside = GraphReplica(watcher, KnowledgeGraph(), "robot")  # no namespace: sees neither
    for robot, replica in replicas.items():
        assert replica.wait_synced(timeout=1.0)
        assert replica.health == "synced" and replica.feed.writer_process == robot
    assert mirrors["robot_a"].node("robot")["battery"] == 0.9
    assert mirrors["robot_b"].node("robot")["battery"] == 0.2
    graphs["robot_b"].update_node("robot", battery=0.1)
    replicas["robot_b"].poll()
    replicas["robot_a"].poll()
    assert mirrors["robot_b"].node("robot")["battery"] == 0.1
    assert mirrors["robot_a"].node("robot")["battery"] == 0.9
    assert outside.health == "no writer" and not outside.synced


class Tracker(Component):
    name = "people_tracker"


def test_activation_stays_inside_its_robot() -> None:
    network = InProcessNetwork()
    hosts = {}
    for robot in ("robot_a", "robot_b"):
        runtime = Runtime()
        runtime.add(Tracker())
        serve_activations(runtime, Namespaced(InProcessBus("tracker", network), robot))
        hosts[robot] = runtime
    main = Runtime()
    main.add(RemoteComponent("people_tracker", host="tracker",
                             bus=Namespaced(InProcessBus("main", network), "robot_b")))
    main.activate("people_tracker")
    for _ in range(3):
        for runtime in (*hosts.values(), main):
            runtime.run(duration=0.1)
    assert hosts["robot_b"].is_active("people_tracker")
    assert not hosts["robot_a"].is_active("people_tracker")


def test_namespace_names_are_checked() -> None:
    assert namespace_prefix("robot_a", 7) == "7/robot_a"
    with pytest.raises(TransportError, match="robot name"):
        namespace_prefix("robot/a")
    with pytest.raises(TransportError, match="domain id"):
        namespace_prefix("robot_a", 999)
