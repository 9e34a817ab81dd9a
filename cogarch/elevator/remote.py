"""The elevator challenge on a robot reached over ROS (``cogarch run DIR --robot ros2``).

The same mission, executive, actions and skills as :func:`cogarch.elevator.run.run_challenge`,
on a :class:`~cogarch.ros.ros2_robot.Ros2Robot`: the map comes from the robot's ``/map``, the
pose from its tf and odometry, the laser from ``scan``, the people from its people sensor's
detections, speech goes out on ``say`` and comes back on ``heard``. The simulated people, the
cab and the doors are on the robot's side (``cogarch sim DIR --ros2`` serves them; see
:mod:`cogarch.elevator.served`), so is the seed.

What the robot knows of the building is the same as in one process: the PDDL problem, the
challenge's waypoints, the cab's geometry and timing (the elevator node), the data hub's shop
list. What it cannot have is the simulator's ground truth, so no SciRoc score is computed
here: the result is the mission's outcome and its records; the served simulator writes the
truth (where the robot ended, on which floor, collisions) to its ``served.json``.
"""

from __future__ import annotations

import json
import sys
import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, TextIO


@dataclass
class RemoteChallengeResult:
    """The mission's side of a run on a ROS robot.

    Attributes:
        outcome: the mission's outcome (``succeeded``, ``failed``, ``timed_out``...) or None
            when it did not finish.
        failure: why it did not succeed (None: it did).
        report: what report.json holds.
    """

    outcome: str | None
    failure: str | None
    report: dict[str, Any]
    out: Path | None = None
    runtime: Any = None
    files: dict[str, str] = field(default_factory=dict)

    @property
    def success(self) -> bool:
        return self.outcome == "succeeded"


def build_remote_runtime(config: Any, link: Any, echo: TextIO | None = None
                         ) -> tuple[Any, Any]:
    """Every tier on the robot ``link`` reaches; returns (runtime, mission machine).

    Raises:
        ConfigError: input files that do not fit together.
        RosError: no robot (no map, scan or odometry in time).
    """
    from cogarch.elevator.datahub import DataHub
    from cogarch.elevator.run import (SYNC_PREDICATES, SYNC_TYPES, MissionRecorder,
                                      _check_problem, _elevator_node, add_mission_side)
    from cogarch.knowledge_graph.kb_sync import KnowledgeGraphSync
    from cogarch.sim.identities import PersonIdentities
    from cogarch.tier1_fsm.mission_loader import load_mission
    from cogarch.tier2_planner.fragments import load_domain
    from cogarch.tier2_planner.knowledge_base import KnowledgeBase

    mission = load_mission(config.mission)
    domain = load_domain(mission.domain.sources)
    kb = KnowledgeBase(domain)
    kb.load_problem(config.problem)
    _check_problem(kb, config)
    hub = DataHub.load(config.shop_list)
    # Everything above is checked before the robot is reached: bad input fails at once.
    runtime, occupancy = link.make_runtime(config.scenario)
    try:
        KnowledgeGraphSync(kb, runtime.graph, types=SYNC_TYPES, predicates=SYNC_PREDICATES)
        _elevator_node(runtime.graph, config)
        machine = add_mission_side(runtime, config, mission, domain, kb, hub, occupancy,
                                   runtime.robot.radius)
        runtime.add(MissionRecorder(None, echo))
        runtime.activate("mission_recorder")
        if echo is not None:
            runtime.subscribe_log(lambda line: print(line.line(), file=echo, flush=True))
        # Names for the tracked people from what the robot's recogniser publishes (the served
        # simulator: its ground truth, as PersonIdentities reads it in one process).
        runtime.add(PersonIdentities(runtime.robot.recognised))
        runtime.activate("person_identities")
    except BaseException:
        runtime.robot.close()
        raise
    return runtime, machine


