"""Missions in YAML: the schema of docs/missions.md, errors with key path and line, `cogarch show`."""

from __future__ import annotations

import textwrap
from pathlib import Path

import pytest

from cogarch.cli import main
from cogarch.errors import ConfigError
from cogarch.runtime import Runtime
from cogarch.tier1_fsm.introspection import render_tree, to_dot, to_mermaid
from cogarch.tier1_fsm.machine import MissionMachine
from cogarch.tier1_fsm.mission_loader import load_mission, parse_mission
from cogarch.tier1_fsm.states import CompositeState, FinalState, GoalState, ParallelState

MISSION = textwrap.dedent("""\
    mission: deliver
    domain: [topological_navigation, social_navigation]
    activate: [people_detector]
    actions:
      move: {destination: "?to"}
      guide: {person: 1, destination: 3}
    states:
      go_kitchen:
        goals: "(robot_at tiago kitchen)"
        transitions:
          - on: reached
            to: chat
          - on: failed
            to: failed
          - after: 5 min
            to: failed
      chat:
        initial: greet
        states:
          greet:
            transitions:
              - response: "*yes*"
                to: done
              - after: 20s
                to: done
          done: {final: chatted}
        transitions:
          - on: chatted
            to: both
      both:
        regions:
          left: {states: {l: {final: true}}}
          right: {states: {r: {final: true}}}
        transitions:
          - on: done
            to: succeeded
      succeeded: {final: true}
      failed: {final: true}
    """)


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "mission.yaml"
    path.write_text(text)
    return path


def test_loads_the_documented_schema(tmp_path):
    mission = load_mission(write(tmp_path, MISSION))
    assert mission.name == "deliver"
    assert mission.root.activate == ("people_detector",)
    assert mission.action_parameters == {"move": {"destination": 2},
                                         "guide": {"person": 1, "destination": 3}}
    go = mission.state("go_kitchen")
    assert isinstance(go, GoalState) and go.goals == ["(robot_at tiago kitchen)"]
    assert [t.describe() for t in go.transitions] == ["on reached", "on failed", "after 5m"]
    chat = mission.state("chat")
    assert isinstance(chat, CompositeState) and chat.initial == "greet"
    greet = mission.state("chat/greet")
    assert greet.transitions[0].arc == "response: *yes*"
    assert greet.transitions[1].after == 20.0
    assert isinstance(mission.state("chat/done"), FinalState)
    assert mission.state("chat/done").outcome == "chatted"
    assert isinstance(mission.state("both"), ParallelState)
    assert mission.state("succeeded").outcome == "succeeded"


def test_the_documented_example_loads():
    """docs/missions.md's example is what other missions copy: it must stay valid."""
    doc = (Path(__file__).resolve().parent.parent / "docs" / "missions.md").read_text()
    example = doc.split("```yaml\n", 1)[1].split("```", 1)[0]
    mission = parse_mission(example, file="docs/missions.md")
    assert mission.name == "take_the_elevator"
    assert mission.state("ride/ask_floor").say == "Which floor is this?"


def test_words_yaml_reads_as_booleans_stay_words(tmp_path):
    mission = parse_mission(textwrap.dedent("""\
        mission: m
        states:
          ask:
            say: yes
            transitions:
              - response: no
                to: end
          end: {final: true}
        """))
    assert mission.state("ask").say == "yes"
    assert mission.state("ask").transitions[0].arc == "response: no"


