"""The planner adapter: unified-planning engines chosen by name, with a real timeout."""

from __future__ import annotations

import multiprocessing
import os
import signal
import time
import warnings
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, NamedTuple

from cogarch.errors import ConfigError, closest
from cogarch.tier2_planner.domain import Domain

if TYPE_CHECKING:
    from cogarch.tier2_planner.knowledge_base import KnowledgeBase

#: Engine options cogarch passes unless the caller overrides them. Kairos would otherwise
#: keep improving a plan until the timeout whenever the problem has a metric; an executive
#: wants the first valid plan.
ENGINE_DEFAULTS: dict[str, dict[str, Any]] = {"kairos": {"anytime": False}}

#: Default of how long past its timeout an engine may run before its process is killed
#: (engines such as kairos overrun their own deadline by a second or more on large problems).
KILL_GRACE_S = 0.5

PLAN, NO_PLAN, TIMEOUT, ERROR = "plan", "no_plan", "timeout", "error"


class PlannedAction(NamedTuple):
    """One step of a plan, a tuple ``(name, args, start, duration)``. ``start`` and
    ``duration`` are seconds for a temporal plan; a sequential plan numbers its steps 0, 1,
    2... with duration 0."""

    name: str
    args: tuple[str, ...]
    start: float
    duration: float

    @property
    def end(self) -> float:
        return self.start + self.duration

    def __str__(self) -> str:
        return f"({' '.join([self.name, *self.args])})"


@dataclass
class PlanResult:
    """What a planning call gave.

    Attributes:
        status: "plan", "no_plan" (naming the goals), "timeout" or "error".
        actions: the plan's steps in start order.
        temporal: True for a time-triggered plan (durative actions), False for sequential.
        validated: the plan passed unified-planning's validator for its kind.
        planning_time: wall seconds, problem building included.
        message: why there is no plan, or what the validator said.
        unmet_goals: the goals that do not hold in the state planned from.
        engine: the engine's name.
        engine_reason: why that engine planned (chosen by kind with ``auto``, or forced).
    """

    status: str
    actions: list[PlannedAction] = field(default_factory=list)
    temporal: bool = False
    validated: bool = False
    planning_time: float = 0.0
    message: str = ""
    unmet_goals: list[str] = field(default_factory=list)
    engine: str = ""
    engine_reason: str = ""

    @property
    def ok(self) -> bool:
        return self.status == PLAN

    @property
    def makespan(self) -> float:
        return max((a.end for a in self.actions), default=0.0)

    def to_json(self) -> dict[str, Any]:
        return {"status": self.status, "engine": self.engine,
                "engine_reason": self.engine_reason, "temporal": self.temporal,
                "validated": self.validated, "planning_time": round(self.planning_time, 6),
                "message": self.message, "unmet_goals": self.unmet_goals,
                "actions": [{"name": a.name, "args": list(a.args), "start": a.start,
                             "duration": a.duration} for a in self.actions]}


def available_engines() -> list[str]:
    """Names of the unified-planning engines that can plan (not validators or compilers)."""
    from cogarch.tier2_planner.up_problem import quiet_environment

    env = quiet_environment()
    names = []
    for name in env.factory.engines:
        try:
            engine_class = env.factory.engine(name)
        except Exception:  # noqa: BLE001 - an engine whose package is broken is not offered
            continue
        if getattr(engine_class, "is_oneshot_planner", lambda: False)():
            names.append(name)
    return names


def _is_planner(name: str) -> bool:
    from cogarch.tier2_planner.up_problem import quiet_environment

    env = quiet_environment()
    if name not in env.factory.engines:
        return False
    try:
        return bool(env.factory.engine(name).is_oneshot_planner())
    except Exception:  # noqa: BLE001 - a broken engine package
        return False


#: The engine name that picks one by problem kind (see :mod:`cogarch.tier2_planner.portfolio`).
AUTO = "auto"


