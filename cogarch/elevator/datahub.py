"""A stand-in for the SciRoc MK:DataHub: the shop list from which the robot takes its floor."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from cogarch.components import Component
from cogarch.errors import ConfigError, closest
from cogarch.user_files import read_text, yaml_error

#: Keys every shop entry has in the SciRoc data hub, and the type each must have.
SHOP_KEYS: dict[str, type | tuple[type, ...]] = {
    "id": str, "type": str, "floor": int, "description": str, "goal": bool}


@dataclass(frozen=True)
class Shop:
    """One entry of the shop list.

    Attributes:
        id: the data hub's identifier.
        type: what kind of place it is ("shop", "restaurant", ...).
        floor: the floor it is on (0 is the ground floor).
        description: free text, as the data hub gives it.
        goal: True for the shop the robot has to reach.
    """

    id: str
    type: str
    floor: int
    description: str
    goal: bool


class DataHub:
    """The shop list of one mission, read from a JSON or YAML file.

    The file holds a list of shops (or a mapping with a ``shops`` list), each with ``id``,
    ``type``, ``floor``, ``description`` and ``goal``; exactly one shop is the goal.

    Args:
        shops: the shop list.
        source: where it came from, for error messages.

    Raises:
        ConfigError: no shop, no goal or several goals, or duplicate ids.
    """

    def __init__(self, shops: list[Shop], source: str = "<shop list>") -> None:
        self.source = source
        if not shops:
            raise ConfigError("the shop list is empty; expected at least one shop", file=source)
        seen: set[str] = set()
        for index, shop in enumerate(shops):
            if shop.id in seen:
                raise ConfigError(f"duplicate shop id '{shop.id}'", file=source,
                                  key=f"shops[{index}].id")
            seen.add(shop.id)
        goals = [s for s in shops if s.goal]
        if len(goals) != 1:
            raise ConfigError(f"expected exactly one shop with goal: true, found {len(goals)}"
                              + (f" ({', '.join(s.id for s in goals)})" if goals else ""),
                              file=source)
        self._shops = list(shops)

    @classmethod
    def load(cls, path: str | Path) -> DataHub:
        """Read a shop list file (``.json``, ``.yaml`` or ``.yml``).

        Raises:
            ConfigError: unreadable file, bad syntax, a missing key or a value of the wrong type.
        """
        path = Path(path)
        source = str(path)
        if path.suffix not in (".json", ".yaml", ".yml"):
            raise ConfigError(f"unknown shop list format '{path.suffix}'; expected .json, "
                              ".yaml or .yml", file=source)
        text = read_text(path, "shop list")
        if path.suffix == ".json":
            try:
                data = json.loads(text)
            except json.JSONDecodeError as exc:
                raise ConfigError(f"invalid JSON: {exc.msg}", file=source,
                                  line=exc.lineno) from None
        else:
            try:
                data = yaml.safe_load(text)
            except yaml.YAMLError as exc:
                raise yaml_error(exc, text, source) from None
        return cls.from_data(data, source)

    @classmethod
    def from_data(cls, data: Any, source: str = "<shop list>") -> DataHub:
        """Build from parsed JSON/YAML: a list of shops or ``{"shops": [...]}``.

        Raises:
            ConfigError: a missing or unknown key, or a value of the wrong type.
        """
        key_prefix = ""
        if isinstance(data, dict):
            unknown = sorted(set(data) - {"shops"})
            if unknown:
                raise ConfigError(f"unknown key(s) {unknown}; expected only 'shops'", file=source,
                                  key=unknown[0])
            data = data.get("shops")
            key_prefix = "shops"
        if not isinstance(data, list):
            raise ConfigError("expected a list of shops", file=source, key=key_prefix or None)
        shops: list[Shop] = []
        for index, entry in enumerate(data):
            where = f"{key_prefix}[{index}]"
            if not isinstance(entry, dict):
                raise ConfigError(f"expected a mapping with keys {list(SHOP_KEYS)}", file=source,
                                  key=where)
            missing = [k for k in SHOP_KEYS if k not in entry]
            if missing:
                raise ConfigError(f"missing key(s) {missing}", file=source, key=where)
            unknown = sorted(set(entry) - set(SHOP_KEYS))
            if unknown:
                raise ConfigError(f"unknown key(s) {unknown}; expected {list(SHOP_KEYS)}",
                                  file=source, key=f"{where}.{unknown[0]}")
            for key, expected in SHOP_KEYS.items():
                value = entry[key]
                # bool is an int in Python; a floor of `true` is a typo, not floor 1.
                wrong = (not isinstance(value, expected)
                         or (expected is int and isinstance(value, bool)))
                if wrong:
                    raise ConfigError(f"expected {expected.__name__}, got {value!r}",  # type: ignore[union-attr]
                                      file=source, key=f"{where}.{key}")
            if entry["floor"] < 0:
                raise ConfigError(f"floor must be >= 0, got {entry['floor']}", file=source,
                                  key=f"{where}.floor")
            shops.append(Shop(**{k: entry[k] for k in SHOP_KEYS}))
        return cls(shops, source)

    # ------------------------------------------------------------------------------ queries
    def shops(self) -> list[Shop]:
        """Every shop, in the order of the list."""
        return list(self._shops)

    def shop(self, shop_id: str) -> Shop:
        """The shop with this id.

        Raises:
            ConfigError: no such shop.
        """
        for s in self._shops:
            if s.id == shop_id:
                return s
        raise ConfigError(f"no shop '{shop_id}'{closest(shop_id, [s.id for s in self._shops])}",
                          file=self.source)

    def goal_shop(self) -> Shop:
        """The shop the robot has to reach."""
        return next(s for s in self._shops if s.goal)

    def target_floor(self) -> int:
        """The floor of the goal shop: where the robot takes the elevator to."""
        return self.goal_shop().floor


class DataHubService(Component):
    """The data hub as a component, so mission states reach it by name (``datahub``).

    Event-driven (it never ticks): states call ``component("datahub").hub``.

    Args:
        hub: the shop list it serves.
    """

    name = "datahub"
    rate_hz = 0.0

    def __init__(self, hub: DataHub, name: str | None = None) -> None:
        super().__init__(name)
        self.hub = hub
