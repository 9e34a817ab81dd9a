"""A likelihood-field particle filter (Monte Carlo localisation as AMCL does it), in numpy."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from cogarch.tier4_skills.localization.config import LocalizationConfig
from cogarch.tier4_skills.localization.likelihood_field import LikelihoodField

Pose = tuple[float, float, float]


def _wrap(angle: np.ndarray | float) -> np.ndarray | float:
    return (angle + np.pi) % (2.0 * np.pi) - np.pi


@dataclass(frozen=True)
class PoseEstimate:
    """The filter's belief: the mean pose, its spread, and how well the last scan fit the map.

    Attributes:
        pose: (x, y, yaw) in the map, the particles' weighted mean.
        std_xy: the particles' position spread (m, the root of the covariance's trace).
        std_yaw: their heading spread (rad, circular).
        fit: share of the last scan's beams ending within ``fit_distance`` of a wall of the
            map, seen from ``pose`` (1 before any scan).
    """

    pose: Pose
    std_xy: float
    std_yaw: float
    fit: float


class ParticleFilter:
    """Particles (x, y, yaw) moved by odometry and weighed by laser scans against a map.

    The motion model is AMCL's differential-drive odometry model (a rotation, a translation,
    a rotation, each with noise from ``alpha1..alpha4``); the measurement model is the
    likelihood field (each beam end scored by its distance to the nearest wall, a Gaussian of
    ``sigma_hit`` mixed with a uniform ``z_rand`` for what the map lacks); resampling is
    low-variance (systematic), and only when the effective sample size falls below half the
    particles, so that a filter standing still does not collapse onto one particle.

    Args:
        field: the map's likelihood field.
        config: the parameters.
        rng: the filter's random generator (the same seed gives the same estimates).
    """

    def __init__(self, field: LikelihoodField, config: LocalizationConfig,
                 rng: np.random.Generator) -> None:
        self.field = field
        self.config = config
        self.rng = rng
        n = config.particles
        self.particles = np.zeros((n, 3))
        self.weights = np.full(n, 1.0 / n)
        self.fit = 1.0
        self.updates = 0

    # ------------------------------------------------------------------------ belief
    def initialise(self, pose: Pose, cov: tuple[float, float, float] | None = None) -> None:
        """Spread the particles around ``pose`` with variances ``cov`` (x, y, yaw; the
        config's ``initial_cov_*`` by default)."""
        c = self.config
        vx, vy, va = cov if cov is not None else (c.initial_cov_xx, c.initial_cov_yy,
                                                  c.initial_cov_aa)
        n = c.particles
        noise = self.rng.normal(0.0, 1.0, (n, 3)) * np.sqrt([vx, vy, va])
        self.particles = np.asarray(pose, dtype=float) + noise
        self.particles[:, 2] = _wrap(self.particles[:, 2])
        self.weights = np.full(n, 1.0 / n)
        self.fit = 1.0

    def estimate(self) -> PoseEstimate:
        """The weighted mean pose and the spread (circular mean for the heading)."""
        w = self.weights
        p = self.particles
        x, y = float(w @ p[:, 0]), float(w @ p[:, 1])
        s, c = float(w @ np.sin(p[:, 2])), float(w @ np.cos(p[:, 2]))
        yaw = math.atan2(s, c)
        var = float(w @ ((p[:, 0] - x) ** 2 + (p[:, 1] - y) ** 2))
        resultant = min(math.hypot(s, c), 1.0)
        std_yaw = math.sqrt(max(-2.0 * math.log(max(resultant, 1e-12)), 0.0))
        return PoseEstimate((x, y, yaw), math.sqrt(var), std_yaw, self.fit)

    # ------------------------------------------------------------------------ motion
    def predict(self, before: Pose, after: Pose) -> None:
        """Move every particle by the odometry motion from ``before`` to ``after`` (poses in
        the odom frame), with AMCL's noise (Thrun et al., Probabilistic Robotics, table 5.6)."""
        c = self.config
        dx, dy = after[0] - before[0], after[1] - before[1]
        trans = math.hypot(dx, dy)
        rot1 = 0.0 if trans < 0.01 else float(_wrap(math.atan2(dy, dx) - before[2]))
        rot2 = float(_wrap(after[2] - before[2] - rot1))
        # Driving backwards is a small rotation and a negative translation, not a half turn:
        # the noise grows with the smaller of the two readings (as in AMCL).
        rot1_n = min(abs(rot1), abs(float(_wrap(rot1 - math.pi))))
        rot2_n = min(abs(rot2), abs(float(_wrap(rot2 - math.pi))))
        n = len(self.particles)
        z = self.rng.normal(0.0, 1.0, (n, 3))
        r1 = rot1 - z[:, 0] * math.sqrt(c.alpha1 * rot1_n ** 2 + c.alpha2 * trans ** 2)
        t = trans - z[:, 1] * math.sqrt(c.alpha3 * trans ** 2
                                        + c.alpha4 * (rot1_n ** 2 + rot2_n ** 2))
        r2 = rot2 - z[:, 2] * math.sqrt(c.alpha1 * rot2_n ** 2 + c.alpha2 * trans ** 2)
        p = self.particles
        heading = p[:, 2] + r1
        p[:, 0] += t * np.cos(heading)
        p[:, 1] += t * np.sin(heading)
        p[:, 2] = _wrap(heading + r2)

    # ------------------------------------------------------------------- measurement
    def update(self, ranges: np.ndarray, angles: np.ndarray, range_max: float) -> float:
        """Weigh the particles by a scan (ranges along ``angles`` in base_link; readings that
        are not finite or reach ``range_max`` carry no wall and are skipped, as in AMCL),
        resample when needed; returns the share of beams that fit the map from the new
        estimate (the estimate's ``fit``)."""
        c = self.config
        ranges = np.asarray(ranges, dtype=float)
        angles = np.asarray(angles, dtype=float)
        ok = np.isfinite(ranges) & (ranges < range_max)
        index = np.flatnonzero(ok)
        if len(index) > c.laser_max_beams:
            index = index[np.linspace(0, len(index) - 1, c.laser_max_beams).round().astype(int)]
        if len(index) == 0:
            return self.fit  # nothing to match (a blind scan): keep the belief
        r, a = ranges[index], angles[index]
        p = self.particles
        heading = p[:, 2:3] + a[None, :]
        ex = p[:, 0:1] + r[None, :] * np.cos(heading)
        ey = p[:, 1:2] + r[None, :] * np.sin(heading)
        d = self.field.lookup(ex, ey)
        if c.do_beamskip:
            # AMCL's beam skipping: a beam that ends far from every wall for most particles
            # hit something the map lacks (a person, a closed cab door) and is left out --
            # unless that is most beams, when the map, not the world, is in doubt.
            near = (d <= c.beam_skip_distance).mean(axis=0) >= c.beam_skip_threshold
            if near.mean() >= 1.0 - c.beam_skip_error_threshold and near.any():
                d = d[:, near]
        z_rand = c.z_rand / range_max
        pz = c.z_hit * np.exp(-0.5 * (d / c.sigma_hit) ** 2) + z_rand
        # The beams of one scan are not independent (neighbours hit the same wall): their
        # log-likelihoods are averaged and scaled by a few effective beams, so that one scan
        # cannot throw away every particle but the luckiest.
        log_w = np.log(pz).mean(axis=1) * min(d.shape[1], _EFFECTIVE_BEAMS)
        log_w += np.log(np.maximum(self.weights, 1e-300))
        log_w -= log_w.max()
        w = np.exp(log_w)
        self.weights = w / w.sum()
        self.updates += 1
        if 1.0 / float(self.weights @ self.weights) < 0.5 * len(self.weights):
            self._resample()
        est = self.estimate().pose
        x, y, yaw = est
        fx = x + r * np.cos(yaw + a)
        fy = y + r * np.sin(yaw + a)
        self.fit = float(np.mean(self.field.lookup(fx, fy) <= c.fit_distance))
        return self.fit

    def _resample(self) -> None:
        """Low-variance (systematic) resampling: one random offset, evenly spaced pointers."""
        n = len(self.weights)
        pointers = (self.rng.random() + np.arange(n)) / n
        cumulative = np.cumsum(self.weights)
        cumulative[-1] = 1.0
        self.particles = self.particles[np.searchsorted(cumulative, pointers)]
        self.weights = np.full(n, 1.0 / n)
        # Roughening (Gordon et al. 1993): copies of one particle are jittered by a share of
        # the cloud's extent, so that the cloud keeps refining instead of collapsing onto the
        # few particles that happened to be drawn near the truth.
        p = self.particles
        extent = np.ptp(p, axis=0)
        extent[2] = min(float(extent[2]), math.pi)
        p += self.rng.normal(0.0, 1.0, p.shape) * (_ROUGHENING * extent * n ** (-1.0 / 3.0))
        p[:, 2] = _wrap(p[:, 2])


#: Roughening's share of the cloud's extent (Gordon et al. suggest about 0.2).
_ROUGHENING = 0.2
#: How many independent beams one scan is worth in the weights (see ``update``).
_EFFECTIVE_BEAMS = 20
