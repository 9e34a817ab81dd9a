"""Bad files and unwritable outputs, as a new user meets them: one line, exit 2, nothing written."""

from __future__ import annotations

from pathlib import Path

import pytest

from cogarch.cli import main

REPO = Path(__file__).resolve().parents[1]
MISSION = str(REPO / "examples" / "elevator_challenge" / "mission.yaml")
SCENARIO = str(REPO / "examples" / "elevator_challenge" / "world.yaml")
BINARY = bytes(range(128, 256)) * 4  # no newline, and no byte of it starts UTF-8


def one_error_line(capsys) -> str:
    err = capsys.readouterr().err
    assert "Traceback" not in err
    lines = [line for line in err.splitlines() if "error:" in line]
    assert len(lines) == 1, err
    return lines[0]


@pytest.mark.parametrize("argv", [
    ["show", "{bad}"],
    ["mission", "{bad}", "--scenario", SCENARIO],
    ["mission", MISSION, "--scenario", "{bad}"],
    ["sim", "{bad}"],
    ["graph", "{bad}", "--out", "{tmp}/graph.png"],
    ["costmap", "{bad}", "--out", "{tmp}/costmap.png"],
], ids=["show", "mission", "mission-scenario", "sim", "graph", "costmap"])
def test_a_binary_input_file_is_one_line_naming_it(tmp_path: Path, capsys, argv) -> None:
    bad = tmp_path / "binary.yaml"
    bad.write_bytes(b"name: x\n" + BINARY)
    code = main([a.format(bad=bad, tmp=tmp_path) for a in argv])
    line = one_error_line(capsys)
    assert code == 2
    assert f"{bad}:2: " in line and "not UTF-8 text" in line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["binary.yaml"]


def test_a_folder_given_as_a_mission_is_named(tmp_path: Path, capsys) -> None:
    assert main(["show", str(tmp_path)]) == 2
    assert "expected a mission file, got a folder" in one_error_line(capsys)


@pytest.mark.parametrize("argv", [
    ["show", MISSION, "--format", "dot", "--out", "{missing}/x.dot"],
    ["graph", "{graph}", "--out", "{missing}/graph.dot"],
    ["execute", "{pddl}/delivery_navigation.pddl", "{pddl}/delivery_parcels.pddl",
     "{pddl}/delivery_problem.pddl", "--simulate", "--trace", "{missing}/t.json"],
], ids=["show", "graph", "execute"])
def test_an_output_in_a_missing_folder_is_refused_before_any_work(tmp_path: Path, capsys,
                                                                  test_data, argv) -> None:
    from cogarch.knowledge_graph.export import save_json
    from cogarch.knowledge_graph.graph import KnowledgeGraph

    graph = tmp_path / "graph.json"
    save_json(KnowledgeGraph(), graph)
    missing = tmp_path / "nowhere"
    code = main([a.format(missing=missing, graph=graph, pddl=test_data / "pddl") for a in argv])
    captured = capsys.readouterr()
    assert code == 2 and "Traceback" not in captured.err
    assert f"{missing}" in captured.err and "does not exist" in captured.err
    assert "dispatch" not in captured.out  # execute stopped before the run
    assert not missing.exists()


def test_an_output_naming_a_folder_is_refused(tmp_path: Path, capsys) -> None:
    assert main(["show", MISSION, "--format", "dot", "--out", str(tmp_path)]) == 2
    assert "is a folder" in one_error_line(capsys)


def test_outputs_are_written_whole_with_the_users_permissions(tmp_path: Path) -> None:
    out = tmp_path / "mission.dot"
    assert main(["show", MISSION, "--format", "dot", "--out", str(out)]) == 0
    assert out.read_text().startswith("digraph")
    assert out.stat().st_mode & 0o044  # readable by others, as with open(); not mkstemp's 0600
    assert [p.name for p in tmp_path.iterdir()] == ["mission.dot"]  # no temporary left


@pytest.mark.parametrize("argv", [
    ["sim", str(REPO / "examples" / "scenarios" / "corridor_walker.yaml"), "--out", "{out}"],
    ["mission", MISSION, "--scenario", SCENARIO, "--out", "{out}"],
    ["run", str(REPO / "examples" / "elevator_challenge"), "--out", "{out}"],
    ["experiment", "paper", "--exp", "1", "--seeds", "1", "--out", "{out}"],
    ["costmap", str(REPO / "tests" / "data" / "maps" / "house.yaml"), "--out", "{out}/c.png"],
], ids=["sim", "mission", "run", "experiment", "costmap"])
def test_an_output_folder_that_cannot_be_made_is_refused_before_the_run(tmp_path: Path, capsys,
                                                                        argv) -> None:
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    out = blocker / "results"
    assert main([a.format(out=out) for a in argv]) == 2
    assert f"{blocker} is a file" in one_error_line(capsys)
    assert [p.name for p in tmp_path.iterdir()] == ["a_file"]
