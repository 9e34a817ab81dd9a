"""How fast the executive reacts to the world while actions run: knowledge change -> replan
started, for a broken over-all condition of a running action and for a change that leaves a
later step of the plan impossible. Target: at most one executive tick (20 Hz: 50 ms of
simulated time). The reference is how long the old executive waited: until the running
action's planned end (over-all) or until the blocked step came up for dispatch."""

from __future__ import annotations

import statistics
import time
from pathlib import Path

from cogarch.components import Component
from cogarch.runtime import Runtime
from cogarch.tier2_planner.dry_run import add_simulated_actions
from cogarch.tier2_planner.executive import Executive
from cogarch.tier2_planner.fragments import load_domain
from cogarch.tier2_planner.knowledge_base import KnowledgeBase

DATA = Path(__file__).resolve().parents[1] / "tests" / "data" / "pddl_constructs"

#: (label, facts removed before planning, seconds into the run, fact removed then)
CASES = [
    ("over-all condition broken 1 s into a 5 s move", [], 1.0, "(door_open hall kitchen)"),
    ("a later step's precondition removed 1 s into the plan", ["(door_open hall kitchen)"],
     1.0, "(door_open corridor kitchen)"),
]


class WorldChange(Component):
    """Removes a fact at its first tick at or after ``at``: a perception component running
    at its own rate (33 Hz, out of phase with the executive's 20 Hz), as a door sensor would."""

    rate_hz = 33.0

    def __init__(self, kb: KnowledgeBase, fact: str, at: float) -> None:
        super().__init__("world_change")
        self.kb, self.fact, self.at = kb, fact, at
        self.changed: tuple[float, float] | None = None

    def step(self) -> None:
        if self.changed is None and self.now >= self.at:
            self.changed = (self.now, time.perf_counter())
            self.kb.remove_fact(self.fact)


def _react(removed_first: list[str], at: float, fact: str) -> tuple[float, float, float]:
    """(simulated seconds change -> replan, wall seconds of the same, old wait in s)."""
    domain = load_domain([DATA / "temporal_domain.pddl"])
    kb = KnowledgeBase(domain)
    kb.load_problem(DATA / "patrol_problem.pddl")
    for f in removed_first:
        kb.remove_fact(f)
    runtime = Runtime()
    bindings = add_simulated_actions(runtime, domain, kb)
    executive = runtime.add(Executive(kb, domain, bindings=bindings))
    marks: dict[str, float] = {}

    def mark(record: dict) -> None:
        if record["event"] == "replan" and "replan" not in marks:
            marks["replan"], marks["replan_wall"] = record["time"], time.perf_counter()

    executive.subscribe(mark)
    change = runtime.add(WorldChange(kb, fact, at))
    runtime.activate("world_change")
    executive.set_goals(kb.goals)
    runtime.run(duration=60, until=lambda: "replan" in marks)
    plan = executive.trace[0]
    if "replan" not in marks or change.changed is None:
        raise RuntimeError(f"no replan after removing {fact}")
    changed, changed_wall = change.changed
    steps = [(a["start"], a["start"] + a["duration"]) for a in plan["actions"]]
    old_wait = next(end for start, end in steps if start <= changed) - changed \
        if not removed_first else next(start for start, _ in steps if start > changed) - changed
    return marks["replan"] - changed, marks["replan_wall"] - changed_wall, old_wait


def run(quick: bool) -> list[dict]:
    repeats = 3 if quick else 7
    tick = 1.0 / Executive.rate_hz
    rows = []
    for label, removed_first, at, fact in CASES:
        samples = [_react(removed_first, at, fact) for _ in range(repeats)]
        simulated = max(s[0] for s in samples)
        wall = statistics.median(s[1] for s in samples)
        rows.append({"benchmark": f"knowledge change -> replan: {label}",
                     "measured": simulated * 1000, "unit": "ms (simulated)",
                     "target": f"<= one tick ({tick * 1000:g} ms)",
                     "passed": simulated <= tick + 1e-9,
                     "reference": f"old executive waited {samples[0][2]:g} s; wall time "
                                  f"of the tick {wall * 1000:.1f} ms"})
    return rows
