"""The executive: plans the goals, dispatches each action to its Tier 3 component, replans."""

from __future__ import annotations

import enum
import json
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from cogarch.clock import SimClock
from cogarch.components import Component, ComponentState
from cogarch.errors import CogarchError, WiringError
from cogarch.tier2_planner import conditions
from cogarch.tier2_planner.domain import AT_END, AT_START, OVER_ALL, Action, Domain
from cogarch.tier2_planner.knowledge_base import KnowledgeBase, KnowledgeEvent
from cogarch.tier2_planner.planner import PLAN, PlannedAction, Planner, PlanningJob, PlanResult
from cogarch.tier3_actions.base import ActionStatus

#: Two plan times closer than this are the same instant (engines separate happenings by an
#: epsilon of 0.001 s or more).
SAME_INSTANT_S = 1e-4


class ExecutiveStatus(enum.Enum):
    """Where the executive is with the current goals."""

    IDLE = "idle"
    PLANNING = "planning"
    EXECUTING = "executing"
    SUCCEEDED = "succeeded"
    FAILED = "failed"
    CANCELLED = "cancelled"

    @property
    def finished(self) -> bool:
        return self in (ExecutiveStatus.SUCCEEDED, ExecutiveStatus.FAILED,
                        ExecutiveStatus.CANCELLED)


@dataclass
class _Step:
    """One plan action as the executive tracks it."""

    index: int
    planned: PlannedAction
    action: Action
    component: str
    state: str = "pending"  # pending, running, done, failed
    dispatched_at: float = 0.0
    undo: list[tuple[str, str, tuple[str, ...], Any]] = field(default_factory=list)

    @property
    def text(self) -> str:
        return str(self.planned)


Listener = Callable[[dict[str, Any]], None]


