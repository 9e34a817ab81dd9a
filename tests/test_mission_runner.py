"""`cogarch mission`: any mission on any scenario, and the errors for ones that do not fit."""

from __future__ import annotations

from pathlib import Path

import pytest

from cogarch.cli import main
from cogarch.errors import ConfigError
from cogarch.mission_runner import run_mission_on_scenario, scenario_knowledge, start_waypoint
from cogarch.sim.scenario import parse_scenario
from cogarch.tier2_planner.fragments import builtin_domain_path, load_domain
from cogarch.tier2_planner.knowledge_base import KnowledgeBase

MISSION = """
mission: to_desk
domain: [topological_navigation]
states:
  go:
    goals: "(robot_at tiago {target})"
    transitions:
      - {{on: reached, to: succeeded}}
      - {{on: failed, to: failed}}
  succeeded: {{final: true}}
  failed: {{final: true}}
"""


def write(tmp_path: Path, scene: str, target: str = "desk") -> tuple[Path, Path]:
    mission, scenario = tmp_path / "mission.yaml", tmp_path / "room.yaml"
    mission.write_text(MISSION.format(target=target))
    scenario.write_text(scene)
    return mission, scenario


def test_the_scenario_becomes_instances_and_facts(one_room):
    kb = KnowledgeBase(load_domain([builtin_domain_path("topological_navigation")]))
    scenario_knowledge(kb, parse_scenario(one_room))
    assert kb.instance_type("tiago") == "robot" and kb.instance_type("desk") == "waypoint"
    assert kb.holds("(robot_at tiago entrance)")
    assert kb.holds("(and (connected entrance desk) (connected desk entrance))")


def test_a_waypoint_named_like_a_domain_type_is_an_error(one_room):
    kb = KnowledgeBase(load_domain([builtin_domain_path("topological_navigation")]))
    clash = parse_scenario(one_room.replace("entrance:", "door:"))
    with pytest.raises(ConfigError, match="waypoint name 'door' is also a type"):
        scenario_knowledge(kb, clash)


def test_a_robot_off_every_waypoint_is_an_error(one_room):
    off = one_room.replace("start: [1.0, 1.5, 0.0]", "start: [3.0, 1.5, 0.0]")
    with pytest.raises(ConfigError, match=r"on no waypoint \(nearest: '(entrance|desk)'"):
        start_waypoint(parse_scenario(off))


def test_mission_runs_to_success_and_writes_its_files(tmp_path, one_room):
    mission, scenario = write(tmp_path, one_room)
    run = run_mission_on_scenario(mission, scenario, seed=1, out=tmp_path / "out",
                                  figures=False)
    assert run.success and run.outcome == "succeeded", run.reason
    assert abs(run.world.robot.x - 4.5) < 0.3
    assert "mission_finished" in Path(run.files["events"]).read_text()


def test_cli_exit_codes(tmp_path, capsys, one_room):
    mission, scenario = write(tmp_path, one_room, target="nowhere")
    assert main(["mission", str(mission), "--scenario", str(scenario)]) == 2
    assert "unknown object 'nowhere'" in capsys.readouterr().err
    nodomain = tmp_path / "bare.yaml"
    nodomain.write_text("mission: bare\nstates:\n  go: {goals: '(robot_at tiago desk)'}\n")
    assert main(["mission", str(nodomain), "--scenario", str(scenario), "--quiet"]) == 2
    assert "names no domain but state 'bare/go' sets goals" in capsys.readouterr().err


def test_a_mission_without_goals_needs_no_domain(tmp_path, capsys, one_room):
    _, scenario = write(tmp_path, one_room)
    bare = tmp_path / "bare.yaml"
    bare.write_text("mission: bare\nstates:\n  wait:\n    transitions: [{after: 1s, to: done}]\n"
                    "  done: {final: succeeded}\n")
    assert main(["mission", str(bare), "--scenario", str(scenario), "--quiet"]) == 0
    assert "outcome: succeeded" in capsys.readouterr().out


def test_a_problem_file_gives_its_own_links(tmp_path, one_room):
    scene = one_room.replace("  desk: [4.5, 1.5, 0.0]", "  mid: [3.0, 1.5, 0.0]\n  desk: [4.5, 1.5, 0.0]")
    mission, scenario = write(tmp_path, scene=scene)
    problem = tmp_path / "links.pddl"
    problem.write_text("(define (problem links) (:domain topological_navigation)\n"
                       "  (:objects entrance mid desk - waypoint)\n"
                       "  (:init (connected entrance mid) (connected mid desk)))\n")
    run = run_mission_on_scenario(mission, scenario, seed=0, problem=problem, figures=False)
    assert run.success, run.reason
    assert not run.knowledge_base.holds("(connected entrance desk)")
    plans = [e.detail for e in run.machine.log.of_kind("executive:plan")]
    assert "(move tiago entrance mid); (move tiago mid desk)" in plans[0]
