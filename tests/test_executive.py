"""The executive: dispatch in order, effects, replanning with reasons, bindings, cancel, trace."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from cogarch.errors import WiringError
from cogarch.runtime import Runtime
from cogarch.tier2_planner.dry_run import add_simulated_actions, dry_run
from cogarch.tier2_planner.executive import Executive, ExecutiveStatus
from cogarch.tier2_planner.fragments import load_domain
from cogarch.tier2_planner.knowledge_base import KnowledgeBase
from cogarch.tier2_planner.simulated_actions import SimulatedAction

DATA = Path(__file__).parent / "data" / "pddl"
CASES = [
    ("project", "pddl/service_robot_domain.pddl", "pddl/service_robot_problem.pddl"),
    ("project", "pddl/door_team_domain.pddl", "pddl/door_team_two_rooms.pddl"),
    ("project", "pddl/lift_costs_domain.pddl", "pddl/lift_costs_problem.pddl"),
    ("shared", "pddl/plansys2/domain_simple.pddl", "pddl/plansys2/problem_simple_1.pddl"),
    ("shared", "pddl/plansys2/road_trip_domain.pddl", "pddl/plansys2/road_trip_problem.pddl"),
    ("shared", "pddl/rosplan/turtlebot_domain.pddl", "pddl/rosplan/turtlebot_problem.pddl"),
] + [("shared", f"pddl/ipc/{d}/domain.pddl", f"pddl/ipc/{d}/instance-{i}.pddl")
     for d in ("elevator-strips", "rovers-time-simple", "turn-and-open-temporal") for i in (1, 2)]
#: Temporal problems whose plans run actions at the same time.
OVERLAPPING = [
    ("project", "pddl/door_team_domain.pddl", "pddl/door_team_two_rooms.pddl"),
    ("shared", "pddl/ipc/turn-and-open-temporal/domain.pddl",
     "pddl/ipc/turn-and-open-temporal/instance-1.pddl"),
]
#: (corpus, domain, problem, the first action, its planned duration, the fact its at-start
#: effect removes): a docked robot that undocks first.
UNDOCKING = [
    ("project", "pddl/service_robot_domain.pddl", "pddl/service_robot_problem.pddl", "undock",
     2.0, "(docked tiago)"),
    ("shared", "pddl/rosplan/turtlebot_domain.pddl", "pddl/rosplan/turtlebot_problem.pddl",
     "undock", 2.0, "(docked kenny)"),
]
LONG_SEARCH = [
    ("project", "pddl/door_team_domain.pddl", "pddl/door_team_eight_rooms.pddl"),
    OVERLAPPING[1],
]


def loaded(root, domain_file, problem_file) -> tuple:
    domain = load_domain([root / domain_file])
    kb = KnowledgeBase(domain)
    kb.load_problem(root / problem_file)
    return domain, kb


def delivery() -> tuple:
    domain = load_domain([DATA / "delivery_navigation.pddl", DATA / "delivery_parcels.pddl"])
    kb = KnowledgeBase(domain)
    kb.load_problem(DATA / "delivery_problem.pddl")
    return domain, kb


def wired(domain, kb, **simulation):
    runtime = Runtime()
    bindings = add_simulated_actions(runtime, domain, kb, **simulation)
    executive = runtime.add(Executive(kb, domain, bindings=bindings, max_replans=3))
    return runtime, executive


def events(executive, kind):
    return [r for r in executive.trace if r["event"] == kind]


@pytest.mark.parametrize("where, domain_file, problem_file", CASES,
                         ids=[p for _, _, p in CASES])
def test_every_problem_reaches_its_goals_in_a_dry_run(corpus, where, domain_file, problem_file):
    domain, kb = loaded(corpus(where), domain_file, problem_file)
    executive = dry_run(domain, kb)
    assert executive.status is ExecutiveStatus.SUCCEEDED, executive.outcome_reason
    assert kb.goals_hold() and executive.replans == 0
    assert executive.plan.validated and executive.plan.temporal == domain.temporal


def test_sequential_plan_runs_one_action_at_a_time_and_applies_effects():
    domain, kb = delivery()
    runtime, executive = wired(domain, kb, instantaneous=2.0)
    executive.set_goals(["(parcel_at box office)"])
    runtime.run(duration=60, until=lambda: executive.status.finished)
    assert executive.status is ExecutiveStatus.SUCCEEDED
    dispatched = [r["action"] for r in events(executive, "dispatch")]
    assert dispatched == ["(pick tiago box kitchen)", "(move tiago kitchen hall)",
                          "(move tiago hall office)", "(drop tiago box office)"]
    times = [r["time"] for r in events(executive, "dispatch")]
    assert all(b - a >= 2.0 for a, b in zip(times, times[1:]))  # never two at once
    assert kb.function("(battery tiago)") == 80.0  # numeric effects applied
    assert kb.holds("(and (parcel_at box office) (robot_at tiago office))")


@pytest.mark.parametrize("where, domain_file, problem_file", OVERLAPPING,
                         ids=[p for _, _, p in OVERLAPPING])
def test_temporal_plan_runs_overlapping_actions_at_once(corpus, where, domain_file,
                                                        problem_file):
    domain, kb = loaded(corpus(where), domain_file, problem_file)
    executive = dry_run(domain, kb)
    assert executive.status is ExecutiveStatus.SUCCEEDED
    running, most = set(), 0
    for record in executive.trace:
        if record["event"] == "dispatch":
            running.add(record["step"])
        elif record["event"] == "outcome":
            running.discard(record["step"])
        most = max(most, len(running))
    assert most >= 2


def test_replans_after_an_injected_failure_and_reaches_the_goal():
    domain, kb = delivery()
    runtime, executive = wired(domain, kb, fail_first={"move": 1})
    executive.set_goals(["(parcel_at box office)"])
    runtime.run(duration=60, until=lambda: executive.status.finished)
    assert executive.status is ExecutiveStatus.SUCCEEDED and kb.goals_hold()
    replans = events(executive, "replan")
    assert len(replans) == 1 and executive.replans == 1
    assert replans[0]["reason"].startswith("(move tiago kitchen hall) failed: injected failure")
    assert len(events(executive, "plan")) == 2


def test_replanning_is_bounded():
    domain, kb = delivery()
    runtime, executive = wired(domain, kb, fail_first={"move": 100})
    executive.set_goals(["(parcel_at box office)"])
    runtime.run(duration=120, until=lambda: executive.status.finished)
    assert executive.status is ExecutiveStatus.FAILED
    assert executive.replans == 3
    assert executive.outcome_reason.startswith("gave up after 3 replan(s)")


def test_a_precondition_that_no_longer_holds_triggers_a_replan():
    domain, kb = delivery()
    runtime, executive = wired(domain, kb, instantaneous=1.0)
    executive.set_goals(["(parcel_at box office)"])
    runtime.run(until=lambda: bool(events(executive, "dispatch")))
    changed_at = executive.now
    kb.set_function("(battery tiago)", 5)  # too low for any move
    kb.add_fact("(connected kitchen office)")  # no help: the battery is the problem
    runtime.run(duration=30, until=lambda: executive.status.finished)
    replan = events(executive, "replan")[0]
    # Noticed at the next tick, not when the move comes up for dispatch.
    assert replan["reason"].startswith("the plan can no longer work: (move tiago kitchen hall) "
                                       "would need")
    assert "(> (battery tiago) 10)" in replan["reason"]
    assert replan["time"] - changed_at <= 1.0 / executive.rate_hz + 1e-9
    assert executive.status is ExecutiveStatus.FAILED and "no_plan" in executive.outcome_reason


def test_new_goals_replan_and_cancel_the_running_action():
    domain, kb = delivery()
    runtime, executive = wired(domain, kb, instantaneous=5.0)
    executive.set_goals(["(parcel_at box office)"])
    runtime.run(duration=1.0)
    executive.set_goals(["(robot_at tiago hall)"])
    runtime.run(duration=60, until=lambda: executive.status.finished)
    assert executive.status is ExecutiveStatus.SUCCEEDED
    assert events(executive, "replan")[0]["reason"] == "the goals changed"
    assert events(executive, "outcome")[0]["outcome"] == "cancelled"
    assert kb.holds("(robot_at tiago hall)") and kb.holds("(parcel_at box kitchen)")


def test_a_missing_action_implementation_is_named_when_the_mission_loads():
    domain, kb = delivery()
    runtime = Runtime()
    runtime.add(SimulatedAction("move"))
    executive = runtime.add(Executive(kb, domain))
    with pytest.raises(WiringError) as err:
        executive.check_bindings()
    assert "'pick'" in str(err.value) and "'drop'" in str(err.value)
    assert "'move'" not in str(err.value)


def test_a_plan_using_an_unbound_action_fails_at_once_without_retrying():
    domain, kb = delivery()
    runtime = Runtime()
    runtime.add(SimulatedAction("move"))
    executive = runtime.add(Executive(kb, domain))
    executive.set_goals(["(parcel_at box office)"])
    runtime.run(duration=5, until=lambda: executive.status.finished)
    assert executive.status is ExecutiveStatus.FAILED
    assert "no implementation for PDDL action(s) 'drop'" in executive.outcome_reason
    assert not events(executive, "dispatch") and not events(executive, "replan")


@pytest.mark.parametrize("where, domain_file, problem_file, action, planned, docked", UNDOCKING,
                         ids=[p for _, _, p, *_ in UNDOCKING])
def test_cancel_stops_the_running_action_and_undoes_its_start_effects(
        corpus, where, domain_file, problem_file, action, planned, docked):
    domain, kb = loaded(corpus(where), domain_file, problem_file)
    runtime, executive = wired(domain, kb)
    executive.set_goals(kb.goals)
    runtime.run(until=lambda: bool(events(executive, "dispatch")))
    assert not kb.holds(docked)  # undock's at-start effect
    executive.cancel()
    assert executive.status is ExecutiveStatus.CANCELLED
    assert kb.holds(docked)
    assert not runtime.is_active(action)


def test_trace_is_json_with_times_outcomes_and_replans():
    domain, kb = delivery()
    runtime, executive = wired(domain, kb, fail_first={"pick": 1})
    progress = []
    executive.subscribe(progress.append)
    executive.set_goals(["(parcel_at box office)"])
    runtime.run(duration=60, until=lambda: executive.status.finished)
    trace = json.loads(executive.trace_json())
    assert trace == progress
    assert [r["event"] for r in trace[:4]] == ["plan", "dispatch", "outcome", "replan"]
    assert trace[-1] == {"event": "finished", "time": trace[-1]["time"],
                         "status": "succeeded", "reason": "the goals hold", "replans": 1}
    assert all(isinstance(r["time"], float) for r in trace)


def test_simulated_actions_are_reproducible_with_a_seed():
    def run(seed):
        domain, kb = delivery()
        trace = dry_run(domain, kb, failure_rate=0.3, stddev=0.5, seed=seed).trace
        for record in trace:
            record.pop("planning_time", None)  # wall time, the only thing allowed to differ
        return trace

    assert run(7) == run(7)
    assert run(7) != run(8)


def test_on_the_wall_clock_planning_runs_beside_the_scheduler():
    from cogarch.clock import WallClock

    domain, kb = delivery()
    runtime = Runtime(clock=WallClock())
    bindings = add_simulated_actions(runtime, domain, kb, instantaneous=0.05)
    executive = runtime.add(Executive(kb, domain, bindings=bindings))
    executive.set_goals(["(parcel_at box office)"])
    ticks_while_planning = []

    def watch():
        if executive.status is ExecutiveStatus.PLANNING:
            ticks_while_planning.append(runtime.clock.now())
        return executive.status.finished

    runtime.run(duration=30, until=watch)
    assert executive.status is ExecutiveStatus.SUCCEEDED
    # The scheduler kept ticking while the engine planned in its own process.
    assert len(ticks_while_planning) >= 2


def test_progress_reports_steps_and_running_actions():
    domain, kb = delivery()
    runtime, executive = wired(domain, kb, instantaneous=2.0)
    executive.set_goals(["(parcel_at box office)"])
    runtime.run(duration=3.0)
    progress = executive.progress
    assert progress["status"] == "executing" and progress["done"] == 1 and progress["steps"] == 4
    assert list(progress["running"]) == ["(move tiago kitchen hall)"]
    assert 0.0 < progress["running"]["(move tiago kitchen hall)"] < 1.0
    executive.set_goals([])
    assert executive.status is ExecutiveStatus.IDLE and not executive.running_actions


@pytest.mark.parametrize("where, domain_file, problem_file, action, planned, docked", UNDOCKING,
                         ids=[p for _, _, p, *_ in UNDOCKING])
def test_an_action_that_overruns_its_planned_duration_is_cancelled_and_replanned(
        corpus, where, domain_file, problem_file, action, planned, docked):
    domain, kb = loaded(corpus(where), domain_file, problem_file)
    runtime = Runtime()
    bindings = add_simulated_actions(runtime, domain, kb)
    runtime.component(action).duration = lambda args: 5 * planned
    executive = runtime.add(Executive(kb, domain, bindings=bindings, max_replans=1,
                                      max_overrun=0.5))
    executive.set_goals(kb.goals)
    runtime.run(duration=60, until=lambda: executive.status.finished)
    outcome = events(executive, "outcome")[0]
    assert outcome["outcome"] == "failed"
    assert outcome["reason"].startswith(f"overran its planned {planned:g} s")
    assert 1.5 * planned <= outcome["time"] <= 1.5 * planned + 0.2
    assert events(executive, "replan")[0]["attempt"] == 1


ADL_DOMAIN = """
(define (domain lights)
  (:requirements :adl :typing)
  (:types room lamp - object)
  (:constants hall - room)
  (:predicates (robot_in ?r - room) (lamp_in ?l - lamp ?r - room) (lit ?l - lamp)
               (swept ?r - room))
  (:action go :parameters (?from ?to - room)
    :precondition (and (robot_in ?from) (not (robot_in ?to)))
    :effect (and (not (robot_in ?from)) (robot_in ?to)))
  (:action switch_on_all :parameters (?r - room)
    :precondition (robot_in ?r)
    :effect (and (forall (?l - lamp) (when (lamp_in ?l ?r) (lit ?l)))
                 (when (not (swept ?r)) (swept ?r)))))
