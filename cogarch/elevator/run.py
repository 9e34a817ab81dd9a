"""Run the elevator challenge end to end on the simulator, score it and write the report.

``run_challenge("examples/elevator_challenge", seed=3, out="out/run")`` builds the seeded
arena, wires the four tiers (mission, executive + planner, actions, skills) on one simulated
clock, runs the mission until it ends or the time limit passes, scores the run by the SciRoc
E04 rules and writes ``report.json``, ``trajectory.png``, ``graph.png`` and
``transcript.txt``. A failure is a result with its reason, never an exception (bad input
files still raise :class:`~cogarch.errors.ConfigError` before anything runs).
"""

from __future__ import annotations

import json
import math
import sys
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TextIO

import numpy as np

from cogarch.components import Component
from cogarch.elevator.datahub import DataHub, DataHubService
from cogarch.elevator.faults import ElevatorFaults
from cogarch.elevator.passengers import CabGeometry, ElevatorPassengers
from cogarch.elevator.scoring import (FloorRecognition, MissionRecord, Score, match_one_to_one,
                                      score_run)
from cogarch.elevator.world import ChallengeConfig, SciRocWorld, build_world, load_config
from cogarch.errors import CogarchError, ConfigError
from cogarch.evaluation.localization_error import LocalizationErrorRecorder
from cogarch.evaluation.metrics import PersonTrack, Trajectory
from cogarch.sim.adapter import SimulatedRobot, SimulatorComponent
from cogarch.sim.identities import PersonIdentities
from cogarch.sim.world import World

#: Person nodes this close (m) to a simulated person count as having detected them.
DETECTION_MATCH = 0.6

#: The PDDL types and predicates mirrored into the knowledge graph (what graph.png shows).
SYNC_TYPES = ("robot", "waypoint", "elevator", "floor")
SYNC_PREDICATES = ("robot_at", "robot_at_floor", "target_floor", "connected", "social_route",
                   "elevator_entrance", "elevator_cab", "robot_in_elevator", "cab_stopped",
                   "target_floor_reached", "waiting_area")


class AddressingRobot(SimulatedRobot):
    """The simulated robot, speaking to the simulated person behind a tracked person node.

    The dialogue skill addresses people by their graph node (the tracker's id); the world
    knows its people by their own ids. Speech aimed at a tracked person reaches the simulated
    person nearest to that node's position (as a real robot's voice reaches whoever it faces).
    """

    def __init__(self, world: World, graph: Any, base_frame: str = "base_link") -> None:
        super().__init__(world, base_frame)
        self.graph = graph
        self._aim: str | None = None

    def aim_speech(self, target: str | tuple[float, float]) -> None:
        """Aim the next utterance at a tracked person or at a point in the map (the dialogue
        skill only passes on the names the adapter has heard, so an action says here whom it
        means)."""
        self._aim = target

    def say(self, text: str, to: str | None = None) -> None:
        aim, self._aim = self._aim, None
        target: str | tuple[float, float] | None = to if to is not None else aim
        if isinstance(target, tuple):
            to = self._person_at(*target)
        elif target is not None and target not in self.world.people_by_id:
            to = self._person_behind(target)
        else:
            to = target
        self.world.say(text, to)

    def _person_behind(self, node: str) -> str | None:
        # The person bound to the track (cogarch.sim.identities) is whom the robot means.
        try:
            name = self.graph.node(node).get("name")
        except CogarchError:
            name = None
        if name in self.world.people_by_id:
            return name
        try:
            x, y, _ = self.graph.pose2d(node)
        except CogarchError:
            return None
        return self._person_at(x, y)

    def _person_at(self, x: float, y: float) -> str | None:
        floor = self.world.robot.floor
        best, best_d = None, 1.0
        for person in self.world.people:
            if person.floor != floor:
                continue
            d = math.hypot(person.x - x, person.y - y)
            if d < best_d:
                best, best_d = person.id, d
        return best


