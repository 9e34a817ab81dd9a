"""Two simulated robots and a watcher on one zenoh network, kept apart by namespaces.

    python examples/distributed/two_robots.py            # watcher + two robot processes

Each robot is its own process with its own world, runtime and knowledge graph, published
under the *same* name (``robot``) as every robot does. What keeps them apart is the namespace
``<domain>/<robot>/`` before every key (``0/robot_a/...``, ``0/robot_b/...``): neither robot
sees the other's graph, activation host or command key. The watcher (this process) opens
one session and one namespace view per robot, mirrors both graphs, and prints a JSON summary:
what each robot reported, and what the watcher saw of each (poses, people, feed health).

Robot ``robot_a`` crosses ``corridor.yaml`` past an unhappy person; ``robot_b`` crosses the
same corridor mirrored (start and goal swapped, a happy person). Everything listens and
connects on 127.0.0.1 only, multicast scouting off.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

from cogarch.knowledge_graph.graph import KnowledgeGraph
from cogarch.transport.graph_replication import GraphReplica, GraphReplication
from cogarch.transport.namespace import Namespaced
from cogarch.transport.zenoh_session import ZenohBus, loopback, pick_free_port

SCENARIO = Path(__file__).with_name("corridor.yaml")
ROBOTS = {"robot_a": {"flip": False, "mood": "negative"},
          "robot_b": {"flip": True, "mood": "positive"}}


def _scenario(flip: bool, mood: str):  # type: ignore[no-untyped-def]
    from cogarch.sim.scenario import parse_scenario

    text = SCENARIO.read_text().replace("mood: negative", f"mood: {mood}")
    if flip:  # drive the other way: start at the far end, face west
        text = (text.replace("start: [1.0, 1.5, 0.0]", "start: [11.0, 1.5, 3.1416]")
                .replace("end: [9.0, 1.5, 0.0]", "end: [3.0, 1.5, 3.1416]")
                .replace("position: [5.0, 2.3, 3.1416]", "position: [7.0, 2.3, 0.0]"))
    return parse_scenario(text, str(SCENARIO))


def run_robot(robot: str, port: int, speed: float, duration: float) -> dict:
    """One robot's process: simulator, people detector, navigation and social_move."""
    from cogarch.runtime import Runtime
    from cogarch.sim.adapter import SimulatedRobot, SimulatorComponent
    from cogarch.sim.world import World
    from cogarch.tier3_actions.social_move import SocialMoveAction
    from cogarch.tier4_skills.navigation.skill import NavigationSkill
    from cogarch.tier4_skills.people.skill import PeopleDetectorSkill
    from cogarch.transport.remote_robot import RobotFeed
    from cogarch.transport.shared_clock import PacedClock

    options = ROBOTS[robot]
    world = World.from_scenario(_scenario(options["flip"], options["mood"]))
    session = ZenohBus(robot, connect=[loopback(port)])
    with Namespaced(session, robot, domain=0, owns_bus=True) as bus:
        runtime = Runtime(clock=PacedClock(speed, start=world.time), robot=SimulatedRobot(world))
        # No controllers: nothing on the network may drive this robot.
        for component in (GraphReplication(bus, publish_as="robot"),
                          SimulatorComponent(world=world), RobotFeed(bus, streams=())):
            runtime.add(component)
            runtime.activate(component.name)
        runtime.add(PeopleDetectorSkill())
        runtime.add(NavigationSkill(occupancy_map=world.occupancy_map))
        action = runtime.add(SocialMoveAction())
        action.dispatch((robot, "start", "end"))
        runtime.activate("social_move", "example")
        runtime.run(duration=duration, until=lambda: action.done)
        summary = {"robot": robot, "status": action.feedback.status.name,
                   "sim_time": round(runtime.clock.now(), 2),
                   "end_pose": [round(v, 2) for v in world.robot.pose],
                   "people": {p: runtime.graph.node(p).get("mood")
                              for p in runtime.graph.nodes("person")}}
        runtime.deactivate("social_move", "example")
        time.sleep(0.3)  # let the watcher read the last changes
    return summary


def watch(speed: float, duration: float) -> dict:
    """The watcher: spawns both robots, mirrors both graphs from one session."""
    port = pick_free_port()
    with ZenohBus("watcher", listen=[loopback(port)]) as session:
        views = {robot: Namespaced(session, robot) for robot in ROBOTS}
        graphs = {robot: KnowledgeGraph() for robot in ROBOTS}
        replicas = {robot: GraphReplica(views[robot], graphs[robot], "robot") for robot in ROBOTS}
        children = {robot: subprocess.Popen(
            [sys.executable, __file__, "--role", robot, "--port", str(port),
             "--speed", str(speed), "--duration", str(duration)],
            stdout=subprocess.PIPE, text=True) for robot in ROBOTS}
        seen: dict[str, dict] = {r: {"poses": 0, "people": {}, "health": set()} for r in ROBOTS}
        try:
            while any(child.poll() is None for child in children.values()):
                for robot, replica in replicas.items():
                    replica.feed.wait(0.02)
                    replica.poll()
                    graph = graphs[robot]
                    seen[robot]["health"].add(replica.health)
                    if graph.has_node("base_link") or graph.parent_frame("base_link"):
                        seen[robot]["poses"] += 1
                        seen[robot]["last_pose"] = [round(v, 2) for v in graph.pose2d("base_link")]
                    for person in graph.nodes("person"):
                        seen[robot]["people"][person] = graph.node(person).get("mood")
            reports = {robot: json.loads(child.stdout.read() or "{}")  # type: ignore[union-attr]
                       for robot, child in children.items()}
        finally:
            for child in children.values():
                if child.poll() is None:
                    child.terminate()
                child.wait(10)
        watcher = {robot: {"last_pose": s.get("last_pose"), "people": s["people"],
                           "health_seen": sorted(s["health"]),
                           "writer_process": replicas[robot].feed.writer_process,
                           "snapshots": replicas[robot].feed.snapshots,
                           "dropped": sum(replicas[robot].feed.dropped.values())}
                   for robot, s in seen.items()}
        for replica in replicas.values():
            replica.close()
        for view in views.values():
            view.close()
    return {"robots": reports, "watcher": watcher}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--role", choices=["watcher", *ROBOTS], default="watcher")
    parser.add_argument("--port", type=int, default=None)
    parser.add_argument("--speed", type=float, default=4.0,
                        help="simulated seconds per real second")
    parser.add_argument("--duration", type=float, default=60.0, help="simulated seconds at most")
    args = parser.parse_args(argv)
    if args.role != "watcher":
        print(json.dumps(run_robot(args.role, args.port, args.speed, args.duration)))
        return 0
    started = time.monotonic()
    summary = watch(args.speed, args.duration)
    summary["wall_time_s"] = round(time.monotonic() - started, 2)
    print(json.dumps(summary, indent=2))
    ok = all(r.get("status") == "SUCCEEDED" for r in summary["robots"].values())
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
