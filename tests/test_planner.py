"""The planner adapter: engines by name, plans validated, no plan named, timeouts enforced."""

from __future__ import annotations

from pathlib import Path

import pytest

from cogarch.errors import ConfigError
from cogarch.tier2_planner.fragments import builtin_domain_path, load_domain
from cogarch.tier2_planner.knowledge_base import KnowledgeBase
from cogarch.tier2_planner.planner import Planner

# Every problem is planned, validated and executed by tests/test_executive.py; here, from each
# corpus, a temporal one with numeric durations and a classical one with action costs.
CASES = [
    ("project", "pddl/service_robot_domain.pddl", "pddl/service_robot_problem.pddl"),
    ("project", "pddl/lift_costs_domain.pddl", "pddl/lift_costs_problem.pddl"),
    ("shared", "pddl/plansys2/road_trip_domain.pddl", "pddl/plansys2/road_trip_problem.pddl"),
    ("shared", "pddl/ipc/elevator-strips/domain.pddl", "pddl/ipc/elevator-strips/instance-1.pddl"),
]
#: (corpus, domain, problem) that no engine solves within a hundredth of a second.
LONG_SEARCH = [
    ("project", "pddl/door_team_domain.pddl", "pddl/door_team_eight_rooms.pddl"),
    ("shared", "pddl/ipc/turn-and-open-temporal/domain.pddl",
     "pddl/ipc/turn-and-open-temporal/instance-1.pddl"),
]


def loaded(root, domain_file, problem_file) -> tuple:
    domain = load_domain([root / domain_file])
    kb = KnowledgeBase(domain)
    kb.load_problem(root / problem_file)
    return domain, kb


def delivery() -> tuple:
    data = Path(__file__).parent / "data" / "pddl"
    domain = load_domain([data / "delivery_navigation.pddl", data / "delivery_parcels.pddl"])
    kb = KnowledgeBase(domain)
    kb.load_problem(data / "delivery_problem.pddl")
    return domain, kb


@pytest.fixture(scope="module")
def kairos() -> Planner:
    return Planner("kairos")


@pytest.mark.parametrize("where, domain_file, problem_file", CASES,
                         ids=[p for _, _, p in CASES])
def test_every_problem_plans_and_validates(kairos, corpus, where, domain_file, problem_file):
    domain, kb = loaded(corpus(where), domain_file, problem_file)
    result = kairos.plan(domain, kb)
    assert result.status == "plan", result.message
    assert result.validated and result.actions
    assert result.temporal == domain.temporal
    starts = [a.start for a in result.actions]
    assert starts == sorted(starts)


def test_plan_of_merged_fragments(kairos):
    domain, kb = delivery()
    result = kairos.plan(domain, kb)
    assert [(a.name, a.args) for a in result.actions] == [
        ("pick", ("tiago", "box", "kitchen")), ("move", ("tiago", "kitchen", "hall")),
        ("move", ("tiago", "hall", "office")), ("drop", ("tiago", "box", "office"))]
    name, args, start, duration = result.actions[0]
    assert (name, start, duration) == ("pick", 0.0, 0.0) and not result.temporal


def test_plans_follow_the_knowledge_base_as_it_changes(kairos):
    domain, kb = delivery()
    kb.add_fact("(connected kitchen office)")
    assert len(kairos.plan(domain, kb).actions) == 3
    kb.set_function("(battery tiago)", 15)  # one move left, then the battery is too low
    kb.remove_fact("(connected kitchen office)")
    result = kairos.plan(domain, kb)
    assert result.status == "no_plan"


def test_no_plan_names_the_unmet_goals(kairos):
    domain, kb = delivery()
    kb.remove_fact("(connected hall office)")
    result = kairos.plan(domain, kb)
    assert result.status == "no_plan" and not result.actions
    assert result.unmet_goals == ["(parcel_at box office)"]
    assert "(parcel_at box office)" in result.message


@pytest.mark.parametrize("where, domain_file, problem_file", LONG_SEARCH,
                         ids=[p for _, _, p in LONG_SEARCH])
