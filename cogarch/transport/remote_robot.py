"""The robot adapter across processes: one process owns the robot, others use it over the bus.

The process that holds the robot adapter (the simulator or the real drivers) runs a
:class:`RobotFeed`, which publishes what its robot senses; another process gives its runtime a
:class:`RemoteRobot`, a RobotAdapter whose sensing comes from that feed and whose commands
(velocity, speech) are sent back to it. The robot's pose travels in the knowledge graph as
usual (``map -> odom -> base_link``, replicated by :mod:`graph_replication`). Keys, for the
robot's process ``P``::

    cogarch/robot/P/sensing    {"t": time, "people": [...], "scan": {...}, "heard": [...]}
    cogarch/robot/P/command    {"op": "velocity", "linear": v, "angular": w, "from": C}
                               | {"op": "say", "text": ..., "to": ..., "from": C}

A feed obeys only the controllers it is given (process ids; none by default: the robot does
not move for whoever can reach the bus) and only commands that pass their checks: a known
``op``, finite speeds within ``max_linear`` / ``max_angular``, text of bounded length. Anything
else is dropped, counted in :attr:`RobotFeed.refused` and logged once per reason. The
``from`` field is what the sender claims: only authentication (mutual TLS, with access
control giving the command key to the controller's certificate alone, docs/transport.md)
makes it true on a shared network.

Only the streams a feed is asked to forward are read from its robot: an adapter's
``people_observations()`` and ``heard()`` hand out each item once, so the process that reads
them remotely must be the only reader.
"""

from __future__ import annotations

import dataclasses
import json
import logging
import math
import threading
from collections import deque
from collections.abc import Sequence
from typing import Any

import numpy as np

from cogarch.components import Component
from cogarch.robot import LaserScan, Utterance
from cogarch.observations import PersonObservation
from cogarch.transport.bus import Bus, check_name
from cogarch.transport.graph_replication import to_json

ROBOT_PREFIX = "cogarch/robot"
STREAMS = ("people", "laser", "heard")
_MAX_COMMANDS = 100    # commands queued between two ticks; more are refused
_MAX_TEXT = 2000       # characters a remote 'say' may have

log = logging.getLogger(__name__)


def sensing_key(robot_process: str) -> str:
    return f"{ROBOT_PREFIX}/{check_name(robot_process, 'robot process id')}/sensing"


def command_key(robot_process: str) -> str:
    return f"{ROBOT_PREFIX}/{check_name(robot_process, 'robot process id')}/command"


def _finite(value: float) -> float | None:
    return value if math.isfinite(value) else None  # JSON has no inf: None is "no return"


def encode_observation(obs: PersonObservation) -> dict[str, Any]:
    data = dataclasses.asdict(obs)
    data["extra"] = {k: v for k, v in obs.extra.items()
                     if isinstance(v, (str, int, float, bool, type(None)))}
    return data


def decode_observation(data: dict[str, Any]) -> PersonObservation:
    data = dict(data)
    data["position"] = tuple(data["position"])
    if data.get("box") is not None:
        data["box"] = tuple(data["box"])
    return PersonObservation(**data)


