"""``cogarch experiment`` (the paper's comparison) and ``cogarch sim`` (one scenario, one method)."""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

#: ``--exp`` shorthands for the paper's experiments.
EXPERIMENT_ALIASES = {"1": "exp1", "2": "exp2", "3": "exp3"}


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``experiment``."""
    parser = subparsers.add_parser(
        "experiment", help="run the paper's social-navigation experiments (tables and plots)")
    sub = parser.add_subparsers(dest="experiment_command", metavar="WHICH", required=True)
    paper = sub.add_parser("paper", help="experiments 1 and 2 of Ginés et al. 2019 and the "
                                         "walking-people and group variants")
    paper.add_argument("--exp", default="all",
                       help="1, 2, 3, an experiment name (walking, group), 'paper' (1 and 2) or "
                            "'all' (default); comma-separated for several")
    paper.add_argument("--seeds", type=int, default=None,
                       help="seeds per method (default: the experiments file's, 10)")
    paper.add_argument("--jobs", type=int, default=None,
                       help="runs at the same time (default: the usable cores)")
    paper.add_argument("--backend", choices=("process", "ray"), default="process",
                       help="where the runs go: a local process pool (default) or a Ray "
                            "cluster (needs pip install 'ray[default]')")
    paper.add_argument("--ray-address", default=None,
                       help="the Ray cluster to join ('auto', 'ray://host:10001'); a local "
                            "one by default (or $RAY_ADDRESS)")
    paper.add_argument("--methods", default=None,
                       help="comma-separated subset of default, lu_smart, mood")
    paper.add_argument("--out", default="out/experiments", help="output directory")
    paper.add_argument("--experiments", default=None,
                       help="an experiments YAML (default: examples/paper_experiments)")
    paper.add_argument("--record", default=None, metavar="DIR",
                       help="record every run as a ROS 2 bag, DIR/<experiment>_<method>_seed<N>"
                            ".mcap (needs pip install 'cogarch[ros]')")
    paper.set_defaults(handler=_run_paper)
    report = sub.add_parser("report", help="rewrite table.md and the path plots from a results.json")
    report.add_argument("results", help="a results.json written by 'cogarch experiment paper'")
    report.add_argument("--out", default=None, help="output directory (default: the file's)")
    report.add_argument("--experiments", default=None,
                        help="take titles, descriptions and notes from this experiments YAML "
                             "(the numbers always come from results.json)")
    report.set_defaults(handler=_run_report)


def register_sim(subparsers: argparse._SubParsersAction) -> None:
    """Add ``sim``."""
    parser = subparsers.add_parser("sim", help="run one scenario with one navigation method")
    parser.add_argument("scenario", help="a simulator scenario YAML with 'goals' (serving: "
                                         "also a challenge directory)")
    parser.add_argument("--method", default="mood", help="default, lu_smart or mood (default)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", default="out/sim", help="output directory")
    parser.add_argument("--time-limit", type=float, default=None,
                        help="simulated seconds allowed (default: the scenario's duration)")
    parser.add_argument("--gif", action="store_true", help="also write an animation (GIF)")
    parser.add_argument("--experiments", default=None, metavar="YAML",
                        help="run with the settings of the experiment of this index that runs "
                             "the scenario (people tracker, navigation, start jitter, goal "
                             "tolerance); by default the experiments.yaml next to the scenario "
                             "if it lists it; 'none' for the framework's defaults")
    from cogarch.ros.options import add_ros_arguments

    add_ros_arguments(parser)
    serve = parser.add_argument_group(
        "serve the simulator as a ROS robot instead of driving it (docs/ros2.md)")
    serve.add_argument("--ros2", action="store_true",
                       help="serve the scenario's robot on DDS with ROS 2 topics (scan, odom, "
                            "tf, map, clock; obeys cmd_vel) until --time-limit or Ctrl-C")
    serve.add_argument("--ros1", action="store_true",
                       help="the same through rospy to a ROS 1 master ($ROS_MASTER_URI)")
    serve.add_argument("--namespace", default="", metavar="NS", help="the robot's ROS namespace")
    serve.add_argument("--domain-id", type=int, default=None, metavar="N",
                       help="the ROS 2 domain id (default: $ROS_DOMAIN_ID, else 0)")
    serve.add_argument("--rate", type=float, default=1.0, metavar="X",
                       help="simulated seconds per wall second (default 1: real time)")
    serve.add_argument("--loopback", action="store_true",
                       help="keep DDS on 127.0.0.1 (the mission runs on this machine)")
    serve.add_argument("--fault", action="append", default=[], metavar="NAME",
                       help="serving a challenge directory (examples/elevator_challenge): "
                            "inject a fault variant, as cogarch run does")
    serve.add_argument("--world", choices=("helpful", "less_helpful"), default="helpful",
                       help="serving a challenge directory: its helpful (default) or less "
                            "helpful world, as cogarch run does")
    serve.add_argument("--no-camera", dest="camera", action="store_false",
                       help="--ros2: serve no camera topics (by default an RGB-D head camera "
                            "is rendered: image, depth, camera_info)")
    serve.add_argument("--camera-rate", type=float, default=5.0, metavar="HZ",
                       help="--ros2: camera frames per simulated second (default 5)")
    serve.add_argument("--camera-setting", action="append", default=[], metavar="KEY=VALUE",
                       help="--ros2: change the camera (width, height, hfov and pitch in "
                            "degrees, mount_x, mount_height, range_min, range_max, ...; "
                            "cogarch.sim.camera.CameraSpec)")
    parser.set_defaults(handler=_run_sim)


# ------------------------------------------------------------------------------ handlers
def _select(specs: dict[str, Any], which: str) -> list[Any]:
    from cogarch.errors import ConfigError, closest

    names: list[str] = []
    for part in (p.strip() for p in which.split(",") if p.strip()):
        if part == "all":
            names += list(specs)
        elif part == "paper":
            names += [n for n, s in specs.items() if s.paper]
        else:
            name = EXPERIMENT_ALIASES.get(part, part)
            if name not in specs:
                known = [*EXPERIMENT_ALIASES, "paper", "all", *specs]
                raise ConfigError(f"unknown experiment {part!r}{closest(part, known)}; expected "
                                  f"one of {', '.join(known)}", key="--exp")
            names.append(name)
    if not names:
        raise ConfigError("no experiment selected", key="--exp")
    return [specs[n] for n in dict.fromkeys(names)]


def _methods(text: str | None) -> tuple[str, ...] | None:
    from cogarch.errors import ConfigError, closest
    from cogarch.evaluation.experiments import METHODS

    if text is None:
        return None
    methods = tuple(m.strip() for m in text.split(",") if m.strip())
    for m in methods:
        if m not in METHODS:
            raise ConfigError(f"unknown method {m!r}{closest(m, METHODS)}; expected one of "
                              f"{', '.join(METHODS)}", key="--methods")
    if not methods:
        raise ConfigError("no method given", key="--methods")
    return methods


def _run_paper(args: argparse.Namespace) -> int:
    from dataclasses import replace

    from cogarch.errors import ConfigError
    from cogarch.evaluation import experiments as ex

    if args.seeds is not None and args.seeds < 1:
        raise ConfigError(f"expected at least 1 seed, got {args.seeds}", key="--seeds")
    if args.jobs is not None and args.jobs < 1:
        raise ConfigError(f"expected at least 1 job, got {args.jobs}", key="--jobs")
    specs = ex.load_experiments(args.experiments or ex.PAPER_EXPERIMENTS)
    chosen = _select(specs, args.exp)
    methods = _methods(args.methods)
    if methods is not None:
        chosen = [replace(s, methods=methods) for s in chosen]
    if args.seeds is not None:
        chosen = [replace(s, seeds=args.seeds) for s in chosen]
    if args.ray_address is not None and args.backend != "ray":
        raise ConfigError("--ray-address needs --backend ray", key="--ray-address")
    if args.backend == "ray":
        _require_ray()
    from cogarch.user_files import check_output_folder

    check_output_folder(args.out)  # before the runs, not after them
    jobs = args.jobs or ex.default_jobs()
    tasks = ex.tasks_for(chosen)
    if args.record is not None:
        from cogarch.ros.session import RosOptions

        tasks = [replace(t, ros=RosOptions(record=Path(args.record) / f"{t.experiment}_"
                                           f"{t.method}_seed{t.seed}.mcap")) for t in tasks]
    where = (f"on Ray, {jobs} at a time" if args.backend == "ray"
             else f"on {jobs} process{'es' if jobs > 1 else ''}")
    print(f"cogarch experiment: {len(tasks)} runs ({', '.join(s.name for s in chosen)}; "
          f"{len(chosen[0].methods)} methods x {chosen[0].seeds} seeds) {where}",
          file=sys.stderr, flush=True)
    started = time.perf_counter()
    outcomes = ex.run_tasks(tasks, jobs=jobs, progress=ex.print_progress,
                            backend=args.backend, ray_address=args.ray_address)
    elapsed = time.perf_counter() - started
    sim_total = sum(o.sim_time for o in outcomes)
    config = {"seeds": chosen[0].seeds, "methods": list(chosen[0].methods), "jobs": jobs,
              "backend": args.backend,
              "wall_time_s": round(elapsed, 1), "simulated_s": round(sim_total, 1)}
    results = ex.collect_results(chosen, outcomes, config)
    out = Path(args.out)
    written = write_outputs(results, out)
    print(f"{len(tasks)} runs: {sim_total:.0f} s simulated in {elapsed:.1f} s wall", file=sys.stderr)
    for path in written:
        print(f"wrote {path}")
    return 0


def _require_ray() -> None:
    """Fail before any run when the Ray backend is asked for and Ray is not installed."""
    import importlib.util

    from cogarch.transport.sweeps import SweepError

    if importlib.util.find_spec("ray") is None:
        raise SweepError("--backend ray needs Ray, which is not installed: "
                         "pip install 'ray[default]' (or pip install 'cogarch[ray]'); "
                         "--backend process runs on this machine")


def _run_report(args: argparse.Namespace) -> int:
    from cogarch.errors import ConfigError

    path = Path(args.results)
    from cogarch.user_files import read_text

    try:
        results = json.loads(read_text(path, "results file"))
    except json.JSONDecodeError as exc:
        raise ConfigError(f"invalid JSON: {exc.msg}", file=str(path), line=exc.lineno) from None
    if not isinstance(results, dict) or not isinstance(results.get("experiments"), dict):
        raise ConfigError("expected a results.json with an 'experiments' mapping", file=str(path))
    if args.experiments:
        from cogarch.evaluation.experiments import load_experiments, paper_reference

        specs = load_experiments(args.experiments)
        for name, experiment in results["experiments"].items():
            if name in specs:
                spec = specs[name]
                experiment.update(title=spec.title, description=spec.description,
                                  notes=spec.notes, paper_reference=paper_reference(spec))
    _scenario_paths(results, lambda scenario: str((path.parent / scenario).resolve()))
    for path_written in write_outputs(results, Path(args.out) if args.out else path.parent):
        print(f"wrote {path_written}")
    return 0


def write_outputs(results: dict[str, Any], out: Path) -> list[Path]:
    """results.json, table.md, one path plot per experiment and the margins figure.

    results.json also gets the judged claims (``findings``) and, per experiment with a paper
    table, the paper-vs-measured rows (``paper_comparison``), as table.md shows them.
    """
    from cogarch.evaluation.findings import all_findings
    from cogarch.evaluation.report import markdown_report, paper_comparison
    from cogarch.user_files import check_output_folder

    check_output_folder(out)
    out.mkdir(parents=True, exist_ok=True)
    written = [out / "results.json", out / "table.md"]
    for experiment in results["experiments"].values():
        if experiment.get("paper_reference"):
            experiment["paper_comparison"] = paper_comparison(experiment)
    results["findings"] = [f.as_dict() for f in all_findings(results)]
    # Scenario paths are stored relative to the results file, so a results directory that is
    # committed or copied still finds its scenarios.
    stored = json.loads(json.dumps(results, default=_json_default))
    _scenario_paths(stored, lambda scenario: os.path.relpath(Path(scenario).resolve(),
                                                             out.resolve()))
    # Compact: the per-seed paths make an indented file several times larger.
    written[0].write_text(json.dumps(stored, separators=(",", ":"), allow_nan=False))
    written[1].write_text(markdown_report(results))
    for name, experiment in results["experiments"].items():
        written.append(plot_experiment(experiment, out / f"paths_{name}.png"))
    margins = plot_margins(results, out / "margins.png")
    if margins is not None:
        written.append(margins)
    return written


def plot_margins(results: dict[str, Any], path: Path) -> Path | None:
    """d_min - R per person and method, with the paper's value marked (None: nothing to draw)."""
    from cogarch.evaluation import plots
    from cogarch.evaluation.metrics import PERSONAL_ZONE_RADIUS

    panels = []
    for experiment in results["experiments"].values():
        ref = experiment.get("paper_reference") or {}
        if not experiment.get("paper"):
            continue
        people = []
        for p in experiment["people"]:
            radius = PERSONAL_ZONE_RADIUS[p["mood"]]
            measured, paper = {}, {}
            for method, result in experiment["methods"].items():
                stat = result["metrics"].get(f"d_min[{p['id']}]")
                if stat and stat.get("mean") is not None:
                    measured[method] = (stat["mean"] - radius, stat["std"] or 0.0)
                figure = ref.get("figures", {}).get(method, {}).get(f"d_min[{p['id']}]")
                if figure is not None:
                    paper[method] = figure["mean"] - radius
            people.append(plots.MarginBar(f"{p['id']}\n{p['mood']}, R {radius} m", measured,
                                          paper))
        panels.append((experiment.get("title", ""), people))
    if not panels:
        return None
    return plots.plot_margins(path, panels)


