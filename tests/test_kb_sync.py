"""Knowledge base -> graph, one way: typed instances become nodes, predicates become arcs."""

from __future__ import annotations

import pytest

from cogarch.errors import ConfigError
from cogarch.knowledge_graph.graph import KnowledgeGraph
from cogarch.knowledge_graph.kb_sync import KnowledgeGraphSync
from cogarch.knowledge_graph.transforms import Transform
from cogarch.tier2_planner.fragments import load_domain
from cogarch.tier2_planner.knowledge_base import KnowledgeBase


def test_existing_knowledge_is_copied_at_start(kb):
    graph = KnowledgeGraph()
    KnowledgeGraphSync(kb, graph, types=["robot", "place"], predicates=["robot_at", "connected"])
    assert graph.node("kitchen")["type"] == "place"  # a room is synced as the configured place
    assert graph.node("tiago")["type"] == "robot"
    assert not graph.has_node("box")  # parcels are not a synced type
    assert graph.arcs("robot_at") == [("tiago", "kitchen", "robot_at")]
    assert len(graph.arcs("connected")) == 4


def test_changes_follow_as_events_including_removals(kb):
    graph = KnowledgeGraph()
    seen = []
    graph.subscribe(seen.append)
    KnowledgeGraphSync(kb, graph, types=["robot", "place"], predicates=["robot_at"])
    seen.clear()
    kb.remove_fact("(robot_at tiago kitchen)")
    kb.add_fact("(robot_at tiago hall)")
    assert graph.arcs("robot_at") == [("tiago", "hall", "robot_at")]
    assert [(e.kind, e.element) for e in seen] == [("remove", "arc"), ("add", "arc")]
    kb.add_instance("garage", "room")
    assert graph.node("garage")["type"] == "place"
    kb.remove_instance("hall", cascade=True)
    assert not graph.has_node("hall") and graph.arcs("robot_at") == []


def test_one_argument_predicates_are_self_arcs():
    domain = load_domain([("lights.pddl", "(define (domain lights) (:types lamp)"
                           " (:predicates (lit ?l - lamp)))")])
    kb = KnowledgeBase(domain)
    kb.add_instance("lamp1", "lamp")
    graph = KnowledgeGraph()
    KnowledgeGraphSync(kb, graph, types=["lamp"], predicates=["lit"])
    kb.add_fact("(lit lamp1)")
    assert graph.arcs("lit") == [("lamp1", "lamp1", "lit")]
    kb.remove_fact("(lit lamp1)")
    assert graph.arcs("lit") == []


def test_nodes_another_tier_made_are_reused_and_kept(kb):
    graph = KnowledgeGraph()
    graph.set_transform("map", "office", Transform.from_2d(3.0, 1.0, 0.0))
    graph.update_node("office", pose_source="map loader")
    KnowledgeGraphSync(kb, graph, types=["place"], predicates=["connected"])
    assert graph.has_arc("hall", "office", "connected")
    kb.remove_instance("office", cascade=True)
    assert graph.has_node("office") and graph.pose2d("office")[0] == 3.0
    assert not graph.has_arc("hall", "office", "connected")


def test_it_stops_following_when_closed(kb):
    graph = KnowledgeGraph()
    sync = KnowledgeGraphSync(kb, graph, types=["robot", "place"], predicates=["robot_at"])
    sync.close()
    kb.add_fact("(robot_at tiago hall)")
    assert graph.arcs("robot_at") == [("tiago", "kitchen", "robot_at")]


@pytest.mark.parametrize("types, predicates, words", [
    (["robto"], [], "did you mean 'robot'"),
    (["robot", "place"], ["robot_att"], "did you mean 'robot_at'"),
    (["robot"], ["robot_at"], "not a synced type"),
])
def test_bad_configuration_is_a_clear_error(kb, types, predicates, words):
    with pytest.raises(ConfigError, match=words):
        KnowledgeGraphSync(kb, KnowledgeGraph(), types=types, predicates=predicates)


def test_three_argument_predicates_are_refused():
    domain = load_domain([("d.pddl", "(define (domain d) (:types a)"
                           " (:predicates (between ?x ?y ?z - a)))")])
    with pytest.raises(ConfigError, match="has 3 arguments"):
        KnowledgeGraphSync(KnowledgeBase(domain), KnowledgeGraph(), types=["a"],
                           predicates=["between"])