class RobotFeed(Component):
    """Publishes this process's robot sensing for other processes and applies their commands.

    Args:
        bus: where to publish (as this bus's process id).
        streams: what to forward: any of ``"people"``, ``"laser"``, ``"heard"``.
        controllers: process ids whose commands are obeyed (none by default).
        max_linear, max_angular: largest speed commands accepted (m/s, rad/s); larger ones
            are refused, not clamped (a sender asking for more is wrong or hostile).
        name: component name (default ``robot_feed``).
        rate_hz: publications per second (the simulator's rate is a good choice).

    Attributes:
        refused: commands dropped, by reason.

    Raises:
        ValueError: an unknown stream.
    """

    name = "robot_feed"
    rate_hz = 20.0

    def __init__(self, bus: Bus, *, streams: Sequence[str] = ("people",),
                 controllers: Sequence[str] = (), max_linear: float = 1.0,
                 max_angular: float = 2.0, name: str | None = None,
                 rate_hz: float | None = None) -> None:
        super().__init__(name, rate_hz=rate_hz)
        unknown = sorted(set(streams) - set(STREAMS))
        if unknown:
            raise ValueError(f"robot_feed: unknown stream(s) {unknown}; known: {list(STREAMS)}")
        self.bus = bus
        self.streams = tuple(streams)
        self.controllers = frozenset(check_name(c, "controller process id") for c in controllers)
        self.max_linear = float(max_linear)
        self.max_angular = float(max_angular)
        self.refused: dict[str, int] = {}
        self._commands: deque[dict[str, Any]] = deque()
        self._lock = threading.Lock()
        self._handle: Any = None

    def on_activate(self) -> None:
        if self.runtime.robot is None:
            raise RuntimeError("robot_feed needs a robot adapter (Runtime(robot=...))")
        self._handle = self.bus.subscribe(command_key(self.bus.process_id), self._on_command)

    def step(self) -> None:
        robot = self.runtime.robot
        with self._lock:
            commands, self._commands = list(self._commands), deque()
        for command in commands:
            if command["op"] == "velocity":
                robot.send_velocity(float(command["linear"]), float(command["angular"]))
            else:
                robot.say(command["text"], command.get("to"))
        message: dict[str, Any] = {"t": self.now, "base_frame": robot.base_frame,
                                   "radius": robot.radius}
        if "people" in self.streams:
            message["people"] = [encode_observation(o) for o in robot.people_observations()]
        if "laser" in self.streams:
            scan = robot.laser_scan()
            message["scan"] = None if scan is None else {
                "ranges": [_finite(float(r)) for r in scan.ranges],
                "angle_min": scan.angle_min, "angle_increment": scan.angle_increment,
                "range_min": scan.range_min, "range_max": scan.range_max,
                "stamp": scan.stamp, "frame": scan.frame}
        if "heard" in self.streams:
            message["heard"] = [dataclasses.asdict(u) for u in robot.heard()]
        # to_json: sensors hand out numpy scalars (a numpy bool is not JSON to the json module).
        self.bus.publish(sensing_key(self.bus.process_id), to_json(message).encode())

    def on_deactivate(self) -> None:
        if self._handle is not None:
            self._handle.close()
            self._handle = None

    def _on_command(self, key: str, payload: bytes) -> None:
        try:
            command = json.loads(payload)
        except (ValueError, UnicodeDecodeError):
            command = None
        reason = self.check_command(command)
        with self._lock:
            if reason is None and len(self._commands) >= _MAX_COMMANDS:
                reason = f"more than {_MAX_COMMANDS} commands waiting"
            if reason is None:
                self._commands.append(command)
                return
            self.refused[reason] = self.refused.get(reason, 0) + 1
            first = self.refused[reason] == 1
        if first:
            log.warning("robot_feed '%s': refused a command: %s (further ones are counted)",
                        self.bus.process_id, reason)

    def check_command(self, command: Any) -> str | None:
        """Why ``command`` must not reach the robot, or None."""
        if not isinstance(command, dict):
            return "not a JSON object"
        sender = command.get("from")
        if sender not in self.controllers:
            return f"'{sender}' is not one of this robot's controllers {sorted(self.controllers)}"
        op = command.get("op")
        if op == "velocity":
            linear, angular = command.get("linear"), command.get("angular")
            for value, limit, what in ((linear, self.max_linear, "linear"),
                                       (angular, self.max_angular, "angular")):
                if isinstance(value, bool) or not isinstance(value, (int, float)) \
                        or not math.isfinite(value):
                    return f"{what} speed {value!r} is not a finite number"
                if abs(value) > limit:
                    return f"{what} speed {value} is beyond the limit {limit}"
            return None
        if op == "say":
            text, to = command.get("text"), command.get("to")
            if not isinstance(text, str) or len(text) > _MAX_TEXT:
                return f"'say' text is not a string of at most {_MAX_TEXT} characters"
            if to is not None and not isinstance(to, str):
                return "'say' addressee is not a string"
            return None
        return f"unknown command {op!r}"


class RemoteRobot:
    """A RobotAdapter for a robot that another process owns (through its :class:`RobotFeed`).

    ``people_observations()`` returns the people of the latest sensing message not returned
    yet (older unread frames are dropped: the tracker wants the current frame, not a backlog),
    ``heard()`` everything heard since the last call, ``laser_scan()`` the latest scan.

    Args:
        bus: the bus to the robot's process.
        robot_process: that process's id.
    """

    def __init__(self, bus: Bus, robot_process: str) -> None:
        self.bus = bus
        self.robot_process = robot_process
        self.base_frame = "base_link"
        self.radius = 0.0
        self.received = 0
        self.dropped = 0
        self._lock = threading.Lock()
        self._people: list[PersonObservation] | None = None
        self._scan: LaserScan | None = None
        self._heard: list[Utterance] = []
        self._command_key = command_key(robot_process)
        self._handle = bus.subscribe(sensing_key(robot_process), self._on_sensing)

    def send_velocity(self, linear: float, angular: float) -> None:
        self._command({"op": "velocity", "linear": float(linear), "angular": float(angular)})

    def say(self, text: str, to: str | None = None) -> None:
        self._command({"op": "say", "text": text, "to": to})

    def laser_scan(self) -> LaserScan | None:
        return self._scan

    def people_observations(self) -> list[PersonObservation]:
        with self._lock:
            people, self._people = self._people, None
        return people or []

    def heard(self) -> list[Utterance]:
        with self._lock:
            heard, self._heard = self._heard, []
        return heard

    def close(self) -> None:
        self._handle.close()

    def _command(self, command: dict[str, Any]) -> None:
        command["from"] = self.bus.process_id
        self.bus.publish(self._command_key, json.dumps(command).encode())

    def _on_sensing(self, key: str, payload: bytes) -> None:
        try:
            message = json.loads(payload)
            people = [decode_observation(p) for p in message.get("people", ())] \
                if "people" in message else None
            scan = message.get("scan")
            heard = [Utterance(**u) for u in message.get("heard", ())][:_MAX_COMMANDS]
            if scan is not None and not isinstance(scan.get("ranges"), list):
                raise TypeError("scan ranges are not a list")
        except (ValueError, TypeError, KeyError, AttributeError, UnicodeDecodeError) as exc:
            self.dropped += 1
            if self.dropped == 1:
                log.warning("remote robot '%s': dropped a malformed sensing message: %r "
                            "(further ones are counted)", self.robot_process, exc)
            return
        with self._lock:
            self.received += 1
            self.base_frame = message.get("base_frame", self.base_frame)
            self.radius = float(message.get("radius", self.radius))
            if people is not None:
                self._people = people
            if scan is not None:
                ranges = np.array([math.inf if r is None else r for r in scan.pop("ranges")])
                self._scan = LaserScan(ranges=ranges, **scan)
            self._heard.extend(heard)
            del self._heard[:-_MAX_COMMANDS]  # nobody reading: keep the latest only
