"""The experiment runner: scenarios x navigation methods x seeds, in parallel, into results.json."""

from __future__ import annotations

import math
import os
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from cogarch.errors import ConfigError
from cogarch.evaluation.metrics import PersonTrack, Trajectory, evaluate_run

#: The three methods compared in the paper, as navigation social modes.
METHODS = ("default", "lu_smart", "mood")

#: Where the paper's experiment definitions live in a source checkout.
PAPER_EXPERIMENTS = Path(__file__).resolve().parents[2] / "examples" / "paper_experiments" \
    / "experiments.yaml"

#: Sample spacing (s) of the paths kept in results.json for plots.
PATH_SAMPLE_PERIOD = 0.5


@dataclass(frozen=True)
class ExperimentSpec:
    """One experiment: a scenario whose goals are visited in order, by every method, per seed.

    Attributes:
        name: key in results.json (``exp1``...).
        title: heading of its table.
        scenario: the simulator scenario YAML.
        methods: navigation social modes compared.
        seeds: how many seeds (0 .. seeds-1).
        paper: whether the paper's findings are checked on it.
        paper_table: the paper's table of this experiment (a key of
            :data:`cogarch.evaluation.paper_tables.PAPER_TABLES`), shown beside the measured
            numbers; None for an experiment the paper did not run.
        paper_people: this scenario's person ids in the order of the paper's person 1, 2, ...
        baseline: another experiment on the same route; the report gives the time each
            method loses against it (e.g. to people reacting to the robot).
        description, notes: text for the report.
        start_jitter_xy, start_jitter_yaw: std of the robot's start pose perturbation per seed.
        goal_tolerance: how close counts as a visited waypoint in the metrics (m).
        time_limit: simulated seconds allowed for the whole route (the scenario's
            ``simulation.duration`` when not given).
        people_tracker: options of the people detector skill (``PeopleTracker`` arguments and
            the view options ``fov_deg``, ``range_min``, ``range_max``, ``view_margin``); the
            tracker's defaults by default. The view itself is the scenario's people sensor: a
            person out of the camera's 58 degree view is remembered, not counted as missed,
            so a robot turning to go round someone does not forget them and cut back.
        navigation: overrides of the navigation parameters (cogarch/tier4_skills/navigation/
            navigation.yaml names), applied to every method alike.
    """

    name: str
    title: str
    scenario: Path
    methods: tuple[str, ...] = METHODS
    seeds: int = 10
    paper: bool = False
    paper_table: str | None = None
    paper_people: tuple[str, ...] = ()
    baseline: str | None = None
    description: str = ""
    notes: str = ""
    start_jitter_xy: float = 0.05
    start_jitter_yaw: float = 0.05
    goal_tolerance: float = 0.3
    time_limit: float | None = None
    people_tracker: tuple[tuple[str, float], ...] = ()
    navigation: dict[str, Any] = field(default_factory=dict)