def _scenario_paths(results: dict[str, Any], change: Callable[[str], str]) -> None:
    """Rewrite every experiment's scenario path in place."""
    for experiment in results["experiments"].values():
        if isinstance(experiment, dict) and "scenario" in experiment:
            experiment["scenario"] = change(experiment["scenario"])


def _json_default(value: Any) -> Any:
    raise TypeError(f"not JSON serialisable: {value!r}")


def plot_experiment(experiment: dict[str, Any], path: Path) -> Path:
    """The paper-style path figure of one experiment from its results.json entry."""
    import numpy as np

    from cogarch.evaluation import plots
    from cogarch.sim.scenario import load_scenario
    from cogarch.sim.world import World

    scenario = load_scenario(experiment["scenario"])
    world = World.from_scenario(scenario, record_history=False)
    people = [plots.PersonMark(p["id"], p["x"], p["y"], p["mood"],
                               np.asarray(p["path"]) if p.get("path") else None)
              for p in experiment["people"]]
    paths = {}
    for method, result in experiment["methods"].items():
        drawn = [seed for seed in sorted(result["paths"], key=int) if result["paths"][seed]]
        if drawn:  # a method whose every run crashed has no path to draw
            paths[method] = np.asarray(result["paths"][drawn[0]])
    seeds = len(next(iter(experiment["methods"].values()))["runs"])
    return plots.plot_paths(path, plots.MapImage.of(world.floor_plan), people,
                            [tuple(w) for w in experiment["waypoints"]], paths,
                            f"{experiment['title']}\n(seed 0 of {seeds}; zones: personal "
                            "radius by mood)", start=tuple(experiment["start"]))


