"""The guard: mutated user files (truncated, a line deleted, tokens swapped, random bytes) get
the project's own error with a location from every loader and command, never another exception.

Few examples per loader in the quick suite, many in CI (COGARCH_HYPOTHESIS_PROFILE=ci).
"""

from __future__ import annotations

import contextlib
import io
import re
import shutil
import warnings
from collections.abc import Callable
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from cogarch.errors import CogarchError, ConfigError, InputWarning

REPO = Path(__file__).resolve().parents[1]
DATA = REPO / "tests" / "data"


@st.composite
def mutated(draw: st.DrawFn, original: bytes) -> bytes:
    """``original`` with one to three edits a user (or a broken disk) might make."""
    text = original
    for _ in range(draw(st.integers(1, 3))):
        kind = draw(st.sampled_from(["truncate", "delete_line", "swap_tokens", "random_bytes",
                                     "duplicate_line"]))
        if kind == "truncate":
            text = text[:draw(st.integers(0, max(len(text) - 1, 0)))]
        elif kind in ("delete_line", "duplicate_line"):
            lines = text.split(b"\n")
            i = draw(st.integers(0, len(lines) - 1))
            lines[i:i + 1] = [] if kind == "delete_line" else [lines[i], lines[i]]
            text = b"\n".join(lines)
        elif kind == "swap_tokens":
            tokens = re.split(rb"(\s+)", text)
            words = [k for k, t in enumerate(tokens) if t.strip()]
            if len(words) >= 2:
                a, b = draw(st.sampled_from(words)), draw(st.sampled_from(words))
                tokens[a], tokens[b] = tokens[b], tokens[a]
            text = b"".join(tokens)
        else:
            at = draw(st.integers(0, len(text)))
            text = text[:at] + draw(st.binary(min_size=1, max_size=8)) + text[at:]
    return text


