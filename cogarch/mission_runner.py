"""Run any mission on any simulator scenario: the four tiers wired on one simulated clock.

``run_mission_on_scenario("mission.yaml", "world.yaml", seed=0)`` loads the mission and the
scenario, builds a knowledge base from the mission's domain fragments whose instances and
facts come from the scenario (the robot, one ``waypoint`` per scenario waypoint, where the
robot starts and which waypoints are linked), and runs the mission with the executive,
the actions, the navigation skill on the world's occupancy map, the people detector and the
dialogue skill. Components the mission names that are not built in (a plug-in skill such as
``wave``) are created from the component registry as usual.
"""

from __future__ import annotations

import json
import math
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TextIO

from cogarch.errors import ConfigError

#: Default robot instance name (the missions shipped with cogarch call the robot tiago).
DEFAULT_ROBOT = "tiago"

#: The robot's start is "at" a waypoint when it is this close (m).
START_TOLERANCE = 0.5

#: The mission outcome that counts as a success (exit code 0 of ``cogarch mission``).
SUCCESS_OUTCOME = "succeeded"


@dataclass
class MissionRun:
    """What :func:`run_mission_on_scenario` gives back.

    Attributes:
        outcome: the mission's outcome (None when it did not finish in time).
        success: the outcome is ``succeeded``.
        reason: why it did not succeed ("" on success).
        sim_time: simulated seconds run.
        runtime, world, machine, knowledge_base: the parts, for inspection.
        files: what was written to ``out`` (name -> path).
    """

    outcome: str | None
    success: bool
    reason: str
    sim_time: float
    runtime: Any = None
    world: Any = None
    machine: Any = None
    knowledge_base: Any = None
    files: dict[str, str] = field(default_factory=dict)


def scenario_knowledge(kb: Any, scenario: Any, robot: str = DEFAULT_ROBOT,
                       link_waypoints: bool = True) -> None:
    """Put the scenario's robot, waypoints and people into the knowledge base.

    :func:`scenario_instances`, then :func:`scenario_facts`; a PDDL problem loaded in
    between (:func:`load_problem_over_scenario`) may use the scenario's names.

    Raises:
        ConfigError: the domain has no ``robot`` or ``waypoint`` type, a scenario name is
            also a name of the domain, or the robot does not start on a waypoint when the
            domain has ``robot_at``.
    """
    scenario_instances(kb, scenario, robot)
    scenario_facts(kb, scenario, robot, link_waypoints)


def scenario_instances(kb: Any, scenario: Any, robot: str = DEFAULT_ROBOT) -> None:
    """The robot (type ``robot``), every scenario waypoint (type ``waypoint``) and, when the
    domain declares a ``person`` type, every scenario person by id (type ``person``: the
    PDDL symbol ``alice`` is the scenario's ``alice``, bound to her track while running)."""
    domain = kb.domain
    types = set(getattr(domain, "types", {}) or {})
    for needed in ("robot", "waypoint"):
        if types and needed not in types:
            raise ConfigError(f"the mission's domain has no type '{needed}', needed to put the "
                              f"scenario's {needed}s into the knowledge base (types: "
                              f"{', '.join(sorted(types))})", key="domain")
    # The planner (unified-planning) wants one namespace for types, predicates, actions and
    # objects: a waypoint called "door" would only fail at planning time, unexplained.
    taken = {"type": types, "predicate": set(getattr(domain, "predicates", {}) or {}),
             "action": set(getattr(domain, "actions", {}) or {})}
    people = [p.id for p in scenario.people] if "person" in types else []
    named = [(robot, "robot"), *((w, "waypoint") for w in scenario.waypoints),
             *((p, "person") for p in people)]
    for name, kind in named:
        for what, names in taken.items():
            if name.lower() in names:
                raise ConfigError(f"the {kind} name '{name}' is also a {what} of the mission's "
                                  f"domain; rename the {kind}",
                                  file=str(scenario.source) if scenario.source else None,
                                  key={"waypoint": f"waypoints.{name}", "robot": "robot",
                                       "person": "people"}[kind])
        if kb.instance_type(name) is None:
            kb.add_instance(name, kind)


