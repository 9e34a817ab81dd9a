"""Navigation parameters: YAML with Nav2's names, validated, and the costmaps and planners built from them."""

from __future__ import annotations

import copy
import inspect
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from cogarch.errors import ConfigError, WiringError, closest
from cogarch.tier4_skills.navigation.costmap import (
    FREE_SPACE,
    NO_INFORMATION,
    Costmap2D,
    LayeredCostmap,
)
from cogarch.tier4_skills.navigation.global_planner import GlobalPlanner
from cogarch.tier4_skills.navigation.layer_registry import resolve_layer
from cogarch.tier4_skills.navigation.local_planner import DWAPlanner
from cogarch.tier4_skills.navigation.occupancy_map import OccupancyMap
from cogarch.tier4_skills.navigation.recoveries import (
    BackUp,
    ClearCostmaps,
    Recovery,
    RecoverySequence,
    Spin,
)
from cogarch.user_files import read_text, yaml_error

#: The parameter file shipped with the package.
DEFAULT_CONFIG_PATH = Path(__file__).with_name("navigation.yaml")

SOCIAL_MODES = ("default", "lu_smart", "mood")
RECOVERIES = ("clear_costmaps", "spin", "backup")

_NUMBER = (int, float)
# Keys of each section and their types; a section's layer entries are checked separately.
_SCHEMA: dict[str, dict[str, Any]] = {
    "": {"social_mode": str, "robot_radius": _NUMBER, "footprint": list,
         "global_costmap": dict, "local_costmap": dict, "planner_server": dict,
         "controller_server": dict, "behavior_server": dict},
    "global_costmap": {"update_frequency": _NUMBER, "track_unknown_space": bool,
                       "plugins": list},
    "local_costmap": {"update_frequency": _NUMBER, "rolling_window": bool, "width": _NUMBER,
                      "height": _NUMBER, "resolution": _NUMBER, "track_unknown_space": bool,
                      "plugins": list},
    "planner_server": {"expected_planner_frequency": _NUMBER, "neutral_cost": _NUMBER,
                       "cost_factor": _NUMBER, "tolerance": _NUMBER, "allow_unknown": bool,
                       "exact_search_max_cells": int, "coarse_factor": int,
                       "corridor_margin": int, "smooth_path": bool,
                       "jump_points": bool},
    "controller_server": {"controller_frequency": _NUMBER, "xy_goal_tolerance": _NUMBER,
                          "yaw_goal_tolerance": _NUMBER, "required_movement_radius": _NUMBER,
                          "movement_time_allowance": _NUMBER, "zone_max_vel_x": _NUMBER,
                          "approach_margin": _NUMBER, "FollowPath": dict},
    "behavior_server": {"max_recovery_attempts": int, "recoveries": list, "spin": dict,
                        "backup": dict, "people_wait_time": _NUMBER, "walker_yield": dict},
}