def load_experiments(path: str | Path = PAPER_EXPERIMENTS) -> dict[str, ExperimentSpec]:
    """Read an experiments index (``defaults`` + ``experiments``) and check every scenario loads.

    Raises:
        ConfigError: naming the file, line and key of the first problem.
    """
    from cogarch.sim.scenario import load_scenario
    from cogarch.sim.yaml_document import Located, load_yaml

    path = Path(path)
    doc = load_yaml(path).section()
    defaults: dict[str, Any] = {}

    def read_common(sec: Any, into: dict[str, Any]) -> None:
        if sec.has("seeds"):
            into["seeds"] = sec.value("seeds", lambda n: n.integer(minimum=1))
        if sec.has("methods"):
            node = sec.get("methods")
            into["methods"] = tuple(item.choice(METHODS) for item in node.items())
            if not into["methods"]:
                raise node.error("expected at least one method")
        for key in ("start_jitter_xy", "start_jitter_yaw"):
            if sec.has(key):
                into[key] = sec.value(key, lambda n: n.number(minimum=0))
        for key in ("goal_tolerance", "time_limit"):
            if sec.has(key):
                into[key] = sec.value(key, lambda n: n.number(minimum=0, strict_minimum=True))
        if sec.has("people_tracker"):
            node = sec.get("people_tracker")
            options = tuple((k, v.number()) for k, v in node.section())
            _check_tracker_options(dict(options), node)
            into["people_tracker"] = options
        if sec.has("navigation"):
            node = sec.get("navigation")
            overrides = node.section() and node.plain()
            _check_navigation_options(overrides, node)
            into["navigation"] = overrides

    defaults_node = doc.get("defaults", None)
    if defaults_node is not None:
        sec = defaults_node.section()
        read_common(sec, defaults)
        sec.finish()
    specs: dict[str, ExperimentSpec] = {}
    for name, node in doc.get("experiments").section():
        sec = node.section()
        values = dict(defaults)
        read_common(sec, values)
        scenario_node = sec.get("scenario")
        scenario = Path(scenario_node.text())
        if not scenario.is_absolute():
            scenario = path.parent / scenario
        if not scenario.is_file():
            raise scenario_node.error(f"scenario file not found: {scenario}")
        loaded = load_scenario(scenario)
        if not loaded.goals:
            raise scenario_node.error(f"scenario {scenario.name} has no 'goals' to visit")
        paper_table, paper_people = _read_paper_reference(sec, loaded)
        specs[name] = ExperimentSpec(
            name=name, title=sec.value("title", Located.text, name), scenario=scenario,
            paper=sec.value("paper", Located.boolean, False), paper_table=paper_table,
            paper_people=paper_people, baseline=sec.value("baseline", Located.text, None),
            description=sec.value("description", Located.text, ""),
            notes=sec.value("notes", Located.text, ""), **values)
        sec.finish()
    doc.finish()
    if not specs:
        raise ConfigError("no experiments defined", file=str(path), key="experiments")
    for name, spec in specs.items():
        if spec.baseline is not None and spec.baseline not in specs:
            raise ConfigError(f"unknown baseline experiment '{spec.baseline}'; known: "
                              f"{', '.join(specs)}", file=str(path),
                              key=f"experiments.{name}.baseline")
    return specs


def _read_paper_reference(sec: Any, scenario: Any) -> tuple[str | None, tuple[str, ...]]:
    """``paper_table`` and ``paper_people`` of one experiment, checked against the scenario.

    Each listed person must exist in the scenario and have the mood of the paper's person
    in that place, so that the paper's figures are never put beside the wrong person.
    """
    from cogarch.evaluation.paper_tables import PAPER_TABLES

    if not sec.has("paper_table"):
        if sec.has("paper_people"):
            raise sec.get("paper_people").error("paper_people needs paper_table")
        return None, ()
    table_node = sec.get("paper_table")
    table = PAPER_TABLES[table_node.choice(tuple(PAPER_TABLES))]
    people_node = sec.get("paper_people")
    ids = tuple(item.text() for item in people_node.items())
    if len(ids) != len(table.moods):
        raise people_node.error(f"{table.name} has {len(table.moods)} people "
                                f"({', '.join(table.moods)}); got {len(ids)}")
    moods = {p.id: p.mood for p in scenario.people}
    for number, (pid, mood) in enumerate(zip(ids, table.moods), start=1):
        if pid not in moods:
            raise people_node.error(f"no person '{pid}' in the scenario; it has "
                                    f"{', '.join(moods) or 'nobody'}")
        if moods[pid] != mood:
            raise people_node.error(f"the paper's person {number} is {mood}, but '{pid}' is "
                                    f"{moods[pid]}")
    return table.name, ids


