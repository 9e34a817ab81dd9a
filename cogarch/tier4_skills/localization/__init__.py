"""Tier 4 localisation: where the robot is in the map, from its odometry and its laser.

:class:`~cogarch.tier4_skills.localization.skill.LocalizationSkill` runs a likelihood-field
particle filter (AMCL's model, :mod:`particle_filter`) and publishes the estimate as the
graph's ``map -> odom`` arc, as ROS's amcl does; every tier reads ``map -> base_link`` and so
drives on the estimate. docs/localization.md tells the whole story.
"""

from cogarch.tier4_skills.localization.config import LocalizationConfig
from cogarch.tier4_skills.localization.likelihood_field import LikelihoodField
from cogarch.tier4_skills.localization.particle_filter import ParticleFilter
from cogarch.tier4_skills.localization.skill import LocalizationSkill

__all__ = ["LikelihoodField", "LocalizationConfig", "LocalizationSkill", "ParticleFilter"]