class Executive(Component):
    """Turns goals into a plan and the plan into dispatched actions, replanning as needed.

    A sequential plan runs one action at a time; a temporal plan runs in schedule order: an
    action starts at its planned time (shifted by the delays so far), once every action
    planned to end before its start has ended and every action planned to start before it has
    started, so overlapping actions run at once; and actions' ends take effect in the planned
    order (an action that finishes early waits for those planned to end before it). Before
    each dispatch the action's conditions are checked against the knowledge base; effects are
    applied when the PDDL says (at start when dispatched, at end on success). When an action
    fails, a precondition no longer holds, the plan ends short of the goals, or the goals
    change, the executive replans from the current knowledge base, at most ``max_replans``
    times per goal set, recording each replan and its reason in :attr:`trace`.

    A failed or cancelled durative action's at-start effects are undone (``rollback``): the
    executive treats it as not having happened, unless its component changed the knowledge
    base itself (the undo only restores what is still as the executive left it).

    Args:
        kb: the knowledge base to plan from and to update.
        domain: the domain the knowledge base is in.
        planner: the planner (kairos in this process by default).
        bindings: PDDL action -> component name, or a list of names (a pool of performers:
            overlapping dispatches of one action go to free members); by default the
            component named as the action.
        max_replans: replans allowed after failures for one goal set.
        rollback: undo a failed action's at-start effects.
        max_overrun: cancel (and replan around) a durative action still running after its
            planned duration times ``1 + max_overrun``; None waits as long as it takes.
    """

    name = "executive"
    rate_hz = 20.0

    def __init__(self, kb: KnowledgeBase, domain: Domain, planner: Planner | None = None,
                 bindings: dict[str, str | list[str]] | None = None, max_replans: int = 3, *,
                 rollback: bool = True, max_overrun: float | None = None,
                 name: str | None = None,
                 rate_hz: float | None = None) -> None:
        super().__init__(name, rate_hz=rate_hz)
        if max_replans < 0:
            raise CogarchError(f"max_replans must be >= 0, got {max_replans}")
        unknown = sorted(set(bindings or {}) - set(domain.actions))
        if unknown:
            raise WiringError(f"bindings name actions the domain does not have: "
                              f"{', '.join(unknown)}")
        self.kb = kb
        self.domain = domain
        self.planner = planner if planner is not None else Planner()
        self.bindings = {a: [c] if isinstance(c, str) else list(c)
                         for a, c in (bindings or {}).items()}
        empty = sorted(a for a, c in self.bindings.items() if not c)
        if empty:
            raise WiringError(f"bindings give no component for: {', '.join(empty)}")
        self.max_replans = max_replans
        self.rollback = rollback
        if max_overrun is not None and max_overrun < 0:
            raise CogarchError(f"max_overrun must be >= 0 (a fraction of the planned duration), "
                               f"got {max_overrun}")
        self.max_overrun = max_overrun
        self.status = ExecutiveStatus.IDLE
        self.outcome_reason = ""
        self.plan: PlanResult | None = None
        self.replans = 0
        self._trace: list[dict[str, Any]] = []
        self._listeners: list[Listener] = []
        self._steps: list[_Step] = []
        self._job: PlanningJob | None = None
        self._replan_reason: str | None = None
        self._setting_goals = False
        self._origin = 0.0  # clock time of plan time 0
        self._delay = 0.0  # how late the schedule runs, seconds
        self._changed_under_plan = False  # the world changed since the plan was last checked
        self._applying = False  # the executive itself is changing the KB (effects, undo)
        self._goals_set_at = 0.0  # clock time timed initial literals count from
        self._timed_done = 0  # how many of the KB's timed literals have been applied
        self._unsubscribe = kb.subscribe(self._on_knowledge)

    # ------------------------------------------------------------------ API for missions
    def set_goals(self, goals: list[str]) -> None:
        """Set new goals and (re)plan for them; running actions of an old plan are cancelled.
        No goals at all stops the executive (IDLE).

        Raises:
            KnowledgeError: a goal naming an unknown predicate, object or function.
        """
        self._setting_goals = True
        try:
            self.kb.set_goals(goals)
        finally:
            self._setting_goals = False
        self._new_goals()
        if self._runtime is not None and not self.active:
            self.runtime.activate(self.name)

    def cancel(self) -> None:
        """Stop planning and every running action; the status becomes CANCELLED."""
        if self.status.finished and not self._running():
            return
        if self._job is not None:
            self._job.cancel()
            self._job = None
        self._cancel_running("cancelled")
        self._finish(ExecutiveStatus.CANCELLED, "cancelled")

    def check_bindings(self, actions: list[str] | None = None) -> None:
        """Make sure every PDDL action (or those given) has a Tier 3 implementation.

        Raises:
            WiringError: naming each action without a component and why.
        """
        problems = []
        for action in actions if actions is not None else list(self.domain.actions):
            for component_name in self._performers(action):
                try:
                    component = self.runtime.component(component_name)
                except CogarchError as exc:
                    problems.append(f"'{action}' (component '{component_name}': {exc})")
                    continue
                if not (hasattr(component, "dispatch") and hasattr(component, "feedback")):
                    problems.append(f"'{action}' (component '{component_name}' is a "
                                    f"{type(component).__name__}, not an ActionComponent)")
        if problems:
            raise WiringError("no implementation for PDDL action(s) " + "; ".join(problems))

    @property
    def trace(self) -> list[dict[str, Any]]:
        """JSON-able records: plan, dispatch, outcome, replan (with reason), finished."""
        return list(self._trace)

    def trace_json(self) -> str:
        return json.dumps(self._trace, indent=2)

    def subscribe(self, listener: Listener) -> Callable[[], None]:
        """Call ``listener`` with each trace record as it happens; returns the unsubscriber."""
        self._listeners.append(listener)
        return lambda: self._listeners.remove(listener) if listener in self._listeners else None

    @property
    def running_actions(self) -> list[str]:
        return [s.text for s in self._steps if s.state == "running"]

    @property
    def progress(self) -> dict[str, Any]:
        """Where execution is: steps done out of the plan, and each running action's progress
        as its component reports it (0..1)."""
        running = {}
        for step in self._steps:
            if step.state == "running":
                component = self.runtime.component(step.component)
                running[step.text] = component.feedback.progress
        return {"status": self.status.value, "replans": self.replans,
                "done": sum(s.state == "done" for s in self._steps),
                "steps": len(self._steps), "running": running}

    # ----------------------------------------------------------------------------- ticks
    def step(self) -> None:
        if self._timed_done < len(self.kb.timed_literals) and not self.status.finished and \
                self.status is not ExecutiveStatus.IDLE:
            self._apply_timed_literals()
        if self.status is ExecutiveStatus.PLANNING:
            self._plan_step()
        if self.status is ExecutiveStatus.EXECUTING and self._changed_under_plan:
            self._changed_under_plan = False
            self._check_plan_still_works()
        if self.status is ExecutiveStatus.EXECUTING:
            self._watch_running()
            if self.status is ExecutiveStatus.EXECUTING:
                self._advance()

    def on_dependency_failed(self, dependency: str, reason: str) -> None:
        for step in self._steps:
            if step.state == "running" and step.component == dependency:
                self._step_failed(step, f"component '{dependency}' failed: {reason}")

    def on_deactivate(self) -> None:
        if self._running() or self._job is not None:
            self.cancel()

    # ------------------------------------------------------------------------- planning
    def _new_goals(self) -> None:
        self.replans = 0
        if self._job is not None:
            self._job.cancel()
            self._job = None
        self._cancel_running("the goals changed")
        if not self.kb.goals:
            self._steps = []
            self.status, self.outcome_reason = ExecutiveStatus.IDLE, "no goals"
            self._record("finished", status="idle", reason="no goals", replans=0)
            return
        first = self.status in (ExecutiveStatus.IDLE,) or self.status.finished
        if first:
            self._goals_set_at = self.now if self._runtime is not None else 0.0
            self._timed_done = 0
        self.outcome_reason = ""
        if not first:
            self._record("replan", reason="the goals changed", attempt=0)
        self._replan_reason = None
        self._steps = []
        self.status = ExecutiveStatus.PLANNING

    def _on_knowledge(self, event: KnowledgeEvent) -> None:
        # Goals set on the knowledge base directly (not through set_goals) replan too.
        if event.element == "goals" and not self._setting_goals and \
                self.status is not ExecutiveStatus.IDLE:
            self._new_goals()
        elif event.element != "goals" and not self._applying and \
                self.status is ExecutiveStatus.EXECUTING:
            # Checked at the start of the next tick (not here, inside whoever is changing the
            # knowledge base): running actions' over-all conditions, and the rest of the plan.
            self._changed_under_plan = True

    def _plan_step(self) -> None:
        if self._job is None:
            if self.kb.goals_hold():
                self._finish(ExecutiveStatus.SUCCEEDED, "the goals hold")
                return
            # On the wall clock the engine plans in a child process, polled each tick, so a
            # slow plan never stalls the scheduler; on the simulated clock it runs where the
            # planner's timeout puts it (a killable child when there is one).
            background = None if isinstance(self.runtime.clock, SimClock) else True
            try:
                self._job = self.planner.start(self.domain, self.kb, background=background,
                                               elapsed=self.now - self._goals_set_at)
            except CogarchError as exc:
                self._finish(ExecutiveStatus.FAILED, f"cannot plan: {exc}")
                return
        # On the simulated clock planning takes no simulated time, which keeps runs
        # reproducible; on the wall clock the engine's process is polled every tick.
        result = self._job.wait() if isinstance(self.runtime.clock, SimClock) else \
            self._job.poll()
        if result is None:
            return
        self._job = None
        self.plan = result
        self._record("plan", status=result.status, engine=result.engine,
                     engine_reason=result.engine_reason,
                     planning_time=round(result.planning_time, 6), temporal=result.temporal,
                     validated=result.validated, message=result.message,
                     actions=[{"action": str(a), "start": a.start, "duration": a.duration}
                              for a in result.actions])
        if result.status != PLAN:
            self._finish(ExecutiveStatus.FAILED, f"{result.status}: {result.message}")
            return
        try:
            self.check_bindings(sorted({a.name for a in result.actions}))
        except WiringError as exc:
            self._finish(ExecutiveStatus.FAILED, str(exc))
            return
        self._steps = [_Step(i, a, self.domain.action(a.name), "")
                       for i, a in enumerate(result.actions)]
        self._origin, self._delay = self.now, 0.0
        self.status = ExecutiveStatus.EXECUTING

    def _request_replan(self, reason: str) -> None:
        if self._replan_reason is None:
            self._replan_reason = reason

    def _replan(self) -> None:
        reason = self._replan_reason or ""
        self._replan_reason = None
        if self.replans >= self.max_replans:
            self._finish(ExecutiveStatus.FAILED,
                         f"gave up after {self.replans} replan(s); last reason: {reason}")
            return
        self.replans += 1
        self._record("replan", reason=reason, attempt=self.replans)
        self._steps = []
        self.status = ExecutiveStatus.PLANNING
        self._plan_step()

    # ------------------------------------------------------------------- watching the world
    def _check_plan_still_works(self) -> None:
        """After a knowledge change made by someone else: a running action whose over-all
        condition broke is cancelled, and so is the whole plan when a later step can no
        longer start (its precondition fails when the rest of the plan is replayed from
        the new state); either way the executive replans in this tick."""
        for step in self._steps:
            if step.state == "running" and step.action.durative:
                broken = self._unmet(step, OVER_ALL)
                if broken:
                    self._replan_now(f"over-all condition of running {step.text} broken: "
                                     + ", ".join(broken), step)
                    return
        blocked = self._first_blocked_step()
        if blocked is not None:
            step, missing = blocked
            self._replan_now(f"the plan can no longer work: {step.text} would need "
                             + ", ".join(missing), None)

    def _first_blocked_step(self) -> tuple[_Step, list[str]] | None:
        """Replay the rest of the plan (running actions' ends, pending actions' starts and
        ends, in plan time order) on a copy of the knowledge base: the first pending step
        whose start conditions fail, with them; None when the rest still works."""
        from cogarch.tier2_planner.up_problem import StateSnapshot

        state = StateSnapshot(self.kb)
        happenings = []
        for step in self._steps:
            if step.state == "running":
                happenings.append((step.planned.end, 0, step.index, "end", step))
            elif step.state == "pending":
                if step.action.durative:
                    happenings.append((step.planned.start, 1, step.index, "start", step))
                    happenings.append((step.planned.end, 0, step.index, "end", step))
                else:
                    happenings.append((step.planned.start, 1, step.index, "both", step))
        # Timed literals still to come are part of the world the plan was made for.
        for time, literal in self.kb.timed_literals[self._timed_done:]:
            at = self._goals_set_at + time - self._origin - self._delay
            happenings.append((at, -1, -1, "timed", literal))
        try:
            for _, _, _, what, item in sorted(happenings, key=lambda h: h[:3]):
                if what == "timed":
                    positive = item[0] != "not"
                    atom = item if positive else item[1]
                    _apply_to(state, [conditions.Change(
                        "add" if positive else "delete", str(atom[0]),
                        tuple(str(a) for a in atom[1:]))])
                    continue
                step = item
                binding = step.action.bind(step.planned.args)
                duration = step.planned.duration if step.action.durative else None
                if what in ("start", "both"):
                    missing = conditions.unsatisfied(step.action.conditions[AT_START], state,
                                                     binding)
                    if step.action.durative and not missing:
                        _apply_to(state, conditions.effect_changes(
                            step.action.effects[AT_START], state, binding, duration))
                        missing = conditions.unsatisfied(step.action.conditions[OVER_ALL],
                                                         state, binding)
                    if missing:
                        return step, missing
                if what in ("end", "both"):
                    _apply_to(state, conditions.effect_changes(
                        step.action.effects[AT_END], state, binding, duration))
        except CogarchError:
            return None  # a value the replay cannot evaluate: leave it to the dispatch check
        return None

    def _replan_now(self, reason: str, broken: _Step | None) -> None:
        """Cancel every running action (the broken one as failed) and replan at once."""
        if broken is not None:
            self.runtime.component(broken.component).cancel()
            self._step_failed(broken, reason)
        self._cancel_running(f"replanning: {reason}")
        self._replan_reason = reason
        self._replan()

    # ------------------------------------------------------------------------ execution
    def _apply_timed_literals(self) -> None:
        """Make the timed initial literals whose time has come true (or false)."""
        timed = self.kb.timed_literals
        while self._timed_done < len(timed) and \
                self._goals_set_at + timed[self._timed_done][0] <= self.now + 1e-9:
            _, literal = timed[self._timed_done]
            self._timed_done += 1
            if literal[0] == "not":
                self.kb.remove_fact([str(t) for t in literal[1]])
            else:
                self.kb.add_fact([str(t) for t in literal])
            self._record("timed_literal", literal=conditions.ground_text(literal, {}))

    def _watch_running(self) -> None:
        temporal = bool(self.plan and self.plan.temporal)
        running = sorted((s for s in self._steps if s.state == "running"),
                         key=lambda s: (s.planned.end, s.index))
        for step in running:
            component = self.runtime.component(step.component)
            if component.state is ComponentState.FAILED:
                self._step_failed(step, component.failure_reason or "component failed")
                continue
            status = component.feedback.status
            if status is ActionStatus.RUNNING and self._overran(step):
                component.cancel()
                self._step_failed(step, f"overran its planned {step.planned.duration:g} s by "
                                        f"more than {self.max_overrun:.0%}")
                continue
            if status is ActionStatus.SUCCEEDED:
                if temporal and any(o.state == "running" and o.planned.end <
                                    step.planned.end - SAME_INSTANT_S for o in running):
                    continue  # its end happens after theirs in the plan: keep that order
                self._step_succeeded(step)
            elif status in (ActionStatus.FAILED, ActionStatus.CANCELLED):
                self._step_failed(step, component.feedback.reason or status.value)

    def _overran(self, step: _Step) -> bool:
        if self.max_overrun is None or not step.action.durative or step.planned.duration <= 0:
            return False
        return self.now - step.dispatched_at > step.planned.duration * (1 + self.max_overrun)

    def _advance(self) -> None:
        if self._replan_reason is not None:
            if not self._running():
                self._replan()
            return
        if not self._running() and self.kb.goals_hold():
            self._finish(ExecutiveStatus.SUCCEEDED, "the goals hold")
            return
        pending = [s for s in self._steps if s.state == "pending"]
        if not pending:
            if not self._running():
                self._request_replan("the plan ended but goals do not hold: "
                                     + ", ".join(self.kb.unmet_goals()))
                self._replan()
            return
        if self.plan and self.plan.temporal and self.now + 1e-9 < \
                self._origin + pending[0].planned.start + self._delay:
            return  # the next start is not due yet (steps are in start order)
        for step in pending:
            if not self._ready(step):
                if not (self.plan and self.plan.temporal):
                    break
                continue
            missing = self._unmet(step, AT_START)
            if missing:
                if self._running():
                    return  # a running action may still bring it about
                self._request_replan(f"precondition of {step.text} no longer holds: "
                                     + ", ".join(missing))
                self._replan()
                return
            self._dispatch(step)
            if self.status is not ExecutiveStatus.EXECUTING:
                return

    def _performers(self, action: str) -> list[str]:
        return self.bindings.get(action, [action])

    def _free_performer(self, step: _Step) -> str | None:
        busy = {s.component for s in self._steps if s.state == "running"}
        return next((c for c in self._performers(step.action.name) if c not in busy), None)

    def _ready(self, step: _Step) -> bool:
        if self._free_performer(step) is None:
            return False
        if not (self.plan and self.plan.temporal):
            return not self._running()
        start = step.planned.start
        if self.now + 1e-9 < self._origin + start + self._delay:
            return False  # not its time yet
        for other in self._steps:
            if other is step:
                continue
            if other.planned.start < start - SAME_INSTANT_S and other.state == "pending":
                return False  # keep the schedule's start order
            if other.planned.end <= start + SAME_INSTANT_S and other.planned.start < start \
                    and other.state != "done":
                return False  # planned to end before this starts
        return True

    def _dispatch(self, step: _Step) -> None:
        step.component = self._free_performer(step) or ""
        component = self.runtime.component(step.component)
        step.state = "running"
        step.dispatched_at = self.now
        if self.plan and self.plan.temporal:
            self._delay = max(self._delay, self.now - self._origin - step.planned.start)
        self._record("dispatch", step=step.index, action=step.text, component=step.component)
        if step.action.durative:
            step.undo = self._apply(step, AT_START)
        component.dispatch(step.planned.args)
        try:
            self.runtime.activate(step.component, activator=self.name)
        except WiringError as exc:  # its skills cannot be wired: fail now, never retry
            self._undo(step)
            step.state = "failed"
            self._finish(ExecutiveStatus.FAILED, f"cannot start {step.text}: {exc}")

    def _step_succeeded(self, step: _Step) -> None:
        missing = self._unmet(step, OVER_ALL) + self._unmet(step, AT_END) \
            if step.action.durative else []
        if missing:
            self._step_failed(step, "conditions no longer hold at its end: " + ", ".join(missing))
            return
        self._apply(step, AT_END)
        step.state = "done"
        self._release(step)
        self._record("outcome", step=step.index, action=step.text, outcome="succeeded",
                     duration=round(self.now - step.dispatched_at, 6))

    def _step_failed(self, step: _Step, reason: str, cancelled: bool = False) -> None:
        if step.state != "running":
            return
        step.state = "failed"
        if self.rollback:
            self._undo(step)
        self._release(step)
        self._record("outcome", step=step.index, action=step.text,
                     outcome="cancelled" if cancelled else "failed", reason=reason,
                     duration=round(self.now - step.dispatched_at, 6))
        if not cancelled:
            self._request_replan(f"{step.text} failed: {reason}")

    def _release(self, step: _Step) -> None:
        self.runtime.deactivate(step.component, activator=self.name)

    def _cancel_running(self, reason: str) -> None:
        for step in self._steps:
            if step.state == "running":
                component = self.runtime.component(step.component)
                component.cancel()
                self._step_failed(step, reason, cancelled=True)

    def _running(self) -> bool:
        return any(s.state == "running" for s in self._steps)

    # --------------------------------------------------------------- conditions, effects
    def _unmet(self, step: _Step, timing: str) -> list[str]:
        binding = step.action.bind(step.planned.args)
        return conditions.unsatisfied(step.action.conditions[timing], self.kb, binding)

    def _apply(self, step: _Step, timing: str) -> list[tuple[str, str, tuple[str, ...], Any]]:
        self._applying = True
        try:
            return self._apply_effects(step, timing)
        finally:
            self._applying = False

    def _apply_effects(self, step: _Step, timing: str
                       ) -> list[tuple[str, str, tuple[str, ...], Any]]:
        action = step.action
        binding = action.bind(step.planned.args)
        duration = step.planned.duration if action.durative else None
        changes = conditions.effect_changes(action.effects[timing], self.kb, binding, duration)
        undo = []
        for change in conditions.order_changes(changes):
            if change.kind == "set":
                before = self.kb.function_value(change.name, change.arguments)
                self.kb.set_function((change.name, *change.arguments), change.value)
                undo.append(("set", change.name, change.arguments, before))
            elif change.kind == "add":
                if self.kb.add_fact(change.name, *change.arguments):
                    undo.append(("added", change.name, change.arguments, None))
            elif self.kb.remove_fact(change.name, *change.arguments):
                undo.append(("removed", change.name, change.arguments, None))
        return undo

    def _undo(self, step: _Step) -> None:
        self._applying = True
        try:
            self._undo_effects(step)
        finally:
            self._applying = False

    def _undo_effects(self, step: _Step) -> None:
        for kind, name, args, before in reversed(step.undo):
            if kind == "added":
                self.kb.remove_fact(name, *args)
            elif kind == "removed":
                self.kb.add_fact(name, *args)
            elif before is not None:
                self.kb.set_function((name, *args), before)
        step.undo = []

    # -------------------------------------------------------------------------- records
    def _finish(self, status: ExecutiveStatus, reason: str) -> None:
        self.status = status
        self.outcome_reason = reason
        self._record("finished", status=status.value, reason=reason, replans=self.replans)

    def _record(self, event: str, **data: Any) -> None:
        record = {"event": event, "time": round(self.now, 6) if self._runtime else 0.0, **data}
        self._trace.append(record)
        for listener in list(self._listeners):
            listener(record)


def _apply_to(state: Any, changes: list[conditions.Change]) -> None:
    """Apply effect changes to a StateSnapshot (deletes before adds)."""
    for change in conditions.order_changes(changes):
        if change.kind == "add":
            state.facts.setdefault(change.name, set()).add(change.arguments)
        elif change.kind == "delete":
            state.facts.get(change.name, set()).discard(change.arguments)
        else:
            state.functions[(change.name, change.arguments)] = change.value
