"""``cogarch plan`` and ``cogarch execute``: output and exit codes."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from cogarch.cli import main

DATA = Path(__file__).parent / "data" / "pddl"
FRAGMENTS = [str(DATA / "delivery_navigation.pddl"), str(DATA / "delivery_parcels.pddl")]
PROBLEM = str(DATA / "delivery_problem.pddl")


def test_plan_prints_the_plan_and_exits_0(capsys):
    assert main(["plan", *FRAGMENTS, PROBLEM]) == 0
    out = capsys.readouterr().out
    assert out.splitlines()[:4] == ["(pick tiago box kitchen)", "(move tiago kitchen hall)",
                                    "(move tiago hall office)", "(drop tiago box office)"]
    assert "validated: True" in out


def test_plan_json(capsys):
    assert main(["plan", *FRAGMENTS, PROBLEM, "--json", "--timeout", "30"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["status"] == "plan" and result["validated"] and len(result["actions"]) == 4


def test_invalid_input_exits_2_naming_file_and_line(tmp_path, capsys):
    bad = tmp_path / "bad.pddl"
    bad.write_text(Path(PROBLEM).read_text().replace("(parcel_at box kitchen)",
                                                      "(parcel_at kitchen box)"))
    assert main(["plan", *FRAGMENTS, str(bad)]) == 2
    err = capsys.readouterr().err
    assert f"{bad}:9:" in err and "type mismatch" in err


def test_an_unsolvable_problem_exits_3(test_data, capsys):
    problem = test_data / "pddl" / "delivery_unreachable.pddl"
    assert main(["plan", *FRAGMENTS, str(problem)]) == 3
    assert "no plan reaches the goals (parcel_at box office)" in capsys.readouterr().err


def test_no_plan_exits_3(tmp_path, capsys):
    cut = tmp_path / "cut.pddl"
    cut.write_text(Path(PROBLEM).read_text().replace("(connected hall office)", ""))
    assert main(["plan", *FRAGMENTS, str(cut)]) == 3
    assert "no plan reaches the goals (parcel_at box office)" in capsys.readouterr().err


@pytest.mark.parametrize("where, domain_file, problem_file", [
    ("project", "pddl/door_team_domain.pddl", "pddl/door_team_eight_rooms.pddl"),
    ("shared", "pddl/ipc/turn-and-open-temporal/domain.pddl",
     "pddl/ipc/turn-and-open-temporal/instance-1.pddl"),
])
def test_timeout_exits_4(corpus, where, domain_file, problem_file, capsys):
    root = corpus(where)
    code = main(["plan", str(root / domain_file), str(root / problem_file), "--timeout", "0.01"])
    assert code == 4 and "timeout" in capsys.readouterr().err


def test_unknown_engine_exits_2(capsys):
    assert main(["plan", *FRAGMENTS, PROBLEM, "--engine", "kairoz"]) == 2
    assert "did you mean 'kairos'" in capsys.readouterr().err


def test_execute_simulated_prints_dispatches_and_replans(capsys, tmp_path):
    trace = tmp_path / "trace.json"
    code = main(["execute", *FRAGMENTS, PROBLEM, "--simulate", "--failure-rate", "0.3",
                 "--seed", "1", "--trace", str(trace)])
    out = capsys.readouterr().out
    assert code == 0, out
    assert "dispatch (pick tiago box kitchen)" in out and "replan 1:" in out
    assert out.rstrip().endswith("succeeded: the goals hold")
    records = json.loads(trace.read_text())
    assert records[-1]["status"] == "succeeded"


def test_execute_json(capsys):
    assert main(["execute", *FRAGMENTS, PROBLEM, "--simulate", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["goals_hold"] and result["status"] == "succeeded"


def test_execute_that_gives_up_exits_1(capsys):
    code = main(["execute", *FRAGMENTS, PROBLEM, "--simulate", "--failure-rate", "1",
                 "--max-replans", "2"])
    assert code == 1
    assert "gave up after 2 replan(s)" in capsys.readouterr().out