def scenario_facts(kb: Any, scenario: Any, robot: str = DEFAULT_ROBOT,
                   link_waypoints: bool = True) -> None:
    """``(robot_at <robot> <wp>)`` for the waypoint the robot starts on and, with
    ``link_waypoints``, ``(connected a b)`` for every ordered pair of waypoints (the metric
    path between them is the navigation skill's business), each only when the knowledge
    base has no such facts yet (a problem's own facts win)."""
    predicates = set(getattr(kb.domain, "predicates", {}) or {})
    if "robot_at" in predicates and not kb.facts("robot_at"):
        kb.add_fact("robot_at", robot, start_waypoint(scenario))
    if link_waypoints and "connected" in predicates and not kb.facts("connected"):
        names = list(scenario.waypoints)
        for a in names:
            for b in names:
                if a != b:
                    kb.add_fact("connected", a, b)


def load_problem_over_scenario(kb: Any, problem: str | Path, scenario: Any) -> list[str]:
    """Add a PDDL problem's objects and facts to a knowledge base that already holds the
    scenario's instances: the problem may use the scenario's waypoints without declaring
    them again (declaring them again is fine), and every waypoint it declares must have a
    pose in the scenario.

    Returns:
        the problem's ``(:goal ...)`` conditions ([] when it has none).

    Raises:
        ConfigError: a bad problem, or a waypoint of it the scenario has no pose for.
    """
    before = list(kb.goals)
    kb.load_problem(problem, replace=False)
    goals = list(kb.goals)
    known = set(scenario.waypoints)
    for name in kb.objects_of("waypoint"):
        if name not in known:
            raise ConfigError(f"waypoint '{name}' has no pose in the scenario "
                              f"{scenario.name} (its waypoints: {', '.join(sorted(known))})",
                              file=str(problem), line=_line_of(problem, name), key=name)
    return goals if goals != before else []


def _line_of(path: str | Path, word: str) -> int | None:
    """The first line of a text file that mentions ``word`` (for errors about it)."""
    import re

    try:
        lines = Path(path).read_text().splitlines()
    except OSError:
        return None
    pattern = re.compile(rf"(?<![\w-]){re.escape(word)}(?![\w-])", re.I)
    return next((i for i, line in enumerate(lines, start=1) if pattern.search(line)), None)


def start_waypoint(scenario: Any) -> str:
    """The waypoint the robot starts on (the nearest within ``START_TOLERANCE``).

    Raises:
        ConfigError: no waypoint there.
    """
    x, y, _ = scenario.robot_start
    best, best_d = None, math.inf
    for name, (wx, wy, _) in scenario.waypoints.items():
        d = math.hypot(wx - x, wy - y)
        if d < best_d:
            best, best_d = name, d
    if best is None or best_d > START_TOLERANCE:
        near = f" (nearest: '{best}', {best_d:.2f} m away)" if best is not None else ""
        raise ConfigError(f"the robot starts at ({x:g}, {y:g}), on no waypoint{near}: add a "
                          f"waypoint there or start the robot at a waypoint's name",
                          file=str(scenario.source) if scenario.source else None,
                          key="robot.start")
    return best


def navigation_config(mission: Any, world: Any, navigation: str | Path | None = None,
                      radius: float | None = None) -> Any:
    """The navigation parameters of a run: ``navigation`` (a Nav2-style YAML file, as the
    elevator challenge's navigation.yaml) over the defaults, else the mission's
    ``navigation:``, else the defaults; ``robot_radius`` is the simulated robot's (``radius``
    when there is no world: a ROS robot) unless the parameters set it.

    Raises:
        ConfigError: a bad parameter file (file, line, key).
    """
    from cogarch.tier4_skills.navigation.config import default_config, load_config

    if navigation is not None:
        config = load_config(navigation)
    elif getattr(mission, "navigation", None) is not None:
        config = mission.navigation
    else:
        config = default_config()
    if "robot_radius" not in config.lines:
        config.data["robot_radius"] = world.robot.radius if world is not None else radius
    return config


def _goal_states(mission: Any) -> list[Any]:
    from cogarch.tier1_fsm.states import GoalState

    return [s for s in mission.states() if isinstance(s, GoalState)]


def _goal_line(problem: str | Path) -> int | None:
    try:
        lines = Path(problem).read_text().splitlines()
    except OSError:
        return None
    return next((i for i, line in enumerate(lines, start=1) if "(:goal" in line.lower()), None)