def _run_sim(args: argparse.Namespace) -> int:
    if args.ros2 or args.ros1:
        return _serve_sim(args)
    import numpy as np

    from cogarch.errors import ConfigError

    if args.fault or args.world != "helpful":
        raise ConfigError("--fault and --world are for serving a challenge (--ros2 / --ros1); "
                          "cogarch run DIR runs one in this process",
                          key="--fault" if args.fault else "--world")
    from cogarch.evaluation import experiments as ex
    from cogarch.evaluation import plots
    from cogarch.sim.scenario import load_scenario
    from cogarch.sim.world import World

    method = _methods(args.method)
    assert method is not None
    if len(method) != 1:
        raise ConfigError("give one method", key="--method")
    if args.time_limit is not None and not args.time_limit > 0:
        raise ConfigError(f"expected a positive time limit, got {args.time_limit}",
                          key="--time-limit")
    scenario_path = Path(args.scenario)
    scenario = load_scenario(scenario_path)
    if not scenario.goals:
        raise ConfigError("the scenario has no 'goals' to drive to", file=str(scenario_path),
                          key="goals")
    if args.experiments is not None and args.experiments.lower() == "none":
        spec = None
    else:
        spec = ex.experiment_of_scenario(scenario_path, args.experiments)
    if spec is None:
        task = ex.RunTask("sim", scenario_path, method[0], args.seed, time_limit=args.time_limit)
        print("cogarch sim: the framework's default settings", file=sys.stderr)
    else:
        task = ex.task_of(spec, method[0], args.seed, experiment="sim",
                          time_limit=args.time_limit)
        index = args.experiments or spec.scenario.parent / "experiments.yaml"
        print(f"cogarch sim: the settings of experiment '{spec.name}' in {index}",
              file=sys.stderr)
    from dataclasses import replace

    from cogarch.ros.options import ros_options
    from cogarch.user_files import check_output_folder

    task = replace(task, ros=ros_options(args))
    out = check_output_folder(args.out)  # before the run, not after it
    outcome = ex.run_once(task)
    ex.print_progress(1, 1, outcome)
    out.mkdir(parents=True, exist_ok=True)
    metrics = {k: (None if isinstance(v, float) and not math.isfinite(v) else v)
               for k, v in outcome.metrics.items()}
    summary = {"scenario": str(scenario_path), "method": method[0], "seed": args.seed,
               "experiment": spec.name if spec is not None else None,
               "reached": outcome.reached, "reason": outcome.reason,
               "sim_time": outcome.sim_time, "wall_time": outcome.wall_time, "metrics": metrics}
    files = [out / "metrics.json"]
    files[0].write_text(json.dumps(summary, indent=1))
    world = World.from_scenario(scenario, record_history=False)
    world_map = plots.MapImage.of(world.floor_plan)
    marks = [_nearest_mark(p, outcome) for p in scenario.people]
    waypoints = [(g.pose[0], g.pose[1]) for g in scenario.goals]
    files.append(plots.plot_paths(out / "path.png", world_map, marks, waypoints,
                                  {method[0]: outcome.robot[:, 1:3]},
                                  f"{scenario.name}: {method[0]}, seed {args.seed} (zones "
                                  "where each person was when the robot came nearest)",
                                  start=tuple(outcome.robot[0, 1:3]),
                                  waypoint_names=[g.name for g in scenario.goals]))
    if args.gif:
        t = outcome.robot[:, 0]
        people_xy = [np.column_stack([np.interp(t, rows[:, 0], rows[:, 1]),
                                      np.interp(t, rows[:, 0], rows[:, 2])])
                     for rows in outcome.people.values()]
        files.append(plots.animate_run(out / "run.gif", world_map, outcome.robot[:, 1:3], t,
                                       marks, people_xy, waypoints, world.robot.radius))
    for line in _metric_lines(metrics):
        print(line)
    for path in files:
        print(f"wrote {path}")
    return 0 if outcome.reached else 1