class MissionRecorder(Component):
    """Watches the run for the score: who the tracker found, what the robot saw, the progress.

    Args:
        world: the simulated world (ground truth, for matching tracked people); None for a
            robot reached over ROS (only the progress lines then).
        echo: where live progress lines go (None: silent).
    """

    name = "mission_recorder"
    rate_hz = 2.0

    def __init__(self, world: World | None, echo: TextIO | None = None, name: str | None = None,
                 observe_range: float = 4.0, observe_fov: float = math.radians(58.0)) -> None:
        super().__init__(name)
        self.world = world
        self.echo = echo
        self.observe_range = observe_range
        self.observe_fov = observe_fov
        self.detected: set[str] = set()
        self.observable: set[str] = set()
        self._last_line = ""
        self._last_print = -math.inf

    def step(self) -> None:
        world = self.world
        if world is None:  # a robot reached over ROS: no ground truth here, progress only
            if self.echo is not None:
                self._progress()
            return
        robot = world.robot
        on_floor = [p for p in world.people if p.floor == robot.floor]
        # Only people the camera could see count: in view and range, walls and other people
        # (occlusion) taken into account, as the simulated people sensor decides.
        sensor = getattr(world, "people_sensor", None)
        if sensor is not None and on_floor:
            seen = sensor.can_see(world.plan(robot.floor), robot.pose, on_floor)
            self.observable.update(p.id for p, ok in zip(on_floor, seen) if ok)
        else:
            for p in on_floor:
                d = math.hypot(p.x - robot.x, p.y - robot.y)
                bearing = math.atan2(p.y - robot.y, p.x - robot.x) - robot.yaw
                bearing = math.atan2(math.sin(bearing), math.cos(bearing))
                if d <= self.observe_range and abs(bearing) <= 0.5 * self.observe_fov:
                    self.observable.add(p.id)
        tracked = []
        for node in self.graph.nodes("person"):
            try:
                x, y, _ = self.graph.pose2d(node)
            except CogarchError:
                continue
            tracked.append((x, y))
        self.detected |= match_one_to_one(tracked, {p.id: (p.x, p.y) for p in on_floor},
                                          DETECTION_MATCH)
        if self.echo is not None:
            self._progress()

    def _progress(self) -> None:
        runtime = self.runtime
        mission = runtime.components.get("mission")
        executive = runtime.components.get("executive")
        states = mission.active_leaves() if mission is not None and mission.active else []
        state = states[0].split("/")[-1] if states else "-"
        step = ", ".join(executive.running_actions) if executive is not None else ""
        # The floor is the simulator's truth: a robot reached over ROS shows none.
        floor = f"floor {self.world.robot.floor}  " if self.world is not None else ""
        line = f"state {state:<22} step {step or '-'}"
        if line != self._last_line or self.now - self._last_print >= 10.0:
            print(f"[{self.now:6.1f} s] {floor}{line}", file=self.echo, flush=True)
            self._last_line = line
            self._last_print = self.now


@dataclass
class ChallengeResult:
    """What one run gives: the score, the report written, and the parts for inspection."""

    score: Score
    report: dict[str, Any]
    out: Path | None
    runtime: Any = None
    world: World | None = None
    files: dict[str, str] = field(default_factory=dict)

    @property
    def success(self) -> bool:
        return self.score.success


def _elevator_node(graph: Any, config: ChallengeConfig) -> None:
    spec = config.scenario.elevator
    assert spec is not None
    # The cab's timing is what the robot knows of the building, as it knows the map: how
    # long its doors stay shut tells it how far the cab went (ElevatorAction.ride_floors).
    graph.add_node(config.elevator, "elevator", door=list(spec.door), cab=list(spec.cab),
                   floors=list(spec.floors), travel_time_per_floor=spec.travel_time_per_floor,
                   door_cycle_time=spec.door_cycle_time)


def _check_problem(kb: Any, config: ChallengeConfig) -> None:
    """Every waypoint the robot knows must have a pose in the world."""
    known = set(config.scenario.waypoints)
    for name in kb.objects_of("waypoint"):
        if name not in known:
            raise ConfigError(f"waypoint '{name}' has no pose in {config.world.name} "
                              f"(its waypoints: {', '.join(sorted(known))})",
                              file=str(config.problem), key=name)
    for name in (config.robot, config.elevator):
        if kb.instance_type(name) is None:
            raise ConfigError(f"the config names '{name}', which {config.problem.name} does "
                              f"not declare", file=str(config.problem))