def build_tiers(mission: Any, scenario_path: str | Path, seed: int | None = None,
                robot: str = DEFAULT_ROBOT, problem: str | Path | None = None,
                max_replans: int = 5, navigation: str | Path | None = None,
                link: Any = None) -> tuple[Any, Any, Any]:
    """Everything a mission needs on a scenario, but the mission machine itself.

    A simulated runtime with the navigation skill (on the world's occupancy map, with
    :func:`navigation_config`), the people detector, the dialogue skill, the people's
    identities (:mod:`cogarch.sim.identities`) and the executive on a knowledge base built
    from the mission's domain fragments and the scenario (:func:`scenario_knowledge`);
    the action components the mission gives options for are created with them, the others
    come from the component registry when the executive dispatches them.

    Before anything runs it checks that every object a goal names exists and every PDDL
    action a state may trigger has a component (:mod:`cogarch.tier1_fsm.load_checks`).

    Args:
        mission: a :class:`~cogarch.tier1_fsm.machine.Mission` or a mission YAML path. It
            must name its domain fragments when a state sets goals.
        scenario_path: the simulator scenario YAML.
        seed: the world's seed (the scenario's when None).
        robot: the robot's instance name in the knowledge base.
        problem: an optional PDDL problem whose objects and facts are added to the
            scenario's (:func:`load_problem_over_scenario`; its ``connected`` facts replace
            the all-pairs links). Its ``(:goal ...)`` is the executive's goal when no state
            sets goals, and refused when one does.
        max_replans: the executive's replans after failures.
        navigation: a navigation parameter file (over the mission's ``navigation:``).
        link: a :class:`~cogarch.ros.robot_link.RobotLink` to drive a ROS robot instead of
            the simulator: the scenario then gives only the waypoints and the footprint;
            map, pose and sensing come from the robot, and the world is None.

    Returns:
        (runtime, world, knowledge base); the knowledge base is None for a mission without
        a domain.

    Raises:
        ConfigError: a bad mission, scenario or problem, or ones that do not fit together.
    """
    from cogarch.knowledge_graph.kb_sync import KnowledgeGraphSync
    from cogarch.sim.adapter import make_sim_runtime
    from cogarch.sim.identities import PersonIdentities
    from cogarch.sim.scenario import load_scenario
    from cogarch.tier1_fsm.action_options import create_action_components
    from cogarch.tier1_fsm.load_checks import check_goal_objects, check_implementations
    from cogarch.tier1_fsm.mission_loader import load_mission
    from cogarch.tier2_planner.executive import Executive
    from cogarch.tier2_planner.fragments import load_domain
    from cogarch.tier2_planner.knowledge_base import KnowledgeBase
    from cogarch.tier4_skills.dialogue.skill import DialogueSkill
    from cogarch.tier4_skills.navigation.skill import NavigationSkill
    from cogarch.tier4_skills.people.skill import PeopleDetectorSkill

    if isinstance(mission, (str, Path)):
        mission = load_mission(mission)
    goal_states = _goal_states(mission)
    has_domain = mission.domain is not None and bool(mission.domain.sources)
    if not has_domain and (goal_states or problem is not None):
        needs = f"state '{goal_states[0].path}' sets goals" if goal_states \
            else "a --problem is given"
        raise ConfigError(f"the mission names no domain but {needs}: add 'domain: "
                          f"[fragment, ...]' so the planner knows its actions",
                          file=mission.source, key="domain")
    scenario = load_scenario(scenario_path)
    kb = domain = None
    problem_goals: list[str] = []
    if has_domain:
        domain = load_domain(mission.domain.sources)
        kb = KnowledgeBase(domain)
        scenario_instances(kb, scenario, robot)
        if problem is not None:
            problem_goals = load_problem_over_scenario(kb, problem, scenario)
        # The knowledge base keeps the problem's goals: start_problem_goals hands them to
        # the executive when the mission starts (no state sets goals of its own).
        scenario_facts(kb, scenario, robot)
        if problem_goals and goal_states:
            raise ConfigError(
                f"the problem's (:goal ...) would never be used: the mission's states set "
                f"their own goals (state '{goal_states[0].path}'); remove the problem's goal, "
                f"or the states' goals", file=str(problem), line=_goal_line(problem))
        check_goal_objects(mission, [*kb.instances(), *domain.constants])

    if link is None:
        runtime, world = make_sim_runtime(scenario, seed)
        occupancy_map, radius = world.occupancy_map, world.robot.radius
    else:
        runtime, occupancy_map = link.make_runtime(scenario)
        world, radius = None, runtime.robot.radius
    if kb is not None:
        # The robot node (the dialogue skill speaks from it) and the waypoints, mirrored from
        # the knowledge base; robot_at shows where the robot is believed to be.
        KnowledgeGraphSync(kb, runtime.graph, types=("robot", "waypoint"),
                           predicates=("robot_at",) if "robot_at" in domain.predicates else ())
    runtime.add(NavigationSkill(occupancy_map=occupancy_map,
                                config=navigation_config(mission, world, navigation, radius)))
    runtime.add(PeopleDetectorSkill())
    runtime.add(DialogueSkill())
    symbols = kb.objects_of("person") if kb is not None and "person" in domain.types else ()
    if world is not None:  # ground truth: who is who (a ROS robot has no such oracle)
        runtime.add(PersonIdentities(world, symbols=symbols))
        runtime.activate("person_identities")
    create_action_components(runtime, mission)
    check_implementations(mission, lambda name: name in runtime.components
                          or name in runtime.registry)
    if kb is not None:
        runtime.add(Executive(kb, domain, max_replans=max_replans))
    return runtime, world, kb


