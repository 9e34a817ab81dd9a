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
    """Put the scenario's robot and waypoints into the knowledge base.

    Adds the robot instance (type ``robot``), every scenario waypoint (type ``waypoint``),
    ``(robot_at <robot> <wp>)`` for the waypoint the robot starts on and, with
    ``link_waypoints``, ``(connected a b)`` for every ordered pair of waypoints (the metric
    path between them is the navigation skill's business). Only what the domain declares is
    added.

    Raises:
        ConfigError: the domain has no ``robot`` or ``waypoint`` type, or the robot does not
            start on a waypoint when the domain has ``robot_at``.
    """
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
    for name, kind in [(robot, "robot"), *((w, "waypoint") for w in scenario.waypoints)]:
        for what, names in taken.items():
            if name.lower() in names:
                raise ConfigError(f"the {kind} name '{name}' is also a {what} of the mission's "
                                  f"domain; rename the {kind}",
                                  file=str(scenario.source) if scenario.source else None,
                                  key=f"waypoints.{name}" if kind == "waypoint" else "robot")
        if kb.instance_type(name) is None:
            kb.add_instance(name, kind)
    predicates = set(getattr(domain, "predicates", {}) or {})
    if "robot_at" in predicates and not kb.facts("robot_at"):
        kb.add_fact("robot_at", robot, start_waypoint(scenario))
    if link_waypoints and "connected" in predicates and not kb.facts("connected"):
        names = list(scenario.waypoints)
        for a in names:
            for b in names:
                if a != b:
                    kb.add_fact("connected", a, b)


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


def build_tiers(mission: Any, scenario_path: str | Path, seed: int | None = None,
                robot: str = DEFAULT_ROBOT, problem: str | Path | None = None,
                max_replans: int = 5) -> tuple[Any, Any, Any]:
    """Everything a mission needs on a scenario, but the mission machine itself.

    A simulated runtime with the navigation skill (on the world's occupancy map), the
    people detector, the dialogue skill and the executive on a knowledge base built from
    the mission's domain fragments and the scenario (:func:`scenario_knowledge`); actions
    come from the component registry when the executive dispatches them.

    Args:
        mission: a :class:`~cogarch.tier1_fsm.machine.Mission` or a mission YAML path (it
            must name its domain fragments).
        scenario_path: the simulator scenario YAML.
        seed: the world's seed (the scenario's when None).
        robot: the robot's instance name in the knowledge base.
        problem: an optional PDDL problem whose objects and facts are added to the
            knowledge base before the scenario's (its ``connected`` facts replace the
            all-pairs links).
        max_replans: the executive's replans after failures.

    Returns:
        (runtime, world, knowledge base).

    Raises:
        ConfigError: a bad mission, scenario or problem, or ones that do not fit together.
    """
    from cogarch.knowledge_graph.kb_sync import KnowledgeGraphSync
    from cogarch.sim.adapter import make_sim_runtime
    from cogarch.sim.scenario import load_scenario
    from cogarch.tier1_fsm.mission_loader import load_mission
    from cogarch.tier2_planner.executive import Executive
    from cogarch.tier2_planner.fragments import load_domain
    from cogarch.tier2_planner.knowledge_base import KnowledgeBase
    from cogarch.tier4_skills.dialogue.skill import DialogueSkill
    from cogarch.tier4_skills.navigation.skill import NavigationSkill
    from cogarch.tier4_skills.people.skill import PeopleDetectorSkill

    if isinstance(mission, (str, Path)):
        mission = load_mission(mission)
    if mission.domain is None or not mission.domain.sources:
        raise ConfigError("the mission names no domain: add 'domain: [fragment, ...]' so the "
                          "planner knows its actions", file=mission.source, key="domain")
    scenario = load_scenario(scenario_path)
    domain = load_domain(mission.domain.sources)
    kb = KnowledgeBase(domain)
    if problem is not None:
        kb.load_problem(problem, replace=False)
    scenario_knowledge(kb, scenario, robot)

    runtime, world = make_sim_runtime(scenario, seed)
    # The robot node (the dialogue skill speaks from it) and the waypoints, mirrored from
    # the knowledge base; robot_at shows where the robot is believed to be.
    KnowledgeGraphSync(kb, runtime.graph, types=("robot", "waypoint"),
                       predicates=("robot_at",) if "robot_at" in domain.predicates else ())
    runtime.add(NavigationSkill(occupancy_map=world.occupancy_map,
                                config={"robot_radius": world.robot.radius}))
    runtime.add(PeopleDetectorSkill())
    runtime.add(DialogueSkill())
    runtime.add(Executive(kb, domain, max_replans=max_replans))
    return runtime, world, kb


def build_mission_runtime(mission_path: str | Path, scenario_path: str | Path,
                          seed: int | None = None, robot: str = DEFAULT_ROBOT,
                          problem: str | Path | None = None, echo: TextIO | None = None,
                          max_replans: int = 5) -> tuple[Any, Any, Any, Any]:
    """:func:`build_tiers` plus the mission machine; returns (runtime, world, machine, kb).

    Args:
        echo: where the mission's event log goes as it grows (None: silent).
        (the others as in :func:`build_tiers`)

    Raises:
        ConfigError: a bad mission, scenario or problem, or ones that do not fit together.
    """
    from cogarch.tier1_fsm.machine import MissionMachine
    from cogarch.tier1_fsm.mission_loader import load_mission

    mission = load_mission(mission_path)
    runtime, world, kb = build_tiers(mission, scenario_path, seed, robot, problem, max_replans)
    machine = MissionMachine(mission, knowledge_base=kb, echo=echo)
    runtime.add(machine)
    return runtime, world, machine, kb


