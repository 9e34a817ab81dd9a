"""Dry runs: any domain executed by the executive with simulated actions on the simulated clock."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from cogarch.components import Component
from cogarch.errors import ConfigError
from cogarch.runtime import Runtime
from cogarch.tier2_planner import conditions
from cogarch.tier2_planner.domain import Action, Domain
from cogarch.tier2_planner.executive import Executive
from cogarch.tier2_planner.knowledge_base import KnowledgeBase
from cogarch.tier2_planner.planner import Planner
from cogarch.tier2_planner.simulated_actions import SimulatedAction


def planned_duration(action: Action, kb: KnowledgeBase,
                     instantaneous: float) -> Callable[[tuple[str, ...]], float]:
    """A duration function for a simulated action: the durative action's ``:duration``
    evaluated in the knowledge base when it is dispatched, else ``instantaneous`` seconds."""
    if not action.durative or action.duration is None:
        return lambda _args: instantaneous
    expr = action.duration

    def duration(args: tuple[str, ...]) -> float:
        try:
            return conditions.number(expr, kb, action.bind(args))
        except conditions.UndefinedValue as exc:
            raise ConfigError(f"duration of ({' '.join([action.name, *args])}): "
                              f"{exc.message}") from None

    return duration


def add_simulated_actions(runtime: Runtime, domain: Domain, kb: KnowledgeBase, *,
                          failure_rate: float = 0.0, stddev: float = 0.0, seed: int = 0,
                          instantaneous: float = 1.0, performers: int = 4,
                          fail_first: dict[str, int] | None = None) -> dict[str, list[str]]:
    """Add simulated actions to ``runtime``: a pool of ``performers`` per domain action (so
    overlapping steps of a temporal plan run at once), named ``move``, ``move#2``...

    Returns:
        the bindings for the executive: PDDL action -> its pool of component names.

    Args:
        failure_rate: chance that one dispatch fails.
        stddev: spread of the durations, seconds.
        seed: random seed (each action draws from its own stream).
        instantaneous: how long an instantaneous (classical) action takes, seconds.
        fail_first: action -> how many of its first dispatches fail (injected failures).

    Raises:
        ConfigError: ``fail_first`` names an action the domain does not have.
    """
    fail_first = dict(fail_first or {})
    unknown = sorted(set(fail_first) - set(domain.actions))
    if unknown:
        raise ConfigError(f"injected failures for unknown action(s) {', '.join(unknown)}; "
                          f"the domain has {', '.join(domain.actions)}")
    bindings: dict[str, list[str]] = {}
    for name, action in domain.actions.items():
        pool = [name] + [f"{name}#{i}" for i in range(2, performers + 1)]
        for member in pool:
            # Injected failures go to the first performer: the one every first dispatch uses.
            runtime.add(SimulatedAction(name, planned_duration(action, kb, instantaneous),
                                        stddev=stddev, success_probability=1.0 - failure_rate,
                                        seed=seed, name=member,
                                        fail_first=fail_first.get(name, 0) if member == name
                                        else 0))
        bindings[name] = pool
    return bindings


class ProgressReporter(Component):
    """Every ``period`` simulated seconds, tells ``listener`` how far each running action
    is: ``{"event": "progress", "time": t, "running": {"(move a b)": 0.4, ...}}``."""

    def __init__(self, executive: Executive, listener: Callable[[dict[str, Any]], None],
                 period: float = 1.0) -> None:
        if period <= 0:
            raise ConfigError(f"progress period must be > 0 seconds, got {period}")
        super().__init__("progress_reporter", rate_hz=1.0 / period)
        self.executive = executive
        self.listener = listener

    def step(self) -> None:
        running = self.executive.progress["running"] if self.executive.running_actions \
            else {}
        if running:
            self.listener({"event": "progress", "time": round(self.now, 6),
                           "running": {a: round(p, 3) for a, p in running.items()}})


def dry_run(domain: Domain, kb: KnowledgeBase, planner: Planner | None = None, *,
            max_replans: int = 5, max_time: float = 36000.0,
            listener: Callable[[dict[str, Any]], None] | None = None,
            progress_every: float | None = None,
            **simulation: Any) -> Executive:
    """Plan and execute the knowledge base's goals with simulated actions.

    Args:
        domain, kb: what to run; the knowledge base's goals are the mission.
        planner: the planner (kairos in this process by default).
        max_replans: replans allowed after failures.
        max_time: simulated seconds before the run is stopped.
        listener: called with each trace record (plan, dispatch, outcome, replan...).
        progress_every: also call ``listener`` with each running action's progress every
            that many simulated seconds (a ``progress`` record, not kept in the trace).
        simulation: passed to :func:`add_simulated_actions`.

    Returns:
        the executive, finished (or still executing when ``max_time`` ran out).
    """
    runtime = Runtime()
    bindings = add_simulated_actions(runtime, domain, kb, **simulation)
    executive = Executive(kb, domain, planner, bindings=bindings, max_replans=max_replans)
    runtime.add(executive)
    if listener is not None:
        executive.subscribe(listener)
    executive.check_bindings()
    if listener is not None and progress_every is not None:
        runtime.add(ProgressReporter(executive, listener, progress_every))
        runtime.activate("progress_reporter")
    executive.set_goals(kb.goals)
    runtime.run(duration=max_time, until=lambda: executive.status.finished)
    return executive
