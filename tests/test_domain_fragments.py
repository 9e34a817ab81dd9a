"""Domain fragments merge into one domain; conflicts and malformed PDDL name file and line."""

from __future__ import annotations

from pathlib import Path

import pytest

from cogarch.errors import ConfigError
from cogarch.tier2_planner.fragments import builtin_domain_path, load_domain

DATA = Path(__file__).parent / "data" / "pddl"
FRAGMENTS = [DATA / "delivery_navigation.pddl", DATA / "delivery_parcels.pddl"]

NAV = """(define (domain nav)
  (:types robot place - object)
  (:predicates (robot_at ?r - robot ?p - place))
  (:action move :parameters (?r - robot ?a ?b - place)
    :precondition (robot_at ?r ?a)
    :effect (and (not (robot_at ?r ?a)) (robot_at ?r ?b))))
"""


def test_fragments_merge_types_predicates_functions_and_actions():
    domain = load_domain(FRAGMENTS)
    assert domain.names == ["delivery_navigation", "delivery_parcels"]
    assert set(domain.actions) == {"move", "pick", "drop"}
    assert domain.types["room"] == "place" and domain.types["parcel"] == "object"
    assert set(domain.predicates) == {"robot_at", "connected", "parcel_at", "carrying"}
    assert domain.functions["battery"].types == ("robot",)
    # Each declaration remembers where it came from.
    assert domain.actions["pick"].source.file.endswith("delivery_parcels.pddl")
    assert domain.predicates["robot_at"].source.file.endswith("delivery_navigation.pddl")
    assert domain.is_subtype("room", "place")


def test_merged_domain_writes_one_pddl_file_that_reads_back():
    domain = load_domain(FRAGMENTS)
    again = load_domain([("merged.pddl", domain.to_pddl())])
    assert set(again.actions) == set(domain.actions)
    assert again.types == domain.types
    assert {n: p.types for n, p in again.predicates.items()} == \
        {n: p.types for n, p in domain.predicates.items()}


def test_same_predicate_with_another_signature_names_both_files_and_lines():
    other = ("(define (domain b)\n (:types robot place - object)\n (:predicates\n"
             "   (robot_at ?r - robot))\n)")
    with pytest.raises(ConfigError) as err:
        load_domain([("nav.pddl", NAV), ("social.pddl", other)])
    message = str(err.value)
    assert message.startswith("social.pddl:4:")
    assert "nav.pddl:3" in message and "robot_at" in message


def test_same_action_twice_names_both_files_and_lines():
    with pytest.raises(ConfigError) as err:
        load_domain([("a.pddl", NAV), ("b.pddl", NAV.replace("(domain nav)", "(domain nav2)"))])
    assert str(err.value).startswith("b.pddl:4:")
    assert "'move' is declared twice" in str(err.value) and "a.pddl:4" in str(err.value)


def test_unknown_parent_type_is_located_with_a_suggestion():
    text = "(define (domain c)\n  (:types robot - object\n    lift - plase))"
    with pytest.raises(ConfigError) as err:
        load_domain([("lift.pddl", text)])
    assert str(err.value).startswith("lift.pddl:3:")
    assert "unknown parent type 'plase'" in str(err.value)


def test_a_fragment_may_use_a_parent_type_declared_in_another():
    child = "(define (domain d) (:types kitchen - place))"
    domain = load_domain([("nav.pddl", NAV), ("kitchen.pddl", child)])
    assert domain.is_subtype("kitchen", "place")


def test_unknown_predicate_in_an_action_is_located():
    bad = NAV.replace("(robot_at ?r ?b)", "(robot_att ?r ?b)")
    with pytest.raises(ConfigError) as err:
        load_domain([("nav.pddl", bad)])
    assert str(err.value).startswith("nav.pddl:6:")
    assert "did you mean 'robot_at'" in str(err.value)


def test_type_mismatch_in_an_action_is_located():
    bad = NAV.replace(":precondition (robot_at ?r ?a)", ":precondition (robot_at ?a ?r)")
    with pytest.raises(ConfigError, match="nav.pddl:5: type mismatch"):
        load_domain([("nav.pddl", bad)])


@pytest.mark.parametrize("text, line, words", [
    ("(define (domain x)\n (:predicates (p ?a))\n (:action a :parameters ()\n", 3, "never closed"),
    ("(define (domain x))\n)", 2, "unexpected ')'"),
    ("(define (domain x)\n (:predicate (p ?a)))", 2, "did you mean ':predicates'"),
    ("(define (domain x)\n (:predicates (p ?a))\n (:action a :parameters ()\n"
     "   :precondtion (p ?x)))", 4, "did you mean ':precondition'"),
    ("(define (problem x))", 1, "is this a problem file"),
])
def test_malformed_pddl_names_the_line(text, line, words):
    with pytest.raises(ConfigError) as err:
        load_domain([("bad.pddl", text)])
    assert err.value.file == "bad.pddl" and err.value.line == line
    assert words in str(err.value)


def test_missing_file_is_a_clear_error(tmp_path):
    with pytest.raises(ConfigError, match="not found"):
        load_domain([tmp_path / "nope.pddl"])


@pytest.mark.parametrize("where", ["project", "shared"])
def test_every_domain_loads_as_one_complete_file(corpus, where):
    paths = sorted((corpus(where) / "pddl").rglob("*domain*.pddl"))
    assert paths
    for path in paths:
        domain = load_domain([path])
        assert domain.actions, path


def test_builtin_domain_path_suggests_the_closest_name():
    shipped = sorted(p.stem for p in builtin_domain_path("elevator").parent.glob("*.pddl"))
    assert builtin_domain_path(shipped[0]).is_file()
    with pytest.raises(ConfigError, match="no built-in domain"):
        builtin_domain_path("no_such_domain_here")