def answers_with_a_located_error(load: Callable[[], object], path: Path) -> None:
    """``load()`` succeeds, or raises a CogarchError; a ConfigError names ``path``."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", InputWarning)
        try:
            load()
        except ConfigError as exc:
            assert exc.file is not None and str(exc).startswith(str(exc.file)), str(exc)
            if Path(exc.file).name == path.name:
                return
            # An error about a file the mutated one names (a map's image, a mission's domain).
            assert Path(exc.file).exists() or "not found" in str(exc) or exc.key, str(exc)
        except CogarchError:
            pass


@pytest.fixture(scope="module")
def work(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("guard")


MISSION = REPO / "examples" / "elevator_challenge" / "mission.yaml"


@given(text=mutated(MISSION.read_bytes()))
def test_mission_loader(work: Path, text: bytes) -> None:
    from cogarch.tier1_fsm.mission_loader import load_mission

    path = work / "mission" / "mission.yaml"
    if not path.parent.is_dir():  # the mission names files beside it
        shutil.copytree(MISSION.parent, path.parent)
    path.write_bytes(text)
    answers_with_a_located_error(lambda: load_mission(path), path)


@given(text=mutated(MISSION.read_bytes()))
def test_cogarch_show(work: Path, text: bytes) -> None:
    from cogarch.cli import main

    path = work / "show" / "mission.yaml"
    if not path.parent.is_dir():
        shutil.copytree(MISSION.parent, path.parent)
    path.write_bytes(text)
    err_stream = io.StringIO()
    with contextlib.redirect_stderr(err_stream), contextlib.redirect_stdout(io.StringIO()):
        code = main(["show", str(path)])
    err = err_stream.getvalue()
    assert code in (0, 2), err
    if code == 2:
        assert err.startswith("cogarch show: error: ") and err.count("\n") == 1, err


SCENARIOS = sorted((REPO / "examples" / "scenarios").glob("*.yaml"))


@pytest.mark.parametrize("original", SCENARIOS, ids=[p.stem for p in SCENARIOS])
def test_scenario_loader_and_world(work: Path, original: Path) -> None:
    from cogarch.sim.scenario import load_scenario
    from cogarch.sim.world import World

    @given(text=mutated(original.read_bytes()))
    def check(text: bytes) -> None:
        path = work / original.name
        path.write_bytes(text)
        answers_with_a_located_error(lambda: World.from_scenario(load_scenario(path)), path)

    check()


MAP = DATA / "maps" / "circle_room.yaml"


@given(text=mutated(MAP.read_bytes()))
def test_map_loader(work: Path, text: bytes) -> None:
    from cogarch.tier4_skills.navigation.occupancy_map import load_map

    path = work / "map" / "circle_room.yaml"
    if not path.parent.is_dir():
        path.parent.mkdir()
        shutil.copy(MAP.with_suffix(".pgm"), path.parent)
    path.write_bytes(text)
    answers_with_a_located_error(lambda: load_map(path), path)


@given(image=mutated(MAP.with_suffix(".pgm").read_bytes()[:4000]))
def test_map_image(work: Path, image: bytes) -> None:
    from cogarch.tier4_skills.navigation.occupancy_map import load_map

    folder = work / "image"
    folder.mkdir(exist_ok=True)
    shutil.copy(MAP, folder)
    (folder / "circle_room.pgm").write_bytes(image)
    answers_with_a_located_error(lambda: load_map(folder / "circle_room.yaml"), MAP)


PDDL = DATA / "pddl"
DOMAINS = ["service_robot_domain.pddl", "door_team_domain.pddl", "lift_costs_domain.pddl",
           "delivery_navigation.pddl"]
PROBLEMS = {"service_robot_domain.pddl": "service_robot_problem.pddl",
            "door_team_domain.pddl": "door_team_two_rooms.pddl",
            "lift_costs_domain.pddl": "lift_costs_problem.pddl",
            "delivery_navigation.pddl": "delivery_problem.pddl"}


@pytest.mark.parametrize("domain_file", DOMAINS)
def test_pddl_domain_loader(work: Path, domain_file: str) -> None:
    from cogarch.tier2_planner.fragments import load_domain

    @given(text=mutated((PDDL / domain_file).read_bytes()))
    def check(text: bytes) -> None:
        path = work / domain_file
        path.write_bytes(text)
        answers_with_a_located_error(lambda: load_domain([path]), path)

    check()


@pytest.mark.parametrize("domain_file", DOMAINS)
def test_pddl_problem_loader(work: Path, domain_file: str) -> None:
    from cogarch.tier2_planner.fragments import load_domain
    from cogarch.tier2_planner.knowledge_base import KnowledgeBase

    fragments = [PDDL / domain_file]
    if domain_file == "delivery_navigation.pddl":
        fragments.append(PDDL / "delivery_parcels.pddl")
    domain = load_domain(fragments)
    problem = PROBLEMS[domain_file]

    @given(text=mutated((PDDL / problem).read_bytes()))
    def check(text: bytes) -> None:
        path = work / problem
        path.write_bytes(text)
        answers_with_a_located_error(lambda: KnowledgeBase(domain).load_problem(path), path)

    check()


@given(text=mutated(b""))
def test_graph_json_loader_of_an_empty_file(work: Path, text: bytes) -> None:
    from cogarch.knowledge_graph.export import load_json

    path = work / "empty.json"
    path.write_bytes(text)
    answers_with_a_located_error(lambda: load_json(path), path)


@pytest.fixture(scope="module")
def graph_json(work: Path) -> bytes:
    from cogarch.knowledge_graph.export import save_json
    from cogarch.knowledge_graph.graph import KnowledgeGraph
    from cogarch.knowledge_graph.transforms import Transform

    graph = KnowledgeGraph()
    graph.add_node("tiago", "robot")
    graph.add_node("kitchen", "room")
    graph.add_arc("tiago", "kitchen", "robot_at")
    graph.set_transform("map", "tiago", Transform.from_2d(1.0, 2.0, 0.5))
    save_json(graph, work / "graph.json")
    return (work / "graph.json").read_bytes()


def test_graph_json_loader(work: Path, graph_json: bytes) -> None:
    from cogarch.knowledge_graph.export import load_json

    @given(text=mutated(graph_json))
    def check(text: bytes) -> None:
        path = work / "mutated_graph.json"
        path.write_bytes(text)
        answers_with_a_located_error(lambda: load_json(path), path)

    check()
