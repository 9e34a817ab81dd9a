"""A user's own mission gets what the elevator challenge gets: configuration, load-time checks,
metrics, logging, one name per person, pictures (tests/data/coffee: a coffee delivery)."""

from __future__ import annotations

import importlib.util
import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from cogarch.cli import main
from cogarch.errors import ConfigError
from cogarch.mission_runner import build_tiers, run_mission_on_scenario
from cogarch.runtime import COMPONENTS
from cogarch.tier1_fsm.mission_loader import load_mission

COFFEE = Path(__file__).parent / "data" / "coffee"
REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def hand_over():
    """The plug-in action, registered as an installed package's entry point would."""
    spec = importlib.util.spec_from_file_location("coffee_hand_over", COFFEE / "hand_over.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    COMPONENTS.register("hand_over", module.HandOverAction, replace=True)
    return module.HandOverAction


@pytest.fixture
def coffee(tmp_path):
    """A copy of the coffee files, to be edited by a test."""
    target = tmp_path / "coffee"
    shutil.copytree(COFFEE, target)
    return target


def run_cli(capsys, *args: str) -> tuple[int, str, str]:
    code = main(list(args))
    captured = capsys.readouterr()
    return code, captured.out, captured.err


@pytest.fixture(scope="module")
def delivery(hand_over, tmp_path_factory):
    out = tmp_path_factory.mktemp("coffee_run")
    run = run_mission_on_scenario(COFFEE / "mission.yaml", COFFEE / "flat.yaml", seed=0,
                                  problem=COFFEE / "problem.pddl", out=out, gif=True)
    return run, out


def test_the_coffee_is_delivered(delivery):
    run, _ = delivery
    assert run.success, run.reason
    assert [(who, what) for _, who, what in run.world.handovers] == [("alice", "take_cup")]


def test_navigation_settings_and_action_options_reach_the_components(delivery):
    run, _ = delivery
    navigation = run.runtime.components["navigation"]
    assert navigation.config.max_vel_x == 0.6 and navigation.config.social_mode == "mood"
    assert navigation.config.data["robot_radius"] == run.world.robot.radius  # not in nav.yaml
    assert run.runtime.components["hand_over"].timeout == 40.0


def test_component_log_lines_are_in_the_event_log_with_name_and_time(delivery):
    run, out = delivery
    lines = [line for line in (out / "events.txt").read_text().splitlines()
             if "log:info" in line and "hand_over" in line]
    assert len(lines) == 2 and "offered the cup to alice" in lines[0]
    assert "alice took the cup" in lines[1]
    logged = [line for line in run.runtime.log_lines if line.component == "hand_over"]
    assert logged[0].time > 0 and logged[0].level == "info"


def test_metrics_json_has_the_social_metrics_of_cogarch_sim(delivery):
    _, out = delivery
    document = json.loads((out / "metrics.json").read_text())
    metrics = document["metrics"]
    for key in ("d_min[alice]", "d_min_surface[alice]", "psi", "psi_person[alice]", "d_t", "tau",
                "hall_intimate", "hall_personal", "hall_social", "chc", "jerk", "ttc_min",
                "collisions", "success"):
        assert key in metrics, key
    assert document["reached"] is True and metrics["success"] == 1.0
    assert 0.6 < metrics["d_min[alice]"] < 2.0  # handed over from the sofa waypoint


def test_one_name_per_person_in_transcript_summary_and_trace(delivery):
    run, out = delivery
    summary = json.loads((out / "summary.json").read_text())
    tracks = [track for track, name in summary["people"].items() if name == "alice"]
    assert tracks, summary["people"]
    transcript = (out / "transcript.txt").read_text()
    assert "tiago -> alice (say): Here is your coffee, please take the cup" in transcript
    assert any(f"alice [track {t}] -> tiago (response): Thank you!" in transcript for t in tracks)
    assert "(hand_over tiago sofa alice)" in (out / "trace.json").read_text()
    assert run.runtime.graph.node("alice")["track"] in tracks  # the PDDL symbol -> the track
    assert (out / "trajectory.png").stat().st_size > 10_000
    assert (out / "run.gif").read_bytes()[:6] == b"GIF89a"


def test_an_unknown_object_in_a_goal_stops_the_load(coffee, capsys):
    mission = coffee / "mission.yaml"
    mission.write_text(mission.read_text().replace("(served alice)", "(served bob)"))
    code, out, err = run_cli(capsys, "mission", str(mission), "--scenario",
                             str(coffee / "flat.yaml"), "--problem", str(coffee / "problem.pddl"))
    assert code == 2 and out == ""  # nothing ran
    assert f"{mission}:10: states.deliver.goals: unknown object 'bob' in goal" in err


def test_a_pddl_action_nothing_performs_stops_the_load(coffee, capsys):
    (coffee / "coffee.pddl").write_text((coffee / "coffee.pddl").read_text().replace(
        "hand_over", "pour_coffee"))
    code, _, err = run_cli(capsys, "mission", str(coffee / "mission.yaml"), "--scenario",
                           str(coffee / "flat.yaml"), "--problem", str(coffee / "problem.pddl"))
    assert code == 2
    assert "actions.hand_over: unknown action 'hand_over'" in err  # the options name it first
    mission = coffee / "mission.yaml"
    mission.write_text(mission.read_text().replace("  hand_over: {timeout: 40}", "  {}"))
    mission.write_text(mission.read_text().replace("actions:\n  {}\n", ""))
    code, _, err = run_cli(capsys, "mission", str(mission), "--scenario",
                           str(coffee / "flat.yaml"), "--problem", str(coffee / "problem.pddl"))
    assert code == 2
    assert "may trigger PDDL action 'pour_coffee' (declared at " in err
    assert "coffee.pddl:12)" in err and "no component performs it" in err
    code, out, _ = run_cli(capsys, "show", str(mission))
    assert "MISSING (no component performs it): pour_coffee" in out


def test_shipped_fragments_have_components_for_every_action(tmp_path):
    mission = tmp_path / "social.yaml"
    mission.write_text("mission: wait\ndomain: [topological_navigation, social_navigation]\n"
                       "states:\n  go: {goals: '(robot_waiting tiago sofa)'}\n")
    runtime, _, _ = build_tiers(load_mission(mission), COFFEE / "flat.yaml")
    assert runtime.component("proxemic_move").pddl_action == "proxemic_move"
    assert runtime.component("cross").pddl_action == "cross"


@pytest.mark.parametrize("options, message", [
    ("{timout: 40}", "mission.yaml:7: actions.hand_over.timout: HandOverAction takes no option "
                     "'timout' (did you mean 'timeout'?)"),
    ("{timeout: -1}", "mission.yaml:7: actions.hand_over: HandOverAction rejects its options: "
                      "timeout must be > 0 s, got -1"),
])
def test_action_options_are_checked_against_the_constructor(hand_over, coffee, options, message):
    mission = coffee / "mission.yaml"
    mission.write_text(mission.read_text().replace("{timeout: 40}", options))
    with pytest.raises(ConfigError) as raised:
        build_tiers(load_mission(mission), coffee / "flat.yaml", problem=coffee / "problem.pddl")
    assert message in str(raised.value)


def test_a_bad_navigation_setting_names_its_line(hand_over, coffee):
    (coffee / "nav.yaml").write_text("controller_server:\n  FollowPath:\n    max_vel: 0.6\n")
    with pytest.raises(ConfigError, match=r"nav.yaml:3: controller_server.FollowPath.max_vel: "
                                          r"unknown DWA parameter \(did you mean 'max_vel_x'"):
        build_tiers(load_mission(coffee / "mission.yaml"), coffee / "flat.yaml",
                    problem=coffee / "problem.pddl")


def test_the_problem_goal_is_refused_when_states_set_goals(hand_over, coffee):
    problem = coffee / "problem.pddl"
    problem.write_text(problem.read_text().rstrip()[:-1] + "\n  (:goal (served alice)))\n")
    with pytest.raises(ConfigError, match=r"problem.pddl:6: the problem's \(:goal \.\.\.\) would "
                                          r"never be used"):
        build_tiers(load_mission(coffee / "mission.yaml"), coffee / "flat.yaml", problem=problem)


def test_the_problem_goal_is_used_when_no_state_sets_goals(hand_over, coffee):
    problem = coffee / "problem.pddl"
    problem.write_text(problem.read_text().rstrip()[:-1] + "\n  (:goal (robot_at tiago sofa)))\n")
    mission = coffee / "wait.yaml"
    mission.write_text("mission: wait\ndomain: [topological_navigation, coffee.pddl]\nstates:\n"
                       "  wait:\n    transitions:\n"
                       "      - {when: '(robot_at tiago sofa)', to: succeeded}\n"
                       "      - {after: 60s, to: failed}\n"
                       "  succeeded: {final: true}\n  failed: {final: true}\n")
    run = run_mission_on_scenario(mission, coffee / "flat.yaml", seed=0, problem=problem)
    assert run.success, run.reason
    assert [e.detail for e in run.machine.log.of_kind("goal_set")] == ["(robot_at tiago sofa)"]


def test_a_mission_ending_in_failure_says_why(hand_over, coffee):
    mission = coffee / "mission.yaml"
    mission.write_text(mission.read_text().replace("after: 120s", "after: 2s"))
    run = run_mission_on_scenario(mission, coffee / "flat.yaml", seed=0,
                                  problem=coffee / "problem.pddl")
    assert run.outcome == "failed"
    assert run.reason == ("the mission ended 'failed': state 'deliver' left after 2s before "
                          "its goals (served alice) held")


def test_python_dash_m_cogarch_and_plan_with_a_fragment_name(tmp_path):
    problem = tmp_path / "p.pddl"
    problem.write_text("(define (problem p) (:domain topological_navigation)\n"
                       "  (:objects tiago - robot a b - waypoint)\n"
                       "  (:init (robot_at tiago a) (connected a b))\n"
                       "  (:goal (robot_at tiago b)))\n")
    done = subprocess.run([sys.executable, "-m", "cogarch", "plan", "topological_navigation",
                           str(problem)], cwd=REPO, capture_output=True, text=True,
                          env={"PYTHONPATH": str(REPO), "PATH": "/usr/bin:/bin"})
    assert done.returncode == 0, done.stderr
    assert "(move tiago a b)" in done.stdout


def test_the_social_layer_switches_are_reached_through_the_navigation_settings(hand_over, coffee):
    (coffee / "nav.yaml").write_text(
        "social_mode: lu_smart\nlocal_costmap:\n  social_layer:\n    plugin: SocialLayer\n"
        "    amplitude: 200\n    factor: 3.0\n")
    runtime, _, _ = build_tiers(load_mission(coffee / "mission.yaml"), coffee / "flat.yaml",
                                problem=coffee / "problem.pddl")
    navigation = runtime.components["navigation"]
    layer = navigation.local_costmap.layer("social_layer")
    assert layer.amplitude == 200 and layer.factor == 3.0
    assert navigation.config.social_mode == "lu_smart"
    override = coffee / "other.yaml"  # --navigation wins over the mission's navigation:
    override.write_text("social_mode: default\n")
    runtime, _, _ = build_tiers(load_mission(coffee / "mission.yaml"), coffee / "flat.yaml",
                                problem=coffee / "problem.pddl", navigation=override)
    assert runtime.components["navigation"].config.social_mode == "default"