@pytest.mark.parametrize("change, line, key, message", [
    (("to: chat\n", "to: chatt\n"), 12, "states.go_kitchen.transitions[0].to",
     "goes to 'chatt', which is not a state it can reach (did you mean 'chat'?)"),
    (("(robot_at tiago kitchen)", "(robot_att tiago kitchen)"), 9, "states.go_kitchen.goals",
     "unknown predicate 'robot_att'"),
    (("(robot_at tiago kitchen)", "(robot_at kitchen)"), 9, "states.go_kitchen.goals",
     "predicate 'robot_at' takes 2 arguments"),
    (("after: 20s", "after: 20 parsecs"), 24, "states.chat.states.greet.transitions[1].after",
     "expected a duration"),
    (("after: 5 min", "after: -5"), 15, "states.go_kitchen.transitions[2].after",
     "expected a duration"),
    (("- on: reached", "- on: reachd"), 11, "states.go_kitchen.transitions[0].on",
     "never ends with 'reachd' (did you mean 'reached'?)"),
    (("move: {destination", "mvoe: {destination"), 5, "actions.mvoe",
     "unknown action 'mvoe' (did you mean 'move'?)"),
    (('destination: "?to"', 'destination: "?too"'), 5, "actions.move.destination",
     "'?too' is not a parameter of move"),
    (("person: 1", "person: 9"), 6, "actions.guide.person", "expected a parameter index below 4"),
    (("initial: greet", "initial: gret"), 18, "states.chat.initial", "did you mean 'greet'?"),
    (("  go_kitchen:\n    goals", "  go_kitchen:\n    gaols"), 9, "states.go_kitchen.gaols",
     "unknown key 'gaols' (did you mean 'goals'?)"),
    (("      - on: chatted\n", "      - no: chatted\n"), 28,
     "states.chat.transitions[0].no", "unknown key 'no'"),
    (("[topological_navigation,", "[topo_nav,"), 2, "domain", "no built-in domain 'topo_nav'"),
    (("    initial: greet\n", "    initial: greet\n    final: x\n"), 18, "states.chat",
     "'states', 'final' cannot be combined"),
])
def test_errors_name_the_key_path_and_line(tmp_path, change, line, key, message):
    old, new = change
    assert old in MISSION
    with pytest.raises(ConfigError) as info:
        load_mission(write(tmp_path, MISSION.replace(old, new, 1)))
    error = info.value
    assert error.file == str(tmp_path / "mission.yaml")
    assert (error.line, error.key) == (line, key), str(error)
    assert message in error.message


def test_file_level_errors(tmp_path):
    with pytest.raises(ConfigError, match="mission file not found"):
        load_mission(tmp_path / "missing.yaml")
    with pytest.raises(ConfigError) as info:
        load_mission(write(tmp_path, "mission: m\nstates: [a\n"))
    assert info.value.line is not None and "not valid YAML" in info.value.message
    with pytest.raises(ConfigError, match="missing key 'states'"):
        load_mission(write(tmp_path, "mission: m\n"))
    with pytest.raises(ConfigError, match="empty mission file"):
        load_mission(write(tmp_path, ""))


def test_callbacks_from_a_file_next_to_the_mission(tmp_path):
    (tmp_path / "steps.py").write_text(
        "def count(ctx):\n"
        "    ctx.blackboard['n'] = ctx.blackboard.get('n', 0) + 1\n"
        "    return 'done' if ctx.blackboard['n'] >= 3 else None\n")
    path = write(tmp_path, textwrap.dedent("""\
        mission: m
        states:
          work:
            run: steps.py:count
            outcomes: [done]
            transitions:
              - on: done
                to: end
          end: {final: succeeded}
        """))
    mission = load_mission(path)
    runtime = Runtime()
    machine = MissionMachine(mission)
    runtime.add(machine)
    runtime.activate("mission")
    runtime.run(until=lambda: machine.finished, duration=5)
    assert machine.outcome == "succeeded" and machine.blackboard["n"] == 3
    with pytest.raises(ConfigError) as info:
        load_mission(write(tmp_path, path.read_text().replace("steps.py:count", "steps.py:cont")))
    assert info.value.key == "states.work.run" and info.value.line == 4
    assert "did you mean 'count'?" in info.value.message