def _check_tracker_options(options: dict[str, float], node: Any) -> None:
    from cogarch.tier4_skills.people.skill import PeopleDetectorSkill

    try:
        PeopleDetectorSkill(**options)
    except TypeError as exc:
        raise node.error(f"unknown people tracker option: {exc}") from None
    except ValueError as exc:
        raise node.error(str(exc)) from None


def _check_navigation_options(overrides: dict[str, Any], node: Any) -> None:
    from cogarch.tier4_skills.navigation.config import NavigationConfig

    if "social_mode" in overrides:
        raise node.error("social_mode is set per method; remove it from 'navigation'")
    try:
        NavigationConfig.from_dict(overrides, source=str(node.file))
    except ConfigError as exc:
        raise node.error(f"invalid navigation parameters: {exc}") from None


# ------------------------------------------------------------------------------ one run
@dataclass(frozen=True)
class RunTask:
    """One (experiment, method, seed) to simulate; picklable for worker processes."""

    experiment: str
    scenario: Path
    method: str
    seed: int
    start_jitter_xy: float = 0.05
    start_jitter_yaw: float = 0.05
    goal_tolerance: float = 0.3
    time_limit: float | None = None
    people_tracker: tuple[tuple[str, float], ...] = ()
    navigation: dict[str, Any] = field(default_factory=dict)
    #: ROS outputs of this run (a cogarch.ros.session.RosOptions: a bag to record...).
    ros: Any = None


@dataclass
class RunOutcome:
    """What one run produced: the ground truth, the metrics and how the navigation ended."""

    task: RunTask
    reached: bool
    reason: str
    sim_time: float
    wall_time: float
    robot: np.ndarray                       # (N, 4) t, x, y, yaw
    people: dict[str, np.ndarray]           # id -> (N, 3) t, x, y
    moods: dict[str, list[str]]
    metrics: dict[str, float] = field(default_factory=dict)


def run_once(task: RunTask) -> RunOutcome:
    """Simulate one robot visiting the scenario's goals in order with one social mode.

    The seed drives the world's noise (people sensor, laser, odometry, misses) and the start
    pose perturbation, so every seed is a different but reproducible run.
    """
    from cogarch.runtime import COMPONENTS
    from cogarch.sim.adapter import make_sim_runtime
    from cogarch.sim.scenario import load_scenario

    started = time.perf_counter()
    scenario = load_scenario(task.scenario)
    # A separate stream from the world's, so the jitter does not shift the world's noise.
    jitter = np.random.default_rng([int(task.seed), 0x5EED])
    x, y, yaw = scenario.robot_start
    start = (x + jitter.normal(0.0, task.start_jitter_xy) if task.start_jitter_xy else x,
             y + jitter.normal(0.0, task.start_jitter_xy) if task.start_jitter_xy else y,
             yaw + jitter.normal(0.0, task.start_jitter_yaw) if task.start_jitter_yaw else yaw)
    scenario = replace(scenario, robot_start=start)
    runtime, world = make_sim_runtime(scenario, seed=task.seed)
    navigation_class = COMPONENTS.resolve("navigation")
    navigation = navigation_class(
        occupancy_map=world.occupancy_map,
        config={"robot_radius": world.robot.radius, **task.navigation,
                "social_mode": task.method})
    runtime.add(navigation)
    runtime.add(COMPONENTS.resolve("people_detector")(**dict(task.people_tracker)))
    runtime.activate("people_detector")
    runtime.activate("navigation")
    ros_session = None
    if task.ros is not None:
        from cogarch.ros.session import attach

        ros_session = attach(runtime, task.ros)
    try:
        reached, reason = _visit_goals(runtime, navigation, scenario, task)
    finally:
        if ros_session is not None:
            ros_session.close()
    robot = world.robot_trajectory()
    people, moods = {}, {}
    recorded = world.people_trajectories()
    for person in world.people:
        people[person.id], moods[person.id] = recorded[person.id] if person.id in recorded \
            else world.person_trajectory(person.id)
    outcome = RunOutcome(task, reached, reason, float(world.time), 0.0, robot, people, moods)
    outcome.metrics = evaluate_outcome(outcome, world.robot.radius,
                                       {p.id: p.radius for p in world.people},
                                       [(g.pose[0], g.pose[1]) for g in scenario.goals])
    outcome.metrics.update(reaction_counts(world.reaction_events,
                                           scenario.reactions != "off" or any(
                                               p.reaction is not None for p in scenario.people)))
    outcome.wall_time = time.perf_counter() - started
    return outcome