class Planner:
    """Plans a knowledge base's goals with a unified-planning engine.

    Args:
        engine: "auto" (the default: per problem, the installed engine that measured best on
            its kind, see :mod:`~cogarch.tier2_planner.portfolio`), or a unified-planning
            engine name to force ("kairos", "fast-downward", "enhsp", ...).
        timeout: seconds, or None for no limit. With a timeout the engine runs in a child
            process that is killed when it overruns; without one it runs in this process
            (the fast path: no process start, the parsed domain stays warm).
        options: engine parameters (``OneshotPlanner(params=...)``) on top of the defaults.
        validate: check every plan with unified-planning's validator for its kind.
        kill_grace: seconds past ``timeout`` before the engine's process is killed.

    Raises:
        ConfigError: an unknown engine name or a negative timeout.
    """

    def __init__(self, engine: str = AUTO, timeout: float | None = None,
                 options: dict[str, Any] | None = None, validate: bool = True,
                 kill_grace: float = KILL_GRACE_S) -> None:
        if timeout is not None and timeout <= 0:
            raise ConfigError(f"planner timeout must be > 0 seconds (or None), got {timeout}",
                              key="timeout")
        if engine != AUTO and not _is_planner(engine):
            known = available_engines()
            raise ConfigError(f"unknown planning engine '{engine}'"
                              f"{closest(engine, [AUTO, *known])}; installed: "
                              f"{', '.join(known) or 'none'} (or '{AUTO}')", key="engine")
        self.engine = engine
        self.timeout = timeout
        self.user_options = dict(options or {})
        self.options = {**ENGINE_DEFAULTS.get(engine, {}), **self.user_options}
        self.validate = validate
        self.kill_grace = kill_grace
        #: Plan in a child process even without a timeout (the command line does: an engine
        #: busy in native code would otherwise not see Ctrl-C or SIGTERM until it returns).
        self.in_child = False
        self._installed: list[str] | None = None

    def plan(self, domain: Domain, kb: KnowledgeBase) -> PlanResult:
        """Plan from the knowledge base's current state to its goals (blocks until done)."""
        return self.start(domain, kb).wait()

    def start(self, domain: Domain, kb: KnowledgeBase,
              background: bool | None = None, elapsed: float = 0.0) -> PlanningJob:
        """Start planning; poll the job (the executive does, every tick) or ``wait()`` for it.

        Args:
            domain, kb: what to plan; the problem is built from the KB before this returns,
                so later KB changes do not affect this call.
            background: run the engine in a child process and return at once. By default
                only with a timeout (the process is what makes the timeout enforceable);
                without a timeout the child is never killed.
            elapsed: seconds since the goals were set: timed initial literals up to then
                have happened, later ones are planned around relative to now.

        Raises:
            ConfigError: the knowledge base cannot be turned into a problem (no goals...),
                or a forced engine lacks a feature the problem needs (one line naming them).
        """
        from cogarch.tier2_planner.up_problem import build_problem

        started = time.perf_counter()
        problem = build_problem(domain, kb, elapsed)
        engine, reason = self.engine_for(problem)
        options = {**ENGINE_DEFAULTS.get(engine, {}), **self.user_options}
        unmet = kb.unmet_goals()
        if background is None:
            background = self.timeout is not None or self.in_child
        if not background or not _can_fork():
            result = _solve(problem, engine, options, self.timeout, self.validate)
            return PlanningJob.finished(self._finish(result, started, unmet, engine, reason))
        return PlanningJob.forked(problem, self, started, unmet, engine, options, reason)

    def engine_for(self, problem: Any) -> tuple[str, str]:
        """(engine, why) for a built UP problem: the portfolio's choice with ``auto``, else
        the forced engine.

        Raises:
            ConfigError: the forced engine lacks features the problem has.
        """
        from cogarch.tier2_planner import portfolio

        if self.engine == AUTO:
            if self._installed is None:
                self._installed = available_engines()
            return portfolio.choose(problem, self._installed)
        missing = portfolio.missing_features(self.engine, problem)
        if missing:
            kind = portfolio.problem_class(problem)
            raise ConfigError(f"engine '{self.engine}' cannot plan this {kind} problem: it "
                              f"lacks {', '.join(missing)}; use --engine auto, or an engine "
                              f"that has them")
        return self.engine, f"forced: engine '{self.engine}'"

    def _finish(self, result: PlanResult, started: float, unmet: list[str], engine: str,
                reason: str) -> PlanResult:
        result.planning_time = time.perf_counter() - started
        result.unmet_goals = unmet
        result.engine = engine
        result.engine_reason = reason
        if result.status == NO_PLAN:
            result.message = ("no plan reaches the goals " + ", ".join(unmet)
                              + (f" ({result.message})" if result.message else ""))
        elif result.status == TIMEOUT and self.timeout is not None:
            result.message = (f"no plan within the timeout of {self.timeout:g} s for the "
                              f"goals {', '.join(unmet)}")
        elif result.status == TIMEOUT:
            # No timeout given, yet the engine stopped: its own time limit (kairos stops at
            # 30 s by default) or it was stopped from outside.
            result.message = (f"the engine '{engine}' stopped before it found a plan for the "
                              f"goals {', '.join(unmet)} (no timeout was given: the engine's "
                              f"own time limit)")
        return result


