"""The two situations a wall-like personal zone traps the robot in (issue 13), as scenarios.

examples/scenarios/approach_negative_person.yaml: a goal 1.0 m in front of a negative person;
examples/scenarios/corridor_negative_person.yaml: a negative person beside the wall of a 2.4 m
corridor. Every method reaches the end within 60 s of simulated time; the mood-adaptive robot
stops at the edge of the 1.6 m zone in the first and reports the intrusion in the second.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from cogarch.evaluation.experiments import RunTask, run_once

SCENARIOS = Path(__file__).resolve().parents[1] / "examples" / "scenarios"


def run(scenario: str, method: str):
    return run_once(RunTask("trap", SCENARIOS / f"{scenario}.yaml", method, seed=0,
                            time_limit=60.0))


def test_approaching_a_negative_person_stops_at_the_zone_edge() -> None:
    outcome = run("approach_negative_person", "mood")
    assert outcome.reached, outcome.reason
    assert outcome.sim_time <= 60.0
    assert "stopped at the personal-zone edge of" in outcome.reason and "1.6 m" in outcome.reason
    d = outcome.metrics["d_min[person_3]"]
    assert 1.6 <= d <= 1.6 + 0.3
    assert outcome.metrics["psi"] == 0.0


def test_a_negative_person_by_a_corridor_wall_is_passed_and_the_intrusion_reported() -> None:
    outcome = run("corridor_negative_person", "mood")
    assert outcome.reached, outcome.reason
    assert outcome.sim_time <= 60.0
    assert "crossed the personal zone of" in outcome.reason
    assert outcome.metrics["collisions"] == 0


@pytest.mark.slow
@pytest.mark.parametrize("scenario", ["approach_negative_person", "corridor_negative_person"])
@pytest.mark.parametrize("method", ["default", "lu_smart"])
def test_the_baselines_reach_the_goal_too(scenario, method) -> None:
    outcome = run(scenario, method)
    assert outcome.reached, outcome.reason
    assert outcome.sim_time <= 60.0