def run_mission_on_scenario(mission_path: str | Path, scenario_path: str | Path,
                            seed: int | None = None, *, time_limit: float | None = None,
                            out: str | Path | None = None, robot: str = DEFAULT_ROBOT,
                            problem: str | Path | None = None, echo: TextIO | None = None,
                            max_replans: int = 5, figures: bool = True,
                            ros: Any = None) -> MissionRun:
    """Run a mission on a scenario until it ends or ``time_limit`` simulated seconds pass.

    Args:
        time_limit: simulated seconds; the scenario's ``simulation.duration``, else 300.
        out: a directory for ``events.txt``, ``transcript.txt``, ``summary.json`` and
            (with ``figures``) ``trajectory.png``.
        echo: where the live event log and the final timeline go (None: silent).
        ros: a :class:`cogarch.ros.session.RosOptions` (record, live, realtime), or None.
        (the others as in :func:`build_mission_runtime`)

    Raises:
        ConfigError: bad input files, or a time limit that is not > 0.
    """
    runtime, world, machine, kb = build_mission_runtime(
        mission_path, scenario_path, seed, robot=robot, problem=problem, echo=echo,
        max_replans=max_replans)
    limit = time_limit if time_limit is not None else (world.scenario.duration or 300.0)
    if not limit > 0:
        raise ConfigError(f"the time limit must be > 0 s, got {limit}", key="time_limit")
    runtime.activate(machine.name)
    if machine.failed and isinstance(machine.error, ConfigError):
        raise machine.error  # wiring found wrong on activation (a missing component...)
    ros_session = None
    if ros is not None:
        from cogarch.ros.session import attach

        ros_session = attach(runtime, ros)
    try:
        runtime.run(duration=limit, until=lambda: machine.finished)
    finally:
        if ros_session is not None:
            ros_session.close()
    if echo is not None:
        print(machine.log.timeline(), file=echo, flush=True)
    outcome = machine.outcome
    success = outcome == SUCCESS_OUTCOME
    if success:
        reason = ""
    elif machine.failed:
        reason = f"the mission component failed: {machine.failure_reason}"
    elif outcome is None:
        reason = f"the mission did not finish within {limit:g} s"
    else:
        executive = runtime.components.get("executive")
        why = getattr(executive, "outcome_reason", "") if executive is not None else ""
        exits = [e.detail for e in machine.log.of_kind("state_exited") if ": " in e.detail]
        why = why or (exits[-1].split(": ", 1)[1] if exits else "")
        reason = f"the mission ended '{outcome}'" + (f": {why}" if why else "")
    run = MissionRun(outcome, success, reason, float(world.time), runtime, world, machine, kb)
    if out is not None:
        run.files = write_run(run, Path(out), figures)
    return run


def write_run(run: MissionRun, out: Path, figures: bool = True) -> dict[str, str]:
    """Write the event log, the dialogue transcript, a JSON summary and (with ``figures``)
    ``trajectory.png`` into ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    files = {"events": out / "events.txt", "transcript": out / "transcript.txt",
             "summary": out / "summary.json"}
    run.machine.log.write(files["events"])
    dialogue = run.runtime.components.get("dialogue")
    if dialogue is not None:
        dialogue.write_transcript(files["transcript"])
    else:
        files["transcript"].write_text("")
    robot = run.world.robot
    summary = {"mission": run.machine.mission.name, "outcome": run.outcome,
               "success": run.success, "reason": run.reason,
               "sim_time_s": round(run.sim_time, 3),
               "robot_pose": [round(robot.x, 3), round(robot.y, 3), round(robot.yaw, 3)],
               "collisions": run.world.collisions}
    files["summary"].write_text(json.dumps(summary, indent=2))
    if figures:
        from cogarch.elevator.run import draw_trajectory  # generic: any world's history

        files["trajectory"] = draw_trajectory(
            run.world, out / "trajectory.png",
            f"{run.machine.mission.name} on {run.world.scenario.name}: {run.outcome}")
    return {name: str(path) for name, path in files.items()}


def main_mission(mission: str, scenario: str, seed: int | None, out: str | None,
                 time_limit: float | None, robot: str, problem: str | None,
                 quiet: bool, ros: Any = None) -> int:
    """The ``cogarch mission`` command's body: exit 0 on success, 1 otherwise."""
    echo = None if quiet else sys.stdout
    run = run_mission_on_scenario(mission, scenario, seed, time_limit=time_limit, out=out,
                                  robot=robot, problem=problem, echo=echo, ros=ros)
    print(f"outcome: {run.outcome or 'none'} after {run.sim_time:.1f} s simulated"
          + (f" ({run.reason})" if run.reason else "")
          + (f"; files in {out}" if out else ""))
    return 0 if run.success else 1
