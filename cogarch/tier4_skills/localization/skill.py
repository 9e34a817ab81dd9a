"""The localisation skill: a particle filter on odometry and laser, publishing ``map -> odom``."""

from __future__ import annotations

import math
import re
from typing import Any

import numpy as np

from cogarch.components import Component
from cogarch.errors import CogarchError, ConfigError
from cogarch.knowledge_graph.transforms import Transform
from cogarch.tier4_skills.localization.config import LocalizationConfig
from cogarch.tier4_skills.localization.likelihood_field import LikelihoodField
from cogarch.tier4_skills.localization.particle_filter import ParticleFilter, PoseEstimate
from cogarch.tier4_skills.navigation.occupancy_map import OccupancyMap

#: What the skill can say about its estimate (``status``).
INITIALISING, TRACKING, LOST = "initialising", "tracking", "lost"
#: Smoothing of the fit's fast and slow averages per scan (AMCL's recovery_alpha_fast and
#: _slow play the same part for its weights).
_FAST, _SLOW = 0.5, 0.05


class LocalizationSkill(Component):
    """Where the robot is in the map of its floor, from odometry and laser (Tier 4 skill).

    Each tick it reads the odometry (graph arc ``odom -> base_link``); once the robot has
    driven ``update_min_d`` or turned ``update_min_a`` since the last update it moves the
    particles by that motion, weighs them by the latest laser scan against the map and
    publishes ``map -> odom`` so that ``map -> base_link`` is the estimate (ROS's amcl does
    the same; between updates the odometry carries the estimate). Everything that reads the
    robot's pose from the graph -- navigation, the actions, the people skill -- drives on it.

    The floor is the robot's belief, never the building's: the graph arc ``robot_at_floor``
    (the knowledge base's fact) from the robot's node. When it names a floor with another
    map, the filter switches to that map and starts again around its estimate (the cab
    carried the robot without moving it across the floor plan). A scan that fits the map
    badly for ``lost_updates`` updates makes the status ``lost``, with the reason: the robot
    was moved without odometry (kidnapped), or it is not on the floor it believes; so does a
    fit that suddenly falls to ``lost_drop`` of its usual level.

    Its state is in the graph too: a node named after the skill (type ``localization``)
    with ``status``, ``reason``, ``floor``, ``fit``, ``std_xy`` and ``std_yaw``.

    Args:
        name: component name (``localization``).
        maps: the map of every floor (floor -> map), or one map for all floors.
        config: the filter's parameters (a LocalizationConfig or a dict of them).
        seed: the filter's random seed (the same seed gives the same estimates).
        robot: the robot's node in the graph (whose ``robot_at_floor`` and ``robot_at`` arcs
            give the floor and, at the start, the waypoint it stands at); None: any.
        initial_pose: (x, y, yaw) in the map at the start; None: the pose of the waypoint
            the robot's ``robot_at`` arc names.
        floor: the floor at the start when the graph does not say.

    Raises:
        ConfigError: no map, or a bad parameter.
    """

    name = "localization"
    rate_hz = 10.0

    def __init__(self, name: str | None = None, *,
                 maps: OccupancyMap | dict[int, OccupancyMap] | None = None,
                 config: LocalizationConfig | dict[str, Any] | None = None, seed: int = 0,
                 robot: str | None = None, initial_pose: tuple[float, float, float] | None = None,
                 floor: int | None = None, base_frame: str = "base_link",
                 odom_frame: str = "odom", map_frame: str = "map", **kwargs: Any) -> None:
        super().__init__(name, **kwargs)
        if maps is None:
            raise ConfigError("the localisation skill needs a map (maps=: one map, or floor -> map)",
                              key="maps")
        self.maps: dict[int | None, OccupancyMap] = (
            {None: maps} if isinstance(maps, OccupancyMap) else dict(maps))
        if not self.maps:
            raise ConfigError("the localisation skill needs at least one map", key="maps")
        self.config = config if isinstance(config, LocalizationConfig) else \
            LocalizationConfig.from_dict(config or {})
        self.rng = np.random.default_rng(np.random.SeedSequence([int(seed), 0x10C]))
        self.robot = robot
        self.initial_pose = initial_pose
        self.base_frame, self.odom_frame, self.map_frame = base_frame, odom_frame, map_frame
        self.floor: int | None = floor
        self.status = INITIALISING
        self.reason = "no scan matched yet"
        self.filter: ParticleFilter | None = None
        self._fields: dict[int, LikelihoodField] = {}  # by id() of the map
        self._odom_at_update: tuple[float, float, float] | None = None
        self._force_update = True
        self._poor_fits = 0
        self._fit_fast: float | None = None  # the fit's averages over a few and many scans
        self._fit_slow: float | None = None
        self._fit_before_loss = 1.0
        #: (time, floor, status, reason) each time the status or the floor changed.
        self.events: list[tuple[float, int | None, str, str]] = []

    # ------------------------------------------------------------------------ lifecycle
    def on_activate(self) -> None:
        believed = self._believed_floor()
        if believed is not None:
            self.floor = believed
        pose = self.initial_pose if self.initial_pose is not None else self._start_waypoint()
        self.filter = ParticleFilter(self._field(self.floor, pose), self.config, self.rng)
        self.filter.initialise(pose)
        self._odom_at_update = self._odom()
        self._force_update = True
        self._set_status(INITIALISING, f"started at ({pose[0]:.2f}, {pose[1]:.2f}) on floor "
                         f"{self._floor_text(self.floor)}")
        if not self._has_map(self.floor):
            self._set_status(LOST, f"no map of floor {self.floor}")
        self._publish()

    def step(self) -> None:
        assert self.filter is not None
        believed = self._believed_floor()
        if believed is not None and believed != self.floor:
            self._change_floor(believed)
        odom = self._odom()
        before = self._odom_at_update
        assert before is not None
        c = self.config
        moved = math.hypot(odom[0] - before[0], odom[1] - before[1])
        turned = abs(math.remainder(odom[2] - before[2], 2.0 * math.pi))
        if not (self._force_update or moved >= c.update_min_d or turned >= c.update_min_a):
            return
        if not self._has_map(self.floor):
            return  # nothing to match against: the odometry carries the estimate
        robot = self.runtime.robot
        scan = robot.laser_scan() if robot is not None else None
        if scan is None:
            return  # no laser yet: the odometry keeps carrying the estimate
        self.filter.predict(before, odom)
        self._odom_at_update = odom
        self._force_update = False
        fit = self.filter.update(scan.ranges, scan.angles(), scan.range_max)
        self._judge(fit)
        self._publish()

    # ------------------------------------------------------------------------- belief
    def estimate(self) -> PoseEstimate:
        """The filter's estimate (pose in the map, spread, fit of the last scan)."""
        if self.filter is None:
            raise CogarchError("the localisation skill is not active: no estimate yet")
        return self.filter.estimate()

    def _judge(self, fit: float) -> None:
        """Lost: the scan fits the map badly for ``lost_updates`` scans, or its fit fell
        below ``lost_drop`` of what it was (the filter then bends to fit the wrong place
        partly, so the level alone is not enough; AMCL watches its weights the same way).
        Found again once the fit is back halfway from the drop to the level before it."""
        c = self.config
        if self._fit_slow is None or self._fit_fast is None:
            self._fit_slow = self._fit_fast = fit
        self._fit_fast += _FAST * (fit - self._fit_fast)
        self._fit_slow += _SLOW * (fit - self._fit_slow)
        self._poor_fits = self._poor_fits + 1 if fit < c.lost_fit else 0
        where = "the map" if self.floor is None else f"the map of floor {self.floor}"
        if self.status != LOST:
            if self._poor_fits >= c.lost_updates:
                reason = f"only {fit:.0%} of the scan fits {where} ({self._poor_fits} scans in a row)"
            elif self._fit_fast < c.lost_drop * self._fit_slow:
                reason = (f"the scan's fit to {where} fell from {self._fit_slow:.0%} to "
                          f"{self._fit_fast:.0%}")
            else:
                self._set_status(TRACKING, f"{fit:.0%} of the scan fits the map")
                return
            self._fit_before_loss = self._fit_slow
            self._set_status(LOST, reason + ": moved without odometry, or not on this floor")
            return
        found = max(c.lost_fit, 0.5 * (1.0 + c.lost_drop) * self._fit_before_loss)
        if self._fit_fast >= found and self._poor_fits == 0:
            self._set_status(TRACKING, f"{fit:.0%} of the scan fits the map again")

    def _change_floor(self, floor: int) -> None:
        assert self.filter is not None
        old_map = self._map(self.floor)
        self.floor = floor
        if not self._has_map(floor):
            self._set_status(LOST, f"no map of floor {floor}")
            return
        if self._map(floor) is old_map:
            self._set_status(self.status, f"now on floor {floor} (the same floor plan)")
            return
        # Another floor plan: the cab kept the robot where it was on the floor plan, so start
        # again around the estimate, as from a start pose.
        pose = self.filter.estimate().pose
        self.filter = ParticleFilter(self._field(floor, pose), self.config, self.rng)
        self.filter.initialise(pose)
        self._force_update = True
        self._poor_fits = 0
        self._fit_fast = self._fit_slow = None
        self._set_status(INITIALISING, f"now on floor {floor}: localising on its map")

    def _set_status(self, status: str, reason: str) -> None:
        changed = status != self.status or not self.events or self.events[-1][1] != self.floor
        self.status, self.reason = status, reason
        if changed:
            self.events.append((self.now, self.floor, status, reason))
            if status == LOST:
                self.log.warning("lost: %s", reason)

    # -------------------------------------------------------------------- graph access
    def _publish(self) -> None:
        assert self.filter is not None and self._odom_at_update is not None
        est = self.filter.estimate()
        map_base = Transform.from_2d(*est.pose)
        odom_base = Transform.from_2d(*self._odom_at_update)
        graph = self.graph
        graph.set_transform(self.map_frame, self.odom_frame, map_base * odom_base.inverse(),
                            self.now)
        attrs = dict(status=self.status, reason=self.reason, floor=self.floor,
                     fit=round(est.fit, 3), std_xy=round(est.std_xy, 3),
                     std_yaw=round(est.std_yaw, 3))
        if graph.has_node(self.name):
            graph.update_node(self.name, **attrs)
        else:
            graph.add_node(self.name, "localization", **attrs)

    def _odom(self) -> tuple[float, float, float]:
        try:
            return self.graph.pose2d(self.base_frame, self.odom_frame)
        except CogarchError as exc:
            raise CogarchError(f"the localisation skill needs odometry: the graph has no "
                               f"transform {self.odom_frame} -> {self.base_frame} ({exc})") from exc

    def _believed_floor(self) -> int | None:
        for _, target, _ in self.graph.arcs("robot_at_floor", source=self.robot):
            match = re.search(r"(-?\d+)$", target)
            if match is not None:
                return int(match.group(1))
        return None

    def _start_waypoint(self) -> tuple[float, float, float]:
        for _, waypoint, _ in self.graph.arcs("robot_at", source=self.robot):
            try:
                return self.graph.pose2d(waypoint, self.map_frame)
            except CogarchError:
                continue
        raise ConfigError("the localisation skill needs a start pose: pass initial_pose= or "
                          "let the graph say where the robot is (a robot_at arc to a waypoint "
                          "with a pose)", key="initial_pose")

    def _has_map(self, floor: int | None) -> bool:
        return None in self.maps or floor in self.maps

    def _map(self, floor: int | None) -> OccupancyMap:
        return self.maps.get(floor, self.maps.get(None, next(iter(self.maps.values()))))

    def _field(self, floor: int | None, pose: tuple[float, float, float]) -> LikelihoodField:
        """The field of the floor's map, the robot's space being what it reaches from
        ``pose`` (made once per map)."""
        occupancy = self._map(floor)
        field = self._fields.get(id(occupancy))
        if field is None:
            field = LikelihoodField(occupancy, self.config.laser_likelihood_max_dist,
                                    reachable_from=(pose[0], pose[1]))
            self._fields[id(occupancy)] = field
        return field

    @staticmethod
    def _floor_text(floor: int | None) -> str:
        return "?" if floor is None else str(floor)
