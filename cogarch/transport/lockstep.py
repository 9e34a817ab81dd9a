"""The people detector in another process, in lockstep with the robot's simulated clock.

A split run must give the same result as a run in one process, so the two processes cannot
drift: the robot's process owns the clock, and every tick of its ``people_detector`` is one
request/reply with the process that runs the real skill. Keys, for the tracker process ``T``::

    cogarch/lockstep/T/people_detector    queryable: {"op": "activate" | "step" | "deactivate"}

A request carries the tick's time, the people observations the robot sensed for this tick and
the transform arcs that place the observations' frames and the robot in the map (copied arc by
arc, so the tracker composes exactly the same matrices). The tracker process sets its clock to
that time, runs the unchanged :class:`PeopleDetectorSkill` hook and replies with what the hook
did to its graph (person nodes added, updated, removed; their ``map -> person`` arcs), which the
stand-in replays into the robot's graph before the tick ends. Nothing advances until the reply
is in: the tracker processes the batch of tick ``k`` before the robot's process goes past it.

In the robot's process::

    with SplitPeopleDetector(runtime) as split:   # spawns the tracker, adds the stand-in
        runtime.run(...)

The tracker process is ``python -m cogarch.transport.lockstep --connect L`` (spawned by
:class:`SplitPeopleDetector`); by default both listen and connect on 127.0.0.1 only, without
multicast scouting, and close their sessions on the way out. A challenge config's
``transport:`` section (mutual TLS, access control, namespace) is used by both processes.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import re
import subprocess
import sys
import threading
import time
from collections.abc import Iterable
from typing import Any

import numpy as np

from cogarch.components import Component
from cogarch.knowledge_graph.graph import GraphEvent, KnowledgeGraph
from cogarch.knowledge_graph.transforms import Transform
from cogarch.tier4_skills.people.field_of_view import SensorView
from cogarch.tier4_skills.people.skill import PeopleDetectorSkill, sensor_view_of
from cogarch.transport.bus import Bus, TransportError, check_name, process_token_expr
from cogarch.transport.graph_replication import to_json
from cogarch.transport.remote_robot import decode_observation, encode_observation

LOCKSTEP_PREFIX = "cogarch/lockstep"
TRACKER_PROCESS = "tracker"


def lockstep_key(host: str, component: str = "people_detector") -> str:
    return (f"{LOCKSTEP_PREFIX}/{check_name(host, 'tracker process id')}/"
            f"{check_name(component, 'component name')}")


# ------------------------------------------------------------------------- graph changes
def _tf(graph: KnowledgeGraph, parent: str, child: str) -> dict[str, Any]:
    transform, stamp = graph.transform(parent, child)
    return {"parent": parent, "child": child, "matrix": transform.matrix.tolist(), "stamp": stamp}


def frame_chains(graph: KnowledgeGraph, frames: Iterable[str]) -> list[dict[str, Any]]:
    """The transform arcs from the root down to each of ``frames`` (parents first)."""
    arcs: dict[str, dict[str, Any]] = {}
    for frame in frames:
        chain = []
        child = frame
        while (parent := graph.parent_frame(child)) is not None and child not in arcs:
            chain.append(_tf(graph, parent, child))
            child = parent
        for arc in reversed(chain):
            arcs[arc["child"]] = arc
    return list(arcs.values())


def _set_arc(graph: KnowledgeGraph, arc: dict[str, Any]) -> None:
    parent, child = arc["parent"], arc["child"]
    current = graph.parent_frame(child)
    if current is not None and current != parent:
        graph.remove_transform(current, child)
    graph.set_transform(parent, child, Transform(np.asarray(arc["matrix"], dtype=float)),
                        stamp=arc["stamp"])


class ChangeRecorder:
    """Records what happens to a graph while it listens, as changes another graph can replay."""

    def __init__(self, graph: KnowledgeGraph) -> None:
        self.graph = graph
        self.changes: list[dict[str, Any]] = []
        self._unsubscribe = graph.subscribe(self._on_event)

    def close(self) -> list[dict[str, Any]]:
        self._unsubscribe()
        return self.changes

    def _on_event(self, event: GraphEvent) -> None:
        if event.element == "node":
            if event.kind == "remove":
                self.changes.append({"op": "remove_node", "node": event.node})
            else:
                attrs = dict(event.attrs)
                node_type = attrs.pop("type")
                self.changes.append({"op": "node", "node": event.node, "type": node_type,
                                     "attrs": attrs})
        elif event.element == "transform":
            if event.kind == "remove":
                self.changes.append({"op": "remove_transform", "parent": event.source,
                                     "child": event.target})
            else:
                self.changes.append({"op": "transform",
                                     **_tf(self.graph, event.source, event.target)})
        else:
            raise TransportError(f"lockstep: the people detector wrote a text arc "
                                 f"{event.source} -{event.label}-> {event.target}, which the "
                                 f"stand-in does not replay")


def replay(graph: KnowledgeGraph, changes: Iterable[dict[str, Any]]) -> None:
    """Apply recorded changes to ``graph`` with the calls the skill made (same events)."""
    for change in changes:
        op = change["op"]
        if op == "node":
            graph.add_node(change["node"], change["type"], **change["attrs"])
        elif op == "remove_node":
            if graph.has_node(change["node"]):
                graph.remove_node(change["node"])
        elif op == "transform":
            _set_arc(graph, change)
        elif op == "remove_transform":
            graph.remove_transform(change["parent"], change["child"])
        else:
            raise TransportError(f"lockstep: unknown graph change '{op}'")


# ------------------------------------------------------------------------ robot's process
class LockstepPeopleDetector(Component):
    """Stands in for ``people_detector`` in the robot's process; the skill runs in ``host``.

    Each hook (activate, every tick, deactivate) is one blocking query to the host process:
    the robot's observations and frames go out, the skill's graph changes come back and are
    replayed here, so this runtime sees the person nodes at the same tick as in one process.

    Args:
        bus: the bus to the host process.
        host: the host process's id.
        name: component name (default ``people_detector``).
        rate_hz: tick rate (the skill's, 10 Hz, by default).
        dependencies: as the skill's (none by default).
        options: keyword options for the remote :class:`PeopleDetectorSkill`.
        timeout: seconds of real time to wait for each reply.

    Raises:
        TransportError: (from the hooks) the host did not answer, or the skill raised there.
    """

    name = "people_detector"
    rate_hz = PeopleDetectorSkill.rate_hz

    def __init__(self, bus: Bus, host: str = TRACKER_PROCESS, *, name: str | None = None,
                 rate_hz: float | None = None, dependencies: tuple[str, ...] | None = None,
                 options: dict[str, Any] | None = None, timeout: float = 30.0) -> None:
        super().__init__(name, rate_hz=rate_hz, dependencies=dependencies)
        self.bus = bus
        self.host = host
        self.options = dict(options or {})
        self.timeout = float(timeout)
        self.requests = 0
        self._key = lockstep_key(host, "people_detector")
        self._view: SensorView | None = None

    def on_activate(self) -> None:
        robot = self.runtime.robot
        if robot is None:
            raise RuntimeError("people_detector needs a robot adapter (Runtime(robot=...)) "
                               "to read people observations from")
        self._view = sensor_view_of(robot)
        self._call({"op": "activate", "options": self.options,
                    "view": dataclasses.asdict(self._view), **self._robot_state([])})

    def step(self) -> None:
        observations = self.runtime.robot.people_observations()
        self._call({"op": "step", "people": [encode_observation(o) for o in observations],
                    **self._robot_state(observations)})

    def on_deactivate(self) -> None:
        self._call({"op": "deactivate", "t": self.now})

    def _robot_state(self, observations: list[Any]) -> dict[str, Any]:
        robot = self.runtime.robot
        base = getattr(robot, "base_frame", "base_link")
        frames = {base, *(o.frame for o in observations)}
        if self._view is not None:
            frames.add(self._view.frame)
        return {"t": self.now, "base_frame": base, "floor": getattr(robot, "floor", None),
                "frames": frame_chains(self.graph, sorted(frames))}

    def _call(self, request: dict[str, Any]) -> None:
        answer: dict[str, Any] = {}
        done = threading.Event()

        def on_reply(key: str, payload: bytes) -> None:
            answer["reply"] = json.loads(payload)

        def on_error(message: str) -> None:
            answer["error"] = message

        self.bus.query(self._key, to_json(request).encode(), on_reply=on_reply,
                       on_error=on_error, on_done=done.set, timeout=self.timeout)
        if not done.wait(self.timeout + 1.0):
            raise TransportError(f"lockstep: '{self.host}' did not answer the people detector's "
                                 f"'{request['op']}' at {self.now:.3f} s")
        self.requests += 1
        if "error" in answer:
            raise TransportError(f"lockstep: the people detector in '{self.host}' failed: "
                                 f"{answer['error']}")
        if "reply" not in answer:
            raise TransportError(f"lockstep: no people detector in '{self.host}' answered "
                                 f"'{request['op']}' at {self.now:.3f} s (is the process up?)")
        replay(self.graph, answer["reply"]["changes"])


# ---------------------------------------------------------------------- tracker's process
class LockstepRobot:
    """The robot as the tracker process knows it: what the last request said it sensed."""

    def __init__(self) -> None:
        self.base_frame = "base_link"
        self.floor: Any = None
        self.people_sensor_view: SensorView | None = None
        self.radius = 0.0
        self._people: list[Any] = []

    def people_observations(self) -> list[Any]:
        people, self._people = self._people, []
        return people


class LockstepHost:
    """Runs the real people detector skill for requests from the robot's process.

    Args:
        bus: where to serve.
        component: the served component's name.
    """

    def __init__(self, bus: Bus, component: str = "people_detector") -> None:
        from cogarch.clock import SimClock
        from cogarch.runtime import Runtime

        self.bus = bus
        self.component = component
        self.robot = LockstepRobot()
        self.clock = SimClock(0.0)
        self.runtime = Runtime(clock=self.clock, graph=KnowledgeGraph(), robot=self.robot)
        self.skill: PeopleDetectorSkill | None = None
        self.served = 0
        self.requested = threading.Event()  # a request came: the robot's process is there
        self._lock = threading.Lock()
        self._handle = bus.serve(lockstep_key(bus.process_id, component), self._on_request)

    def close(self) -> None:
        self._handle.close()

    def handle(self, request: dict[str, Any]) -> dict[str, Any]:
        """Apply one request and return the reply (``{"changes": [...]}``)."""
        if request.get("op") == "ping":
            return {"changes": []}
        with self._lock:
            self.served += 1
            t = float(request["t"])
            if t > self.clock.now():
                self.clock.wait_until(t)
            graph = self.runtime.graph
            for arc in request.get("frames", ()):
                _set_arc(graph, arc)
            robot = self.robot
            robot.base_frame = request.get("base_frame", robot.base_frame)
            robot.floor = request.get("floor", robot.floor)
            op = request["op"]
            if op == "activate":
                robot.people_sensor_view = SensorView(**request["view"])
                if self.skill is None:
                    self.skill = PeopleDetectorSkill(self.component, **request.get("options", {}))
                    self.runtime.add(self.skill)
            elif self.skill is None:
                raise TransportError(f"lockstep: '{op}' before 'activate'")
            robot._people = [decode_observation(p) for p in request.get("people", ())]
            recorder = ChangeRecorder(graph)
            try:
                if op == "activate":
                    self.skill.on_activate()
                elif op == "step":
                    self.skill.step()
                elif op == "deactivate":
                    self.skill.on_deactivate()
                else:
                    raise TransportError(f"lockstep: unknown request '{op}'")
            finally:
                changes = recorder.close()
            return {"changes": changes}

    def _on_request(self, request: Any) -> None:
        self.requested.set()
        try:
            reply = self.handle(json.loads(request.payload))
            request.reply(to_json(reply).encode())
        except Exception as exc:  # noqa: BLE001 - the robot's process reports it
            request.reply_error(f"{type(exc).__name__}: {exc}")
        finally:
            request.finish()


def serve_tracker(connect: str, robot_process: str = "main", process_id: str = TRACKER_PROCESS,
                  ready_timeout: float = 30.0, settings: Any = None) -> int:
    """The tracker process's body: serve the people detector until ``robot_process`` leaves.

    Args:
        connect: the locator the robot's process listens on.
        settings: the ``transport:`` settings both processes share (certificates, access
            control, namespace), or None for plain loopback.
    """
    from cogarch.transport.zenoh_session import ZenohSettings, open_bus

    import os

    parent = os.getppid()
    gone = threading.Event()
    settings = ZenohSettings(connect=[connect]) if settings is None else \
        dataclasses.replace(settings, listen=None, connect=[connect])
    with open_bus(process_id, settings) as bus:
        host = LockstepHost(bus)
        seen = threading.Event()
        bus.watch_tokens(process_token_expr(robot_process),
                         lambda key: seen.set(), lambda key: gone.set())
        # The robot's process is there once its token is seen or its first request (a ping)
        # comes: on a loaded machine either may come first.
        deadline = time.monotonic() + ready_timeout
        while not (seen.is_set() or host.requested.is_set()):
            if time.monotonic() > deadline:
                print(f"tracker: process '{robot_process}' never appeared", file=sys.stderr)
                return 1
            seen.wait(0.1)
        # Until its token goes, or the process that started this one is gone.
        while not gone.wait(0.5) and os.getppid() == parent:
            pass
        host.close()
    return 0


class SplitPeopleDetector:
    """Runs a runtime's ``people_detector`` in a child process, in lockstep (context manager).

    Opens a zenoh bus as ``main``, spawns ``python -m cogarch.transport.lockstep`` connected
    to it, waits until its people detector answers, and adds a :class:`LockstepPeopleDetector`
    to ``runtime`` (before anything activates ``people_detector``). ``close()`` ends the
    child and the session.

    Without settings, ``main`` listens on a free loopback port (plain TCP). With the
    ``transport:`` settings of a mission's config, both processes use them (the child reads
    them from ``settings_file``): the same certificate, access control and namespace; ``main``
    listens where they say (a free port where they say port 0) and the child connects to the
    first of those locators (on loopback when it is every interface).

    Args:
        runtime: the robot's runtime.
        options: keyword options for the remote skill.
        start_timeout: seconds to wait for the child to serve.
        settings: a :class:`~cogarch.transport.zenoh_session.ZenohSettings`, or None.
        settings_file: the file whose ``transport:`` section ``settings`` came from.

    Raises:
        TransportError: zenoh is missing, or the child did not come up.
    """

    def __init__(self, runtime: Any, *, options: dict[str, Any] | None = None,
                 start_timeout: float = 60.0, settings: Any = None,
                 settings_file: str | None = None) -> None:
        from cogarch.transport.zenoh_session import (ZenohSettings, loopback, open_bus,
                                                     pick_free_port)

        if settings is not None and settings_file is None:
            raise ValueError("the child reads the settings from settings_file: give both")
        self.port = pick_free_port()
        own_settings = settings is not None
        if settings is None:
            settings = ZenohSettings(listen=[loopback(self.port)])
        else:
            settings = dataclasses.replace(settings, listen=[
                _FREE_PORT.sub(f":{self.port}", e, count=1) for e in settings.listen])
        self.locator = _on_loopback(settings.listen[0])
        self.bus = open_bus("main", settings)
        command = [sys.executable, "-m", "cogarch.transport.lockstep", "--connect", self.locator]
        if settings_file is not None and own_settings:
            command += ["--transport", str(settings_file)]
        self.process: subprocess.Popen[bytes] | None = subprocess.Popen(command)
        try:
            self._wait_served(start_timeout)
        except BaseException:
            self.close()
            raise
        self.stand_in = runtime.add(LockstepPeopleDetector(self.bus, options=options))

    def _wait_served(self, timeout: float) -> None:
        import time

        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.process is not None and self.process.poll() is not None:
                raise TransportError(f"the tracker process exited with code "
                                     f"{self.process.returncode} before serving")
            if self._answers_ping():
                return
            time.sleep(0.1)
        raise TransportError(f"the tracker process did not serve within {timeout:g} s")

    def _answers_ping(self) -> bool:
        replied = threading.Event()
        done = threading.Event()
        self.bus.query(lockstep_key(TRACKER_PROCESS), b'{"op": "ping"}',
                       on_reply=lambda key, payload: replied.set(), on_done=done.set,
                       timeout=1.0)
        done.wait(2.0)
        return replied.is_set()

    def close(self) -> None:
        process, self.process = self.process, None
        self.bus.close()  # the child sees main's token go and exits
        if process is not None:
            try:
                process.wait(10)
            except subprocess.TimeoutExpired:
                process.terminate()
                process.wait(10)

    def __enter__(self) -> SplitPeopleDetector:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


_FREE_PORT = re.compile(r":0(?=$|#)")  # a locator's port 0: pick one (the child must know it)
_ANY_ADDRESS = {"0.0.0.0": "127.0.0.1", "[::]": "[::1]"}


def _on_loopback(locator: str) -> str:
    """The locator a process on this machine connects to for ``locator`` (listened on)."""
    protocol, _, address = locator.partition("/")
    for every, loop in _ANY_ADDRESS.items():
        if address.startswith(every + ":"):
            address = loop + address[len(every):]
    return f"{protocol}/{address}"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="serve the people detector in lockstep")
    parser.add_argument("--connect", required=True, help="the locator main listens on")
    parser.add_argument("--transport", default=None, metavar="FILE",
                        help="a file whose 'transport:' section both processes use")
    parser.add_argument("--robot-process", default="main")
    args = parser.parse_args(argv)
    settings = None
    if args.transport is not None:
        from cogarch.transport.settings import load_transport_settings

        settings = load_transport_settings(args.transport)
    return serve_tracker(args.connect, args.robot_process, settings=settings)


if __name__ == "__main__":
    sys.exit(main())
