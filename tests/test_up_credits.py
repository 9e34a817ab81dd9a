"""unified-planning's credits banner: silenced by cogarch, still printed when turned back on."""

from __future__ import annotations

import io

import pytest

pytest.importorskip("unified_planning")


def test_silenced_credits_skip_the_stack_walk_and_print_when_turned_on(monkeypatch) -> None:
    import inspect

    from unified_planning.shortcuts import OneshotPlanner

    from cogarch.tier2_planner.up_problem import quiet_environment

    env = quiet_environment()
    engine = next((e for e in ("fast-downward", "enhsp", "pyperplan") if e in env.factory.engines),
                  None)
    if engine is None:
        pytest.skip("no unified-planning engine that prints credits is installed (the planners extra)")
    walks = []
    real_stack = inspect.stack
    monkeypatch.setattr(inspect, "stack", lambda *a, **k: walks.append(1) or real_stack(*a, **k))
    with OneshotPlanner(name=engine):
        pass
    assert walks == []  # silenced: no inspect.stack() for a banner nobody sees
    banner = io.StringIO()
    env.credits_stream = banner
    try:
        with OneshotPlanner(name=engine):
            pass
    finally:
        env.credits_stream = None
    assert "Credits" in banner.getvalue() and walks