def _serve_sim(args: argparse.Namespace) -> int:
    from cogarch.errors import ConfigError

    if args.ros2 and args.ros1:
        raise ConfigError("give one of --ros2 and --ros1", key="--ros2")
    unused = [flag for flag, used in (("--record", args.record is not None),
                                      ("--live", getattr(args, "live", False)),
                                      ("--gif", args.gif), ("--experiments", args.experiments))
              if used]
    if unused:  # the served robot is driven from outside: nothing of a sim run applies
        raise ConfigError(f"{', '.join(unused)} not used when serving the simulator "
                          "(--ros2 / --ros1): record on the mission's side", key=unused[0])
    if args.time_limit is not None and not args.time_limit > 0:
        raise ConfigError(f"expected a positive time limit, got {args.time_limit}",
                          key="--time-limit")
    common = dict(seed=args.seed, namespace=args.namespace, rate=args.rate,
                  duration=args.time_limit, faults=tuple(args.fault), world_kind=args.world)
    if args.ros1:
        from cogarch.ros.ros1_robot import main_serve_ros1

        if args.camera_setting:
            raise ConfigError("the simulated camera is served over ROS 2 (--ros2) only",
                              key="--camera-setting")

        return main_serve_ros1(args.scenario, out=args.out if args.out != "out/sim" else None,
                               **common)
    from cogarch.ros.sim_server import main_serve
    from cogarch.sim.camera import camera_from_arguments

    camera = camera_from_arguments(args.camera, args.camera_setting)
    return main_serve(args.scenario, domain_id=args.domain_id, loopback=args.loopback,
                      out=args.out if args.out != "out/sim" else None, camera=camera,
                      camera_rate_hz=args.camera_rate, **common)


def _nearest_mark(person: Any, outcome: Any) -> Any:
    """A person drawn where they were when the robot came nearest (the metrics' d_min moment),
    with their trail when they walked."""
    import numpy as np

    from cogarch.evaluation import plots

    rows = outcome.people.get(person.id)
    if rows is None or len(rows) == 0 or len(outcome.robot) == 0:
        return plots.PersonMark(person.id, person.pose[0], person.pose[1], person.mood)
    t = outcome.robot[:, 0]
    px, py = np.interp(t, rows[:, 0], rows[:, 1]), np.interp(t, rows[:, 0], rows[:, 2])
    k = int(np.argmin(np.hypot(outcome.robot[:, 1] - px, outcome.robot[:, 2] - py)))
    j = min(int(np.searchsorted(rows[:, 0], t[k])), len(rows) - 1)
    moods = outcome.moods.get(person.id) or [person.mood]
    return plots.PersonMark(person.id, float(px[k]), float(py[k]), moods[min(j, len(moods) - 1)],
                            rows[:, 1:3] if person.behaviour == "walk" else None)


def _metric_lines(metrics: dict[str, Any]) -> list[str]:
    return [f"  {k:<28} {'inf' if v is None else f'{v:.3f}'}" for k, v in metrics.items()]
