"""The simulator behind the RobotAdapter interface, and the component that steps it on the runtime clock."""

from __future__ import annotations

from typing import Any

from cogarch.components import Component
from cogarch.knowledge_graph.transforms import Transform
from cogarch.robot import LaserScan, Utterance
from cogarch.sim.scenario import Scenario, load_scenario
from cogarch.sim.world import World
from cogarch.observations import PersonObservation


class SimulatedRobot:
    """A RobotAdapter driving the simulated robot of a World.

    Args:
        world: the simulated world.
        base_frame: the robot's base frame name.
    """

    def __init__(self, world: World, base_frame: str = "base_link") -> None:
        self.world = world
        self.base_frame = base_frame
        self.radius = world.robot.radius
        self._observed_step = -1

    def send_velocity(self, linear: float, angular: float) -> None:
        """Command the base (clamped to the robot's speed limits); held until the next command."""
        self.world.robot.command(linear, angular)

    def laser_scan(self) -> LaserScan | None:
        return self.world.laser_scan()

    def people_observations(self) -> list[PersonObservation]:
        """The people sensor's frame for the current step; [] when called again in the same step."""
        if self._observed_step == self.world.steps:
            return []
        self._observed_step = self.world.steps
        return self.world.observe_people()

    def say(self, text: str, to: str | None = None) -> None:
        self.world.say(text, to)

    def heard(self) -> list[Utterance]:
        return self.world.heard()

    # ------------------------------------------------------------------- simulator extras
    def open_door(self, door_id: str) -> None:
        """Open a door the robot can open (a push-button door, a door it can handle).

        Raises:
            KeyError: unknown door.
            PermissionError: the robot cannot open this door (people must).
        """
        self.world.open_door(door_id, by="robot")

    def close_door(self, door_id: str) -> None:
        self.world.close_door(door_id, by="robot")

    @property
    def floor(self) -> int:
        """The floor the robot is on (ground truth; a real robot would have to ask)."""
        return self.world.robot.floor


class SimulatorComponent(Component):
    """Steps the world on the runtime's clock and keeps the robot's frames in the graph.

    Every step it writes ``map -> odom`` and ``odom -> base_link``: ``odom -> base_link`` is
    the (possibly drifting) odometry and ``map -> odom`` the correction that makes
    ``map -> base_link`` the true pose, as a perfect localiser would. With
    ``perfect_localization=False`` it leaves ``map -> odom`` to a localisation skill
    (:mod:`cogarch.tier4_skills.localization`), so that the robot side knows only its
    estimate; the world keeps the truth for the metrics. On activation it adds a node of type
    ``waypoint`` with a transform arc ``map -> <name>`` for every waypoint.

    Args:
        name: component name ("simulator").
        world: the world; by default the one behind ``runtime.robot`` (a SimulatedRobot).
        rate_hz: steps per simulated second (the scenario's ``simulation.rate_hz`` by default).
        perfect_localization: publish ``map -> odom`` from the true pose.
    """

    name = "simulator"
    rate_hz = 20.0

    def __init__(self, name: str | None = None, *, world: World | None = None,
                 rate_hz: float | None = None, perfect_localization: bool = True,
                 **kwargs: Any) -> None:
        if rate_hz is None and world is not None:
            rate_hz = world.scenario.rate_hz
        super().__init__(name, rate_hz=rate_hz, **kwargs)
        self._world = world
        self.perfect_localization = perfect_localization

    @property
    def world(self) -> World:
        if self._world is None:
            robot = self.runtime.robot
            if not isinstance(robot, SimulatedRobot):
                raise RuntimeError("the simulator component needs a world: pass world= or use a "
                                   f"runtime whose robot is a SimulatedRobot (got {robot!r})")
            self._world = robot.world
        return self._world

    def on_activate(self) -> None:
        world = self.world
        graph = self.graph
        for name, (x, y, yaw) in world.waypoints.items():
            if not graph.has_node(name):
                graph.add_node(name, "waypoint")
            graph.set_transform("map", name, Transform.from_2d(x, y, yaw), self.now)
        self.publish()

    def step(self) -> None:
        self.world.advance_to(self.now)
        self.publish()

    def publish(self) -> None:
        """Write the robot's frames for the current world state."""
        robot = self.world.robot
        base = self.runtime.robot.base_frame if isinstance(self.runtime.robot, SimulatedRobot) \
            else "base_link"
        odom_base = Transform.from_2d(*robot.odom_pose)
        stamp = self.now
        if self.perfect_localization:
            map_base = Transform.from_2d(robot.x, robot.y, robot.yaw)
            self.graph.set_transform("map", "odom", map_base * odom_base.inverse(), stamp)
        self.graph.set_transform("odom", base, odom_base, stamp)


def make_sim_runtime(scenario_or_world: Scenario | World | str, seed: int | None = None,
                     activate: bool = True, perfect_localization: bool = True
                     ) -> tuple[Any, World]:
    """A Runtime on a simulated clock whose robot is the simulated one, with the simulator active.

    Args:
        scenario_or_world: a World, a Scenario, or the path of a scenario YAML.
        seed: the world's seed (the scenario's when None; ignored for a World).
        activate: activate the "simulator" component (frames and waypoints are in the graph).
        perfect_localization: the simulator publishes ``map -> odom`` from the truth (False:
            a localisation skill must).

    Returns:
        (runtime, world).
    """
    from cogarch.clock import SimClock
    from cogarch.runtime import Runtime

    if isinstance(scenario_or_world, World):
        world = scenario_or_world
    else:
        scenario = scenario_or_world if isinstance(scenario_or_world, Scenario) \
            else load_scenario(scenario_or_world)
        world = World.from_scenario(scenario, seed)
    runtime = Runtime(clock=SimClock(world.time), robot=SimulatedRobot(world))
    runtime.add(SimulatorComponent(world=world, perfect_localization=perfect_localization))
    if activate:
        runtime.activate("simulator")
    return runtime, world