def build_mission_runtime(mission_path: str | Path, scenario_path: str | Path,
                          seed: int | None = None, robot: str = DEFAULT_ROBOT,
                          problem: str | Path | None = None, echo: TextIO | None = None,
                          max_replans: int = 5, navigation: str | Path | None = None,
                          link: Any = None) -> tuple[Any, Any, Any, Any]:
    """:func:`build_tiers` plus the mission machine; returns (runtime, world, machine, kb).

    The components' log lines (``self.log.info(...)``) go into the mission's event log, so
    they are echoed and written with it.

    Args:
        echo: where the mission's event log goes as it grows (None: silent).
        (the others as in :func:`build_tiers`)

    Raises:
        ConfigError: a bad mission, scenario or problem, or ones that do not fit together.
    """
    from cogarch.tier1_fsm.machine import MissionMachine
    from cogarch.tier1_fsm.mission_loader import load_mission

    mission = load_mission(mission_path)
    runtime, world, kb = build_tiers(mission, scenario_path, seed, robot, problem, max_replans,
                                     navigation, link)
    machine = MissionMachine(mission, knowledge_base=kb, echo=echo)
    runtime.add(machine)
    runtime.subscribe_log(lambda line: machine.log.record(
        line.time, f"log:{line.level}", line.component, line.message))
    return runtime, world, machine, kb


def start_problem_goals(runtime: Any, machine: Any) -> None:
    """Give the executive the problem's goals, left in the knowledge base by
    :func:`build_tiers` for a mission without goal states."""
    executive = runtime.components.get("executive")
    goals = list(machine.knowledge_base.goals) if machine.knowledge_base is not None else []
    if executive is None or not goals or _goal_states(machine.mission):
        return
    runtime.activate(executive.name, machine.name)
    executive.set_goals(goals)
    machine.log.record(runtime.clock.now(), "goal_set", "problem", " ".join(goals))


def failure_reason(runtime: Any, machine: Any, limit: float) -> str:
    """Why a mission did not succeed, from its own records ("" when it did): the state and
    the transition that led to the final state, and the executive's reason when the
    transition was the executive giving up."""
    outcome = machine.outcome
    if outcome == SUCCESS_OUTCOME:
        return ""
    if machine.failed:
        return f"the mission component failed: {machine.failure_reason}"
    if outcome is None:
        return f"the mission did not finish within {limit:g} s"
    transitions = machine.log.of_kind("transition")
    if not transitions:
        return f"the mission ended '{outcome}'"
    last = transitions[-1]
    state = last.state.split("/")[-1]
    trigger = last.detail.split(" -> ")[0]
    why = f"the mission ended '{outcome}': state '{state}' left {trigger}"
    if trigger.startswith("on failed"):
        executive = runtime.components.get("executive")
        trace = getattr(executive, "trace", []) if executive is not None else []
        reasons = [r.get("reason") for r in trace if r.get("event") in ("finished", "failed")
                   and r.get("reason")]
        detail = getattr(executive, "outcome_reason", "") or (reasons[-1] if reasons else "")
        if detail:
            why += f" ({detail})"
    elif trigger.startswith("after"):
        running = [e.detail for e in machine.log.of_kind("goal_set") if e.state == last.state]
        if running:
            why += f" before its goals {running[-1]} held"
    return why