@dataclass
class NavigationConfig:
    """Validated navigation parameters (the YAML document as nested dicts).

    Build it with :func:`load_config` / :func:`default_config`, or ``NavigationConfig.from_dict``
    for overrides in code; the ``make_*`` methods build the parts.
    """

    data: dict[str, Any]
    source: str = str(DEFAULT_CONFIG_PATH)
    lines: dict[str, int] = field(default_factory=dict)

    # ----------------------------------------------------------------------- loading
    @classmethod
    def from_dict(cls, overrides: dict[str, Any] | None = None, *, source: str = "<dict>",
                  lines: dict[str, int] | None = None) -> NavigationConfig:
        """The defaults with ``overrides`` merged in (nested dicts merge, lists replace).

        Raises:
            ConfigError: an unknown key, a value of the wrong type or an unknown layer plugin.
        """
        config = cls(copy.deepcopy(_defaults()), source, dict(lines or {}))
        if overrides:
            if not isinstance(overrides, dict):
                raise ConfigError("navigation parameters must be a mapping", file=source)
            config._check(overrides, "")
            _merge(config.data, overrides)
        config._check(config.data, "")
        return config

    def section(self, name: str) -> dict[str, Any]:
        return self.data[name]

    @property
    def social_mode(self) -> str:
        return str(self.data["social_mode"])

    @property
    def max_vel_x(self) -> float:
        return float(self.data["controller_server"]["FollowPath"]["max_vel_x"])

    # ----------------------------------------------------------------------- checking
    def _error(self, key: str, message: str) -> ConfigError:
        return ConfigError(message, file=self.source, line=self.lines.get(key), key=key)

    def _check(self, data: dict[str, Any], section: str) -> None:
        for name, value in data.items():
            key = f"{section}.{name}" if section else str(name)
            schema = _SCHEMA[section]
            if name in schema:
                expected = schema[name]
                if isinstance(value, bool) and expected is not bool and expected != int:
                    raise self._error(key, f"expected {_type_name(expected)}, got {value!r}")
                if not isinstance(value, expected) or (expected == int and isinstance(value, bool)):
                    raise self._error(key, f"expected {_type_name(expected)}, got {value!r}")
                if name in _SCHEMA and isinstance(value, dict):
                    self._check(value, name)
            elif section in ("global_costmap", "local_costmap") and isinstance(value, dict):
                self._check_layer(key, value)
            else:
                raise self._error(key, f"unknown parameter{closest(str(name), schema)}; "
                                       f"known: {', '.join(schema)}")
        if section == "" and "robot_radius" in data and not data["robot_radius"] > 0:
            raise self._error("robot_radius", f"must be > 0 (m), got {data['robot_radius']}")
        if section == "" and data.get("footprint"):
            points = data["footprint"]
            if len(points) < 3 or not all(
                    isinstance(p, (list, tuple)) and len(p) == 2
                    and all(isinstance(v, _NUMBER) and not isinstance(v, bool) for v in p)
                    for p in points):
                raise self._error("footprint", "must be [] or a polygon of at least three "
                                               f"[x, y] points in base_link, got {points!r}")
        if section == "" and "social_mode" in data and data["social_mode"] not in SOCIAL_MODES:
            raise self._error("social_mode", f"must be one of {', '.join(SOCIAL_MODES)}, got "
                                             f"{data['social_mode']!r}"
                                             f"{closest(str(data['social_mode']), SOCIAL_MODES)}")
        if section == "behavior_server":
            for index, name in enumerate(data.get("recoveries", [])):
                if name not in RECOVERIES:
                    raise self._error(f"behavior_server.recoveries[{index}]",
                                      f"unknown recovery {name!r}{closest(str(name), RECOVERIES)};"
                                      f" known: {', '.join(RECOVERIES)}")

    def _check_layer(self, key: str, params: dict[str, Any]) -> None:
        plugin = params.get("plugin")
        if not isinstance(plugin, str):
            raise self._error(f"{key}.plugin", "each layer needs 'plugin: <LayerName>'")
        try:
            layer_class = resolve_layer(plugin)
        except WiringError as exc:
            raise self._error(f"{key}.plugin", str(exc)) from None
        accepted = _accepted_parameters(layer_class)
        for name in params:
            if name != "plugin" and name not in accepted:
                raise self._error(f"{key}.{name}", f"unknown parameter of {plugin}"
                                                   f"{closest(str(name), accepted)}; known: "
                                                   f"{', '.join(sorted(accepted))}")

    # ----------------------------------------------------------------------- building
    def make_costmap(self, name: str, occupancy_map: OccupancyMap | None) -> LayeredCostmap:
        """Build ``global_costmap`` (the map's size) or ``local_costmap`` (a rolling window).

        Raises:
            ConfigError: a layer rejects its parameters, or the global costmap has no map.
        """
        section = self.data[name]
        unknown = NO_INFORMATION if section.get("track_unknown_space", True) else FREE_SPACE
        rolling = bool(section.get("rolling_window", False))
        if rolling:
            resolution = float(section["resolution"])
            width = max(1, int(round(float(section["width"]) / resolution)))
            height = max(1, int(round(float(section["height"]) / resolution)))
            master = Costmap2D(width, height, resolution, default_value=unknown)
        else:
            if occupancy_map is None:
                raise self._error(name, "the global costmap needs an occupancy map")
            master = Costmap2D(occupancy_map.width, occupancy_map.height,
                               occupancy_map.resolution, occupancy_map.origin[0],
                               occupancy_map.origin[1], default_value=unknown)
        footprint = [tuple(p) for p in self.data.get("footprint") or []]
        costmap = LayeredCostmap(master, rolling_window=rolling, name=name,
                                 footprint=footprint or None,
                                 robot_radius=float(self.data["robot_radius"]))
        for index, layer_name in enumerate(section["plugins"]):
            params = section.get(layer_name)
            if not isinstance(params, dict):
                raise self._error(f"{name}.plugins[{index}]",
                                  f"layer '{layer_name}' has no parameter block '{name}."
                                  f"{layer_name}' with its plugin")
            kwargs = {k: v for k, v in params.items() if k != "plugin"}
            layer_class = resolve_layer(params["plugin"])
            if "occupancy_map" in _accepted_parameters(layer_class):
                kwargs["occupancy_map"] = occupancy_map
                if "track_unknown_space" not in kwargs:
                    kwargs["track_unknown_space"] = bool(section.get("track_unknown_space", True))
            try:
                layer = layer_class(layer_name, **kwargs)
            except ConfigError as exc:
                if exc.file:  # about another file (the map), not these parameters
                    raise
                raise ConfigError(exc.message, file=self.source,
                                  line=self.lines.get(f"{name}.{exc.key}"),
                                  key=f"{name}.{exc.key}" if exc.key else f"{name}.{layer_name}"
                                  ) from None
            costmap.add_layer(layer)
        return costmap

    def make_global_planner(self) -> GlobalPlanner:
        p = self.data["planner_server"]
        try:
            return GlobalPlanner(**{k: v for k, v in p.items()
                                    if k != "expected_planner_frequency"})
        except ConfigError as exc:
            key = f"planner_server.{exc.key}"
            raise ConfigError(exc.message, file=self.source, line=self.lines.get(key),
                              key=key) from None

    def make_local_planner(self) -> DWAPlanner:
        controller = self.data["controller_server"]
        params = dict(controller["FollowPath"])
        params["controller_frequency"] = controller["controller_frequency"]
        accepted = _accepted_parameters(DWAPlanner)
        for name in params:
            if name not in accepted:
                raise self._error(f"controller_server.FollowPath.{name}",
                                  f"unknown DWA parameter{closest(name, accepted)}")
        try:
            return DWAPlanner(**params)
        except ConfigError as exc:
            key = f"controller_server.FollowPath.{exc.key}"
            raise ConfigError(exc.message, file=self.source, line=self.lines.get(key),
                              key=key) from None

    def make_recoveries(self, clear_costmaps: Any) -> RecoverySequence:
        b = self.data["behavior_server"]
        behaviours: list[Recovery] = []
        for name in b["recoveries"]:
            if name == "clear_costmaps":
                behaviours.append(ClearCostmaps(clear_costmaps))
            elif name == "spin":
                behaviours.append(Spin(**b.get("spin", {})))
            else:
                behaviours.append(BackUp(**b.get("backup", {})))
        return RecoverySequence(behaviours, b["max_recovery_attempts"])