def test_tree_mermaid_and_dot_show_states_actions_and_transitions(tmp_path):
    mission = load_mission(write(tmp_path, MISSION))
    tree = render_tree(mission)
    assert "go_kitchen [goal] (initial)" in tree
    lines = tree.splitlines()
    at = next(i for i, line in enumerate(lines) if "may trigger actions" in line)
    assert lines[at].endswith("may trigger actions: cross, guide, move, proxemic_move, social_move")
    assert lines[at + 1].endswith("plans may also need: open_door")  # cross needs an open door
    assert "arc 'response: *yes*' -> done" in tree
    mermaid = to_mermaid(mission)
    assert mermaid.startswith("stateDiagram-v2")
    assert "s_deliver_go_kitchen --> s_deliver_chat : on reached" in mermaid
    assert "state \"chat\" as s_deliver_chat {" in mermaid
    dot = to_dot(mission)
    assert dot.startswith('digraph "deliver"') and "subgraph cluster_s_deliver_chat" in dot
    assert dot.count("{") == dot.count("}")


def test_cogarch_show_command(tmp_path, capsys):
    path = write(tmp_path, MISSION)
    assert main(["show", str(path)]) == 0
    assert "mission deliver" in capsys.readouterr().out
    out = tmp_path / "m.mmd"
    assert main(["show", str(path), "--format", "mermaid", "--out", str(out)]) == 0
    assert out.read_text().startswith("stateDiagram-v2")
    bad = write(tmp_path, MISSION.replace("to: chat\n", "to: chatt\n"))
    assert main(["show", str(bad)]) == 2
    assert "mission.yaml:12: states.go_kitchen.transitions[0].to" in capsys.readouterr().err


def test_anchors_and_merge_keys_are_followed():
    mission = parse_mission(textwrap.dedent("""\
        mission: m
        states:
          first:
            transitions: &leave
              - after: 1s
                to: last
          second: &plain
            description: shared
            transitions: *leave
          third:
            <<: *plain
            say: hi
          last: {final: true}
        """))
    assert mission.state("second").transitions[0].after == 1.0
    assert mission.state("third").description == "shared"
    assert mission.state("third").transitions[0].target == "last"


def test_parallel_regions_from_yaml_run_side_by_side():
    mission = parse_mission(textwrap.dedent("""\
        mission: m
        states:
          both:
            regions:
              fast:
                states:
                  wait: {transitions: [{after: 1s, to: end}]}
                  end: {final: true}
              slow:
                states:
                  wait: {transitions: [{after: 3s, to: end}]}
                  end: {final: true}
            transitions:
              - on: done
                to: finished
              - after: 10s
                to: too_late
          finished: {final: succeeded}
          too_late: {final: true}
        """))
    runtime = Runtime()
    machine = MissionMachine(mission)
    runtime.add(machine)
    runtime.activate("mission")
    runtime.run(until=lambda: machine.finished, duration=20)
    assert machine.outcome == "succeeded"
    assert runtime.clock.now() == pytest.approx(3.0, abs=0.11)
    assert {"m/both/fast/end", "m/both/slow/end"} <= {e.state for e in machine.log.of_kind("state_entered")}


def test_cogarch_show_a_python_mission(tmp_path, monkeypatch, capsys):
    (tmp_path / "deliver_mission.py").write_text(
        "from cogarch.tier1_fsm import FinalState, Mission, State, Transition\n"
        "def build():\n"
        "    return Mission('py', [State('wait', transitions=[Transition('end', after=3)]),\n"
        "                          FinalState('end')])\n")
    monkeypatch.chdir(tmp_path)
    monkeypatch.syspath_prepend(str(tmp_path))
    assert main(["show", "deliver_mission:build", "--format", "mermaid"]) == 0
    assert "s_py_wait --> s_py_end : after 3s" in capsys.readouterr().out
    assert main(["show", "deliver_mission:nothing"]) == 2
    assert "is not a Mission" in capsys.readouterr().err