def run_mission_on_scenario(mission_path: str | Path, scenario_path: str | Path,
                            seed: int | None = None, *, time_limit: float | None = None,
                            out: str | Path | None = None, robot: str = DEFAULT_ROBOT,
                            problem: str | Path | None = None, echo: TextIO | None = None,
                            max_replans: int = 5, figures: bool = True,
                            navigation: str | Path | None = None,
                            gif: bool = False, ros: Any = None, link: Any = None) -> MissionRun:
    """Run a mission on a scenario until it ends or ``time_limit`` simulated seconds pass.

    Args:
        time_limit: simulated seconds; the scenario's ``simulation.duration``, else 300.
        out: a directory for the outputs (:func:`write_run`).
        echo: where the live event log and the final timeline go (None: silent).
        figures: draw the pictures into ``out``.
        gif: also write ``run.gif`` (an animation of the run) into ``out``.
        ros: a :class:`cogarch.ros.session.RosOptions` (record, live, realtime), or None.
        link: drive a ROS robot (:func:`build_tiers`); the run's ground-truth outputs
            (metrics.json, the pictures) are then the robot's business, not written here.
        (the others as in :func:`build_mission_runtime`)

    Raises:
        ConfigError: bad input files, or a time limit that is not > 0.
    """
    if max_replans < 0:
        raise ConfigError(f"--max-replans must be >= 0, got {max_replans}", key="max_replans")
    runtime, world, machine, kb = build_mission_runtime(
        mission_path, scenario_path, seed, robot=robot, problem=problem, echo=echo,
        max_replans=max_replans, navigation=navigation, link=link)
    if world is not None:
        duration = world.scenario.duration
    else:
        from cogarch.sim.scenario import load_scenario

        duration = load_scenario(scenario_path).duration
    limit = time_limit if time_limit is not None else (duration or 300.0)
    if not limit > 0:
        raise ConfigError(f"the time limit must be > 0 s, got {limit}", key="time_limit")
    runtime.activate(machine.name)
    if machine.failed and isinstance(machine.error, ConfigError):
        raise machine.error  # wiring found wrong on activation (a missing component...)
    start_problem_goals(runtime, machine)
    ros_session = None
    if ros is not None:
        from cogarch.ros.session import attach

        ros_session = attach(runtime, ros)
    outputs = _robot_outputs(runtime) if link is not None else None
    try:
        runtime.run(duration=limit, until=lambda: machine.finished)
    finally:
        if ros_session is not None:
            ros_session.close()
        if link is not None:
            runtime.robot.send_velocity(0.0, 0.0)  # the mission is over: the base stands
            runtime.robot.close()
    if echo is not None:
        print(machine.log.timeline(), file=echo, flush=True)
    outcome = machine.outcome
    success = outcome == SUCCESS_OUTCOME
    reason = failure_reason(runtime, machine, limit)
    sim_time = float(world.time) if world is not None else float(runtime.clock.now())
    run = MissionRun(outcome, success, reason, sim_time, runtime, world, machine, kb)
    if out is not None:
        run.files = write_run(run, Path(out), figures, gif=gif)
    return run


def _robot_outputs(runtime: Any) -> Any:
    """On a ROS robot: publish the people, costmaps and plan to its DDS domain (for RViz)."""
    from cogarch.ros.ros2_robot import DdsTopicSink
    from cogarch.ros.run_topics import RunPublisher

    robot = runtime.robot
    if not hasattr(robot, "node"):
        return None
    publisher = RunPublisher([DdsTopicSink(robot.node, robot.topics)],
                             only=("/people", "/people/poses", "/global_costmap/costmap",
                                   "/local_costmap/costmap", "/plan"))
    runtime.add(publisher)
    runtime.activate(publisher.name)
    return publisher


def run_metrics(run: MissionRun) -> dict[str, Any]:
    """The social-navigation metrics of the run, as ``cogarch sim`` writes them
    (docs/metrics.md): d_min per person, Psi, d_t, tau, Hall zones, CHC, jerk, TTC..."""
    from cogarch.evaluation.metrics import PersonTrack, Trajectory, evaluate_run

    world = run.world
    robot = Trajectory.from_rows(world.robot_trajectory())
    tracks = []
    recorded = world.people_trajectories()
    for person in world.people:
        if person.id not in recorded:  # nobody recorded (no step yet): an empty track
            recorded[person.id] = world.person_trajectory(person.id)
        rows, moods = recorded[person.id]
        tracks.append(PersonTrack(person.id, rows[:, 0], rows[:, 1], rows[:, 2], moods,
                                  person.radius))
    # No waypoint list: success is the mission's own outcome, and no collision.
    metrics = evaluate_run(robot, tracks, world.robot.radius, [], 0.0,
                           reached=run.success).flat()
    return {k: (None if isinstance(v, float) and not math.isfinite(v) else v)
            for k, v in metrics.items()}


