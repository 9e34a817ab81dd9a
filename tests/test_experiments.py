"""The experiment runner, report and CLI on the real simulator and navigation skill."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from cogarch.cli import main
from cogarch.errors import ConfigError
from cogarch.evaluation import experiments as ex
from cogarch.evaluation.commands import write_outputs
from cogarch.evaluation.findings import all_findings

SMALL_ROOM = """\
name: small_room
map:
  resolution: 0.05
  rooms:
    - [0.0, 0.0, 6.0, 4.0]
robot:
  start: a
  max_linear_speed: 0.3
waypoints:
  a: [1.0, 1.0, 0.0]
  b: [5.0, 1.0, 0.0]
people:
  - id: grumpy
    position: [3.0, 1.4, 3.1416]
    mood: negative
goals: [a, b]
simulation:
  duration: 60
"""


@pytest.fixture(scope="module")
def small_room(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("scenario") / "small_room.yaml"
    path.write_text(SMALL_ROOM)
    return path


@pytest.fixture(scope="module")
def default_run(small_room: Path) -> ex.RunOutcome:
    return ex.run_once(ex.RunTask("small", small_room, "default", seed=0))


def test_one_run_reaches_the_goal_and_measures_it(default_run: ex.RunOutcome) -> None:
    m = default_run.metrics
    assert default_run.reached, default_run.reason
    assert m["success"] == 1.0
    assert m["d_t"] >= 4.0 - 0.3                     # at least the straight line minus tolerance
    assert m["tau"] >= (4.0 - 0.3) / 0.3             # no faster than the speed limit
    assert m["d_min[grumpy]"] < 1.6                   # inflation alone passes inside 1.6 m
    assert m["psi_person[grumpy]"] > 0 and m["psi"] == m["psi_person[grumpy]"]
    assert default_run.robot.shape[1] == 4 and len(default_run.robot) > 100


def test_same_seed_same_numbers(small_room: Path, default_run: ex.RunOutcome) -> None:
    again = ex.run_once(ex.RunTask("small", small_room, "default", seed=0))
    assert again.metrics == default_run.metrics


def test_results_report_and_plots_are_written(small_room: Path, default_run: ex.RunOutcome,
                                              tmp_path: Path) -> None:
    spec = ex.ExperimentSpec("small", "A small room", small_room, methods=("default",), seeds=1,
                             paper=True)
    results = ex.collect_results([spec], [default_run], {"seeds": 1})
    stats = results["experiments"]["small"]["methods"]["default"]["metrics"]["d_t"]
    assert stats["values"] == [pytest.approx(default_run.metrics["d_t"])]
    assert stats["std"] == 0.0
    written = write_outputs(results, tmp_path)
    assert [p.name for p in written] == ["results.json", "table.md", "paths_small.png",
                                         "margins.png"]
    stored = json.loads((tmp_path / "results.json").read_text())
    assert stored["experiments"]["small"]
    # Claims whose methods were not run are listed as such, not dropped.
    verdicts = {f["claim"]: f["reproduced"] for f in stored["findings"]}
    assert verdicts["ROS default navigation invades every person's personal zone"] is True
    assert verdicts["the proposed method never enters a personal zone (Psi = 0 on every seed)"] \
        is None
    table = (tmp_path / "table.md").read_text()
    assert "| ROS default |" in table and "invades every person's personal zone" in table
    assert "not run" in table
    assert (tmp_path / "paths_small.png").stat().st_size > 10_000


def test_paper_experiments_file_loads() -> None:
    specs = ex.load_experiments()
    assert {"exp1", "exp2", "walking", "group"} <= set(specs)
    assert specs["exp2"].paper and not specs["walking"].paper
    assert specs["exp1"].methods == ex.METHODS and specs["exp1"].seeds == 10
    tasks = ex.tasks_for([specs["exp1"]], seeds=2)
    assert [(t.method, t.seed) for t in tasks] == [(m, s) for m in ex.METHODS for s in (0, 1)]


@pytest.mark.parametrize("text, key, message", [
    ("experiments:\n  e:\n    scenario: s.yaml\n    sedes: 3\n", "experiments.e.sedes",
     "did you mean 'seeds'"),
    ("experiments:\n  e:\n    scenario: s.yaml\n    methods: [mood, ros]\n",
     "experiments.e.methods[1]", "expected one of default, lu_smart, mood"),
    ("experiments:\n  e:\n    scenario: missing.yaml\n", "experiments.e.scenario",
     "scenario file not found"),
    ("experiments:\n  e:\n    scenario: s.yaml\n    people_tracker: {timeout: -1}\n",
     "experiments.e.people_tracker", "invalid timeout"),
    ("experiments:\n  e:\n    scenario: s.yaml\n    navigation: {local_costmap: {widht: 4}}\n",
     "experiments.e.navigation", "invalid navigation parameters"),
])
def test_bad_experiment_files_name_the_key(tmp_path: Path, small_room: Path, text: str,
                                           key: str, message: str) -> None:
    (tmp_path / "s.yaml").write_text(small_room.read_text())
    path = tmp_path / "experiments.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError, match=message) as info:
        ex.load_experiments(path)
    assert info.value.key == key and info.value.line is not None


def test_cli_rejects_unknown_experiment_and_method(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["experiment", "paper", "--exp", "4"]) == 2
    assert "unknown experiment '4'" in capsys.readouterr().err
    assert main(["experiment", "paper", "--methods", "mod"]) == 2
    assert "did you mean 'mood'" in capsys.readouterr().err


def test_cli_sim_writes_metrics_and_plot(small_room: Path, tmp_path: Path) -> None:
    assert main(["sim", str(small_room), "--method", "default", "--out", str(tmp_path)]) == 0
    summary = json.loads((tmp_path / "metrics.json").read_text())
    assert summary["reached"] and summary["metrics"]["d_t"] > 3.5
    assert (tmp_path / "path.png").is_file()


def _same_values(a: list | None, b: list) -> bool:
    """Per-seed values equal to rounding (None stands for a missing or infinite value)."""
    if a is None or len(a) != len(b):
        return False
    return all((x is None and y is None) or (x is not None and y is not None
                                            and abs(x - y) <= 1e-9 * max(1.0, abs(x)))
               for x, y in zip(a, b))


@pytest.mark.slow
def test_the_committed_results_are_what_the_code_measures() -> None:
    """Every experiment, every method, the committed seeds: the same numbers and verdicts.

    The committed examples/paper_experiments/results/ are the project's claim about the
    paper; this reruns them (same seeds, so the same runs bit for bit) so that a change to
    the navigation, the simulator or the metrics cannot leave them stale.
    """
    committed_path = ex.PAPER_EXPERIMENTS.parent / "results" / "results.json"
    committed = json.loads(committed_path.read_text())
    specs = ex.load_experiments()
    chosen = [specs[name] for name in committed["experiments"] if name in specs]
    seeds = committed["config"]["seeds"]
    outcomes = ex.run_tasks(ex.tasks_for(chosen, seeds=seeds), jobs=ex.default_jobs())
    results = ex.collect_results(chosen, outcomes, {"seeds": seeds})
    changed = []
    for name, experiment in results["experiments"].items():
        for method, result in experiment["methods"].items():
            before = committed["experiments"][name]["methods"][method]["metrics"]
            for key, stat in result["metrics"].items():
                old = before.get(key, {}).get("values")
                if not _same_values(old, stat["values"]):
                    changed.append(f"{name} {method} {key}: committed {old}, now {stat['values']}")
    assert not changed, ("the committed results are stale; rerun `cogarch experiment paper "
                         "--out examples/paper_experiments/results`:\n" + "\n".join(changed[:20]))
    verdicts = {(f.experiment, f.claim): f.reproduced for f in all_findings(results)}
    committed_verdicts = {(f["experiment"], f["claim"]): f["reproduced"]
                          for f in committed["findings"]}
    assert verdicts == committed_verdicts


def test_a_crashed_run_is_reported_not_fatal(small_room: Path, default_run: ex.RunOutcome,
                                             tmp_path: Path) -> None:
    import numpy as np

    crashed = ex.RunOutcome(ex.RunTask("small", small_room, "default", seed=1), False,
                            "crashed: IndexError: boom", 0.0, 0.1, np.zeros((0, 4)), {}, {})
    spec = ex.ExperimentSpec("small", "A small room", small_room, methods=("default",), seeds=2)
    results = ex.collect_results([spec], [default_run, crashed], {"seeds": 2})
    d_t = results["experiments"]["small"]["methods"]["default"]["metrics"]["d_t"]
    assert d_t["values"] == [pytest.approx(default_run.metrics["d_t"]), None]
    assert d_t["n_finite"] == 1
    write_outputs(results, tmp_path)
    assert "seed 1 (crashed: IndexError: boom)" in (tmp_path / "table.md").read_text()


def test_cli_sim_runs_with_the_settings_of_the_scenarios_experiment(
        small_room: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    scenario = tmp_path / "room.yaml"
    scenario.write_text(small_room.read_text())
    (tmp_path / "experiments.yaml").write_text(
        "defaults:\n  start_jitter_xy: 0.0\n  people_tracker: {timeout: 3.0}\n"
        "  navigation: {local_costmap: {width: 4.0, height: 4.0}}\n"
        "experiments:\n  room:\n    scenario: room.yaml\n")
    spec = ex.experiment_of_scenario(scenario)
    assert spec is not None and spec.name == "room"
    task = ex.task_of(spec, "mood", 0)
    assert task == ex.tasks_for([spec], seeds=1)[2]
    assert task.navigation == {"local_costmap": {"width": 4.0, "height": 4.0}}
    assert dict(task.people_tracker) == {"timeout": 3.0} and task.start_jitter_xy == 0.0
    out = tmp_path / "out"
    assert main(["sim", str(scenario), "--method", "mood", "--out", str(out)]) == 0
    assert "settings of experiment 'room'" in capsys.readouterr().err
    summary = json.loads((out / "metrics.json").read_text())
    assert summary["experiment"] == "room"
    # The same run as the experiment's (mood, seed 0).
    assert summary["metrics"]["d_t"] == pytest.approx(ex.run_once(task).metrics["d_t"])
    assert main(["sim", str(scenario), "--method", "mood", "--out", str(out),
                 "--experiments", "none"]) == 0
    assert "default settings" in capsys.readouterr().err
    assert json.loads((out / "metrics.json").read_text())["experiment"] is None
    # A scenario with no experiments file next to it runs on the framework's defaults.
    assert ex.experiment_of_scenario(small_room) is None


def test_cli_sim_with_an_experiments_file_that_does_not_run_the_scenario(
        small_room: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code = main(["sim", str(small_room), "--out", str(tmp_path),
                 "--experiments", str(ex.PAPER_EXPERIMENTS)])
    assert code == 2
    assert "is not one of its experiments: exp1 (exp1_two_neutral.yaml)" in capsys.readouterr().err


@pytest.mark.slow
def test_cli_sim_matches_the_experiment_run_of_a_paper_scenario(tmp_path: Path) -> None:
    spec = ex.load_experiments()["exp2"]
    assert main(["sim", str(spec.scenario), "--method", "mood", "--seed", "1",
                 "--out", str(tmp_path)]) == 0
    summary = json.loads((tmp_path / "metrics.json").read_text())
    outcome = ex.run_once(ex.tasks_for([spec], seeds=2)[-1])
    assert (outcome.task.method, outcome.task.seed) == ("mood", 1)
    assert summary["reached"] and summary["metrics"]["d_t"] == pytest.approx(outcome.metrics["d_t"])


def test_run_tasks_goes_through_the_sweep_runner_in_task_order(small_room: Path,
                                                               default_run: ex.RunOutcome) -> None:
    tasks = [ex.RunTask("small", small_room, "default", seed=0),
             ex.RunTask("small", small_room, "mood", seed=0)]
    seen: list[tuple[int, int, str]] = []
    outcomes = ex.run_tasks(tasks, jobs=2,
                            progress=lambda done, total, o: seen.append((done, total, o.task.method)))
    assert [o.task for o in outcomes] == tasks
    assert sorted(seen) == sorted([(1, 2, seen[0][2]), (2, 2, seen[1][2])])
    assert {m for _, _, m in seen} == {"default", "mood"}
    assert outcomes[0].metrics["d_t"] == pytest.approx(default_run.metrics["d_t"])


def test_run_tasks_reports_bad_input_with_its_file(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\nmap: {resolution: 0.05}\nrobto: {}\n")
    tasks = [ex.RunTask("bad", bad, "default", seed=s) for s in (0, 1)]
    with pytest.raises(ConfigError) as info:
        ex.run_tasks(tasks, jobs=2)
    assert info.value.file == str(bad)


def test_ray_backend_without_ray_names_the_install_command(
        capsys: pytest.CaptureFixture[str]) -> None:
    import importlib.util

    if importlib.util.find_spec("ray") is not None:
        pytest.skip("ray is installed")
    assert main(["experiment", "paper", "--exp", "1", "--backend", "ray"]) == 2
    assert "pip install 'ray[default]'" in capsys.readouterr().err
    from cogarch.transport.sweeps import SweepError

    with pytest.raises(SweepError, match=r"pip install 'ray\[default\]'"):
        ex.run_tasks([ex.RunTask("x", Path("x.yaml"), "default", seed=0)], backend="ray")


def test_committed_results_redraw_from_another_directory(tmp_path) -> None:
    import json as _json
    from pathlib import Path as _Path

    from cogarch.cli import main as cli_main

    results = _Path(__file__).resolve().parents[1] / "examples/paper_experiments/results"
    assert cli_main(["experiment", "report", str(results / "results.json"),
                     "--out", str(tmp_path)]) == 0
    written = _json.loads((tmp_path / "results.json").read_text())
    for experiment in written["experiments"].values():
        assert (tmp_path / experiment["scenario"]).resolve().is_file()
    assert (tmp_path / "paths_exp2.png").read_bytes()[:4] == b"\x89PNG"
