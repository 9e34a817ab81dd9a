"""The knowledge base: typed instances, facts, functions, goals, queries, events, problem files."""

from __future__ import annotations

import pytest

from cogarch.errors import ConfigError
from cogarch.tier2_planner.knowledge_base import KnowledgeBase, KnowledgeError


def test_problem_loads_instances_facts_functions_and_goals(kb):
    assert kb.instances("place") == {"kitchen": "room", "hall": "room", "office": "room"}
    assert ("robot_at", "tiago", "kitchen") in kb.facts()
    assert kb.function("(battery tiago)") == 100.0
    assert kb.goals == ["(parcel_at box office)"]
    assert kb.unmet_goals() == ["(parcel_at box office)"]


def test_facts_as_text_or_tuple_and_queries_with_patterns(kb):
    assert kb.add_fact("(robot_at tiago hall)")
    assert not kb.add_fact("robot_at", "tiago", "hall")  # already true
    answers = kb.query("robot_at ?r ?p")
    assert answers == [{"r": "tiago", "p": "hall"}, {"r": "tiago", "p": "kitchen"}]
    assert answers[0]["?r"] == "tiago"
    assert kb.query("(connected hall ?to)") == [{"to": "kitchen"}, {"to": "office"}]
    assert kb.query("robot_at tiago office") == []
    assert kb.query("robot_at tiago hall") == [{}]
    assert kb.query("(and (robot_at tiago ?here) (connected ?here ?next))") == [
        {"here": "hall", "next": "kitchen"}, {"here": "hall", "next": "office"},
        {"here": "kitchen", "next": "hall"}]
    assert kb.remove_fact(("robot_at", "tiago", "hall"))
    assert not kb.remove_fact(("robot_at", "tiago", "hall"))


def test_holds_evaluates_conditions_and_comparisons(kb):
    assert kb.holds("(robot_at tiago kitchen)")
    assert kb.holds("(and (robot_at tiago kitchen) (not (robot_at tiago hall)))")
    assert kb.holds("(or (robot_at tiago hall) (parcel_at box kitchen))")
    assert kb.holds("(> (battery tiago) 50)")
    assert not kb.holds("(<= (battery tiago) (- 100 1))")
    assert kb.holds("(exists (?p - room) (parcel_at box ?p))")
    assert not kb.holds("(forall (?p - room) (connected hall ?p))")


@pytest.mark.parametrize("call, words", [
    (lambda kb: kb.add_instance("lift", "elevatr"), "unknown type 'elevatr'"),
    (lambda kb: kb.add_fact("(robot_att tiago kitchen)"), "did you mean 'robot_at'"),
    (lambda kb: kb.add_fact("(robot_at tiago)"), "takes 2 argument(s)"),
    (lambda kb: kb.add_fact("(robot_at tiago kitchn)"), "did you mean 'kitchen'"),
    (lambda kb: kb.add_fact("(robot_at kitchen tiago)"), "type mismatch"),
    (lambda kb: kb.holds("(> (batery tiago) 3)"), "did you mean 'battery'"),
    (lambda kb: kb.set_function("(battery tiago)", "full"), "expected a number"),
    (lambda kb: kb.set_goals(["(parcel_at box garage)"]), "unknown object 'garage'"),
    (lambda kb: kb.add_instance("box", "robot"), "already exists with type 'parcel'"),
])
def test_bad_input_is_a_clear_error_with_the_closest_name(kb, call, words):
    with pytest.raises(KnowledgeError) as err:
        call(kb)
    assert words in str(err.value)


def test_change_events_reach_subscribers_until_they_unsubscribe(kb):
    events = []
    unsubscribe = kb.subscribe(events.append)
    kb.add_instance("garage", "room")
    kb.add_fact("connected", "garage", "hall")
    kb.set_function("(battery tiago)", 80)
    kb.set_goals(["(robot_at tiago garage)"])
    kb.remove_instance("garage", cascade=True)  # its facts and the goal naming it go first
    assert [(e.kind, e.element, e.name) for e in events] == [
        ("add", "instance", "garage"), ("add", "fact", "connected"),
        ("update", "function", "battery"), ("update", "goals", "goals"),
        ("remove", "fact", "connected"), ("update", "goals", "goals"),
        ("remove", "instance", "garage")]
    assert events[2].value == 80.0 and kb.goals == []
    unsubscribe()
    kb.add_fact("(robot_at tiago hall)")
    assert len(events) == 7


def test_save_and_load_round_trip(kb, tmp_path):
    kb.set_function("(battery tiago)", 42.5)
    path = tmp_path / "saved.pddl"
    kb.save_problem(path)
    again = KnowledgeBase(kb.domain)
    again.load_problem(path)
    assert again.facts() == kb.facts()
    assert again.instances() == kb.instances()
    assert again.function_values() == kb.function_values()
    assert again.goals == kb.goals


def test_unknown_predicate_in_a_problem_names_file_and_line(kb, tmp_path):
    path = tmp_path / "bad.pddl"
    path.write_text("(define (problem p) (:domain delivery_navigation)\n (:objects r - robot)\n"
                    " (:init\n  (robot_att r r))\n (:goal (and)))")
    with pytest.raises(ConfigError) as err:
        kb.load_problem(path)
    assert err.value.file == str(path) and err.value.line == 4
    assert "did you mean 'robot_at'" in str(err.value)


def test_type_mismatch_in_a_problem_names_file_and_line(kb, tmp_path):
    path = tmp_path / "bad.pddl"
    path.write_text("(define (problem p) (:domain delivery_parcels)\n (:objects r - robot "
                    "b - parcel)\n (:init)\n (:goal (and\n  (robot_at b r))))")
    with pytest.raises(ConfigError, match=r"bad.pddl:5: .*type mismatch"):
        kb.load_problem(path)


def test_problem_for_another_domain_is_refused(kb):
    with pytest.raises(ConfigError, match="problem is for domain 'rovers'"):
        kb.load_problem_string("(define (problem p) (:domain rovers) (:init) (:goal (and)))")
