"""The elevator challenge's arena served as a ROS robot (``cogarch sim DIR --ros2``).

:func:`served_challenge` builds what :func:`cogarch.elevator.run.build_runtime` builds on the
simulator's side of one run: the seeded world (people, moods, the cab, its doors, the floors)
and the simulated people's behaviour (the passengers who ride, the injected faults) on a
runtime of their own, which :class:`~cogarch.ros.sim_server.SimRobotServer` ticks after every
world step. The robot's side is the mission run with ``cogarch run DIR --robot ros2``.

:func:`ground_truth` is what only this side knows, for ``served.json``: where the robot ended
and on which floor, whether that is the challenge's end point on the goal floor, collisions,
the passengers' states and everything said.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any


def is_challenge(path: str | Path) -> bool:
    """A challenge directory (with config.yaml) or its config.yaml, not a scenario."""
    path = Path(path)
    return (path.is_dir() and (path / "config.yaml").is_file()) or path.name == "config.yaml"


def served_challenge(path: str | Path, seed: int = 0, faults: tuple[str, ...] = (),
                     world: str = "helpful") -> tuple[Any, Any, Any]:
    """(world, sim-side runtime, config) of one seeded run of the challenge in ``path``.

    Raises:
        ConfigError: bad challenge files, an unknown fault or world.
    """
    from cogarch.clock import SimClock
    from cogarch.elevator.run import add_sim_behaviour
    from cogarch.elevator.world import build_world, load_config
    from cogarch.runtime import Runtime
    from cogarch.sim.world import World

    config = load_config(path)
    sworld = build_world(config, seed, faults, world)
    arena = World.from_scenario(sworld.scenario, sworld.seed)
    behaviour = Runtime(clock=SimClock(arena.time))
    add_sim_behaviour(behaviour, arena, sworld)
    return arena, behaviour, config


def ground_truth(world: Any, behaviour: Any, config: Any) -> dict[str, Any]:
    """What the served challenge's world says of the run (for served.json)."""
    from cogarch.elevator.datahub import DataHub

    robot = world.robot
    target = int(DataHub.load(config.shop_list).target_floor())
    end = world.waypoints.get("wp_end")
    at_end = end is not None and math.hypot(robot.x - end[0], robot.y - end[1]) <= 0.5
    riders = behaviour.components["elevator_passengers"]
    passengers = riders.passengers.values()
    return {
        "floor": int(robot.floor),
        "target_floor": target,
        "end_reached": bool(at_end and robot.floor == target),
        "passengers": [{"id": p.id, "destination": p.destination, "state": p.state}
                       for p in passengers],
        # Where everybody ended and what the passengers did when: a failed served run's
        # story (who stood where when the robot could not get out) without a recording.
        "people": {q.id: [round(q.x, 3), round(q.y, 3), int(q.floor)] for q in world.people},
        "passenger_log": [f"{t:.2f} {who}: {what}" for t, who, what in riders.log],
        "transcript": [f"{u.stamp:.2f} {u.speaker}: {u.text}" for u in world.transcript],
    }


__all__ = ["is_challenge", "served_challenge", "ground_truth"]
