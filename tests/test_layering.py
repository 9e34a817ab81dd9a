"""The core modules (robot interface, components, runtime, clock, shared types) import no tier."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import cogarch

CORE = ["robot", "components", "runtime", "scheduler", "clock", "errors", "observations",
        "registry", "proxemics"]


def imported_modules(path: Path) -> set[str]:
    names = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
        elif isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
    return names


@pytest.mark.parametrize("module", CORE)
def test_a_core_module_imports_no_tier(module: str) -> None:
    path = Path(cogarch.__file__).parent / f"{module}.py"
    tiers = sorted(name for name in imported_modules(path) if name.startswith("cogarch.tier"))
    assert not tiers, f"cogarch/{module}.py imports {', '.join(tiers)}"


def test_the_observation_type_still_imports_from_its_old_place() -> None:
    from cogarch.observations import PersonObservation
    from cogarch.tier4_skills.people.observations import PersonObservation as OldPlace

    assert OldPlace is PersonObservation
