"""The navigation skill: a goal pose in; costmaps, global and local planners, recoveries; velocity out."""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from cogarch.components import Component
from cogarch.errors import ConfigError, closest
from cogarch.tier4_skills.navigation.config import (
    SOCIAL_MODES,
    NavigationConfig,
    default_config,
    load_config,
)
from cogarch.tier4_skills.navigation.costmap import (
    INSCRIBED_INFLATED_OBSTACLE,
    Costmap2D,
    LayeredCostmap,
)
from cogarch.tier4_skills.navigation.global_planner import PlanResult
from cogarch.tier4_skills.navigation.local_planner import zone_rows
from cogarch.tier4_skills.navigation.obstacle_layer import ObstacleLayer
from cogarch.tier4_skills.navigation.occupancy_map import OccupancyMap, load_map
from cogarch.tier4_skills.navigation.people import Person, people_from_graph
from cogarch.tier4_skills.navigation.proxemic_layer import ProxemicLayer
from cogarch.tier4_skills.navigation.social_layer import STILL_SPEED, SocialLayer
from cogarch.tier4_skills.navigation.yielding import Walker, WalkerYield

Pose = tuple[float, float, float]


@dataclass
class ZoneIntrusion:
    """How the robot crossed one person's personal zone during the current goal.

    Attributes:
        person: the graph node id.
        radius: the zone's radius (m), from the person's mood.
        closest: the smallest distance (m) from the robot's centre to the person.
        seconds: time spent inside the zone.
    """

    person: str
    radius: float
    closest: float
    seconds: float = 0.0

    def describe(self) -> str:
        return (f"crossed the personal zone of {self.person} (closest {self.closest:.2f} m of "
                f"{self.radius:g} m, {self.seconds:.1f} s)")


@dataclass
class Approach:
    """A goal that is a person: stop at their zone's edge, facing the goal.

    Attributes:
        person: the person approached.
        radius: the zone radius (m) the robot stays out of.
        explicit: asked for with :meth:`NavigationSkill.approach_person` (the target follows
            the person) rather than found from a goal inside a zone.
        kind: "personal-zone edge", or "body" when only the person's body was in the way.
    """

    person: str
    radius: float
    explicit: bool = False
    kind: str = "personal-zone edge"

    def describe(self) -> str:
        if self.kind == "body":
            return f"stopped next to {self.person}, {self.radius:.2f} m: the goal was on them"
        return f"stopped at the personal-zone edge of {self.person}, {self.radius:g} m"


class NavigationStatus(enum.Enum):
    """Where the current goal is."""

    IDLE = "idle"
    ACTIVE = "active"
    SUCCEEDED = "succeeded"
    FAILED = "failed"