def build_runtime(config: ChallengeConfig, sworld: SciRocWorld, echo: TextIO | None = None
                  ) -> tuple[Any, World, Any]:
    """Wire every tier on the simulated world; returns (runtime, world, mission machine).

    Raises:
        ConfigError: a mission, domain, problem or shop list that does not fit together.
    """
    from cogarch.clock import SimClock
    from cogarch.knowledge_graph.graph import KnowledgeGraph
    from cogarch.knowledge_graph.kb_sync import KnowledgeGraphSync
    from cogarch.runtime import Runtime
    from cogarch.tier1_fsm.mission_loader import load_mission
    from cogarch.tier2_planner.fragments import load_domain
    from cogarch.tier2_planner.knowledge_base import KnowledgeBase

    mission = load_mission(config.mission)
    domain = load_domain(mission.domain.sources)  # the fragments the mission names
    kb = KnowledgeBase(domain)
    kb.load_problem(config.problem)
    _check_problem(kb, config)
    hub = DataHub.load(config.shop_list)

    world = World.from_scenario(sworld.scenario, sworld.seed)
    graph = KnowledgeGraph()
    runtime = Runtime(clock=SimClock(world.time), graph=graph,
                      robot=AddressingRobot(world, graph))
    perfect = sworld.localization == "perfect"
    runtime.add(SimulatorComponent(world=world, perfect_localization=perfect))
    runtime.activate("simulator")
    KnowledgeGraphSync(kb, graph, types=SYNC_TYPES, predicates=SYNC_PREDICATES)
    _elevator_node(graph, config)
    if not perfect:
        from cogarch.tier4_skills.localization.skill import LocalizationSkill

        # The robot starts where the problem says (robot_at), on the floor it says
        # (robot_at_floor); from there on it knows only what its odometry and laser tell it.
        # Every floor has the same floor plan in the simulator, so one map serves them all.
        runtime.add(LocalizationSkill(maps=world.occupancy_map, config=config.localization,
                                      seed=sworld.seed, robot=config.robot))
        runtime.activate("localization")
    runtime.add(LocalizationErrorRecorder(world))
    runtime.activate("localization_recorder")

    # Sim-side behaviour first, so that people react in the same tick as the world.
    add_sim_behaviour(runtime, world, sworld)
    machine = add_mission_side(runtime, config, mission, domain, kb, hub, world.occupancy_map,
                               world.robot.radius)
    runtime.add(MissionRecorder(world, echo))
    runtime.activate("mission_recorder")
    if echo is not None:  # components' self.log lines, with their name and the sim time
        runtime.subscribe_log(lambda line: print(line.line(), file=echo, flush=True))
    # One name per person: the transcript and the addressing use the simulated person's id.
    runtime.add(PersonIdentities(world))
    runtime.activate("person_identities")
    return runtime, world, machine


def add_sim_behaviour(runtime: Any, world: World, sworld: SciRocWorld) -> None:
    """The simulated people's part of the challenge on ``runtime``: the passengers who ride
    the cab and the injected faults (in one process, or beside a served simulator)."""
    cab = world.elevator
    assert cab is not None
    geometry = CabGeometry.for_cab(cab.cab, cab.door.segment)
    if sworld.cab_spots is not None:
        geometry = geometry.anywhere(cab.cab, sworld.cab_spots)
    runtime.add(ElevatorPassengers(world, sworld.passengers, geometry))
    runtime.activate("elevator_passengers")
    if sworld.faults:
        runtime.add(ElevatorFaults(world, sworld.faults, sworld.door_blocker))
        runtime.activate("elevator_faults")


def add_mission_side(runtime: Any, config: ChallengeConfig, mission: Any, domain: Any, kb: Any,
                     hub: DataHub, occupancy_map: Any, radius: float) -> Any:
    """The robot's part: the data hub, navigation, the actions, the executive and the mission
    machine (added, not activated; the machine's name is ``mission``)."""
    from cogarch.tier1_fsm.load_checks import check_goal_objects, check_implementations
    from cogarch.tier1_fsm.machine import MissionMachine
    from cogarch.tier2_planner.executive import Executive
    from cogarch.tier3_actions.elevator import ELEVATOR_ACTIONS
    from cogarch.tier3_actions.move import MoveAction
    from cogarch.tier3_actions.proxemic_move import ProxemicMoveAction
    from cogarch.tier3_actions.social_move import SocialMoveAction
    from cogarch.tier4_skills.navigation.skill import NavigationSkill

    runtime.add(DataHubService(hub))
    nav = NavigationSkill(occupancy_map=occupancy_map,
                          config=config.navigation if config.navigation else
                          {"robot_radius": radius})
    runtime.add(nav)
    roles = mission.action_parameters
    runtime.add(MoveAction(parameters=roles.get("move")))
    runtime.add(SocialMoveAction(parameters=roles.get("social_move")))
    runtime.add(ProxemicMoveAction(parameters=roles.get("proxemic_move")))
    for cls in ELEVATOR_ACTIONS.values():
        runtime.add(cls())
    check_goal_objects(mission, [*kb.instances(), *domain.constants])
    check_implementations(mission, lambda name: name in runtime.components
                          or name in runtime.registry)
    executive = Executive(kb, domain, max_replans=8)
    runtime.add(executive)
    machine = MissionMachine(mission, knowledge_base=kb)
    runtime.add(machine)
    return machine