def reaction_counts(events: Sequence[Any], reacting: bool) -> dict[str, float]:
    """How often the robot made people react: scared, blocking (threatening) and in all.

    Nothing when nobody in the scenario reacts, so experiments without reactions keep their
    columns.
    """
    if not reacting:
        return {}
    kinds = [e.reaction for e in events]
    return {"reactions_scared": float(kinds.count("scared")),
            "reactions_blocking": float(kinds.count("threatening")),
            "reactions_total": float(len(kinds))}


def _visit_goals(runtime: Any, navigation: Any, scenario: Any, task: RunTask) -> tuple[bool, str]:
    """Drive to each goal in turn; (reached all, why not -- or how, for an approach)."""
    from cogarch.tier4_skills.navigation.skill import NavigationStatus

    limit = task.time_limit if task.time_limit is not None else (scenario.duration or 300.0)
    deadline = runtime.clock.now() + limit
    notes: list[str] = []
    for goal in scenario.goals:
        # Waypoints are passed through, not turned to: every method pays the same, and the
        # paper's tau is the time to cover the route.
        navigation.set_goal(goal.pose[0], goal.pose[1])
        runtime.run(until=lambda: navigation.status is not NavigationStatus.ACTIVE
                    or runtime.clock.now() >= deadline)
        if navigation.status is NavigationStatus.FAILED:
            return False, f"{goal.name}: {navigation.failure_reason}"
        if navigation.status is not NavigationStatus.SUCCEEDED:
            return False, f"{goal.name}: time limit {limit:g} s"
        if getattr(navigation, "result_reason", ""):  # an approach, a zone crossed
            notes.append(f"{goal.name}: {navigation.result_reason}")
    return True, "; ".join(notes)


def run_safely(task: RunTask) -> RunOutcome:
    """``run_once``, turning a crash of the run into a failed outcome so the others go on.

    A crash is a bug in some component, not bad input; the report lists it with the failed
    runs and its metrics are missing (left out of the means), instead of one run's traceback
    discarding every other run's numbers.
    """
    started = time.perf_counter()
    try:
        return run_once(task)
    except ConfigError:
        raise
    except Exception as exc:  # noqa: BLE001 - reported as this run's failure
        return RunOutcome(task, False, f"crashed: {type(exc).__name__}: {exc}", 0.0,
                          time.perf_counter() - started, np.zeros((0, 4)), {}, {})


def evaluate_outcome(outcome: RunOutcome, robot_radius: float, person_radius: dict[str, float],
                     waypoints: Sequence[tuple[float, float]]) -> dict[str, float]:
    """The flat metrics of one run (see docs/metrics.md)."""
    trajectory = Trajectory.from_rows(outcome.robot)
    tracks = [PersonTrack(pid, rows[:, 0], rows[:, 1], rows[:, 2], outcome.moods[pid],
                          person_radius[pid]) for pid, rows in outcome.people.items()]
    return evaluate_run(trajectory, tracks, robot_radius, waypoints,
                        outcome.task.goal_tolerance, reached=outcome.reached).flat()


# --------------------------------------------------------------------------- many runs
def tasks_for(specs: Sequence[ExperimentSpec], seeds: int | None = None) -> list[RunTask]:
    """Every run of the given experiments (``seeds`` overrides each experiment's count)."""
    return [task_of(spec, method, seed) for spec in specs for method in spec.methods
            for seed in range(spec.seeds if seeds is None else seeds)]


