"""The engine portfolio: ``auto`` picks an engine by problem kind and says why; a forced
engine that lacks a feature of the problem is a one-line error naming it."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from cogarch.cli import main
from cogarch.errors import ConfigError
from cogarch.tier2_planner import portfolio
from cogarch.tier2_planner.fragments import load_domain
from cogarch.tier2_planner.knowledge_base import KnowledgeBase
from cogarch.tier2_planner.planner import Planner, available_engines
from cogarch.tier2_planner.up_problem import build_problem

DATA = Path(__file__).parent / "data" / "pddl_constructs"
INSTALLED = available_engines()


def load(domain: str, problem: str):  # type: ignore[no-untyped-def]
    d = load_domain([DATA / domain])
    kb = KnowledgeBase(d)
    kb.load_problem(DATA / problem)
    return d, kb


@pytest.mark.parametrize("domain, problem, kind, engine", [
    ("temporal_domain.pddl", "temporal_problem.pddl", portfolio.TEMPORAL, "kairos"),
    ("numeric_domain.pddl", "numeric_problem.pddl", portfolio.NUMERIC, "kairos"),
    ("costs_domain.pddl", "costs_problem.pddl", portfolio.COSTS, "kairos"),
    ("clash_domain.pddl", "clash_problem.pddl", portfolio.CLASSICAL, "kairos"),
    ("driverlog_domain.pddl", "driverlog_large.pddl", portfolio.LARGE_CLASSICAL,
     "fast-downward"),
])
def test_auto_picks_the_engine_measured_best_for_the_kind(domain, problem, kind, engine):
    if engine not in INSTALLED:
        pytest.skip(f"{engine} is not installed")
    d, kb = load(domain, problem)
    built = build_problem(d, kb)
    assert portfolio.problem_class(built) == kind
    chosen, why = Planner().engine_for(built)
    assert chosen == engine and why.startswith(f"auto: {kind} problem -> {engine}")


def test_auto_plans_and_the_result_says_which_engine_and_why():
    d, kb = load("numeric_domain.pddl", "numeric_problem.pddl")
    result = Planner().plan(d, kb)
    assert result.ok and result.validated and result.engine == "kairos"
    assert result.to_json()["engine_reason"].startswith("auto: numeric problem -> kairos")


@pytest.mark.skipif("fast-downward" not in INSTALLED, reason="fast-downward is not installed")
def test_forcing_an_engine_that_lacks_the_kind_is_a_one_line_error(capsys):
    d, kb = load("temporal_domain.pddl", "temporal_problem.pddl")
    with pytest.raises(ConfigError, match=r"engine 'fast-downward' cannot plan this temporal "
                                          r"problem: it lacks .*continuous_time"):
        Planner("fast-downward").plan(d, kb)
    code = main(["plan", "--engine", "fast-downward", str(DATA / "temporal_domain.pddl"),
                 str(DATA / "temporal_problem.pddl")])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "lacks" in err and "timed_effects" in err


def test_plan_json_names_the_engine_and_the_reason(capsys):
    code = main(["plan", "--json", str(DATA / "costs_domain.pddl"),
                 str(DATA / "costs_problem.pddl")])
    out = json.loads(capsys.readouterr().out)
    assert code == 0 and out["engine"] == "kairos"
    assert out["engine_reason"].startswith("auto: costs problem")
    assert [a["name"] for a in out["actions"]] == ["lift"]  # the cheaper plan


@pytest.mark.skipif("enhsp" not in INSTALLED, reason="up-enhsp is not installed")
def test_enhsp_is_a_second_opinion_on_numeric_problems():
    d, kb = load("numeric_domain.pddl", "numeric_problem.pddl")
    result = Planner("enhsp").plan(d, kb)
    assert result.ok and result.validated, result.message
    assert [a.name for a in result.actions].count("charge") == 1