def _can_fork() -> bool:
    return hasattr(os, "fork") and "fork" in multiprocessing.get_all_start_methods()


class PlanningJob:
    """One planning call in progress: finished already, or an engine in a child process."""

    def __init__(self) -> None:
        self._result: PlanResult | None = None
        self._process: Any = None
        self._connection: Any = None
        self._planner: Planner | None = None
        self._started = 0.0
        self._unmet: list[str] = []
        self._engine = ""
        self._reason = ""

    @classmethod
    def finished(cls, result: PlanResult) -> PlanningJob:
        job = cls()
        job._result = result
        return job

    @classmethod
    def forked(cls, problem: Any, planner: Planner, started: float, unmet: list[str],
               engine: str, options: dict[str, Any], reason: str) -> PlanningJob:
        job = cls()
        context = multiprocessing.get_context("fork")
        receive, send = context.Pipe(duplex=False)
        # With fork the child inherits the problem (and the warm imports): nothing to pickle.
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", DeprecationWarning)  # fork with threads running
            job._process = context.Process(
                target=_child, args=(send, problem, engine, options, planner.timeout,
                                     planner.validate), daemon=True)
            job._process.start()
        send.close()
        job._connection = receive
        job._planner = planner
        job._started = started
        job._unmet = unmet
        job._engine, job._reason = engine, reason
        return job

    @property
    def done(self) -> bool:
        return self.poll() is not None

    def poll(self) -> PlanResult | None:
        """The result when planning has ended (or its time is up), else None. Never blocks."""
        if self._result is not None:
            return self._result
        assert self._planner is not None
        timeout = self._planner.timeout
        if self._connection.poll():
            try:
                result = self._connection.recv()
            except EOFError:
                code = self._process.exitcode
                result = PlanResult(ERROR, message=f"the planning process died (exit code "
                                    f"{code})")
            self._close()
            self._result = self._planner._finish(result, self._started, self._unmet,
                                                 self._engine, self._reason)
        elif timeout is not None and \
                time.perf_counter() - self._started > timeout + self._planner.kill_grace:
            self._close()
            self._result = self._planner._finish(PlanResult(TIMEOUT), self._started,
                                                 self._unmet, self._engine, self._reason)
        return self._result

    def wait(self) -> PlanResult:
        """Block until the result (at most the timeout plus the kill grace). Interrupted
        (Ctrl-C, or SIGTERM turned into an exception), it kills the engine first."""
        try:
            return self._wait()
        except BaseException:
            self.cancel()
            raise

    def _wait(self) -> PlanResult:
        while True:
            result = self.poll()
            if result is not None:
                return result
            assert self._planner is not None
            timeout = self._planner.timeout
            remaining = 0.5 if timeout is None else \
                self._started + timeout + self._planner.kill_grace - time.perf_counter()
            self._connection.poll(max(0.0, min(remaining, 0.5)) + 0.001)

    def cancel(self) -> None:
        """Stop planning (kills the engine's process)."""
        if self._result is None and self._process is not None:
            self._close()
            self._result = PlanResult(ERROR, message="planning cancelled")

    def _close(self) -> None:
        if self._process is not None:
            if self._process.is_alive():
                _kill_tree(self._process.pid)
                if self._process.is_alive():
                    self._process.kill()
            self._process.join(timeout=2)
            self._connection.close()
            self._process = None


