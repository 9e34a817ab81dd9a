"""Knowledge graph queries, transform composition, notifications and export."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from cogarch.knowledge_graph import GraphError, KnowledgeGraph, Transform
from cogarch.knowledge_graph import export


@pytest.fixture
def graph() -> KnowledgeGraph:
    g = KnowledgeGraph()
    g.add_node("tiago", "robot")
    g.add_node("kitchen", "waypoint")
    g.add_node("hall", "waypoint")
    g.add_node("person_3", "person", mood="negative")
    g.add_arc("tiago", "kitchen", "robot_at")
    g.add_arc("tiago", "tiago", "idle")
    g.add_arc("tiago", "person_3", "say: hello")
    g.add_arc("person_3", "tiago", "response: hi")
    return g


def test_nodes_by_type_and_attributes(graph: KnowledgeGraph) -> None:
    assert graph.nodes("waypoint") == ["kitchen", "hall"]
    assert graph.node("person_3") == {"type": "person", "mood": "negative"}
    graph.update_node("person_3", mood="positive")
    assert graph.node("person_3")["mood"] == "positive"
    with pytest.raises(GraphError, match="already exists with type 'robot'"):
        graph.add_node("tiago", "person")
    with pytest.raises(GraphError, match="unknown node 'kitchn'.*did you mean 'kitchen'"):
        graph.node("kitchn")


def test_arcs_by_label_pattern_and_neighbours(graph: KnowledgeGraph) -> None:
    assert graph.arcs(label="robot_at") == [("tiago", "kitchen", "robot_at")]
    assert graph.arcs(label="say:*") == [("tiago", "person_3", "say: hello")]
    assert graph.arcs(target="tiago", label="response:*") == [("person_3", "tiago", "response: hi")]
    assert graph.arcs(source="tiago", label="idle") == [("tiago", "tiago", "idle")]
    assert graph.neighbours("tiago") == ["kitchen", "tiago", "person_3"]
    graph.remove_arc("tiago", "kitchen", "robot_at")
    assert graph.arcs(label="robot_at") == []
    with pytest.raises(GraphError):
        graph.add_arc("tiago", "nowhere", "robot_at")


def test_transform_chain_matches_hand_computed_pose() -> None:
    g = KnowledgeGraph()
    # map -> odom: shifted 1 m in x; odom -> base_link: at (2, 0) facing +y;
    # base_link -> camera: 0.1 m forward, 1.2 m up, optical frame (z forward, x right, y down);
    # camera -> person_3: 3 m in front of the camera along its z.
    g.set_transform("map", "odom", Transform.from_2d(1.0, 0.0, 0.0))
    g.set_transform("odom", "base_link", Transform.from_2d(2.0, 0.0, math.pi / 2))
    g.set_transform("base_link", "camera",
                    Transform.from_xyz_rpy((0.1, 0.0, 1.2), (-math.pi / 2, 0.0, -math.pi / 2)))
    g.set_transform("camera", "person_3", Transform.from_xyz_rpy((0.0, 0.0, 3.0)))
    pose = g.lookup_transform("map", "person_3")
    # The robot is at (3, 0) facing +y; the person is 3.1 m ahead of it, 1.2 m up.
    assert pose.translation == pytest.approx([3.0, 3.1, 1.2], abs=1e-9)
    # The inverse direction and a path through a common ancestor.
    back = g.lookup_transform("person_3", "map")
    assert (back * pose).almost_equal(Transform())
    g.set_transform("map", "kitchen", Transform.from_2d(5.0, 5.0, 0.0))
    in_base = g.lookup_transform("base_link", "kitchen")
    # kitchen relative to a robot at (3, 0) facing +y: 5 m ahead, 2 m to its right.
    assert in_base.to_2d() == pytest.approx((5.0, -2.0, -math.pi / 2))
    assert g.pose2d("base_link") == pytest.approx((3.0, 0.0, math.pi / 2))


def test_transform_errors() -> None:
    g = KnowledgeGraph()
    g.set_transform("map", "odom", Transform.from_2d(0, 0))
    g.set_transform("world2", "thing", Transform.from_2d(0, 0))
    with pytest.raises(GraphError, match="not connected"):
        g.lookup_transform("map", "thing")
    with pytest.raises(GraphError, match="already has parent 'map'"):
        g.set_transform("world2", "odom", Transform.from_2d(0, 0))
    with pytest.raises(GraphError, match="loop"):
        g.set_transform("odom", "map", Transform.from_2d(0, 0))
    with pytest.raises(GraphError, match="unknown node 'nowhere'"):
        g.lookup_transform("map", "nowhere")


def test_quaternion_round_trip() -> None:
    rng = np.random.default_rng(1)
    for _ in range(20):
        tf = Transform.from_xyz_rpy(rng.normal(size=3), rng.uniform(-3, 3, size=3))
        again = Transform.from_quaternion(tf.translation, tf.quaternion)
        assert again.almost_equal(tf, 1e-9)
        assert Transform.from_dict(tf.to_dict()).almost_equal(tf, 1e-9)


def test_subscribers_receive_add_update_remove(graph: KnowledgeGraph) -> None:
    graph.add_node("map", "frame")
    events = []
    unsubscribe = graph.subscribe(events.append)
    graph.add_node("person_4", "person", mood="neutral")
    graph.update_node("person_4", mood="negative")
    graph.set_transform("map", "person_4", Transform.from_2d(1, 2))
    graph.set_transform("map", "person_4", Transform.from_2d(1, 3))
    graph.add_arc("tiago", "person_4", "ask: which floor?")
    graph.remove_node("person_4")
    kinds = [(e.kind, e.element) for e in events]
    assert kinds == [("add", "node"), ("update", "node"), ("add", "transform"),
                     ("update", "transform"), ("add", "arc"), ("remove", "transform"),
                     ("remove", "arc"), ("remove", "node")]
    assert events[1].attrs["mood"] == "negative"
    unsubscribe()
    graph.add_node("person_5", "person")
    assert len(events) == 8


def test_json_round_trip_and_dot(graph: KnowledgeGraph, tmp_path) -> None:
    graph.set_transform("map", "kitchen", Transform.from_2d(1.5, -2.0, 0.3), stamp=4.0)
    graph.update_node("person_3", velocity=np.array([0.2, 0.0]))
    path = tmp_path / "g.json"
    export.save_json(graph, path)
    again = export.load_json(path)
    written, reread = json.loads(path.read_text()), export.to_json(again)
    for key in ("nodes", "arcs"):
        assert reread[key] == written[key]
    for before, after in zip(written["transforms"], reread["transforms"], strict=True):
        assert Transform.from_dict(after).almost_equal(Transform.from_dict(before), 1e-12)
    assert again.pose2d("kitchen") == pytest.approx((1.5, -2.0, 0.3))
    assert again.transform("map", "kitchen")[1] == 4.0
    assert again.arcs(label="say:*") == [("tiago", "person_3", "say: hello")]
    dot = export.to_dot(graph)
    assert '"tiago" -> "kitchen" [label="robot_at", color=black]' in dot
    assert "color=blue" in dot


def test_bad_json_is_a_clear_error(tmp_path) -> None:
    from cogarch.errors import ConfigError

    path = tmp_path / "bad.json"
    path.write_text('{"format": "cogarch-knowledge-graph", "nodes": [{"id": "a"}]}')
    with pytest.raises(ConfigError, match=r"bad.json: nodes\[0\]: missing type"):
        export.load_json(path)
    path.write_text("{not json")
    with pytest.raises(ConfigError, match="bad.json:1: invalid JSON"):
        export.load_json(path)


def test_png_drawing(graph: KnowledgeGraph, tmp_path) -> None:
    graph.set_transform("map", "kitchen", Transform.from_2d(1.0, 1.0))
    out = tmp_path / "graph.png"
    export.draw_png(graph, out)
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_add_nodes_is_add_node_for_each() -> None:
    graph, events = KnowledgeGraph(), []
    graph.add_node("robot", "robot", battery=0.5)
    graph.subscribe(events.append)
    graph.add_nodes({"p1": {"type": "person", "mood": "neutral"}, "p2": {"type": "person"}})
    assert graph.node("p1") == {"type": "person", "mood": "neutral"}
    assert [(e.kind, e.node) for e in events] == [("add", "p1"), ("add", "p2")]
    assert graph.nodes("person") == ["p1", "p2"]  # the by-type index sees the fast path
    graph.remove_node("p2")
    assert graph.nodes("person") == ["p1"]
    graph.add_nodes({"p3": {"type": "person"}, "robot": {"type": "robot", "battery": 0.4}})
    assert graph.nodes("person") == ["p1", "p3"]
    assert graph.node("robot")["battery"] == 0.4 and graph.has_node("p3")
    with pytest.raises(GraphError, match="'p4': attributes need a 'type'"):
        graph.add_nodes({"p4": {"mood": "neutral"}})
    with pytest.raises(GraphError, match="already exists with type 'robot'"):
        graph.add_nodes({"robot": {"type": "person"}})
    assert not graph.has_node("p4")


def test_add_nodes_copies_the_attributes_unless_told_not_to() -> None:
    graph = KnowledgeGraph()
    mine, given = {"type": "person", "mood": "neutral"}, {"type": "person", "mood": "neutral"}
    graph.add_nodes({"p1": mine})
    graph.add_nodes({"p2": given}, copy=False)
    mine["mood"] = given["mood"] = "negative"
    assert graph.node("p1")["mood"] == "neutral"   # a copy
    assert graph.node("p2")["mood"] == "negative"  # kept as given
    graph.add_node("p3", "person")
    assert graph.nodes("person") == ["p1", "p2", "p3"] and graph.nx_graph.has_node("p2")
