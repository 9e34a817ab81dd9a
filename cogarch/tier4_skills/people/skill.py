"""The people detector skill: robot's people observations -> tracked ``person`` nodes in the graph."""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

from cogarch.components import Component
from cogarch.knowledge_graph.graph import GraphError
from cogarch.knowledge_graph.transforms import Transform
from cogarch.tier4_skills.people.field_of_view import SensorView
from cogarch.tier4_skills.people.tracking import PeopleTracker, PersonTrack

#: Skill options that describe the people sensor's view rather than the tracker.
VIEW_OPTIONS = ("fov_deg", "range_min", "range_max", "sensor_frame", "view_margin")

#: Node type of a tracked person in the knowledge graph.
PERSON_NODE_TYPE = "person"


class PeopleDetectorSkill(Component):
    """Reads ``robot.people_observations()``, tracks the people and keeps the graph up to date.

    The observations come from the simulated people sensor or from the camera pipeline; both
    give :class:`PersonObservation` in some frame of the graph. Each live track is the graph
    node ``person_k`` of type ``person`` with attributes ``mood`` (the mood acted on, from the
    track's mood belief), ``mood_probabilities`` (the belief; None until a face reading
    counted), ``mood_confidence`` (the belief's probability of ``mood``, 0 until then; see
    :func:`cogarch.proxemics.zone_radius_of_belief` for what a navigation layer makes of
    it), ``mood_observed``, ``confidence``, ``last_seen`` and ``velocity`` ([vx, vy] in the
    map frame), and its pose is the transform arc
    ``map -> person_k`` (the constant-velocity position at the tick, yaw = heading). Tracks
    that go stale are removed from the graph; deactivating the skill removes its people,
    since nobody would keep them current.

    The tracker forgets a person only when the sensor should see them and does not, so it
    needs the sensor's field of view. It comes from, in order: ``sensor_view``; the robot
    adapter's ``people_sensor_view`` attribute (a :class:`SensorView`, e.g.
    ``SensorView.from_intrinsics(...)`` for a real camera); the simulator's people sensor
    (the scenario's ``people_sensor``); else the TIAGo head camera's defaults in
    ``base_link``. The view options below replace single fields of it. When the robot
    believes it is somewhere new (the ``place`` attribute of its graph node changes, e.g. at
    a new elevator stop), people remembered out of view are dropped: they were on the other
    floor.

    Args:
        name: component name (default ``people_detector``).
        rate_hz: tick rate.
        tracker: the tracker to use, as given (its ``view`` included); a
            ``PeopleTracker(**tracker_options)`` with the view above by default.
        sensor_view: the people sensor's view.
        **tracker_options: passed to :class:`PeopleTracker` (``timeout``,
            ``out_of_view_timeout``, ``gate_distance``...), except the view options
            ``fov_deg`` (degrees), ``range_min``, ``range_max`` (m), ``sensor_frame`` and
            ``view_margin`` (m), which adjust the view.

    Raises:
        ValueError: both a tracker and options, or an invalid option value.
        TypeError: an unknown option.
    """

    name = "people_detector"
    rate_hz = 10.0

    def __init__(self, name: str | None = None, *, rate_hz: float | None = None,
                 dependencies: tuple[str, ...] | list[str] | None = None,
                 tracker: PeopleTracker | None = None, sensor_view: SensorView | None = None,
                 **tracker_options: Any) -> None:
        super().__init__(name, rate_hz=rate_hz, dependencies=dependencies)
        if tracker is not None and (tracker_options or sensor_view is not None):
            raise ValueError("give either a tracker or tracker and view options, not both")
        self._view_options = {k: tracker_options.pop(k) for k in VIEW_OPTIONS
                              if k in tracker_options}
        self._sensor_view = sensor_view
        self._own_tracker = tracker is None
        self.tracker = tracker if tracker is not None else PeopleTracker(**tracker_options)
        if self._own_tracker:
            # Checked now so a bad option fails at configuration, not at activation.
            self.tracker.view = self._view(None)
        self._published: set[str] = set()
        self._floor: Any = None

    @property
    def map_frame(self) -> str:
        return self.tracker.map_frame

    def on_activate(self) -> None:
        if self.runtime.robot is None:
            raise RuntimeError("people_detector needs a robot adapter (Runtime(robot=...)) "
                               "to read people observations from")
        if self._own_tracker:
            self.tracker.view = self._view(self.runtime.robot)

    def step(self) -> None:
        robot = self.runtime.robot
        observations = robot.people_observations()
        now = self.now
        viewer = self._robot_position(robot)
        floor = self._believed_place()
        if floor is not None and self._floor is not None and floor != self._floor:
            view = self.tracker.view
            pose = self._sensor_pose(view.frame) if view is not None else None
            for track_id in self.tracker.forget_out_of_view(now, pose):
                self._remove(track_id)
        self._floor = floor
        self.tracker.update(observations, now, graph=self.graph, viewer=viewer)
        for track_id in self.tracker.dropped:
            self._remove(track_id)
        for track in self.tracker.tracks:
            self._publish(track, now)

    def _believed_place(self) -> Any:
        """Where the robot believes it is (the ``place`` attribute of its graph node, which
        the elevator actions change at every new stop), never the simulator's truth."""
        robots = self.graph.nodes("robot")
        return self.graph.node(robots[0]).get("place") if robots else None

    def on_deactivate(self) -> None:
        for track_id in sorted(self._published):
            self._remove(track_id)
        self.tracker.reset()
        self._floor = None

    def people(self) -> list[PersonTrack]:
        """The live tracks (the same people as the graph's ``person`` nodes)."""
        return self.tracker.tracks

    @property
    def sensor_view(self) -> SensorView | None:
        """The view the tracker counts misses in (None: every unseen frame is a miss)."""
        return self.tracker.view

    def _view(self, robot: Any) -> SensorView:
        view = self._sensor_view or sensor_view_of(robot)
        options = self._view_options
        if not options:
            return view
        changes: dict[str, Any] = {}
        if "fov_deg" in options:
            changes["fov"] = math.radians(float(options["fov_deg"]))
        for key in ("range_min", "range_max"):
            if key in options:
                changes[key] = float(options[key])
        if "view_margin" in options:
            changes["margin"] = float(options["view_margin"])
        if "sensor_frame" in options:
            changes["frame"] = str(options["sensor_frame"])
        return replace(view, **changes)

    # ------------------------------------------------------------------------------ graph
    def _sensor_pose(self, frame: str) -> tuple[float, float, float] | None:
        try:
            return self.graph.pose2d(frame, self.map_frame)
        except GraphError:
            return None

    def _robot_position(self, robot: Any) -> tuple[float, float] | None:
        base = getattr(robot, "base_frame", "base_link")
        try:
            x, y, _ = self.graph.pose2d(base, self.map_frame)
        except GraphError:
            return None  # no robot pose yet: headings then only follow walking
        return (x, y)

    def _publish(self, track: PersonTrack, now: float) -> None:
        x, y, _ = track.predicted(now)
        vx, vy = track.velocity_at(now)
        self.graph.add_node(
            track.id, PERSON_NODE_TYPE,
            mood=track.mood,
            mood_probabilities=(dict(track.mood_probabilities)
                                if track.mood_probabilities is not None else None),
            mood_observed=track.mood_seen_at is not None,
            mood_confidence=track.mood_confidence,
            confidence=track.confidence,
            last_seen=track.last_seen,
            velocity=[vx, vy])
        self.graph.set_transform(self.map_frame, track.id,
                                 Transform.from_2d(x, y, track.heading), stamp=now)
        self._published.add(track.id)

    def _remove(self, track_id: str) -> None:
        self._published.discard(track_id)
        if self.graph.has_node(track_id):
            self.graph.remove_node(track_id)


def sensor_view_of(robot: Any) -> SensorView:
    """The people sensor's view a robot adapter describes, else the TIAGo head camera's.

    An adapter gives it as ``people_sensor_view`` (a :class:`SensorView`); the simulated
    robot's is its world's people sensor spec, seen from its base frame.
    """
    base = getattr(robot, "base_frame", "base_link")
    view = getattr(robot, "people_sensor_view", None)
    if isinstance(view, SensorView):
        return view
    if view is not None:
        raise ValueError(f"robot adapter's people_sensor_view must be a SensorView, got {view!r}")
    spec = getattr(getattr(getattr(robot, "world", None), "people_sensor", None), "spec", None)
    if spec is not None and all(hasattr(spec, k) for k in ("fov", "range_min", "range_max")):
        return SensorView.from_spec(spec, frame=base)
    return SensorView(frame=base)