def write_run(run: MissionRun, out: Path, figures: bool = True,
              gif: bool = False) -> dict[str, str]:
    """Write what a study needs into ``out``: ``events.txt`` (the mission's event log with
    the components' log lines), ``transcript.txt``, ``summary.json``, ``metrics.json`` (the
    same social metrics as ``cogarch sim``), ``trace.json`` (the executive's plan trace)
    and, with ``figures``, ``trajectory.png`` (paths, labelled waypoints, each person's zone
    where they were when the robot came nearest) and, with ``gif``, ``run.gif``."""
    out.mkdir(parents=True, exist_ok=True)
    files = {"events": out / "events.txt", "transcript": out / "transcript.txt",
             "summary": out / "summary.json", "metrics": out / "metrics.json"}
    run.machine.log.write(files["events"])
    dialogue = run.runtime.components.get("dialogue")
    if dialogue is not None:
        dialogue.write_transcript(files["transcript"])
    else:
        files["transcript"].write_text("")
    identities = run.runtime.components.get("person_identities")
    if run.world is not None:
        robot = run.world.robot
        pose, collisions = (robot.x, robot.y, robot.yaw), run.world.collisions
    else:  # a ROS robot: where it believes it is; contacts are the robot's to report
        base = run.runtime.robot.base_frame
        pose, collisions = run.runtime.graph.lookup_transform("map", base).to_2d(), None
    summary = {"mission": run.machine.mission.name, "outcome": run.outcome,
               "success": run.success, "reason": run.reason,
               "sim_time_s": round(run.sim_time, 3),
               "robot_pose": [round(float(v), 3) for v in pose],
               "collisions": collisions,
               "people": dict(sorted(identities.bindings.items())) if identities else {}}
    files["summary"].write_text(json.dumps(summary, indent=2))
    if run.world is None:
        del files["metrics"]  # the social metrics need the ground truth of the world
        figures = gif = False
    metrics = run_metrics(run) if run.world is not None else None
    if metrics is not None:
        files["metrics"].write_text(json.dumps(
            {"mission": run.machine.mission.name, "scenario": run.world.scenario.name,
             "seed": run.world.seed, "reached": run.success, "reason": run.reason,
             "sim_time": round(run.sim_time, 3), "metrics": metrics}, indent=1))
    executive = run.runtime.components.get("executive")
    if executive is not None:
        files["trace"] = out / "trace.json"
        files["trace"].write_text(executive.trace_json())
    if figures:
        from cogarch.evaluation.plots import draw_world_run

        files["trajectory"] = draw_world_run(
            run.world, out / "trajectory.png",
            f"{run.machine.mission.name} on {run.world.scenario.name}: {run.outcome}")
    if gif:
        from cogarch.evaluation.plots import animate_world_run

        files["gif"] = animate_world_run(run.world, out / "run.gif")
    return {name: str(path) for name, path in files.items()}


def main_mission(mission: str, scenario: str, seed: int | None, out: str | None,
                 time_limit: float | None, robot: str, problem: str | None,
                 quiet: bool, navigation: str | None = None, max_replans: int = 5,
                 gif: bool = False, ros: Any = None, link: Any = None) -> int:
    """The ``cogarch mission`` command's body: exit 0 on success, 1 otherwise."""
    from cogarch.errors import ConfigError as _ConfigError

    if gif and out is None:
        raise _ConfigError("--gif needs --out (the directory the animation goes to)",
                           key="--gif")
    echo = None if quiet else sys.stdout
    run = run_mission_on_scenario(mission, scenario, seed, time_limit=time_limit, out=out,
                                  robot=robot, problem=problem, echo=echo,
                                  max_replans=max_replans, navigation=navigation, gif=gif,
                                  ros=ros, link=link)
    print(f"outcome: {run.outcome or 'none'} after {run.sim_time:.1f} s "
          + ("simulated" if link is None else f"on the {link.kind} robot")
          + (f" ({run.reason})" if run.reason else "")
          + (f"; files in {out}" if out else ""))
    return 0 if run.success else 1
