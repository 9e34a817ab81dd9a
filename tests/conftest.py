"""Shared test fixtures: where the test data lives.

The project carries its own test data in tests/data (maps, PDDL). The reference corpus in
../shared/data beside the checkout (real ROS maps and PDDL from other projects) is extra: tests
that read it take the ``shared_data`` fixture and skip with one line where it is absent, as on a
fresh clone. ``COGARCH_SHARED_DATA`` points at the corpus when it lives elsewhere.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path

import pytest
from hypothesis import HealthCheck, settings

_REPO = Path(__file__).resolve().parents[1]


# Property-based tests: few examples in the quick suite, many in CI (.ci/run sets
# COGARCH_HYPOTHESIS_PROFILE=ci). No deadline: the machine is shared, and speed is measured by
# benchmarks, not by tests. derandomize keeps the quick suite deterministic; CI explores.
settings.register_profile("quick", max_examples=25, deadline=None, derandomize=True,
                          suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("ci", max_examples=300, deadline=None,
                          suppress_health_check=[HealthCheck.too_slow])
settings.load_profile(os.environ.get("COGARCH_HYPOTHESIS_PROFILE", "quick"))


def _shared_data_dir() -> Path:
    configured = os.environ.get("COGARCH_SHARED_DATA")
    return Path(configured) if configured else _REPO.parent / "shared" / "data"


@pytest.fixture(scope="session")
def test_data() -> Path:
    """The project's own test data, tests/data."""
    return _REPO / "tests" / "data"


@pytest.fixture(scope="session")
def shared_data() -> Path:
    """The reference corpus ../shared/data; the test skips where it is absent."""
    path = _shared_data_dir()
    if not path.is_dir():
        pytest.skip(f"reference corpus not found at {path} (a fresh clone has no ../shared)")
    return path


@pytest.fixture
def kb(test_data: Path):
    """A knowledge base of the delivery domain (two fragments) and its problem, tests/data/pddl."""
    from cogarch.tier2_planner.fragments import load_domain
    from cogarch.tier2_planner.knowledge_base import KnowledgeBase

    pddl = test_data / "pddl"
    kb = KnowledgeBase(load_domain([pddl / "delivery_navigation.pddl",
                                    pddl / "delivery_parcels.pddl"]))
    kb.load_problem(pddl / "delivery_problem.pddl")
    return kb


@pytest.fixture(scope="session")
def one_room(test_data: Path) -> str:
    """The text of tests/data/scenarios/one_room.yaml: a room with waypoints entrance, desk."""
    return (test_data / "scenarios" / "one_room.yaml").read_text()


@pytest.fixture(scope="session")
def to_desk_mission(test_data: Path) -> str:
    """The text of tests/data/missions/to_desk.yaml: drive to one_room's desk."""
    return (test_data / "missions" / "to_desk.yaml").read_text()


@pytest.fixture
def corpus(request: pytest.FixtureRequest, test_data: Path) -> Callable[[str], Path]:
    """``corpus("project")`` is tests/data, ``corpus("shared")`` the reference corpus (or a
    skip): for tests parametrized over both."""

    def root(name: str) -> Path:
        if name == "project":
            return test_data
        if name == "shared":
            return request.getfixturevalue("shared_data")
        raise ValueError(f"unknown corpus {name!r}; expected 'project' or 'shared'")

    return root
