"""The localisation skill's parameters, with the names a Nav2 AMCL user knows."""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any

from cogarch.errors import ConfigError, closest

#: Parameters that must be > 0 (the others must be >= 0).
_POSITIVE = ("particles", "laser_max_beams", "laser_likelihood_max_dist", "sigma_hit",
             "update_min_d", "update_min_a", "fit_distance", "lost_updates",
             "beam_skip_distance")
#: Parameters that are integers.
_INTEGER = ("particles", "laser_max_beams", "lost_updates")
#: Parameters that are shares in [0, 1].
_SHARES = ("z_hit", "z_rand", "lost_fit", "lost_drop", "beam_skip_threshold", "beam_skip_error_threshold")
#: Parameters that are true or false.
_BOOLEAN = ("do_beamskip",)


@dataclass(frozen=True)
class LocalizationConfig:
    """How the particle filter localises (AMCL's parameters where AMCL has one).

    The defaults differ from Nav2's where the simulated TIAGo-like base differs from the
    robots Nav2 is tuned for: ``alpha2``, ``alpha3`` 0.03 and ``alpha1`` 0.01 (Nav2: 0.2)
    cover the less helpful world's odometry drift with a margin of 1.5 to 4 in standard
    deviation (with ``alpha1`` 0.03 the heading wandered by up to 5 degrees while the robot
    turned in the crowded cab), ``alpha4`` 0.005 (its
    odometry has no distance error from turning on the spot), and ``sigma_hit`` 0.1 m
    (Nav2: 0.2) suits a laser with centimetre noise; docs/localization.md has the figures.

    Attributes:
        particles: particles in the filter (a fixed count; AMCL adapts between
            ``min_particles`` and ``max_particles`` by KLD sampling, which cogarch does not).
        alpha1: rotation noise from rotation (AMCL's odometry model, per unit of motion).
        alpha2: rotation noise from translation.
        alpha3: translation noise from translation.
        alpha4: translation noise from rotation.
        laser_max_beams: beams of each scan used in the update (evenly spread).
        laser_likelihood_max_dist: distance (m) to the nearest wall beyond which a beam
            end counts as far from everything.
        sigma_hit: std (m) of a beam end around the wall it hit.
        z_hit: weight of the hit part of the beam model.
        z_rand: weight of the random part (people, closed doors: what the map lacks).
        do_beamskip: leave out the beams that end far from every wall for most particles
            (people, a closed door: what the map lacks) ...
        beam_skip_distance: ... farther than this (m) ...
        beam_skip_threshold: ... for more than this share of the particles; unless more
            than ``beam_skip_error_threshold`` of the beams would go.
        update_min_d: metres driven before the filter takes the next scan.
        update_min_a: radians turned before the filter takes the next scan.
        initial_cov_xx, initial_cov_yy: variance (m^2) of the start pose's x and y.
        initial_cov_aa: variance (rad^2) of the start pose's heading.
        fit_distance: a beam end this close (m) to a wall of the map fits the map.
        lost_fit: the filter is *lost* when fewer than this share of beams fit the map ...
        lost_updates: ... for this many updates in a row (a kidnapped robot, a wrong floor);
        lost_drop: ... or when the fit falls below this share of its level so far.
    """

    particles: int = 300
    alpha1: float = 0.01
    alpha2: float = 0.03
    alpha3: float = 0.03
    alpha4: float = 0.005
    laser_max_beams: int = 60
    laser_likelihood_max_dist: float = 2.0
    sigma_hit: float = 0.1
    z_hit: float = 0.5
    z_rand: float = 0.5
    do_beamskip: bool = True
    beam_skip_distance: float = 0.5
    beam_skip_threshold: float = 0.3
    beam_skip_error_threshold: float = 0.9
    update_min_d: float = 0.2
    update_min_a: float = 0.2
    initial_cov_xx: float = 0.25 ** 2
    initial_cov_yy: float = 0.25 ** 2
    initial_cov_aa: float = (math.pi / 24) ** 2
    fit_distance: float = 0.2
    lost_fit: float = 0.35
    lost_updates: int = 3
    lost_drop: float = 0.6

    @classmethod
    def from_dict(cls, values: dict[str, Any], file: str | None = None,
                  key: str = "localization", lines: dict[str, int] | None = None
                  ) -> LocalizationConfig:
        """Defaults overridden by ``values``, every key and value checked.

        Args:
            values: parameter name -> value.
            file, key, lines: where the values came from, for messages (the section's key,
                and the line of each parameter).

        Raises:
            ConfigError: an unknown parameter (with the closest name) or a bad value.
        """
        names = [f.name for f in fields(cls)]
        lines = lines or {}
        checked: dict[str, Any] = {}
        for name, value in values.items():
            where = f"{key}.{name}"
            if name not in names:
                raise ConfigError(f"unknown localisation parameter '{name}'"
                                  f"{closest(name, names)}; expected one of {', '.join(names)}",
                                  file=file, line=lines.get(name), key=where)
            checked[name] = _checked(name, value, file, lines.get(name), where)
        if checked.get("z_hit", cls.z_hit) + checked.get("z_rand", cls.z_rand) <= 0:
            raise ConfigError("z_hit and z_rand must not both be 0", file=file, key=key)
        return cls(**checked)


def _checked(name: str, value: Any, file: str | None, line: int | None, where: str) -> Any:
    if name in _BOOLEAN:
        if not isinstance(value, bool):
            raise ConfigError(f"expected true or false, got {value!r}", file=file, line=line,
                              key=where)
        return value
    integer = name in _INTEGER
    ok = not isinstance(value, bool) and (isinstance(value, int) if integer else
                                          isinstance(value, (int, float)) and math.isfinite(value))
    low = "> 0" if name in _POSITIVE else ">= 0"
    if ok:
        ok = value > 0 if name in _POSITIVE else value >= 0
        if name in _SHARES:
            ok = ok and value <= 1
            low = "in [0, 1]"
    if not ok:
        kind = "an integer" if integer else "a number"
        raise ConfigError(f"expected {kind} {low}, got {value!r}", file=file, line=line, key=where)
    return int(value) if integer else float(value)


def read_localization(node: Any) -> LocalizationConfig:
    """The config of a YAML ``localization:`` mapping (a ``Located`` value).

    Raises:
        ConfigError: not a mapping, an unknown key or a bad value, with the file and line.
    """
    section = node.section()
    values = {k: v.value for k, v in section}
    lines = {k: v.line for k, v in section}
    return LocalizationConfig.from_dict(values, file=node.file, key=node.path or "localization",
                                        lines=lines)