def test_timeout_is_enforced_and_reported(corpus, where, domain_file, problem_file):
    domain, kb = loaded(corpus(where), domain_file, problem_file)
    result = Planner("kairos", timeout=0.01).plan(domain, kb)
    assert result.status == "timeout"
    assert result.planning_time < 3.0  # killed within the grace, not left to run
    assert "0.01 s" in result.message


def test_timeout_runs_in_a_child_that_still_returns_plans():
    domain, kb = delivery()
    result = Planner("kairos", timeout=20).plan(domain, kb)
    assert result.status == "plan" and len(result.actions) == 4 and result.validated


def test_fast_downward_plans_a_classical_domain():
    fragments = ["topological_navigation", "social_navigation"]
    domain = load_domain([builtin_domain_path(f) for f in fragments])
    kb = KnowledgeBase(domain)
    kb.add_instance("tiago", "robot")
    for wp in ("a", "b", "c"):
        kb.add_instance(wp, "waypoint")
    kb.add_fact("(robot_at tiago a)")
    kb.add_fact("(connected a b)")
    kb.add_fact("(social_route b c)")
    kb.set_goals(["(robot_at tiago c)"])
    for engine in ("fast-downward", "kairos"):
        result = Planner(engine).plan(domain, kb)
        assert [a.name for a in result.actions] == ["move", "social_move"], engine
        assert result.validated and result.engine == engine


@pytest.mark.parametrize("where, domain_file, problem_file", [
    ("project", "pddl/service_robot_domain.pddl", "pddl/service_robot_problem.pddl"),
    ("shared", "pddl/rosplan/turtlebot_domain.pddl", "pddl/rosplan/turtlebot_problem.pddl"),
])
def test_engine_unable_to_plan_a_problem_says_why(corpus, where, domain_file, problem_file):
    domain, kb = loaded(corpus(where), domain_file, problem_file)
    with pytest.raises(ConfigError, match=r"engine 'fast-downward' cannot plan this temporal "
                                          r"problem: it lacks .*continuous_time"):
        Planner("fast-downward").plan(domain, kb)


def test_unknown_engine_and_bad_timeout_are_config_errors():
    with pytest.raises(ConfigError, match="did you mean 'kairos'"):
        Planner("kairos2")
    with pytest.raises(ConfigError, match="timeout"):
        Planner("kairos", timeout=0)


def test_planning_without_goals_is_a_clear_error(kairos):
    domain, kb = delivery()
    kb.set_goals([])
    with pytest.raises(ConfigError, match="no goals"):
        kairos.plan(domain, kb)


def test_fast_downward_finds_the_cheapest_plan_with_integer_action_costs(test_data):
    domain, kb = loaded(test_data, "pddl/lift_costs_domain.pddl", "pddl/lift_costs_problem.pddl")
    result = Planner("fast-downward").plan(domain, kb)
    assert result.status == "plan" and result.validated and not result.temporal
    # Stopping at floor 1 on the way up (cost 1 + 1) beats the direct trip f0 -> f2 (cost 3).
    assert [(a.name, a.args) for a in result.actions if a.name == "travel"] == [
        ("travel", ("f0", "f1")), ("travel", ("f1", "f2"))]


def test_fast_downward_plans_integer_action_costs_of_the_ipc_elevator(shared_data):
    domain, kb = loaded(shared_data, "pddl/ipc/elevator-strips/domain.pddl",
                        "pddl/ipc/elevator-strips/instance-1.pddl")
    result = Planner("fast-downward").plan(domain, kb)
    assert result.status == "plan" and result.validated and not result.temporal


def test_an_engine_that_stops_on_its_own_time_limit_says_so() -> None:
    # No timeout given, yet the engine stops (kairos's own limit, 30 s unless set): that is
    # a result with its reason, never a crash (formatting the missing timeout was one).
    data = Path(__file__).parent / "data" / "pddl_constructs"
    domain = load_domain([data / "driverlog_domain.pddl"])
    kb = KnowledgeBase(domain)
    kb.load_problem(data / "driverlog_large.pddl")
    result = Planner("kairos", options={"timeout": 0.05}).plan(domain, kb)
    assert result.status == "timeout"
    assert "stopped before it found a plan" in result.message
    assert "no timeout was given" in result.message