class NavigationSkill(Component):
    """Moves the robot to a goal pose around obstacles and people (Tier 4 skill "navigation").

    Each tick (``controller_frequency``) it reads the robot pose (graph arc map -> base_link),
    the people (graph nodes of type ``person``) and the laser (``runtime.robot.laser_scan()``);
    updates the local and global costmaps at their rates; replans at
    ``expected_planner_frequency`` or as soon as the global costmap changes along the path;
    and sends the DWA command with ``runtime.robot.send_velocity``. When only people's zones
    block the way it stands still for up to ``people_wait_time``; when the robot is stuck it
    runs recoveries (clear costmaps, spin, back up); after ``max_recovery_attempts`` the goal
    fails with a reason so the executive can replan.

    People's zones are costs, not walls (docs/social_layer.md): a goal inside someone's
    personal zone is an *approach* -- the robot stops at the zone's edge facing the goal and
    succeeds with that reason (:attr:`result_reason`); :meth:`approach_person` asks for it
    explicitly. When every way crosses a zone the robot takes the cheapest crossing, at
    ``zone_max_vel_x`` while inside a standing person's zone, and :attr:`intrusions` records it.
    When a walker's zone is about to cross the path it stands at the side for them, at most
    ``walker_yield.max_wait`` per person and goal (:mod:`yielding`; :attr:`yielding_to`).

    Args:
        name: component name (``navigation``).
        occupancy_map: the map, or a path to a map_server YAML file; :meth:`set_map` sets it later.
        config: parameters (a NavigationConfig, a YAML path, or a dict of overrides).
        base_frame: the robot's frame in the graph.
    """

    name = "navigation"
    rate_hz = 10.0

    def __init__(self, name: str | None = None, *,
                 occupancy_map: OccupancyMap | str | Path | None = None,
                 config: NavigationConfig | str | Path | dict[str, Any] | None = None,
                 base_frame: str = "base_link", **kwargs: Any) -> None:
        if isinstance(config, NavigationConfig):
            cfg = config
        elif isinstance(config, dict):
            cfg = NavigationConfig.from_dict(config)
        elif config is None:
            cfg = default_config()
        else:
            cfg = load_config(config)
        controller = cfg.section("controller_server")
        kwargs.setdefault("rate_hz", _rate(cfg, "controller_server", "controller_frequency"))
        super().__init__(name, **kwargs)
        self.config = cfg
        self.base_frame = base_frame
        self.local_planner = cfg.make_local_planner()
        self.global_planner = cfg.make_global_planner()
        self.recoveries = cfg.make_recoveries(self.clear_costmaps)
        self.local_costmap: LayeredCostmap = cfg.make_costmap("local_costmap", None)
        self.global_costmap: LayeredCostmap | None = None
        self.occupancy_map: OccupancyMap | None = None
        self._xy_tolerance_default = float(controller["xy_goal_tolerance"])
        self._yaw_tolerance = float(controller["yaw_goal_tolerance"])
        self._movement_radius = float(controller["required_movement_radius"])
        self._movement_time = float(controller["movement_time_allowance"])
        self._zone_max_vel_x = float(controller.get("zone_max_vel_x", self.local_planner.max_vel_x))
        self._approach_margin = float(controller.get("approach_margin", 0.05))
        for key, value in (("zone_max_vel_x", self._zone_max_vel_x),
                           ("approach_margin", self._approach_margin)):
            if not value >= 0 or (key == "zone_max_vel_x" and value == 0):
                raise ConfigError(f"must be > 0, got {value}", file=cfg.source,
                                  line=cfg.lines.get(f"controller_server.{key}"),
                                  key=f"controller_server.{key}")
        self._people_wait_time = float(cfg.section("behavior_server")["people_wait_time"])
        if self._people_wait_time < 0:
            raise ConfigError(f"must be >= 0 (s), got {self._people_wait_time}",
                              file=cfg.source, key="behavior_server.people_wait_time")
        self.walker_yield = _walker_yield(cfg)
        self._replan_period = 1.0 / _rate(cfg, "planner_server", "expected_planner_frequency")
        self._local_period = 1.0 / _rate(cfg, "local_costmap", "update_frequency")
        self._global_period = 1.0 / _rate(cfg, "global_costmap", "update_frequency")
        self.status = NavigationStatus.IDLE
        self.progress = 0.0
        self.path: list[tuple[float, float]] = []
        self._path_source: list[tuple[float, float]] | None = None
        self._path_array = np.zeros((0, 2))
        self.goal: tuple[float, float, float | None] | None = None
        # Where the robot actually heads: the goal, or the free cell the planner moved it to.
        self._target: tuple[float, float] | None = None
        self.xy_tolerance = self._xy_tolerance_default
        self.social_mode = ""
        self.approach: Approach | None = None  # set while the goal is a person's zone edge
        self._target_yaw: float | None = None
        self._explicit_person: tuple[str, float | None] | None = None  # id, distance
        #: Why the last goal succeeded, when there is more to say than "reached it".
        self.result_reason = ""
        #: Personal zones the robot entered during the current goal, by person id.
        self.intrusions: dict[str, ZoneIntrusion] = {}
        self._people: list[Person] = []
        self._last_step_time: float | None = None
        self.replans = 0  # plans made for the current goal
        self.last_plan: PlanResult | None = None
        self._command = (0.0, 0.0)
        self._last_local = -math.inf
        self._last_global = -math.inf
        self._last_plan_time = -math.inf
        self._cost_ahead_at_plan = np.zeros(0)
        self._escaping = False
        self._path_cells = np.zeros((0, 2), dtype=np.int64)
        self._initial_length = 0.0
        self._progress_anchor: tuple[float, float, float] | None = None  # x, y, time
        self._last_scan_stamp: float | None = None
        self._need_plan = True
        self._waiting_since: float | None = None  # standing still for people to clear the way
        self._waited_version = -1
        if occupancy_map is not None:
            self.set_map(occupancy_map)
        self.set_social_mode(cfg.social_mode)

    # --------------------------------------------------------------------------- public API
    def set_map(self, occupancy_map: OccupancyMap | str | Path) -> None:
        """Use a map (an OccupancyMap or a map_server YAML path); rebuilds the global costmap."""
        if not isinstance(occupancy_map, OccupancyMap):
            occupancy_map = load_map(occupancy_map)
        self.occupancy_map = occupancy_map
        self.global_costmap = self.config.make_costmap("global_costmap", occupancy_map)
        for layer in self.local_costmap.layers:
            if hasattr(layer, "set_map"):
                layer.set_map(occupancy_map)
        self.local_costmap.reset_layers()
        if self.social_mode:
            self.set_social_mode(self.social_mode)
        self._need_plan = True

    def set_goal(self, x: float, y: float, yaw: float | None = None,
                 xy_tolerance: float | None = None) -> None:
        """Start navigating to (x, y) in the map frame, optionally ending at heading ``yaw``."""
        for value, what in ((x, "x"), (y, "y")):
            if not isinstance(value, (int, float)) or not math.isfinite(value):
                raise ConfigError(f"goal {what} must be a finite number, got {value!r}", key=what)
        if xy_tolerance is not None and not xy_tolerance > 0:
            raise ConfigError(f"xy_tolerance must be > 0 (m), got {xy_tolerance}",
                              key="xy_tolerance")
        self.goal = (float(x), float(y), None if yaw is None else float(yaw))
        self._target = (float(x), float(y))
        self._target_yaw = self.goal[2]
        self.approach = None
        self._explicit_person = None
        self.result_reason = ""
        self.intrusions = {}
        self._last_step_time = None
        self.xy_tolerance = self._xy_tolerance_default if xy_tolerance is None \
            else float(xy_tolerance)
        self.status = NavigationStatus.ACTIVE
        self.failure_reason = None
        self.progress = 0.0
        self.path = []
        self._path_cells = np.zeros((0, 2), dtype=np.int64)
        self.replans = 0
        self._initial_length = 0.0
        self._need_plan = True
        self._progress_anchor = None
        self._waiting_since = None
        self.walker_yield.reset()
        self.recoveries.reset()

    def approach_person(self, person: str, distance: float | None = None,
                        xy_tolerance: float | None = None) -> None:
        """Drive up to ``person`` (a graph node) and stop at the edge of their personal zone.

        The robot stops ``approach_margin`` outside the zone of the person's mood (the social
        layer's table, in every social mode) or ``distance`` m from them when given, facing
        them; the stop point follows the person while they move. It succeeds with the reason
        in :attr:`result_reason` ("stopped at the personal-zone edge of person_3, 1.6 m").

        Raises:
            ConfigError: the graph has no such person with a pose, or a bad distance.
        """
        if distance is not None and not (isinstance(distance, (int, float)) and distance > 0):
            raise ConfigError(f"distance must be > 0 (m), got {distance!r}", key="distance")
        known = {p.id: p for p in people_from_graph(self.graph)}
        if person not in known:
            raise ConfigError(f"no person {person!r} with a pose in the graph"
                              f"{closest(str(person), list(known))}", key="person")
        target = known[person]
        self.set_goal(target.x, target.y, xy_tolerance=xy_tolerance)
        self._explicit_person = (person, None if distance is None else float(distance))

    @property
    def waiting_for_people(self) -> bool:
        """True while the robot stands still because only people's zones block its way."""
        return self._waiting_since is not None

    def cancel(self) -> None:
        """Drop the goal and stop the robot."""
        if self.status is NavigationStatus.ACTIVE:
            self.status = NavigationStatus.IDLE
        self.goal = None
        self.approach = None
        self._explicit_person = None
        self.path = []
        self._path_cells = np.zeros((0, 2), dtype=np.int64)
        self._waiting_since = None
        self.recoveries.reset()
        self._send(0.0, 0.0)

    def set_social_mode(self, mode: str) -> None:
        """``default`` (inflation only), ``lu_smart`` (Lu & Smart's layer) or ``mood`` (the paper's)."""
        if mode not in SOCIAL_MODES:
            raise ConfigError(f"unknown social mode {mode!r}{closest(str(mode), SOCIAL_MODES)}; "
                              f"expected one of {', '.join(SOCIAL_MODES)}", key="social_mode")
        self.social_mode = mode
        for costmap in self._costmaps():
            for layer in costmap.layers:
                if isinstance(layer, SocialLayer):
                    layer.enabled = mode == "mood"
                elif isinstance(layer, ProxemicLayer):
                    layer.enabled = mode == "lu_smart"
            # Redraw everything so the zones of a layer just switched off disappear.
            costmap.initialized = False
            for layer in costmap.layers:
                if isinstance(layer, (SocialLayer, ProxemicLayer)):
                    layer.reset()
        self._last_local = self._last_global = -math.inf
        self._need_plan = True

    def clear_costmaps(self) -> None:
        """Forget the obstacle layers' marks in both costmaps (a recovery)."""
        for costmap in self._costmaps():
            costmap.reset_layers(layer.name for layer in costmap.layers
                                 if isinstance(layer, ObstacleLayer))
        self._last_local = self._last_global = -math.inf

    @property
    def velocity(self) -> tuple[float, float]:
        """The last command sent (v m/s, w rad/s)."""
        return self._command

    # ------------------------------------------------------------------------ lifecycle
    def on_deactivate(self) -> None:
        if self.status is NavigationStatus.ACTIVE:
            self.status = NavigationStatus.IDLE
        self._send(0.0, 0.0)

    def step(self) -> None:
        pose = self._robot_pose()
        now = self.now
        if pose is not None:
            self._update_costmaps(pose, now)
        if self.status is not NavigationStatus.ACTIVE or self.goal is None:
            return
        stale = getattr(self._runtime.robot, "sensing_stale", None)  # a real robot's watchdog
        reason = stale() if stale is not None else None
        if reason:
            self._finish_failed(reason)  # stops the base; the executive replans or reports
            return
        if pose is None:
            self._finish_failed(f"no robot pose: the graph has no transform map -> "
                                f"{self.base_frame}")
            return
        if self.global_costmap is None:
            self._finish_failed("navigation has no map: construct it with occupancy_map= or "
                                "call set_map()")
            return
        dt = 1.0 / self.rate_hz if self.rate_hz > 0 else 0.1
        if self.recoveries.running:
            command = self.recoveries.step(pose, dt)
            if command is not None:
                self._send(*command)
                return
            self._need_plan = True
            self._progress_anchor = None
        inside_still_zone = self._record_intrusions(pose, now)
        if self._goal_reached(pose):
            return
        if self._waiting_since is not None and self.global_costmap.version == self._waited_version:
            return  # nothing changed since the last try: keep standing
        if self._should_replan(now) and not self._plan(pose, now):
            return
        planner = self.local_planner
        if self._yield_to_walkers(pose, dt):
            return
        top_speed = planner.max_vel_x
        if inside_still_zone:  # crossing someone's zone: slowly (and briefly, the path is cheapest)
            planner.max_vel_x = max(planner.min_vel_x, min(top_speed, self._zone_max_vel_x))
        try:
            command = planner.compute_velocity(pose, self._command, self._path_points(),
                                               self.local_costmap.master, self._zones_near(pose))
        finally:
            planner.max_vel_x = top_speed
        if not command.valid:
            self._stuck(pose, command.reason)
            return
        self._send(command.linear, command.angular)
        self._update_progress(pose, now)

    # ------------------------------------------------------------------------- internals
    def _costmaps(self) -> list[LayeredCostmap]:
        return [c for c in (self.global_costmap, self.local_costmap) if c is not None]

    def _robot_pose(self) -> Pose | None:
        try:
            return self.graph.pose2d(self.base_frame, "map")
        except Exception:  # noqa: BLE001 - no localisation yet
            return None

    def _update_costmaps(self, pose: Pose, now: float) -> None:
        people = people_from_graph(self.graph)
        self._people = people
        for costmap in self._costmaps():
            for layer in costmap.layers:
                if isinstance(layer, (SocialLayer, ProxemicLayer)):
                    layer.set_people(people)
        robot = self.runtime.robot
        scan = robot.laser_scan() if robot is not None else None
        if scan is not None and scan.stamp != self._last_scan_stamp:
            self._last_scan_stamp = scan.stamp
            try:
                sensor = self.graph.pose2d(scan.frame, "map")
            except Exception:  # noqa: BLE001 - a scan frame without its own arc is the base
                sensor = pose
            for costmap in self._costmaps():
                for layer in costmap.layers:
                    if isinstance(layer, ObstacleLayer) and layer.enabled:
                        layer.add_scan(scan, *sensor)
        if now - self._last_local >= self._local_period - 1e-9:
            self._last_local = now
            self.local_costmap.update(*pose)
        if self.global_costmap is not None and now - self._last_global >= self._global_period - 1e-9:
            self._last_global = now
            window = self.global_costmap.update(*pose)
            if not window.empty and self._path_changed(pose):
                self._need_plan = True

    def _path_points(self) -> np.ndarray:
        """``path`` as an (N, 2) array, converted once per new path (not on every tick)."""
        if self._path_source is not self.path or len(self._path_array) != len(self.path):
            self._path_array = np.asarray(self.path, dtype=np.float64).reshape(-1, 2)
            self._path_source = self.path
        return self._path_array

    def _path_changed(self, pose: Pose) -> bool:
        """Whether the global costmap changed along the rest of the current path."""
        if self.global_costmap is None or not self.path or len(self._path_cells) != len(self.path):
            return False
        grid = self.global_costmap.master.grid
        points = self._path_points()
        ahead = int(np.argmin(np.hypot(points[:, 0] - pose[0], points[:, 1] - pose[1])))
        values = grid[self._path_cells[ahead:, 0], self._path_cells[ahead:, 1]]
        # Cells the robot escapes through (it started inside a zone) were >= 253 at plan time.
        if (values >= INSCRIBED_INFLATED_OBSTACLE).any() and not self._escaping:
            return True
        cost = float(self._cell_costs(values).sum())
        return cost > self._cost_ahead_at_plan[ahead] * 1.02 + 1e-9

    def _cell_costs(self, values: np.ndarray) -> np.ndarray:
        return self.global_planner.neutral_cost + self.global_planner.cost_factor \
            * values.astype(np.float64)

    def _should_replan(self, now: float) -> bool:
        return self._need_plan or not self.path or now - self._last_plan_time >= self._replan_period

    def _plan(self, pose: Pose, now: float) -> bool:
        assert self.global_costmap is not None and self.goal is not None
        aim = self._aim(pose)
        result = self.global_planner.plan(self.global_costmap.master, (pose[0], pose[1]), aim)
        round_lanes = self._lanes_grid(pose, aim)
        if round_lanes is not None and result.ok:
            # Go round the walkers' lanes when a way round exists and costs no more time than
            # the yield could spend standing for the walker and then crossing.
            detour = self.global_planner.plan(round_lanes, (pose[0], pose[1]), aim)
            budget = self.local_planner.max_vel_x * (self.walker_yield.max_wait
                                                     + self.walker_yield.beat_horizon)
            if detour.ok and _length(detour.path) <= _length(result.path) + budget:
                result = detour
        self._last_plan_time = now
        self._need_plan = False
        self.last_plan = result
        if not result.ok:
            self.path = []
            self._path_cells = np.zeros((0, 2), dtype=np.int64)
            if not result.recoverable:  # fail fast: no recovery brings a goal onto the map
                self._finish_failed(f"global planner: {result.reason}")
            elif self._blocked_only_by_people(pose):
                # Socially, and usually quickest: stand and let the people pass.
                if self._waiting_since is None:
                    self._waiting_since = now
                self._waited_version = self.global_costmap.version
                self._send(0.0, 0.0)
                if now - self._waiting_since > self._people_wait_time:
                    self._waiting_since = None
                    self._stuck(pose, f"global planner: {result.reason}; people blocked the "
                                      f"way for {self._people_wait_time:g} s")
            else:
                self._waiting_since = None
                self._stuck(pose, f"global planner: {result.reason}")
            return False
        self._waiting_since = None
        self.replans += 1
        self.path = result.path
        goal_cell = self.global_costmap.master.world_to_map(*aim)
        if result.goal_cell is not None and goal_cell != (result.goal_cell[1], result.goal_cell[0]):
            self._target = result.path[-1]  # the goal was on an obstacle
        else:
            self._target = aim
        self._path_cells = result.cells
        values = self.global_costmap.master.grid[result.cells[:, 0], result.cells[:, 1]]
        # Cost of the path from each of its cells to the goal, to compare the rest of it later.
        self._cost_ahead_at_plan = np.cumsum(self._cell_costs(values)[::-1])[::-1]
        self._escaping = bool((values >= INSCRIBED_INFLATED_OBSTACLE).any())
        if self._initial_length == 0.0:
            self._initial_length = max(_length(self.path), 1e-6)
        return True

    def _lanes_grid(self, pose: Pose, aim: tuple[float, float]) -> Costmap2D | None:
        """The global costmap with the lanes of the walkers whose beat crossed the way
        (:meth:`WalkerYield.lanes`, mood mode) made non-enterable, or None when there are
        none. A lane the robot or its aim is in is left out: the yield decides there."""
        if self.social_mode != "mood" or self.global_costmap is None:
            return None
        lanes = self.walker_yield.lanes()
        if not lanes:
            return None
        master = self.global_costmap.master
        grid = None
        for x0, y0, x1, y1, reach in lanes:
            if _segment_distance(aim[0], aim[1], x0, y0, x1, y1) < reach or \
                    _segment_distance(pose[0], pose[1], x0, y0, x1, y1) < reach - _LANE_EDGE:
                continue  # the goal is in it, or the robot is well inside it
            c0, r0 = master.world_to_map_unbounded(min(x0, x1) - reach, min(y0, y1) - reach)
            c1, r1 = master.world_to_map_unbounded(max(x0, x1) + reach, max(y0, y1) + reach)
            c0, r0 = max(c0, 0), max(r0, 0)
            c1, r1 = min(c1 + 1, master.width), min(r1 + 1, master.height)
            if c0 >= c1 or r0 >= r1:
                continue
            cx = master.origin_x + (np.arange(c0, c1) + 0.5) * master.resolution
            cy = master.origin_y + (np.arange(r0, r1) + 0.5) * master.resolution
            inside = _segment_distance(cx[None, :], cy[:, None], x0, y0, x1, y1) < reach
            if grid is None:
                grid = master.grid.copy()
            # Where the robot stands stays free: it may have drifted just inside the edge.
            inside &= np.hypot(cx[None, :] - pose[0], cy[:, None] - pose[1]) > _LANE_EDGE
            window = grid[r0:r1, c0:c1]
            window[inside] = np.maximum(window[inside], INSCRIBED_INFLATED_OBSTACLE)
        if grid is None:
            return None
        out = Costmap2D(master.width, master.height, master.resolution, master.origin_x,
                        master.origin_y)
        out.grid = grid
        return out

    def _blocked_only_by_people(self, pose: Pose) -> bool:
        """Whether the goal would be reachable without the people layers' keep-out cells."""
        assert self.global_costmap is not None and self.goal is not None
        records = [layer.keep_out for layer in self.global_costmap.layers
                   if isinstance(layer, (SocialLayer, ProxemicLayer)) and layer.enabled
                   and layer.keep_out.any()]
        if not records:
            return False
        master = self.global_costmap.master
        without = Costmap2D(master.width, master.height, master.resolution, master.origin_x,
                            master.origin_y)
        without.grid = master.grid.copy()
        for record in records:
            record.restore(without.grid)
        return self.global_planner.plan(without, (pose[0], pose[1]), self._aim(pose)).ok

    def _goal_reached(self, pose: Pose) -> bool:
        assert self.goal is not None and self._target is not None
        gx, gy = self._target
        gyaw = self._target_yaw
        if math.hypot(pose[0] - gx, pose[1] - gy) > self.xy_tolerance:
            return False
        if self.approach is not None and self.approach.kind != "body":
            person = next((p for p in self._people if p.id == self.approach.person), None)
            if person is not None and \
                    math.hypot(pose[0] - person.x, pose[1] - person.y) < self.approach.radius:
                return False  # near the spot but inside the zone: not there yet
        if gyaw is not None:
            error = math.atan2(math.sin(gyaw - pose[2]), math.cos(gyaw - pose[2]))
            if abs(error) > self._yaw_tolerance:
                limit = self.local_planner.max_vel_theta
                self._send(0.0, max(-limit, min(limit, 1.5 * error)))
                return True
        self._send(0.0, 0.0)
        self.status = NavigationStatus.SUCCEEDED
        self.progress = 1.0
        notes = [self.approach.describe()] if self.approach is not None else []
        notes += [i.describe() for i in self.intrusions.values()]
        notes += self.walker_yield.notes()
        self.result_reason = "; ".join(notes)
        return True

    # ------------------------------------------------------------- people's zones
    def _social_layer(self) -> SocialLayer | None:
        """The global costmap's social layer (its mood table), enabled or not."""
        for costmap in self._costmaps():
            for layer in costmap.layers:
                if isinstance(layer, SocialLayer):
                    return layer
        return None

    def zone_radius(self, person: Person) -> float:
        """The personal-zone radius (m) of a person: the social layer's, from their mood
        belief when they have one, else from their mood's table entry."""
        layer = self._social_layer()
        if layer is not None:
            return layer.zone_radius(person)
        from cogarch.proxemics import PERSONAL_ZONE_RADIUS
        return PERSONAL_ZONE_RADIUS.get(person.mood, PERSONAL_ZONE_RADIUS["neutral"])

    def _body_radius(self) -> float:
        """How near (m) the robot's centre may come to a person's centre without touching."""
        layer = self._social_layer()
        body = layer.body_radius if layer is not None else 0.25
        return body + self.local_costmap.inscribed_radius

    def _aim(self, pose: Pose) -> tuple[float, float]:
        """Where to plan to: the goal, or the zone edge of the person the goal is an approach to."""
        assert self.goal is not None
        gx, gy = self.goal[0], self.goal[1]
        people = {p.id: p for p in self._people}
        approach: Approach | None = None
        person: Person | None = None
        if self._explicit_person is not None:
            pid, distance = self._explicit_person
            person = people.get(pid)
            if person is not None:
                gx, gy = person.x, person.y  # follow them
                self.goal = (gx, gy, self.goal[2])
                radius = distance if distance is not None else self.zone_radius(person)
                approach = Approach(pid, radius, explicit=True)
            elif self.approach is not None:  # out of sight: keep the last stop point
                return self._target or (gx, gy)
        else:
            # A goal inside someone's zone (mood mode) or on their body (any mode).
            best = math.inf
            for p in self._people:
                d = math.hypot(gx - p.x, gy - p.y)
                if self.social_mode == "mood" and d < self.zone_radius(p) and d < best:
                    best, person, approach = d, p, Approach(p.id, self.zone_radius(p))
                elif d < self._body_radius() and d < best:
                    best, person = d, p
                    approach = Approach(p.id, self._body_radius() + self._approach_margin,
                                        kind="body")
        if approach is None or person is None:
            self.approach = None
            self._target_yaw = self.goal[2]
            return gx, gy
        stand = approach.radius + (self._approach_margin if approach.kind != "body" else 0.0)
        spot = self._edge_spot(person, stand, (gx, gy), pose)
        self.approach = approach
        # Face the goal (the person, when the goal is on them).
        fx, fy = (gx, gy) if math.hypot(gx - spot[0], gy - spot[1]) > 0.05 else (person.x, person.y)
        self._target_yaw = math.atan2(fy - spot[1], fx - spot[0])
        return spot

    def _edge_spot(self, person: Person, stand: float, goal: tuple[float, float],
                   pose: Pose) -> tuple[float, float]:
        """The point ``stand`` m from ``person`` nearest the goal that the robot can stand on
        and that is in nobody else's zone (ties: nearest the robot)."""
        assert self.global_costmap is not None
        master = self.global_costmap.master
        toward = (goal[0] - person.x, goal[1] - person.y)
        if math.hypot(*toward) < 1e-3:
            toward = (pose[0] - person.x, pose[1] - person.y)
        base = math.atan2(toward[1], toward[0])
        best: tuple[float, float, float] | None = None
        spot = (person.x + stand * math.cos(base), person.y + stand * math.sin(base))
        for k in range(72):
            angle = base + math.radians(5.0 * ((k + 1) // 2) * (1 if k % 2 else -1))
            x, y = person.x + stand * math.cos(angle), person.y + stand * math.sin(angle)
            cell = master.world_to_map(x, y)
            if cell is None or master.grid[cell[1], cell[0]] >= INSCRIBED_INFLATED_OBSTACLE:
                continue
            if any(other.id != person.id and math.hypot(x - other.x, y - other.y)
                   < self.zone_radius(other) for other in self._people):
                continue
            key = (round(math.hypot(x - goal[0], y - goal[1]), 3),
                   math.hypot(x - pose[0], y - pose[1]))
            if best is None or key < best[:2]:
                best = (*key, 0.0)
                spot = (x, y)
        return spot

    def _zones_near(self, pose: Pose) -> np.ndarray | None:
        """The personal zones the DWA's rollouts can reach (mood mode), or None.

        The approached person's zone is left out: the robot is meant to come to its edge.
        """
        if self.social_mode != "mood":
            return None
        layer = self._social_layer()
        if layer is None:
            return None
        reach = self.local_planner.max_vel_x * self.local_planner.sim_time + 0.5
        skip = self.approach.person if self.approach is not None else None
        rows = [layer.zone_row(p) for p in self._people if p.id != skip
                and math.hypot(p.x - pose[0], p.y - pose[1])
                < reach + layer.reach_of(p.mood, p.speed, layer.zone_radius(p))]
        return zone_rows(rows) if rows else None

    def _yield_to_walkers(self, pose: Pose, dt: float) -> bool:
        """Stand still this cycle for a walker whose zone is about to cross the path (mood
        mode; bounded, see :mod:`yielding`), turned to watch them; whether the robot stands."""
        if self.social_mode != "mood" or not self.walker_yield.enabled:
            return False
        skip = self.approach.person if self.approach is not None else None
        people = [Walker(p.id, p.x, p.y, p.vx, p.vy, self._yield_radius(p), p.last_seen)
                  for p in self._people if p.id != skip]
        walkers = [w for w in people if math.hypot(w.vx, w.vy) >= self.walker_yield.min_speed]
        if not people and not self.walker_yield.beats and self.walker_yield.yielding_to is None:
            return False
        conflict = self.walker_yield.decide(pose, self._path_points(),
                                            self.local_planner.max_vel_x, walkers, dt,
                                            now=self.now, people=people,
                                            turn_rate=self.local_planner.max_vel_theta)
        if conflict is None:
            return False
        turn = 0.0
        if conflict.look_at is not None:  # watch the walker: the camera sees ahead only
            error = math.atan2(conflict.look_at[1] - pose[1], conflict.look_at[0] - pose[0]) \
                - pose[2]
            error = math.atan2(math.sin(error), math.cos(error))
            limit = self.local_planner.max_vel_theta
            turn = max(-limit, min(limit, 1.5 * error)) if abs(error) > 0.1 else 0.0
        self._send(0.0, turn)
        self._progress_anchor = None  # standing on purpose is not being stuck
        return True

    def _yield_radius(self, person: Person) -> float:
        """The zone a walker is yielded to: theirs once their mood was read; the largest of
        the table while it never was (the zone in the costmaps stays the paper's neutral one:
        waiting for someone whose mood is unknown as for the touchiest costs only time, a
        walker met inside their real zone is an intrusion)."""
        layer = self._social_layer()
        if person.mood_observed or person.mood_probabilities:
            return self.zone_radius(person)
        if layer is None:
            return self.zone_radius(person)
        return max(layer.personal_zone_radius.values())

    @property
    def yielding_to(self) -> str | None:
        """The walker the robot stands still for now (mood mode), or None."""
        return self.walker_yield.yielding_to

    def _record_intrusions(self, pose: Pose, now: float) -> bool:
        """Update :attr:`intrusions`; whether the robot is inside a standing person's zone."""
        dt = 0.0 if self._last_step_time is None else max(0.0, now - self._last_step_time)
        self._last_step_time = now
        inside_still = False
        for person in self._people:
            radius = self.zone_radius(person)
            d = math.hypot(pose[0] - person.x, pose[1] - person.y)
            if d >= radius:
                continue
            record = self.intrusions.get(person.id)
            if record is None:
                record = self.intrusions[person.id] = ZoneIntrusion(person.id, radius, d)
            record.closest = min(record.closest, d)
            record.seconds += dt
            if person.speed < STILL_SPEED:
                inside_still = True
        return inside_still and self.social_mode == "mood"

    def _update_progress(self, pose: Pose, now: float) -> None:
        if self.path and self._initial_length > 0:
            remaining = _remaining_length(self._path_points(), pose)
            self.progress = max(self.progress, min(1.0, max(0.0, 1.0 - remaining
                                                            / self._initial_length)))
        anchor = self._progress_anchor
        if anchor is None or math.hypot(pose[0] - anchor[0], pose[1] - anchor[1]) \
                >= self._movement_radius:
            self._progress_anchor = (pose[0], pose[1], now)
        elif now - anchor[2] > self._movement_time:
            self._stuck(pose, f"no progress: moved less than {self._movement_radius} m in "
                              f"{self._movement_time} s")

    def _stuck(self, pose: Pose, reason: str) -> None:
        self._send(0.0, 0.0)
        if self.recoveries.exhausted:
            self._finish_failed(f"{reason} (after {self.recoveries.attempts} recovery attempts)")
            return
        self.recoveries.begin(pose)
        self._progress_anchor = None

    def _finish_failed(self, reason: str) -> None:
        self._send(0.0, 0.0)
        self.status = NavigationStatus.FAILED
        self.failure_reason = reason

    def _send(self, linear: float, angular: float) -> None:
        self._command = (float(linear), float(angular))
        robot = self._runtime.robot if self._runtime is not None else None
        if robot is not None:
            robot.send_velocity(self._command[0], self._command[1])


def _rate(config: NavigationConfig, section: str, key: str) -> float:
    value = float(config.section(section)[key])
    if not value > 0:
        name = f"{section}.{key}"
        raise ConfigError(f"must be a rate > 0 (Hz), got {value}", file=config.source,
                          line=config.lines.get(name), key=name)
    return value


def _walker_yield(config: NavigationConfig) -> WalkerYield:
    """``behavior_server.walker_yield`` as a :class:`WalkerYield`."""
    params = dict(config.section("behavior_server").get("walker_yield") or {})
    known = ("max_wait", "horizon", "step", "margin", "min_speed", "beat_horizon",
             "turn_wait", "beat_memory")
    for name, value in params.items():
        key = f"behavior_server.walker_yield.{name}"
        if name not in known:
            raise ConfigError(f"unknown parameter{closest(str(name), known)}; known: "
                              f"{', '.join(known)}", file=config.source,
                              line=config.lines.get(key), key=key)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(f"expected a number, got {value!r}", file=config.source,
                              line=config.lines.get(key), key=key)
    try:
        return WalkerYield(**{k: float(v) for k, v in params.items()})
    except ConfigError as exc:
        raise ConfigError(exc.message, file=config.source,
                          line=config.lines.get(exc.key or ""), key=exc.key) from None


#: m: a robot this near a walker's lane edge (inside) plans round it from where it stands.
_LANE_EDGE = 0.35


def _segment_distance(px, py, x0: float, y0: float, x1: float, y1: float):  # type: ignore[no-untyped-def]
    """Distance from point(s) (px, py) to the segment (x0, y0)-(x1, y1)."""
    dx, dy = x1 - x0, y1 - y0
    length2 = dx * dx + dy * dy
    t = 0.0 if length2 == 0 else np.clip(((px - x0) * dx + (py - y0) * dy) / length2, 0.0, 1.0)
    return np.hypot(px - x0 - t * dx, py - y0 - t * dy)


def _length(path: list[tuple[float, float]]) -> float:
    if len(path) < 2:
        return 0.0
    p = np.asarray(path)
    return float(np.hypot(*np.diff(p, axis=0).T).sum())


def _remaining_length(path: list[tuple[float, float]] | np.ndarray, pose: Pose) -> float:
    p = np.asarray(path)
    nearest = int(np.argmin(np.hypot(p[:, 0] - pose[0], p[:, 1] - pose[1])))
    return float(np.hypot(p[nearest, 0] - pose[0], p[nearest, 1] - pose[1])) + \
        _length(path[nearest:])
