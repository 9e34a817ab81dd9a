"""The executive watches the world while actions run: a broken over-all condition cancels
the running action and replans within one tick, and so does a knowledge change that leaves a
later step of the plan impossible."""

from __future__ import annotations

from pathlib import Path

from cogarch.runtime import Runtime
from cogarch.tier2_planner.dry_run import add_simulated_actions
from cogarch.tier2_planner.executive import Executive, ExecutiveStatus
from cogarch.tier2_planner.fragments import load_domain
from cogarch.tier2_planner.knowledge_base import KnowledgeBase

DATA = Path(__file__).parent / "data" / "pddl_constructs"


def patrol():  # type: ignore[no-untyped-def]
    domain = load_domain([DATA / "temporal_domain.pddl"])
    kb = KnowledgeBase(domain)
    kb.load_problem(DATA / "patrol_problem.pddl")
    runtime = Runtime()
    bindings = add_simulated_actions(runtime, domain, kb)
    executive = runtime.add(Executive(kb, domain, bindings=bindings, max_replans=3))
    return kb, runtime, executive


def records(executive, kind):  # type: ignore[no-untyped-def]
    return [r for r in executive.trace if r["event"] == kind]


def test_a_broken_over_all_condition_cancels_and_replans_within_one_tick():
    kb, runtime, executive = patrol()
    executive.set_goals(kb.goals)
    runtime.run(duration=1.0)
    assert executive.running_actions == ["(move tiago hall kitchen)"]
    changed_at = executive.now
    kb.remove_fact("(door_open hall kitchen)")  # 1 s into a 5 s move through that door
    runtime.run(duration=60, until=lambda: executive.status.finished)
    failed = [r for r in records(executive, "outcome") if r["outcome"] == "failed"][0]
    replan = records(executive, "replan")[0]
    tick = 1.0 / executive.rate_hz
    assert failed["action"] == "(move tiago hall kitchen)" and "over-all" in failed["reason"]
    assert failed["time"] - changed_at <= tick + 1e-9
    assert replan["time"] == failed["time"] and "(door_open hall kitchen)" in replan["reason"]
    assert executive.status is ExecutiveStatus.SUCCEEDED, executive.outcome_reason
    assert kb.holds("(robot_at tiago kitchen)")
    moves = [r["action"] for r in records(executive, "dispatch")]
    assert moves[1:] == ["(move tiago hall corridor)", "(move tiago corridor kitchen)"]
    # the failed move's at-start effect was undone before the replan: the robot is in the hall
    assert records(executive, "plan")[1]["actions"][0]["action"] == "(move tiago hall corridor)"


def test_a_change_that_leaves_a_later_step_impossible_replans_at_once():
    kb, runtime, executive = patrol()
    kb.remove_fact("(door_open hall kitchen)")  # plan the corridor route
    executive.set_goals(kb.goals)
    runtime.run(duration=1.0)
    assert executive.running_actions == ["(move tiago hall corridor)"]
    changed_at = executive.now
    kb.remove_fact("(door_open corridor kitchen)")  # the second move can no longer start
    kb.add_fact("(door_open hall kitchen)")  # while the direct door opens again
    runtime.run(duration=60, until=lambda: executive.status.finished)
    replan = records(executive, "replan")[0]
    assert replan["time"] - changed_at <= 1.0 / executive.rate_hz + 1e-9
    assert replan["reason"].startswith("the plan can no longer work: (move tiago corridor "
                                       "kitchen) would need (door_open corridor kitchen)")
    assert executive.status is ExecutiveStatus.SUCCEEDED, executive.outcome_reason


def test_changes_that_do_not_touch_the_plan_leave_it_running():
    kb, runtime, executive = patrol()
    executive.set_goals(kb.goals)
    runtime.run(duration=1.0)
    kb.remove_fact("(door_open hall corridor)")  # a door the plan does not use
    kb.add_fact("(lights_on hall)")
    runtime.run(duration=60, until=lambda: executive.status.finished)
    assert executive.status is ExecutiveStatus.SUCCEEDED and not records(executive, "replan")


def test_execute_simulate_shows_running_actions_progress(capsys):
    from cogarch.cli import main

    code = main(["execute", "--simulate", str(DATA / "temporal_domain.pddl"),
                 str(DATA / "temporal_problem.pddl")])
    lines = capsys.readouterr().out.splitlines()
    assert code == 0
    progress = [line for line in lines if "running (move tiago hall kitchen)" in line]
    assert len(progress) == 4  # one a simulated second over the 4 s move
    fractions = [int(line.rsplit(" ", 1)[1].rstrip("%")) for line in progress]
    assert fractions == sorted(fractions) and 0 < fractions[0] < fractions[-1] < 100
    assert any("timed literal (door_open hall kitchen)" in line for line in lines)