def run_challenge(path: str | Path, seed: int = 0, out: str | Path | None = None,
                  faults: tuple[str, ...] = (), echo: TextIO | None = None,
                  figures: bool = True, time_limit: float | None = None,
                  split: bool = False, world: str = "helpful",
                  ros: Any = None) -> ChallengeResult:
    """Run the challenge in ``path`` once and score it.

    Args:
        path: a challenge directory (with config.yaml) or its config file.
        seed: varies people, moods, noise; the same seed gives the same run.
        out: directory for the report files (nothing is written when None).
        faults: fault variants to inject on top of the config's.
        echo: where to print live progress and the score table (None: silent).
        figures: draw trajectory.png and graph.png (when ``out`` is given).
        time_limit: seconds of simulated time; the config's (SciRoc: 300) when None.
        split: run the people detector in a second process, in lockstep over zenoh
            (:mod:`cogarch.transport.lockstep`); the same seed gives the same run.
        world: ``helpful`` (default) or ``less_helpful``
            (:func:`cogarch.elevator.world.build_world`).
        ros: a :class:`cogarch.ros.session.RosOptions`: record the run as a ROS 2 bag,
            serve it live to Foxglove, pace it to real time (None: none of these).

    Raises:
        ConfigError: bad input files (before anything runs).
    """
    started = time.perf_counter()
    config = load_config(path, time_limit)
    sworld = build_world(config, seed, faults, world)
    runtime, world, machine = build_runtime(config, sworld, echo)
    split_run = None
    if split:
        from cogarch.transport.lockstep import SplitPeopleDetector

        # The config's ``transport:`` section (certificates, access control), if it has one.
        config_file = Path(path) / "config.yaml" if Path(path).is_dir() else Path(path)
        split_run = SplitPeopleDetector(runtime, settings=config.transport,
                                        settings_file=config_file)
    if echo is not None:
        print(f"cogarch run: {config.directory} seed {seed}, {sworld.world.replace('_', ' ')} world"
              + (f", faults {', '.join(sworld.faults)}" if sworld.faults else ""), file=echo)
    ros_session = None
    if ros is not None:  # before the run: a bag that cannot be written is bad input
        from cogarch.ros.session import attach

        ros_session = attach(runtime, ros)
    try:
        failure = drive_mission(runtime, machine, config)
    finally:
        if split_run is not None:
            split_run.close()
        ros_summary = ros_session.close() if ros_session is not None else None
    failure = failure or _mission_failure(runtime, machine, config)
    score = score_run(_record(runtime, world, machine, config, failure))
    wall = time.perf_counter() - started
    report = _report(runtime, world, machine, config, sworld, score, wall)
    if ros_summary is not None:
        report["ros"] = ros_summary
    result = ChallengeResult(score, report, Path(out) if out else None, runtime, world)
    if out is not None:
        result.files = write_outputs(result, config, figures)
        report["wall_time_s"] = round(time.perf_counter() - started, 3)
        Path(result.files["report"]).write_text(json.dumps(report, indent=2, default=_json))
    if echo is not None:
        print(score.table(), file=echo)
        loc = report["localization"]
        if "position_error_m" in loc and loc["mode"] != "perfect":
            pos, head = loc["position_error_m"], loc["heading_error_deg"]
            print(f"localisation ({loc['mode'].replace('_', ' ')}): position error mean "
                  f"{pos['mean']:.3f} m, max {pos['max']:.3f} m, final {pos['final']:.3f} m; "
                  f"heading mean {head['mean']:.1f} deg, max {head['max']:.1f} deg", file=echo)
        print(f"sim time {report['sim_time_s']:.1f} s, wall time {report['wall_time_s']:.1f} s"
              + (f"; report in {out}" if out else ""), file=echo, flush=True)
    return result


def drive_mission(runtime: Any, machine: Any, config: ChallengeConfig) -> str | None:
    """Run the mission until it finishes or its time limit (plus a second) is up; a crash is
    a failed run with its reason (returned), never a traceback. In one process and on a
    robot alike; the caller closes what it opened."""
    try:
        runtime.activate(machine.name)
        runtime.run(duration=config.time_limit + 1.0, until=lambda: machine.finished)
    except Exception as exc:  # noqa: BLE001 - a crash is a failed run with its reason
        return "the run crashed: " + "".join(
            traceback.format_exception_only(type(exc), exc)).strip()
    return None