def load_config(path: str | Path | None = None) -> NavigationConfig:
    """Load parameters from a YAML file over the defaults (the shipped file when ``path`` is None).

    Raises:
        ConfigError: unreadable file, bad YAML, unknown key or bad value (file, line and key).
    """
    if path is None:
        return default_config()
    path = Path(path)
    text = read_text(path, "navigation parameters file")
    data, lines = _parse(text, str(path))
    return NavigationConfig.from_dict(data or {}, source=str(path), lines=lines)


def default_config() -> NavigationConfig:
    """The parameters shipped in ``navigation.yaml``."""
    return NavigationConfig(copy.deepcopy(_defaults()), str(DEFAULT_CONFIG_PATH))


_DEFAULTS: dict[str, Any] | None = None


def _defaults() -> dict[str, Any]:
    global _DEFAULTS
    if _DEFAULTS is None:
        _DEFAULTS, _ = _parse(DEFAULT_CONFIG_PATH.read_text(), str(DEFAULT_CONFIG_PATH))
    return _DEFAULTS


def _parse(text: str, source: str) -> tuple[Any, dict[str, int]]:
    try:
        data = yaml.safe_load(text)
        node = yaml.compose(text)
    except yaml.YAMLError as exc:
        raise yaml_error(exc, text, source) from None
    lines: dict[str, int] = {}
    _collect_lines(node, "", lines)
    return data, lines


def _collect_lines(node: Any, prefix: str, lines: dict[str, int]) -> None:
    if isinstance(node, yaml.MappingNode):
        for key, value in node.value:
            path = f"{prefix}.{key.value}" if prefix else str(key.value)
            lines[path] = key.start_mark.line + 1
            _collect_lines(value, path, lines)


def _merge(base: dict[str, Any], overrides: dict[str, Any]) -> None:
    for key, value in overrides.items():
        if isinstance(value, dict) and isinstance(base.get(key), dict):
            _merge(base[key], value)
        else:
            base[key] = copy.deepcopy(value)


def _accepted_parameters(cls: Any) -> set[str]:
    names: set[str] = set()
    for klass in inspect.getmro(cls):
        init = klass.__dict__.get("__init__")
        if init is None:
            continue
        for p in inspect.signature(init).parameters.values():
            if p.kind is p.KEYWORD_ONLY:
                names.add(p.name)
    return names


def _type_name(expected: Any) -> str:
    if expected is _NUMBER:
        return "a number"
    return {bool: "true or false", int: "an integer", str: "text", list: "a list",
            dict: "a mapping"}.get(expected, str(expected))
