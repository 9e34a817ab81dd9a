"""The elevator challenge end to end: the report files, a full run, every fault variant."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from cogarch.cli import main
from cogarch.elevator.run import run_challenge

CHALLENGE = Path(__file__).resolve().parents[1] / "examples" / "elevator_challenge"
REPORT_KEYS = {"outcome", "score", "achievements", "penalties", "metrics", "plan_trace",
               "replans", "sim_time_s", "wall_time_s"}


def test_a_cut_short_run_is_a_reported_failure_with_every_file(tmp_path):
    result = run_challenge(CHALLENGE, seed=0, out=tmp_path, time_limit=12)
    report = json.loads((tmp_path / "report.json").read_text())
    assert REPORT_KEYS <= set(report)
    assert report["outcome"] == "failure"
    assert "did not finish within 12 s" in report["reason"]
    assert report["sim_time_s"] <= 13.5
    assert report["achievements"] == {"entered_elevator": False, "recognised_floor": False,
                                      "exited_at_right_floor": False}
    assert {"d_min", "psi", "distance_m", "time_s"} <= set(report["metrics"])
    assert report["plan_trace"][0]["event"] == "plan"
    for name in ("trajectory.png", "graph.png", "transcript.txt"):
        assert (tmp_path / name).stat().st_size > 0, name
    assert "I have to go to Pizzeria" in (tmp_path / "transcript.txt").read_text()
    assert not result.success


def test_cli_rejects_bad_input_with_one_line(capsys):
    assert main(["run", str(CHALLENGE / "missing")]) == 2
    assert "no challenge config" in capsys.readouterr().err
    assert main(["run", str(CHALLENGE), "--fault", "gremlins"]) == 2
    assert "unknown fault 'gremlins'" in capsys.readouterr().err


def _check_success(result):
    report = result.report
    assert report["outcome"] == "success", report["reason"]
    assert all(report["achievements"].values())
    assert report["metrics"]["exit_floors"][-1] == report["target_floor"] == 2
    assert report["sim_time_s"] <= 300
    assert next(p for p in report["penalties"] if p["kind"] == "collision")["count"] == 0


@pytest.mark.slow
def test_full_run_reaches_the_goal(tmp_path):
    result = run_challenge(CHALLENGE, seed=0, out=tmp_path)
    _check_success(result)
    for name in ("report.json", "trajectory.png", "graph.png", "transcript.txt"):
        assert (tmp_path / name).exists()
    transcript = (tmp_path / "transcript.txt").read_text()
    assert "I am going to floor 2." in transcript and "which floor is this?" in transcript
    assert "Please, let me exit." in transcript
    # One name per person: whom the robot asks is who answers (the simulated person's id,
    # with the track it was bound to), never a track id for one and a person id for the other.
    lines = transcript.splitlines()
    pairs = [(ask.split("tiago -> ", 1)[1].split(" (ask)")[0], answer.split("] ", 1)[1])
             for ask, answer in zip(lines, lines[1:])
             if "tiago -> " in ask and "(ask)" in ask and "(response)" in answer]
    assert pairs, transcript
    for asked, answer in pairs:
        assert answer.startswith(f"{asked} -> tiago (response)"), (asked, answer)


@pytest.mark.slow
@pytest.mark.parametrize("fault, evidence", [
    ("doors_stay_closed", "the doors did not open"),
    ("door_blocked", "go ahead"),
    ("no_press", "No, sorry."),
    ("no_answer", None),
])
def test_fault_variants_are_overcome(fault, evidence):
    # door_blocked on seed 0 used to jam the rider getting out between the blocker and the
    # robot: the robot now waits until nobody stands in front of the door.
    result = run_challenge(CHALLENGE, seed=0, faults=(fault,))
    _check_success(result)
    report = result.report
    assert report["faults"] == [fault]
    said = "\n".join(result.runtime.components["dialogue"].transcript_lines())
    reasons = " ".join(r["reason"] for r in report["replan_reasons"])
    if fault == "doors_stay_closed":
        assert evidence in reasons  # wait_doors gave up, the replan called the cab again
    elif fault == "door_blocked":
        # The robot asked the person in the doorway to move (waiting or getting in) and they did.
        assert "step aside from the door" in said or "make room for me" in said
        assert evidence in said
    elif fault == "no_answer":
        calls = [line for line in said.splitlines() if "press the elevator button" in line]
        assert len(calls) >= 2  # the first request went unanswered: asked again
    else:
        # Somebody refused (in whatever words) and the robot asked again.
        from cogarch.tier4_skills.dialogue.understanding import understand

        heard = [h.text for h in result.runtime.components["dialogue"].heard]
        assert any(understand(t, context="request").intent == "refuse" for t in heard), heard


@pytest.mark.slow
def test_door_blocked_is_overcome_on_most_seeds():
    # Seeds 0, 1, 2 and 4 failed before the robot let the people out first and asked again
    # when the doors shut on it; a rate, not one lucky seed.
    results = [run_challenge(CHALLENGE, seed=seed, faults=("door_blocked",))
               for seed in range(5)]
    failures = [(seed, r.report["reason"]) for seed, r in enumerate(results) if not r.success]
    assert len(failures) <= 1, failures
    for result in results:
        if not result.success:
            assert result.report["reason"]  # every failure says why