def _mission_failure(runtime: Any, machine: Any, config: ChallengeConfig) -> str | None:
    """Why the mission did not succeed, from the mission's own records (None: it did)."""
    if machine.failed:
        return f"the mission component failed: {machine.failure_reason}"
    if machine.outcome is None:
        return f"the mission did not finish within {config.time_limit:g} s"
    if machine.outcome == "succeeded":
        return None
    executive = runtime.components.get("executive")
    if machine.outcome == "timed_out":
        # Where the mission was stuck and the last thing that went wrong there.
        entered = [e.state.split("/")[-1] for e in machine.log.of_kind("state_entered")]
        stuck = next((s for s in reversed(entered) if s not in ("timed_out", "challenge")), "?")
        trace = getattr(executive, "trace", []) if executive is not None else []
        last = next((r["reason"] for r in reversed(trace)
                     if r.get("event") == "replan" and r.get("attempt", 0) > 0), "")
        return (f"time limit of {config.time_limit:g} s reached in state '{stuck}'"
                + (f" (last replan: {last})" if last else ""))
    reason = getattr(executive, "outcome_reason", "") if executive is not None else ""
    failed_states = [e for e in machine.log.of_kind("outcome") if "failed" in e.detail]
    where = failed_states[-1].state.split("/")[-1] if failed_states else "?"
    return f"mission ended '{machine.outcome}' in state '{where}'" + (
        f": {reason}" if reason else "")


# ------------------------------------------------------------------------------ scoring
def _record(runtime: Any, world: World, machine: Any, config: ChallengeConfig,
            failure: str | None) -> MissionRecord:
    history = world.history
    t = np.array([s.t for s in history])
    robot = Trajectory(t, np.array([s.robot[0] for s in history]),
                       np.array([s.robot[1] for s in history]),
                       np.array([s.robot[2] for s in history]))
    robot_floor = np.array([s.robot[5] for s in history])
    cab = world.elevator
    assert cab is not None
    in_cab = np.array([cab.inside(s.robot[0], s.robot[1]) for s in history])
    people, floors = [], {}
    for i, person in enumerate(world.people):
        states = [s.people[i] for s in history]
        people.append(PersonTrack(person.id, t, np.array([p.x for p in states]),
                                  np.array([p.y for p in states]), [p.mood for p in states],
                                  person.radius))
        floors[person.id] = np.array([p.floor for p in states])
    # The truth to score against comes from the data hub, never from the robot's belief.
    target = DataHub.load(config.shop_list).target_floor()
    ask_floor = runtime.components["ask_floor"]
    recognitions = [FloorRecognition(tt, heard, int(robot_floor[min(np.searchsorted(t, tt),
                                                                     len(t) - 1)]))
                    for tt, heard in ask_floor.recognitions if heard == target]
    end = world.waypoints.get("wp_end")
    end_reached = bool(end is not None and machine.outcome == "succeeded"
                       and math.hypot(robot.x[-1] - end[0], robot.y[-1] - end[1]) <= 0.5)
    spec = config.scenario.elevator
    assert spec is not None
    x1, y1, x2, y2 = spec.door
    door_y = 0.5 * (y1 + y2)
    doorway = (min(x1, x2), door_y - 0.5, max(x1, x2), door_y + 0.5)
    # The cab and the metre in front of its door: getting in and out is close by design.
    elevator_area = (spec.cab[0] - 0.3, spec.cab[1], spec.cab[2] + 0.3, door_y + 1.0)
    recorder = runtime.components["mission_recorder"]
    said = " ".join(u.text.lower() for u in world.transcript if u.speaker == "robot")
    trace = runtime.components["executive"].trace
    succeeded = {r["action"].strip("()").split()[0] for r in trace
                 if r.get("event") == "outcome" and r.get("outcome") == "succeeded"}
    acts = {
        "announce_goal": f"going to floor {target}" in said,
        "ask_press": "ask_press" in succeeded,
        "ask_floor": bool(ask_floor.recognitions),
        "ask_exit": "let me exit" in said and "exit_elevator" in succeeded,
    }
    return MissionRecord(
        robot=robot, robot_floor=robot_floor, robot_in_cab=in_cab, people=people,
        people_floor=floors, robot_radius=world.robot.radius, target_floor=int(target),
        doorway=doorway, elevator_area=elevator_area, floor_recognitions=recognitions,
        end_reached=end_reached, detected_people=recorder.detected,
        observable_people=recorder.observable, dialogue_acts=acts,
        sim_time_s=float(world.time), failure=failure)