def _kill_tree(pid: int) -> None:
    """Kill the planning child and every process it started.

    The child leads its own process group, but unified-planning starts each engine with
    ``start_new_session=True`` (fast-downward's driver, which starts the translator and the
    search), so killing the child's group alone would leave the engine running as an
    orphan. The child is stopped first so that it cannot start another engine while its
    descendants are listed; each descendant's whole group is then killed, which also ends
    what the engine started."""
    try:
        os.killpg(pid, signal.SIGSTOP)
    except (ProcessLookupError, PermissionError):
        pass
    groups = {pid}
    for descendant in _descendants(pid):
        try:
            groups.add(os.getpgid(descendant))
        except (ProcessLookupError, PermissionError):
            continue
    groups.discard(os.getpgrp())  # never our own group, whatever an engine did
    for group in sorted(groups, key=lambda g: g != pid):
        try:
            os.killpg(group, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            pass


def _descendants(pid: int) -> list[int]:
    """Every process below ``pid`` (children, their children...), read from /proc; empty
    where there is no /proc (the process-group kill is then all there is)."""
    parents: dict[int, list[int]] = {}
    try:
        entries = [e for e in os.listdir("/proc") if e.isdigit()]
    except OSError:
        return []
    for entry in entries:
        try:
            with open(f"/proc/{entry}/stat", encoding="ascii", errors="replace") as stat:
                # The name field may hold spaces and parentheses: the fields after the
                # last ")" are the fixed ones (state, then the parent's pid).
                parent = int(stat.read().rsplit(")", 1)[1].split()[1])
        except (OSError, IndexError, ValueError):
            continue
        parents.setdefault(parent, []).append(int(entry))
    found: list[int] = []
    todo = [pid]
    while todo:
        for child in parents.get(todo.pop(), []):
            found.append(child)
            todo.append(child)
    return found


def _child(connection: Any, problem: Any, engine: str, options: dict[str, Any],
           timeout: float | None, validate: bool) -> None:
    os.setpgid(0, 0)  # its own group, so the parent can end it with everything it starts
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    try:
        result = _solve(problem, engine, options, timeout, validate)
    except BaseException as exc:  # noqa: BLE001 - report every failure to the parent
        result = PlanResult(ERROR, message=f"{type(exc).__name__}: {exc}")
    connection.send(result)
    connection.close()


def _solve(problem: Any, engine: str, options: dict[str, Any], timeout: float | None,
           validate: bool) -> PlanResult:
    """Run one engine on one UP problem, convert and validate the plan."""
    from unified_planning.engines import PlanGenerationResultStatus as Status
    from unified_planning.shortcuts import OneshotPlanner

    from cogarch.tier2_planner.up_problem import quiet_environment

    quiet_environment()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            with OneshotPlanner(name=engine, params=options or None) as oneshot:
                # As unified-planning does, an engine is tried even on a problem kind it does
                # not declare (fast-downward plans integer action costs typed as reals); the
                # undeclared features are named if it then fails.
                unsupported = "" if oneshot.supports(problem.kind) else _unsupported(engine,
                                                                                      problem)
                result = oneshot.solve(problem, timeout=timeout)
        except Exception as exc:  # noqa: BLE001 - engines raise their own kinds
            detail = f"{type(exc).__name__}: {exc}".rstrip(": ")
            return PlanResult(ERROR, message=f"engine '{engine}' failed ({detail})"
                                             + (f"; {unsupported}" if unsupported else ""))
    status = result.status
    if status in (Status.SOLVED_SATISFICING, Status.SOLVED_OPTIMALLY) and result.plan is not None:
        planned = _convert(result.plan, problem.__dict__.get("_cogarch_actions"))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            checked, message = _validate(problem, result.plan, planned) if validate \
                else (False, "")
        return PlanResult(PLAN if checked or not validate else ERROR, planned,
                          temporal=hasattr(result.plan, "timed_actions"),
                          validated=checked, message=message)
    if status in (Status.UNSOLVABLE_PROVEN, Status.UNSOLVABLE_INCOMPLETELY):
        return PlanResult(NO_PLAN, message="proved unsolvable" if status ==
                          Status.UNSOLVABLE_PROVEN else "search space exhausted")
    if status == Status.TIMEOUT:
        return PlanResult(TIMEOUT)
    logs = "; ".join(str(m.message) for m in result.log_messages or [])[:800]
    return PlanResult(ERROR, message=f"engine '{engine}' returned {status.name}"
                      + (f": {logs}" if logs else "") + (f"; {unsupported}" if unsupported else ""))


def _unsupported(engine: str, problem: Any) -> str:
    from unified_planning.shortcuts import get_environment

    supported = get_environment().factory.engine(engine).supported_kind()
    missing = sorted(f.lower() for f in problem.kind.features if f not in supported.features)
    return f"engine '{engine}' does not declare support for {', '.join(missing) or 'it'}"


def _convert(plan: Any, names: dict[str, str] | None = None) -> list[PlannedAction]:
    """The engine's plan in the user's names (``names``: engine action -> user action)."""
    names = names or {}
    if hasattr(plan, "timed_actions"):
        steps = sorted(plan.timed_actions, key=lambda s: s[0])
        return [PlannedAction(names.get(ai.action.name, ai.action.name),
                              tuple(str(p) for p in ai.actual_parameters),
                              float(start), float(duration) if duration is not None else 0.0)
                for start, ai, duration in steps]
    return [PlannedAction(names.get(ai.action.name, ai.action.name),
                          tuple(str(p) for p in ai.actual_parameters),
                          float(i), 0.0) for i, ai in enumerate(plan.actions)]


#: A sequential plan longer than this is checked by cogarch's own PDDL evaluator (the one
#: the executive dispatches with) instead of UP's sequential validator, which grounds each
#: step by expression substitution: 70 s for driverlog's 356-step plan on a loaded machine,
#: as long as fast-downward's whole search.
UP_VALIDATOR_MAX_STEPS = 40


def _validate(problem: Any, plan: Any, planned: list[PlannedAction] | None = None
              ) -> tuple[bool, str]:
    """Check a plan with UP's validator for its kind (or, for a long sequential plan,
    with cogarch's evaluator, see UP_VALIDATOR_MAX_STEPS).

    UP's time-triggered validator compares durations exactly, so a plan whose durations an
    engine printed rounded (kairos writes nanoseconds) fails on ``(= ?duration (/ d s))``;
    such a plan is then checked by the kairos validator (also a UP validator engine), which
    allows for that rounding. The message says which validator accepted it.
    """
    from unified_planning.engines import ValidationResultStatus
    from unified_planning.shortcuts import PlanValidator, get_environment

    temporal = hasattr(plan, "timed_actions")
    state = problem.__dict__.get("_cogarch_state")
    if not temporal and planned is not None and state is not None and \
            len(planned) > UP_VALIDATOR_MAX_STEPS:
        return _validate_with_conditions(planned, *state)
    names = ["up_time_triggered_validator"] if temporal else ["sequential_plan_validator"]
    if temporal and "kairos-val" in get_environment().factory.engines:
        names.append("kairos-val")
    messages = []
    for name in names:
        try:
            with PlanValidator(name=name) as validator:
                checked = validator.validate(problem, plan)
        except Exception as exc:  # noqa: BLE001
            messages.append(f"validator '{name}' failed: {exc}")
            continue
        if checked.status == ValidationResultStatus.VALID:
            return True, (f"validated by {name} ({'; '.join(messages)})" if messages else "")
        reason = getattr(checked, "reason", None)
        logs = "; ".join(str(m.message) for m in checked.log_messages or [])
        messages.append(f"{name}: {reason.name if reason is not None else 'invalid'}"
                        f"{' ' + logs if logs else ''}")
    return False, "the engine's plan fails validation: " + "; ".join(messages)


def _validate_with_conditions(planned: list[PlannedAction], domain: Domain,
                              state: Any) -> tuple[bool, str]:
    """Replay a sequential plan on a copy of the state it was planned from: each step's
    precondition must hold, its effects apply (deletes before adds), the goals hold at
    the end."""
    from cogarch.tier2_planner import conditions
    from cogarch.tier2_planner.domain import AT_END, AT_START

    import copy

    state = copy.copy(state)  # replayed on a copy: the snapshot stays as planned from
    facts = state.facts = {p: set(a) for p, a in state.facts.items()}
    state.functions = dict(state.functions)
    for i, step in enumerate(planned):
        action = domain.actions.get(step.name)
        if action is None:
            return False, f"step {i} {step}: the domain has no action '{step.name}'"
        binding = action.bind(step.args)
        missing = conditions.unsatisfied(action.conditions[AT_START], state, binding)
        if missing:
            return False, (f"the engine's plan fails validation: step {i} {step}: precondition "
                           f"{', '.join(missing)} does not hold")
        changes = conditions.effect_changes(action.effects[AT_END], state, binding)
        for change in conditions.order_changes(changes):
            if change.kind == "add":
                facts.setdefault(change.name, set()).add(change.arguments)
            elif change.kind == "delete":
                facts.get(change.name, set()).discard(change.arguments)
            else:
                state.functions[(change.name, change.arguments)] = change.value
    unmet = conditions.unsatisfied(state.goals, state, {})
    if unmet:
        return False, f"the engine's plan fails validation: goals {', '.join(unmet)} do not hold"
    return True, (f"validated by cogarch's PDDL evaluator ({len(planned)} steps, more than "
                  f"UP's validator takes in reasonable time)")