"""


def test_constants_negative_conditions_forall_and_conditional_effects():
    domain = load_domain([("lights.pddl", ADL_DOMAIN)])
    kb = KnowledgeBase(domain)
    kb.load_problem_string("""(define (problem p) (:domain lights)
      (:objects kitchen - room l1 l2 l3 - lamp)
      (:init (robot_in hall) (lamp_in l1 kitchen) (lamp_in l2 kitchen) (lamp_in l3 hall))
      (:goal (and (lit l1) (lit l2) (robot_in hall))))""")
    executive = dry_run(domain, kb)
    assert executive.status is ExecutiveStatus.SUCCEEDED, executive.outcome_reason
    assert kb.holds("(and (lit l1) (lit l2) (swept kitchen) (robot_in hall))")
    assert not kb.holds("(lit l3)")  # only the lamps of the room it was in


@pytest.mark.parametrize("where, domain_file, problem_file", LONG_SEARCH,
                         ids=[p for _, _, p in LONG_SEARCH])
def test_a_planner_timeout_is_enforced_inside_the_executive(corpus, where, domain_file,
                                                            problem_file):
    from cogarch.tier2_planner.planner import Planner

    domain, kb = loaded(corpus(where), domain_file, problem_file)
    executive = dry_run(domain, kb, Planner("kairos", timeout=0.01))
    assert executive.status is ExecutiveStatus.FAILED
    assert executive.outcome_reason.startswith("timeout: no plan within the timeout of 0.01 s")