def _report(runtime: Any, world: World, machine: Any, config: ChallengeConfig,
            sworld: SciRocWorld, score: Score, wall: float) -> dict[str, Any]:
    executive = runtime.components["executive"]
    trace = executive.trace
    replans = [r for r in trace if r.get("event") == "replan" and r.get("attempt", 0) > 0]
    report = score.to_dict()
    report.update({
        "seed": sworld.seed,
        "world": sworld.world,
        "wrong_floor_rate": round(sworld.wrong_floor_rate, 3),
        "faults": list(sworld.faults),
        "target_floor": DataHub.load(config.shop_list).target_floor(),
        "target_floor_believed": machine.blackboard.get("target_floor"),
        "goal_shop": machine.blackboard.get("goal_shop"),
        "mission_outcome": machine.outcome,
        "replans": len(replans),
        "replan_reasons": [{"time": r["time"], "reason": r["reason"]} for r in replans],
        "plan_trace": trace,
        "states": [{"time": round(e.time, 3), "state": e.state.split("/")[-1]}
                   for e in machine.log.of_kind("state_entered")],
        "passengers": [{"id": p.id, "destination": p.destination, "state": p.state}
                       for p in runtime.components["elevator_passengers"].passengers.values()],
        "sim_time_s": round(float(world.time), 3),
        "wall_time_s": round(wall, 3),
        "collisions_counted_by_simulator": world.collisions,
        "localization": _localization_report(runtime, sworld),
        "log": [line.line() for line in runtime.log_lines],  # the components' self.log lines
    })
    return report


def _localization_report(runtime: Any, sworld: SciRocWorld) -> dict[str, Any]:
    """How the robot knew its pose, and how far its estimate was from the truth."""
    report: dict[str, Any] = {"mode": sworld.localization,
                              **runtime.components["localization_recorder"].summary()}
    skill = runtime.components.get("localization")
    if skill is not None:
        report["status"] = skill.status
        report["events"] = [{"time": round(t, 3), "floor": floor, "status": status,
                             "reason": reason} for t, floor, status, reason in skill.events]
    return report


def _json(value: Any) -> Any:
    if hasattr(value, "tolist"):
        return value.tolist()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return str(value)


# ------------------------------------------------------------------------------ outputs
def write_outputs(result: ChallengeResult, config: ChallengeConfig,
                  figures: bool = True) -> dict[str, str]:
    """Write report.json, transcript.txt and (with ``figures``) trajectory.png, graph.png."""
    assert result.out is not None and result.runtime is not None and result.world is not None
    out = result.out
    out.mkdir(parents=True, exist_ok=True)
    files = {"report": str(out / "report.json"), "transcript": str(out / "transcript.txt")}
    (out / "report.json").write_text(json.dumps(result.report, indent=2, default=_json))
    result.runtime.components["dialogue"].write_transcript(out / "transcript.txt") \
        if "dialogue" in result.runtime.components else (out / "transcript.txt").write_text("")
    if figures:
        from cogarch.knowledge_graph.export import draw_png

        files["trajectory"] = str(draw_trajectory(result.world, out / "trajectory.png",
                                                  f"SciRoc E04, seed {result.report['seed']}: "
                                                  f"{result.score.outcome}"))
        draw_png(result.runtime.graph, out / "graph.png", title="knowledge graph at the end")
        files["graph"] = str(out / "graph.png")
    return files


def draw_trajectory(world: World, path: Path, title: str) -> Path:
    """One panel per floor the robot was on: map, named waypoints, the robot's path, people's
    trails and zones where each was when the robot came nearest
    (:func:`cogarch.evaluation.plots.draw_world_run`)."""
    from cogarch.evaluation.plots import draw_world_run

    return draw_world_run(world, path, title)


def main_run(path: str, seed: int, out: str | None, faults: tuple[str, ...],
             quiet: bool = False, split: bool = False, world: str = "helpful",
             ros: Any = None) -> int:
    """The ``cogarch run`` command's body: exit 0 on success, 1 on a failed run."""
    result = run_challenge(path, seed, out, faults, echo=None if quiet else sys.stdout,
                           split=split, world=world, ros=ros)
    if not result.success and not quiet:
        print(f"failed: {result.score.reason}", file=sys.stdout)
    return 0 if result.success else 1