def run_tasks(tasks: Sequence[RunTask], jobs: int = 1,
              progress: Callable[[int, int, RunOutcome], None] | None = None,
              backend: str = "process", ray_address: str | None = None) -> list[RunOutcome]:
    """Run every task, ``jobs`` at a time; results come back in task order.

    The runs go through :func:`cogarch.transport.sweeps.run`: ``jobs=1`` runs them here in
    order, else on a local process pool (``backend="process"``) or a Ray cluster
    (``backend="ray"``, at ``ray_address``). Each run is independent and seeded, so the
    outcome depends on neither ``jobs`` nor the backend. A run that crashes is a failed
    outcome (see ``run_safely``), not the end of the sweep.

    Raises:
        ConfigError: a run's scenario or settings are invalid.
        SweepError: an unknown backend, Ray missing for ``backend="ray"``, or a worker that
            died.
    """
    from cogarch.transport.sweeps import SweepError, run

    if not tasks:
        return []
    if jobs > 1 and backend == "process":
        # Forked workers inherit the modules imported here: import what a run needs once,
        # not once per worker.
        import cogarch.sim.adapter  # noqa: F401
        import cogarch.tier4_skills.navigation.skill  # noqa: F401
        import cogarch.tier4_skills.people.skill  # noqa: F401
    try:
        return run(run_safely, [{"task": task} for task in tasks], jobs=max(1, jobs),
                   backend=backend, ray_address=ray_address, progress=progress)
    except SweepError as exc:
        if isinstance(exc.__cause__, ConfigError):
            raise exc.__cause__ from None  # bad input: its own file, line and key
        raise


def print_progress(done: int, total: int, outcome: RunOutcome) -> None:
    """One line per finished run on stderr."""
    task, m = outcome.task, outcome.metrics
    status = (f"ok ({outcome.reason})" if outcome.reason else "ok") if outcome.reached \
        else f"FAILED ({outcome.reason})"
    measured = f"Psi {m['psi']:5.2f} %  d_t {m['d_t']:5.2f} m  " if m else ""
    print(f"[{done:>{len(str(total))}}/{total}] {task.experiment} {task.method:<8} seed "
          f"{task.seed:<2} {outcome.sim_time:6.1f} s sim in {outcome.wall_time:5.1f} s wall "
          f"({outcome.sim_time / max(outcome.wall_time, 1e-9):5.0f}x)  {measured}{status}",
          file=sys.stderr, flush=True)


def _downsample(rows: np.ndarray, period: float) -> list[list[float]]:
    """(t, x, y, ...) rows every ``period`` seconds, always keeping the last one."""
    if len(rows) == 0:
        return []
    keep = np.unique(np.concatenate([
        np.searchsorted(rows[:, 0], np.arange(rows[0, 0], rows[-1, 0], period)), [len(rows) - 1]]))
    return [[round(float(v), 4) for v in row[1:3]] for row in rows[keep]]


