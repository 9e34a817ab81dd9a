"""The people observation type, re-exported from its core module cogarch.observations (kept so
code that imports it from here still works)."""

from cogarch.observations import MOODS, PersonObservation

__all__ = ["MOODS", "PersonObservation"]
