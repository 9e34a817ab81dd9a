"""Which robot a run drives: the built-in simulator, or a ROS robot (``--adapter ros2``).

:class:`RobotLink` is what the run commands' options ask for; :meth:`RobotLink.make_runtime`
gives the runtime whose robot is the ROS 2 adapter, with the component that keeps its frames
in the graph, on a clock paced at the robot's rate (1: real time; a simulator served faster
than real time with ``--rate`` is driven at the same rate).
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass, field
from typing import Any

from cogarch.errors import ConfigError

#: The robots a run can drive.
ADAPTERS = ("sim", "ros2", "ros1")


@dataclass(frozen=True)
class RobotLink:
    """How to reach a robot that is not simulated in this process.

    Attributes:
        kind: ``ros2`` (DDS) or ``ros1`` (rospy, through the bridge process).
        domain_id: the ROS 2 domain id (None: ``ROS_DOMAIN_ID``, else 0).
        namespace: the robot's ROS namespace.
        rate: simulated seconds per wall second of the robot (1 for a real robot).
        loopback: keep DDS to 127.0.0.1 (a simulator on this machine; tests).
        sensor_timeout: wall seconds of silence on scan or odometry that stop navigation.
        wait: wall seconds to wait for the robot's first map, scan and odometry.
        topics: topic renames (setting -> ROS name).
        use_sim_time: the mission's clock is the robot's ``/clock``
            (:class:`~cogarch.ros.sim_time.RobotClock`), not the wall clock at ``rate``.
        people_source: where the mission's people come from
            (:data:`~cogarch.ros.ros2_robot.PEOPLE_SOURCES`): ``observations`` (a people
            node's detections, the served simulator's), ``camera`` (the robot's camera topics
            through the camera people pipeline, in this process) or ``none``.
        models_dir: the vision models cache for ``camera`` (None: the default cache).
    """

    kind: str = "ros2"
    domain_id: int | None = None
    namespace: str = ""
    rate: float = 1.0
    loopback: bool = False
    sensor_timeout: float = 1.0
    wait: float = 15.0
    topics: dict[str, str] = field(default_factory=dict)
    use_sim_time: bool = False
    people_source: str = "observations"
    models_dir: str | None = None

    def make_runtime(self, scenario: Any) -> tuple[Any, Any]:
        """(runtime, occupancy map) for a mission on this robot: the scenario gives only
        the waypoints; map, pose and sensing come from the robot.

        Raises:
            RosError: no DDS, or no map / scan / odometry from the robot in time.
        """
        from cogarch.clock import PacedClock, SimClock
        from cogarch.runtime import Runtime

        if self.kind == "ros1":
            from cogarch.ros.ros1_robot import make_ros1_robot

            robot, component = make_ros1_robot(self, scenario)
        else:
            from cogarch.ros.dds import DdsNode, check_domain_id, default_domain_id
            from cogarch.ros.ros2_robot import RobotTopics, Ros2Robot, Ros2RobotComponent

            domain = default_domain_id() if self.domain_id is None \
                else check_domain_id(self.domain_id)
            node = DdsNode(domain, self.namespace, loopback=self.loopback)
            topics = RobotTopics().with_overrides(self.topics)
            # The footprint and the people sensor's view are the site description's (a ROS
            # robot publishes neither).
            from cogarch.tier4_skills.people.field_of_view import SensorView

            sensor = view = None
            if self.people_source == "camera":
                # The camera stream through the video pipeline (people followed between
                # detector runs: over 10 fps on one thread), its view the camera's own.
                from cogarch.tier4_skills.people.camera_pipeline import video_pipeline
                from cogarch.tier4_skills.people.camera_sensor import CameraPeopleSensor

                try:
                    sensor = CameraPeopleSensor(video_pipeline(models_dir=self.models_dir))
                except BaseException:
                    node.close()
                    raise
            else:
                view = SensorView.from_spec(scenario.people_sensor)
            robot = Ros2Robot(node, topics, radius=scenario.robot.radius,
                              sensor_timeout=self.sensor_timeout, people_sensor=sensor,
                              people_sensor_view=view, people_source=self.people_source)
            component = Ros2RobotComponent(waypoints=dict(scenario.waypoints), wait=self.wait)
        try:
            occupancy = robot.occupancy_map(self.wait)
        except BaseException:
            robot.close()
            raise
        if self.use_sim_time:
            from cogarch.ros.sim_time import CLOCK_QOS, RobotClock

            clock: Any = RobotClock(robot.node.reader("/clock", "rosgraph_msgs/msg/Clock",
                                                      CLOCK_QOS), wait=self.wait)
            try:
                clock.now()  # the robot's time, or one clear error now
            except BaseException:
                robot.close()
                raise
        else:
            clock = PacedClock(SimClock(0.0), speed=self.rate)
        runtime = Runtime(clock=clock, robot=robot)
        runtime.add(component)
        runtime.activate(component.name)  # waits for the first scan and odometry
        return runtime, occupancy


def add_adapter_arguments(parser: argparse.ArgumentParser, flag: str = "--adapter") -> None:
    """``--adapter {sim,ros2,ros1}``, ``--namespace``, ``--domain-id`` and ``--rate``."""
    parser.set_defaults(adapter_flag=flag)  # errors name the flag this command has
    group = parser.add_argument_group("robot (default: the built-in simulator)")
    group.add_argument(flag, dest="adapter", choices=ADAPTERS, default="sim",
                       help="sim (default): the scenario's simulated robot in this process; "
                            "ros2: a ROS 2 robot over DDS (docs/ros2.md); ros1: a ROS 1 "
                            "robot through rospy")
    group.add_argument("--namespace", default="", metavar="NS",
                       help="the robot's ROS namespace (topics scan -> /NS/scan)")
    group.add_argument("--domain-id", type=int, default=None, metavar="N",
                       help="the ROS 2 domain id (default: $ROS_DOMAIN_ID, else 0)")
    group.add_argument("--robot-rate", type=float, default=1.0, metavar="X",
                       help="simulated seconds per wall second of the robot (1 for a real "
                            "robot; the --rate a simulator is served at)")
    group.add_argument("--use-sim-time", action="store_true",
                       help="take the mission's time from the robot's /clock (a simulator "
                            "served at any --rate), as a ROS node with use_sim_time does")
    group.add_argument("--people-source", choices=("observations", "camera", "none"),
                       default="observations",
                       help="where a ROS robot's people come from: observations (default; a "
                            "people node's detections on people/observations, as the served "
                            "simulator publishes), camera (its image, depth and camera_info "
                            "through the camera people pipeline here; needs the vision "
                            "models: cogarch models fetch) or none")
    group.add_argument("--loopback", action="store_true",
                       help="keep DDS on 127.0.0.1 (a simulator served on this machine "
                            "with --loopback)")


def robot_link(args: argparse.Namespace) -> RobotLink | None:
    """The RobotLink the parsed arguments ask for (None: the built-in simulator).

    Raises:
        ConfigError: a rate that is not > 0, or ROS options without a ROS robot.
    """
    kind = getattr(args, "adapter", "sim")
    rate = float(getattr(args, "robot_rate", 1.0))
    source = getattr(args, "people_source", "observations")
    if kind == "sim":
        if getattr(args, "namespace", "") or getattr(args, "domain_id", None) is not None \
                or getattr(args, "use_sim_time", False) or source != "observations":
            flag = getattr(args, "adapter_flag", "--adapter")
            raise ConfigError("--namespace, --domain-id, --use-sim-time and --people-source "
                              "are for a ROS "
                              f"robot: add {flag} ros2 (or ros1)", key=flag)
        return None
    if not rate > 0:
        raise ConfigError(f"expected a rate > 0, got {rate}", key="--robot-rate")
    sim_time = bool(getattr(args, "use_sim_time", False))
    if sim_time and rate != 1.0:
        raise ConfigError("--use-sim-time takes the robot's pace from /clock: leave out "
                          "--robot-rate", key="--robot-rate")
    if kind == "ros1" and source == "camera":
        raise ConfigError("--people-source camera is for a ROS 2 robot (--adapter ros2); the "
                          "ROS 1 bridge carries no camera topics", key="--people-source")
    return RobotLink(kind=kind, domain_id=getattr(args, "domain_id", None),
                     namespace=getattr(args, "namespace", ""), rate=rate,
                     loopback=bool(getattr(args, "loopback", False)), use_sim_time=sim_time,
                     people_source=source)
