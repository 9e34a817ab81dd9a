"""PDDL constructs real domains use (IPC, ROSPlan, PlanSys2), from small files in
tests/data/pddl_constructs: each plans and validates in the user's own names, or is refused at
load with the file, the line and the construct's name."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from cogarch.cli import main
from cogarch.errors import ConfigError
from cogarch.tier2_planner.dry_run import dry_run
from cogarch.tier2_planner.executive import ExecutiveStatus
from cogarch.tier2_planner.fragments import load_domain
from cogarch.tier2_planner.knowledge_base import KnowledgeBase, KnowledgeError
from cogarch.tier2_planner.planner import Planner, available_engines

DATA = Path(__file__).parent / "data" / "pddl_constructs"
ENGINES = [e for e in ("kairos", "fast-downward") if e in available_engines()]


def load(domain: str | list[str], problem: str) -> tuple:
    files = [domain] if isinstance(domain, str) else domain
    d = load_domain([DATA / f for f in files])
    kb = KnowledgeBase(d)
    kb.load_problem(DATA / problem)
    return d, kb


@pytest.mark.parametrize("engine", ENGINES)
def test_an_object_named_as_a_type_plans_in_the_users_names(engine: str) -> None:
    domain, kb = load("clash_domain.pddl", "clash_problem.pddl")
    result = Planner(engine).plan(domain, kb)
    assert result.ok and result.validated, result.message
    assert [str(a) for a in result.actions][-1] == "(drop robot cart hall)"
    assert any(a.name == "grab" and a.args == ("robot", "cart", "kitchen")
               for a in result.actions)


@pytest.mark.parametrize("engine", ENGINES)
def test_either_types_plan_and_the_plan_uses_the_users_action_names(engine: str) -> None:
    domain, kb = load("either_domain.pddl", "either_problem.pddl")
    assert domain.action("teleport").parameters[0] == ("?x", "(either aircraft person)")
    result = Planner(engine).plan(domain, kb)
    assert result.ok and result.validated, result.message
    assert "(teleport bob rome paris)" in [str(a) for a in result.actions]
    assert {a.name for a in result.actions} <= set(domain.actions)


def test_either_types_are_checked_in_the_knowledge_base() -> None:
    domain, kb = load("either_domain.pddl", "either_problem.pddl")
    kb.add_fact("(at plane1 paris)")  # an aircraft is one of the either's members
    with pytest.raises(KnowledgeError, match="type mismatch"):
        kb.add_fact("(at madrid paris)")  # a city is not
    assert kb.objects_of("(either aircraft person)") == ["plane1", "ann", "bob"]


def test_an_either_parent_type_is_refused_with_its_line() -> None:
    text = "(define (domain d) (:types a b\n c - (either a b)))"
    with pytest.raises(ConfigError, match=r"one parent") as err:
        load_domain([("bad.pddl", text)])
    assert err.value.line == 2


def test_derived_predicates_are_refused_at_load_naming_the_construct() -> None:
    with pytest.raises(ConfigError) as err:
        load_domain([DATA / "derived_domain.pddl"])
    assert err.value.file.endswith("derived_domain.pddl") and err.value.line == 6
    assert "derived predicates (:derived) are not supported" in str(err.value)


def test_duration_inequalities_conditional_effects_and_timed_literals_plan_and_run() -> None:
    domain, kb = load("temporal_domain.pddl", "temporal_problem.pddl")
    move = domain.action("move")
    assert [op for op, _ in move.duration_constraints] == [">=", "<="]
    assert kb.timed_literals[0][0] == 10.0
    result = Planner("kairos").plan(domain, kb)
    assert result.ok and result.validated, result.message
    (step,) = result.actions
    assert step.start >= 10.0 - 1e-6  # waits for the door the timed literal opens
    assert 4.0 - 1e-6 <= step.duration <= 8.0 + 1e-6  # within the duration inequality
    executive = dry_run(domain, kb)
    assert executive.status is ExecutiveStatus.SUCCEEDED, executive.outcome_reason
    assert kb.holds("(lights_on kitchen)")  # the conditional effect applied
    events = [r["event"] for r in executive.trace]
    assert events.index("timed_literal") < events.index("dispatch")


def test_a_timed_literal_in_a_domain_without_durative_actions_is_refused() -> None:
    domain = load_domain([DATA / "clash_domain.pddl"])
    kb = KnowledgeBase(domain)
    problem = (DATA / "clash_problem.pddl").read_text().replace(
        "(cart_at cart kitchen)", "(cart_at cart kitchen)\n (at 5 (cart_at cart hall))")
    with pytest.raises(ConfigError, match="no durative actions") as err:
        kb.load_problem_string(problem, "p.pddl")
    assert err.value.line == 7


def test_constants_of_one_fragment_are_used_by_another() -> None:
    domain, kb = load(["constants_navigation.pddl", "constants_charging.pddl"],
                      "constants_problem.pddl")
    assert domain.constants == {"dock": "waypoint", "tiago": "robot"}
    result = Planner("kairos").plan(domain, kb)
    assert result.ok and result.validated, result.message
    assert "(charge tiago)" in [str(a) for a in result.actions]
    assert "dock - waypoint" not in kb.to_problem_pddl()  # a constant is not an object


def test_a_negative_duration_is_refused_naming_the_action(capsys) -> None:
    code = main(["plan", str(DATA / "negative_duration_domain.pddl"),
                 str(DATA / "negative_duration_problem.pddl")])
    err = capsys.readouterr().err
    assert code == 2 and "negative_duration_domain.pddl:8" in err and "'rest'" in err
    code = main(["plan", str(DATA / "negative_function_duration_domain.pddl"),
                 str(DATA / "negative_duration_problem.pddl")])
    err = capsys.readouterr().err
    assert code == 2 and "'rest'" in err and "(rest_time tiago) = -3" in err


def test_a_missing_parenthesis_in_the_middle_reports_its_real_line() -> None:
    with pytest.raises(ConfigError) as err:
        load_domain([DATA / "missing_paren_domain.pddl"])
    assert err.value.line == 11 and "(:action move ...) opened at line 7" in str(err.value)
    inner = "(define (domain d)\n (:action a :parameters ()\n :precondition (and (p)\n" \
            " :effect (and)\n (:action b :parameters () :effect (and)))"
    with pytest.raises(ConfigError) as err:
        load_domain([("inner.pddl", inner)])
    assert err.value.line == 3  # the '(' of the precondition's (and ...) is never closed


def test_removing_an_object_still_named_is_refused_or_cascades() -> None:
    domain, kb = load("either_domain.pddl", "either_problem.pddl")
    with pytest.raises(KnowledgeError) as err:
        kb.remove_instance("bob")
    assert "(at bob rome)" in str(err.value) and "goal (at bob paris)" in str(err.value)
    assert kb.instance_type("bob") == "person"  # nothing changed
    assert kb.remove_instance("bob", cascade=True)
    assert kb.goals == ["(at ann paris)"] and not [f for f in kb.facts() if "bob" in f]
    executive = dry_run(domain, kb)  # plans the goals left without a KeyError
    assert executive.status is ExecutiveStatus.SUCCEEDED, executive.outcome_reason


def _children(pid: int) -> list[int]:
    found = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                found.append(int(entry.name))
    return found


@pytest.mark.skipif(not Path("/proc").is_dir(), reason="needs /proc to find the engine process")
@pytest.mark.parametrize("command, sig, code, engine_spawns", [
    (["plan", "--engine", "kairos"], signal.SIGTERM, 143, False),
    pytest.param(["plan", "--engine", "kairos"], signal.SIGINT, 130, False,
                 marks=pytest.mark.slow),
    # fast-downward's driver runs in a session of its own (unified-planning starts it so)
    # and starts the translator: both must go with the planning process.
    pytest.param(["execute", "--simulate"], signal.SIGTERM, 143, True, marks=pytest.mark.slow),
])
def test_an_interrupted_plan_exits_with_one_line_and_no_engine_left(
        command: list[str], sig: int, code: int, engine_spawns: bool) -> None:
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[1])}
    # Ctrl-C as in a terminal: a runner started in the background (`cmd &` in a script) has
    # SIGINT ignored, and Python then installs no KeyboardInterrupt for the command.
    process = subprocess.Popen(
        [sys.executable, "-m", "cogarch.cli", *command,
         str(DATA / "driverlog_domain.pddl"), str(DATA / "driverlog_large.pddl")],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    deadline = time.monotonic() + 120
    engines: list[int] = []
    while not engines and process.poll() is None and time.monotonic() < deadline:
        time.sleep(0.2)
        engines = _children(process.pid)
    assert engines, "the engine process never started"
    time.sleep(0.5)
    started = [g for pid in engines for g in _children(pid)]  # what the engine started
    while engine_spawns and not any(_children(pid) for pid in started) \
            and time.monotonic() < deadline:
        time.sleep(0.1)  # wait for the engine's own children (the translator)
        started = [g for pid in engines for g in _children(pid)]
    engines += started + [g for pid in started for g in _children(pid)]
    assert not engine_spawns or len(engines) >= 3, "the engine never started its processes"
    process.send_signal(sig)
    _, err = process.communicate(timeout=30)
    assert process.returncode == code, err
    assert err.strip().count("\n") == 0 and "Traceback" not in err, err
    for pid in engines:
        assert not Path(f"/proc/{pid}").exists() or \
            "zombie" in (Path(f"/proc/{pid}/status").read_text().lower()), pid
