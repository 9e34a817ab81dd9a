"""The simulator served as a ROS 2 robot over DDS (what Gazebo's ROS bridge does for Gazebo).

:class:`SimRobotServer` steps a :class:`~cogarch.sim.world.World` at ``rate`` times real time
and, every step, obeys the latest ``cmd_vel``, publishes ``scan``, ``odom``, ``/tf``
(``map -> odom`` and ``odom -> base_link``) and ``/clock`` (rosgraph_msgs/Clock, simulated time,
for ``use_sim_time``), and at the start the latched ``map``. What is said on ``say`` goes
to the world's people; what they say comes out on ``heard``. Names, types and QoS are the
robot adapter's (:class:`~cogarch.ros.ros2_robot.RobotTopics`), so ``cogarch mission
--adapter ros2`` drives it exactly as it would drive a real robot.

With a camera (:class:`~cogarch.sim.camera.SimCamera`, on by default in ``cogarch sim
--ros2``) it renders an RGB-D head camera at ``camera_rate_hz`` simulated frames a second:
``camera/image_raw`` (rgb8), ``camera/depth/image_raw`` (32FC1 metres, registered to the
image), ``camera/camera_info``, and the camera's mount on ``/tf_static`` (``base_link ->
camera_link -> camera_optical_frame``), for a mission's camera people sensor. What its
people sensor sees goes out too, as what it is, the sensor's detections (cogarch_msgs/
PersonObservationArray on ``people/observations``, in ``base_link``, with the mood read), and
the people on the robot's floor with their names on ``people/names`` (the ground truth that
stands in for a face recogniser, as in one process). Speech goes both ways with speaker and
addressee as well (cogarch_msgs/Utterance on ``speech/said`` and ``speech/heard``, beside
the plain ``say`` and ``heard``). See docs/ros2.md.
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass
from typing import Any

from cogarch.knowledge_graph.transforms import Transform
from cogarch.ros import conversions as conv
from cogarch.ros.messages import TYPES, stamp
from cogarch.observations import PersonObservation
from cogarch.ros.ros2_robot import RobotTopics, SpeechMerge


@dataclass
class ServeResult:
    """What a served run did: simulated and wall seconds, steps, commands obeyed, the robot's
    final true pose and its collisions."""

    sim_time: float
    wall_time: float
    steps: int
    commands: int
    pose: tuple[float, float, float]
    collisions: int
    late_steps: int


class SimRobotServer:
    """Serves one simulated world's robot on DDS.

    Args:
        world: the world (its scenario's ``simulation.rate_hz`` is the step rate).
        node: the DDS node (domain, namespace).
        topics: topic names (the adapter's defaults).
        rate: simulated seconds per wall second (1: real time).
        base_frame: the robot's base frame.
        behaviour: a runtime of sim-side components (the elevator's passengers and faults)
            ticked after every world step up to the world's time, or None.
        people_rate_hz: people-sensor frames per simulated second (the people skill's rate).
        camera: the simulated RGB-D camera (:class:`~cogarch.sim.camera.SimCamera`), or None
            for no camera topics.
        camera_rate_hz: camera frames per simulated second (rounded to a whole number of
            world steps).
    """

    def __init__(self, world: Any, node: Any, topics: RobotTopics | None = None, *,
                 rate: float = 1.0, base_frame: str = "base_link", behaviour: Any = None,
                 people_rate_hz: float = 10.0, camera: Any = None,
                 camera_rate_hz: float = 5.0) -> None:
        from cogarch.errors import ConfigError

        if not (math.isfinite(rate) and rate > 0):
            raise ConfigError(f"expected a rate > 0 (simulated seconds per wall second), "
                              f"got {rate}", key="--rate")
        if camera is not None and not (math.isfinite(camera_rate_hz)
                                       and 0 < camera_rate_hz <= world.scenario.rate_hz):
            raise ConfigError(f"expected a camera rate > 0 and at most the simulation's "
                              f"{world.scenario.rate_hz:g} Hz, got {camera_rate_hz:g}",
                              key="--camera-rate")
        self.world = world
        self.node = node
        self.topics = topics or RobotTopics()
        self.rate = float(rate)
        self.base_frame = base_frame
        t = self.topics
        self._scan = node.writer(t.scan, "sensor_msgs/msg/LaserScan", "sensor_data")
        self._odom = node.writer(t.odom, "nav_msgs/msg/Odometry", "sensor_data")
        self._tf = node.writer(t.tf, "tf2_msgs/msg/TFMessage", "tf")
        self._map = node.writer(t.map, "nav_msgs/msg/OccupancyGrid", "latched")
        self._clock = node.writer("/clock", "rosgraph_msgs/msg/Clock", "default")
        self._heard = node.writer(t.heard, "std_msgs/msg/String", "default")
        self._speech_heard = node.writer(t.speech_heard, "cogarch_msgs/msg/Utterance", "default")
        self._observations = node.writer(t.people_observations,
                                         "cogarch_msgs/msg/PersonObservationArray", "sensor_data")
        self._names = node.writer(t.people_names, "cogarch_msgs/msg/PersonObservationArray",
                                  "default")
        self._cmd_vel = node.reader(t.cmd_vel, "geometry_msgs/msg/Twist", "default")
        self._say = node.reader(t.say, "std_msgs/msg/String", "default")
        self._said = node.reader(t.speech_said, "cogarch_msgs/msg/Utterance", "default")
        self._speech = SpeechMerge()
        self.behaviour = behaviour
        self._people_every = max(1, round(world.scenario.rate_hz / people_rate_hz))
        self.camera = camera
        self.frames = 0
        self.render_seconds = 0.0
        if camera is not None:
            camera.prepare()  # the people's pictures: never inside the paced loop
            self._camera_every = max(1, round(world.scenario.rate_hz / camera_rate_hz))
            self._image = node.writer(t.image, "sensor_msgs/msg/Image", "sensor_data")
            self._depth = node.writer(t.depth, "sensor_msgs/msg/Image", "sensor_data")
            self._camera_info = node.writer(t.camera_info, "sensor_msgs/msg/CameraInfo",
                                            "sensor_data")
            self._tf_static = node.writer(t.tf_static, "tf2_msgs/msg/TFMessage", "latched")
        self.commands = 0
        self.steps = 0
        self.late_steps = 0
        self.last_command_wall: float | None = None
        self._t0 = world.time
        self._dt = 1.0 / world.scenario.rate_hz

    def publish_map(self) -> None:
        """The latched map (and the camera's mount on ``/tf_static``, latched too)."""
        self._map.write(conv.occupancy_grid_msg(self.world.occupancy_map, self.world.time))
        if self.camera is not None:
            spec, now = self.camera.spec, self.world.time
            self._tf_static.write(conv.tf_message([
                conv.transform_stamped(self.base_frame, spec.frame, spec.mount(), now),
                conv.transform_stamped(spec.frame, spec.optical_frame, OPTICAL_FROM_BODY, now)]))

    def publish_camera(self) -> None:
        """Render the camera now; write depth and camera_info before the image (a reader
        pairs each image with the newest depth)."""
        from cogarch.sim.camera import figures

        world, camera = self.world, self.camera
        spec, now = camera.spec, world.time
        started = time.perf_counter()
        frame = camera.render(world.plan(world.robot.floor), world.robot.pose,
                              figures(world.people, world.robot.floor), now)
        self.render_seconds += time.perf_counter() - started
        self.frames += 1
        self._depth.write(conv.image_msg(frame.depth, now, spec.optical_frame))
        self._camera_info.write(conv.camera_info_msg(spec.intrinsics(), spec.width, spec.height,
                                                     now, spec.optical_frame))
        self._image.write(conv.image_msg(frame.rgb, now, spec.optical_frame))

    def step(self) -> None:
        """Obey the commands that arrived, advance one step, publish the sensing."""
        world = self.world
        twists = self._cmd_vel.take()
        if twists:
            last = twists[-1]
            world.robot.command(float(last.linear.x), float(last.angular.z))
            self.commands += len(twists)
            self.last_command_wall = time.perf_counter()
        said = self._said.take()
        rich, plain = self._speech.merge(said, [m.data for m in self._say.take()])
        for message in rich:
            world.say(message.text, self._listener(message))
        for text in plain:
            world.say(text)
        self.steps += 1
        world.advance_to(self._t0 + self.steps * self._dt)  # no rounding piles up
        if self.behaviour is not None:  # people react in the same step as the world
            clock = self.behaviour.clock
            self.behaviour.run(duration=world.time + 1e-9 - clock.now())
        self.publish()

    def _listener(self, message: Any) -> str | None:
        """Who hears an utterance meant for someone: the person of that name, else the one
        standing where the voice is aimed (within a metre, on the robot's floor), else
        whoever is in earshot (as :class:`cogarch.elevator.run.AddressingRobot`)."""
        world = self.world
        if message.to in world.people_by_id:
            return message.to
        if not message.aimed:
            return None
        best, best_d = None, 1.0
        for person in world.people:
            if person.floor != world.robot.floor:
                continue
            d = math.hypot(person.x - message.at.x, person.y - message.at.y)
            if d < best_d:
                best, best_d = person.id, d
        return best

    def publish(self) -> None:
        world = self.world
        now = world.time
        robot = world.robot
        self._clock.write(_clock_msg(now))
        scan = world.laser_scan()
        if scan is not None:
            self._scan.write(conv.scan_msg(scan))
        odom_base = Transform.from_2d(*robot.odom_pose)
        map_odom = Transform.from_2d(robot.x, robot.y, robot.yaw) * odom_base.inverse()
        self._tf.write(conv.tf_message([
            conv.transform_stamped("map", "odom", map_odom, now),
            conv.transform_stamped("odom", self.base_frame, odom_base, now)]))
        self._odom.write(conv.odometry_msg(now, robot.odom_pose, robot.v, robot.w,
                                           child=self.base_frame))
        for utterance in world.heard():
            # The twin with the speaker first (a listener with both counts it once).
            self._speech_heard.write(conv.utterance_msg(utterance.text, now,
                                                        speaker=utterance.speaker))
            self._heard.write(TYPES.String(data=utterance.text))
        if self.camera is not None and self.steps % self._camera_every == 0:
            self.publish_camera()
        if self.steps % self._people_every == 0:
            self._observations.write(conv.person_observations_msg(
                world.observe_people(), now, self.base_frame))
            here = [PersonObservation((p.x, p.y, 0.0), "map", now, extra={"name": p.id})
                    for p in world.people if p.floor == robot.floor]
            self._names.write(conv.person_observations_msg(here, now, "map"))

    def serve(self, duration: float | None = None, until: Any = None,
              echo: Any = None) -> ServeResult:
        """Step until ``duration`` simulated seconds pass (None: until interrupted) or
        ``until()`` is true, paced to ``rate`` times real time (a step that takes longer
        than its share is counted in ``late_steps``, never skipped: the world stays
        deterministic in its steps, not in when commands arrive)."""
        world = self.world
        dt = 1.0 / world.scenario.rate_hz
        self.publish_map()
        self.publish()
        start_sim, start_wall = world.time, time.perf_counter()
        end = None if duration is None else start_sim + duration
        try:
            while end is None or world.time < end - 1e-9:
                if until is not None and until():
                    break
                self.step()
                due = start_wall + (world.time - start_sim) / self.rate
                delay = due - time.perf_counter()
                if delay > 0:
                    time.sleep(delay)
                elif delay < -dt / self.rate:
                    self.late_steps += 1
        except KeyboardInterrupt:
            if echo is not None:
                print("interrupted", file=echo)
        robot = world.robot
        return ServeResult(world.time - start_sim, time.perf_counter() - start_wall,
                           self.steps, self.commands, (robot.x, robot.y, robot.yaw),
                           world.collisions, self.late_steps)


def _optical_from_body() -> Transform:
    """camera_link (x forward, y left, z up) -> its optical frame (x right, y down, z
    forward), REP 103's rotation."""
    return Transform.from_xyz_rpy((0.0, 0.0, 0.0), (-math.pi / 2, 0.0, -math.pi / 2))


OPTICAL_FROM_BODY = _optical_from_body()


def _clock_msg(t: float) -> Any:
    from cogarch.ros.messages import typestore

    return typestore().types["rosgraph_msgs/msg/Clock"](clock=stamp(t))


def main_serve(scenario: str, *, seed: int | None, domain_id: int | None, namespace: str,
               rate: float, duration: float | None, loopback: bool = False,
               out: str | None = None, node_factory: Any = None,
               faults: tuple[str, ...] = (), world_kind: str = "helpful",
               camera: Any = None, camera_rate_hz: float = 5.0) -> int:
    """``cogarch sim SCENARIO --ros2``: serve until ``duration`` or Ctrl-C; exit 0.
    ``node_factory`` makes another node than a DDS one (ROS 1: ``--ros1``). A challenge
    directory (``examples/elevator_challenge``) serves that challenge's seeded arena with its
    passengers, ``faults`` and ``world_kind`` (:mod:`cogarch.elevator.served`). ``camera``
    (a :class:`~cogarch.sim.camera.CameraSpec`, None: no camera) serves an RGB-D camera at
    ``camera_rate_hz``."""
    import json
    from pathlib import Path

    from cogarch.elevator.served import ground_truth, is_challenge, served_challenge
    from cogarch.ros.dds import DdsNode, check_domain_id, default_domain_id
    from cogarch.sim.scenario import load_scenario
    from cogarch.sim.world import World

    if node_factory is None:
        domain = default_domain_id() if domain_id is None else check_domain_id(domain_id)
    behaviour = config = None
    if is_challenge(scenario):
        world, behaviour, config = served_challenge(scenario, 0 if seed is None else seed,
                                                    faults, world_kind)
    else:
        if faults or world_kind != "helpful":
            from cogarch.errors import ConfigError

            raise ConfigError("--fault and --world are for a challenge directory "
                              "(e.g. examples/elevator_challenge), not a scenario",
                              key="--fault" if faults else "--world")
        world = World.from_scenario(load_scenario(scenario), seed)
    node = DdsNode(domain, namespace, loopback=loopback) if node_factory is None \
        else node_factory()
    try:
        from cogarch.sim.camera import SimCamera

        server = SimRobotServer(world, node, rate=rate, behaviour=behaviour,
                                camera=None if camera is None else SimCamera(camera),
                                camera_rate_hz=camera_rate_hz)
    except BaseException:
        node.close()
        raise
    print(f"cogarch sim: serving '{world.scenario.name}' as a ROS robot on {node.where}"
          f"{f', namespace {namespace}' if namespace else ''} at {rate:g}x real time "
          f"(sensing on {server._scan.topic}, {server._odom.topic}, {server._tf.topic}, "
          f"{server._map.topic}"
          f"{'' if server.camera is None else f', {server._image.topic}, {server._depth.topic}, {server._camera_info.topic} at {camera_rate_hz:g} Hz'}"
          f"; commands on {server._cmd_vel.topic})",
          file=sys.stderr, flush=True)
    import signal

    def stop(_signum: int, _frame: Any) -> None:
        raise KeyboardInterrupt  # SIGTERM (a test, a process manager) stops as Ctrl-C does

    previous = signal.signal(signal.SIGTERM, stop)
    try:
        result = server.serve(duration, echo=sys.stderr)
    finally:
        signal.signal(signal.SIGTERM, previous)
        node.close()
    x, y, yaw = result.pose
    print(f"served {result.sim_time:.1f} s simulated in {result.wall_time:.1f} s wall, "
          f"{result.commands} velocity commands, robot at ({x:.2f}, {y:.2f}, {yaw:.2f}), "
          f"{result.collisions} collisions, {result.late_steps} late steps"
          + ("" if not server.frames else
             f", {server.frames} camera frames ({1000 * server.render_seconds / server.frames:.0f} "
             "ms each to render)"), flush=True)
    if out is not None:
        folder = Path(out)
        folder.mkdir(parents=True, exist_ok=True)
        (folder / "served.json").write_text(json.dumps({
            "scenario": world.scenario.name, "sim_time": round(result.sim_time, 3),
            "wall_time": round(result.wall_time, 3), "steps": result.steps,
            "commands": result.commands, "pose": [round(v, 3) for v in result.pose],
            "collisions": result.collisions, "late_steps": result.late_steps,
            "distance": round(world.robot.distance_travelled, 3),
            **({} if config is None else ground_truth(world, behaviour, config))}, indent=1))
    return 0