def run_challenge_on_robot(path: str | Path, link: Any, out: str | Path | None = None,
                           echo: TextIO | None = None, time_limit: float | None = None,
                           ros: Any = None) -> RemoteChallengeResult:
    """Run the challenge's mission on the robot ``link`` reaches
    (a :class:`~cogarch.ros.robot_link.RobotLink`), until it ends or the time limit
    (mission-clock seconds) passes. ``ros``: a :class:`cogarch.ros.session.RosOptions` to
    record the mission's side as a bag or serve it live (``realtime`` is the robot's own).

    Raises:
        ConfigError: bad input files (before the robot is reached).
        RosError: no robot.
    """
    from cogarch.elevator.run import _json, _mission_failure, drive_mission
    from cogarch.elevator.world import load_config

    started = time.perf_counter()
    config = load_config(path, time_limit)
    runtime, machine = build_remote_runtime(config, link, echo)
    if echo is not None:
        print(f"cogarch run: {config.directory} on a {link.kind.upper()} robot "
              f"({runtime.robot.node.where})", file=echo)
    ros_session = None
    if ros is not None:
        from cogarch.ros.session import attach

        ros_session = attach(runtime, replace(ros, realtime=False))
    try:
        failure = drive_mission(runtime, machine, config)
    finally:
        ros_summary = ros_session.close() if ros_session is not None else None
        runtime.robot.send_velocity(0.0, 0.0)  # leave the robot standing
        runtime.robot.close()
    failure = failure or _mission_failure(runtime, machine, config)
    report = _remote_report(runtime, machine, config, link, failure,
                            time.perf_counter() - started)
    if ros_summary is not None:
        report["ros"] = ros_summary
    result = RemoteChallengeResult(machine.outcome, failure, report,
                                   Path(out) if out else None, runtime)
    if out is not None:
        folder = Path(out)
        folder.mkdir(parents=True, exist_ok=True)
        dialogue = runtime.components.get("dialogue")
        (folder / "transcript.txt").write_text(
            "\n".join(dialogue.transcript_lines()) + "\n" if dialogue is not None else "")
        (folder / "report.json").write_text(json.dumps(report, indent=2, default=_json))
        result.files = {"report": str(folder / "report.json"),
                        "transcript": str(folder / "transcript.txt")}
    if echo is not None:
        print(f"mission outcome: {machine.outcome}" + (f" ({failure})" if failure else ""),
              file=echo)
        print(f"mission time {report['sim_time_s']:.1f} s, wall time {report['wall_time_s']:.1f} s"
              "; no SciRoc score here (the ground truth is the simulator's: its served.json)"
              + (f"; report in {out}" if out else ""), file=echo, flush=True)
    return result


def _remote_report(runtime: Any, machine: Any, config: Any, link: Any, failure: str | None,
                   wall: float) -> dict[str, Any]:
    from cogarch.elevator.datahub import DataHub

    trace = runtime.components["executive"].trace
    replans = [r for r in trace if r.get("event") == "replan" and r.get("attempt", 0) > 0]
    return {
        "robot": link.kind,
        "where": runtime.robot.node.where,
        "namespace": link.namespace,
        "mission_outcome": machine.outcome,
        "failure": failure,
        "target_floor": DataHub.load(config.shop_list).target_floor(),
        "target_floor_believed": machine.blackboard.get("target_floor"),
        "goal_shop": machine.blackboard.get("goal_shop"),
        "replans": len(replans),
        "replan_reasons": [{"time": r["time"], "reason": r["reason"]} for r in replans],
        "plan_trace": trace,
        "states": [{"time": round(e.time, 3), "state": e.state.split("/")[-1]}
                   for e in machine.log.of_kind("state_entered")],
        "sim_time_s": round(float(runtime.clock.now()), 3),
        "wall_time_s": round(wall, 3),
        "commands_sent": runtime.robot.commands_sent,
        "log": [line.line() for line in runtime.log_lines],
    }


def main_run_on_robot(path: str, link: Any, out: str | None, quiet: bool = False,
                      ros: Any = None) -> int:
    """``cogarch run DIR --robot ros2``: exit 0 when the mission succeeded, 1 otherwise."""
    result = run_challenge_on_robot(path, link, out, echo=None if quiet else sys.stdout,
                                    ros=ros)
    if quiet:
        print(f"mission outcome: {result.outcome}" + (f" ({result.failure})"
                                                      if result.failure else ""))
    return 0 if result.success else 1


__all__ = ["RemoteChallengeResult", "build_remote_runtime", "run_challenge_on_robot",
           "main_run_on_robot"]