def collect_results(specs: Sequence[ExperimentSpec], outcomes: Sequence[RunOutcome],
                    config: dict[str, Any]) -> dict[str, Any]:
    """The results.json document: per experiment, method and metric the mean, std and values."""
    from cogarch.evaluation.report import summarise
    from cogarch.sim.scenario import load_scenario

    experiments: dict[str, Any] = {}
    for spec in specs:
        scenario = load_scenario(spec.scenario)
        runs = [o for o in outcomes if o.task.experiment == spec.name]
        if not runs:
            continue
        ran = [o for o in runs if o.people] or runs
        first = min(ran, key=lambda o: o.task.seed)
        people = []
        for p in scenario.people:
            rows = first.people.get(p.id, np.zeros((0, 3)))
            people.append({"id": p.id, "mood": p.mood, "radius": p.radius,
                           "x": p.pose[0], "y": p.pose[1], "behaviour": p.behaviour,
                           "path": _downsample(rows, PATH_SAMPLE_PERIOD)
                           if p.behaviour == "walk" else None})
        methods: dict[str, Any] = {}
        for method in spec.methods:
            mine = sorted((o for o in runs if o.task.method == method), key=lambda o: o.task.seed)
            if not mine:
                continue
            keys = sorted({k for o in mine for k in o.metrics})
            methods[method] = {
                "metrics": {k: summarise([o.metrics.get(k, math.nan) for o in mine]) for k in keys},
                "runs": [{"seed": o.task.seed, "reached": o.reached, "reason": o.reason,
                          "sim_time": round(o.sim_time, 3), "wall_time": round(o.wall_time, 3)}
                         for o in mine],
                "paths": {str(o.task.seed): _downsample(o.robot, PATH_SAMPLE_PERIOD)
                          for o in mine},
            }
        experiments[spec.name] = {
            "title": spec.title, "scenario": str(spec.scenario), "paper": spec.paper,
            "paper_reference": paper_reference(spec), "baseline": spec.baseline,
            "reactions": scenario.reactions,
            "description": spec.description, "notes": spec.notes, "people": people,
            "waypoints": [[g.pose[0], g.pose[1]] for g in scenario.goals],
            "waypoint_names": [g.name for g in scenario.goals],
            "start": list(scenario.robot_start[:2]), "methods": methods}
    return {"config": config, "experiments": experiments}


def paper_reference(spec: ExperimentSpec) -> dict[str, Any] | None:
    """The paper's figures for ``spec`` keyed by this scenario's metric names, or None."""
    from cogarch.evaluation.paper_tables import PAPER_TABLES

    if spec.paper_table is None:
        return None
    table = PAPER_TABLES[spec.paper_table]
    rename = {f"d_min[{n}]": f"d_min[{pid}]" for n, pid in enumerate(spec.paper_people, start=1)}
    return {"table": table.name, "caption": table.caption,
            "people": {pid: n for n, pid in enumerate(spec.paper_people, start=1)},
            "figures": {method: {rename.get(k, k): {"mean": mean, "std": std}
                                 for k, (mean, std) in figures.items()}
                        for method, figures in table.figures.items()}}


def default_jobs() -> int:
    """Worker processes to use: the cores this process may run on."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


def experiment_of_scenario(scenario: str | Path,
                           experiments: str | Path | None = None) -> ExperimentSpec | None:
    """The experiment that runs ``scenario``, so that one run of it matches the experiment's.

    Args:
        scenario: a simulator scenario YAML.
        experiments: the experiments index to look in; by default the ``experiments.yaml``
            next to the scenario, if there is one.

    Returns:
        the first experiment whose scenario is this file, or None when no index is next to
        it (or the one next to it does not list it).

    Raises:
        ConfigError: the index is invalid, or ``experiments`` was given and does not list
            the scenario.
    """
    scenario = Path(scenario).resolve()
    path = Path(experiments) if experiments is not None else scenario.parent / "experiments.yaml"
    if experiments is None and not path.is_file():
        return None
    specs = load_experiments(path)
    for spec in specs.values():
        if spec.scenario.resolve() == scenario:
            return spec
    if experiments is None:
        return None
    listed = ", ".join(f"{s.name} ({s.scenario.name})" for s in specs.values())
    raise ConfigError(f"scenario {scenario.name} is not one of its experiments: {listed}",
                      file=str(path), key="experiments")


def task_of(spec: ExperimentSpec, method: str, seed: int, experiment: str | None = None,
            time_limit: float | None = None) -> RunTask:
    """The run of ``spec`` with one method and seed (exactly as ``tasks_for`` makes it)."""
    return RunTask(experiment or spec.name, spec.scenario, method, seed, spec.start_jitter_xy,
                   spec.start_jitter_yaw, spec.goal_tolerance,
                   time_limit if time_limit is not None else spec.time_limit,
                   spec.people_tracker, spec.navigation)
