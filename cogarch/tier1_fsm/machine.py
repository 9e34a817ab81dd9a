"""The mission: a hierarchical state machine, and the component that runs it on the runtime clock."""

from __future__ import annotations

import sys
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, TextIO

from cogarch.components import Component
from cogarch.errors import CogarchError, ConfigError, closest
from cogarch.tier1_fsm.context import StateContext
from cogarch.tier1_fsm.introspection import EventLog
from cogarch.tier1_fsm.mission_domain import DomainSignature, condition_atoms, signature_of
from cogarch.tier1_fsm.states import (ActionState, CompositeState, FinalState, GoalState,
                                      ParallelState, State)
from cogarch.tier1_fsm.transitions import SourceLocation, Transition


def _error(message: str, location: SourceLocation, fallback_key: str) -> ConfigError:
    return ConfigError(message, file=location.file, line=location.line,
                       key=location.key or fallback_key)


class Mission:
    """A mission: top-level states plus what they are checked against.

    Building one resolves every transition target (a sibling of the state, or of one of its
    ancestors), checks ``on`` outcomes against what each state can end with, and, with a
    domain, checks every predicate and action name. Python and YAML missions are the same
    model; the loader only adds file locations to the errors.

    Args:
        name: the mission's name (the top state's name).
        states: the top-level states.
        initial: the first state; the first listed by default.
        activate: components held for the whole mission.
        domain: what to check goals, conditions and actions against: a Tier 2 ``Domain`` or
            a :class:`DomainSignature`; None skips those checks.
        action_parameters: per PDDL action, the options given to its action component
            (for example which parameter is the destination: ``{"move": {"destination": 2}}``).
        action_options: per PDDL action, keyword arguments for its component's constructor
            (``{"hand_over": {"timeout": ActionOption(40, location)}}``), checked against
            the constructor when the component is created
            (:func:`~cogarch.tier1_fsm.action_options.create_action_components`).
        source: the file the mission came from.

    Raises:
        ConfigError: a transition to nowhere, an outcome a state never has, an unknown
            predicate or action.
    """

    def __init__(self, name: str, states: Sequence[State], *, initial: str | None = None,
                 activate: Sequence[str] = (), domain: Any | None = None,
                 action_parameters: dict[str, dict[str, Any]] | None = None,
                 action_options: dict[str, dict[str, Any]] | None = None,
                 source: str | None = None, location: SourceLocation = SourceLocation()) -> None:
        self.name = name
        self.root = CompositeState(name, states, initial=initial, activate=activate,
                                   location=location)
        if domain is not None and not isinstance(domain, DomainSignature):
            domain = signature_of(domain)  # a Tier 2 Domain (or a knowledge base's domain)
        self.domain = domain
        self.action_parameters = dict(action_parameters or {})
        self.action_options = dict(action_options or {})
        #: Navigation parameters the mission names (a NavigationConfig), or None.
        self.navigation: Any = None
        self.source = source
        self._resolve_targets()
        self._check_outcomes()
        if domain is not None:
            self._check_domain(domain)

    # -------------------------------------------------------------------------- lookup
    def states(self) -> list[State]:
        """Every state, parents first (the top state included)."""
        return list(self.root.walk())

    def state(self, path: str) -> State:
        """A state by its path below the top (``ride/ask_floor``) or by its path with the top."""
        for state in self.root.walk():
            if state.path in (path, f"{self.name}/{path}"):
                return state
        raise KeyError(path)

    # ---------------------------------------------------------------------- validation
    def _resolve_targets(self) -> None:
        for state in self.root.walk():
            for i, transition in enumerate(state.transitions):
                transition.target_state = self._find_target(state, transition.target)
                if transition.target_state is None:
                    known = self._visible_names(state)
                    raise _error(
                        f"transition of state '{state.path}' goes to '{transition.target}', "
                        f"which is not a state it can reach{closest(transition.target, known)}; "
                        f"reachable: {', '.join(known) or 'none'}",
                        transition.location, f"{state.path}.transitions[{i}].to")

    @staticmethod
    def _scopes(state: State) -> list[CompositeState]:
        scopes = []
        scope = state.parent
        while scope is not None:
            if isinstance(scope, CompositeState):
                scopes.append(scope)
            scope = scope.parent
        return scopes

    def _find_target(self, state: State, name: str) -> State | None:
        for scope in self._scopes(state):
            if name in scope.states:
                return scope.states[name]
        return None

    def _visible_names(self, state: State) -> list[str]:
        return sorted({n for scope in self._scopes(state) for n in scope.states})

    def _check_outcomes(self) -> None:
        for state in self.root.walk():
            produced = state.outcomes()
            for i, transition in enumerate(state.transitions):
                if transition.on is None or produced is None:
                    continue
                if transition.on not in produced:
                    raise _error(
                        f"state '{state.path}' never ends with '{transition.on}'"
                        f"{closest(transition.on, produced)}; it ends with: "
                        f"{', '.join(sorted(produced)) or 'nothing (it waits for a trigger)'}",
                        state.locations.get(f"transitions[{i}].on", transition.location),
                        f"{state.path}.transitions[{i}].on")

    def _check_condition(self, condition: str, domain: DomainSignature,
                         location: SourceLocation, key: str) -> None:
        try:
            atoms = condition_atoms(condition)
        except ValueError as exc:
            raise _error(str(exc), location, key) from None
        for name, arity in atoms:
            if name not in domain.predicates:
                raise _error(f"unknown predicate '{name}' in {condition!r}"
                             f"{closest(name, domain.predicates)}; the domain has: "
                             f"{', '.join(sorted(domain.predicates))}", location, key)
            if domain.predicates[name] != arity:
                raise _error(f"predicate '{name}' takes {domain.predicates[name]} arguments, "
                             f"{condition!r} gives {arity}", location, key)

    def _check_domain(self, domain: DomainSignature) -> None:
        for state in self.root.walk():
            if isinstance(state, GoalState):
                for i, goal in enumerate(state.goals):
                    self._check_condition(goal, domain, state.locations.get(
                        f"goals[{i}]", state.location), f"{state.path}.goals[{i}]")
            if isinstance(state, ActionState):
                self._check_action(state.action_name, domain,
                                   state.locations.get("action", state.location),
                                   f"{state.path}.action", len(state.arguments))
            for i, transition in enumerate(state.transitions):
                if transition.when is not None:
                    self._check_condition(transition.when, domain, state.locations.get(
                        f"transitions[{i}].when", transition.location),
                        f"{state.path}.transitions[{i}].when")
        for action in {**self.action_parameters, **self.action_options}:
            self._check_action(action, domain, SourceLocation(file=self.source),
                               f"actions.{action}", None)

    @staticmethod
    def _check_action(name: str, domain: DomainSignature, location: SourceLocation, key: str,
                      arity: int | None) -> None:
        if name not in domain.actions:
            raise _error(f"unknown action '{name}'{closest(name, domain.actions)}; the domain has: "
                         f"{', '.join(sorted(domain.actions))}", location, key)
        expected = len(domain.actions[name].parameters)
        if arity is not None and arity != expected:
            raise _error(f"action '{name}' takes {expected} parameters "
                         f"({' '.join(domain.actions[name].parameters)}), got {arity}",
                         location, key)


@dataclass
class _Outcome:
    outcome: str


@dataclass
class _Jump:
    transition: Transition
    source: State


class MissionMachine(Component):
    """Runs a :class:`Mission` as a component ticking on the runtime clock.

    Each tick checks the condition, arc and timeout transitions of the active states from the
    outside in, then steps the innermost state; at most one transition per region and tick,
    so a tick never blocks. Entering a state activates its components on its behalf (BICA),
    says its line and runs its entry hook; leaving it undoes that in reverse. When the top
    state ends, the mission records its ``outcome`` and deactivates itself.

    The same mission runs on the simulator or on a real robot: it only talks to components,
    the knowledge base and the graph.

    Args:
        mission: the state machine to run.
        knowledge_base: checks ``when`` conditions; the executive's knowledge base by default.
        executive: the executive component's name (for its knowledge base and trace).
        echo: a stream to print the event log to as it grows (None: silent).
    """

    name = "mission"
    rate_hz = 10.0

    def __init__(self, mission: Mission, name: str | None = None, *,
                 knowledge_base: Any | None = None, executive: str = "executive",
                 echo: TextIO | None = None, rate_hz: float | None = None) -> None:
        super().__init__(name, rate_hz=rate_hz)
        self.mission = mission
        self._knowledge_base = knowledge_base
        self.executive_name = executive
        self.log = EventLog(echo=echo)
        self.blackboard: dict[str, Any] = {}
        self.outcome: str | None = None
        self.arcs_added: list[tuple[float, str, str, str]] = []
        self._contexts: dict[State, StateContext] = {}
        self._current: dict[CompositeState, State] = {}
        self._region_outcomes: dict[ParallelState, dict[str, str]] = {}
        self._unsubscribe: list[Any] = []
        self._watched: set[int] = set()

    # ------------------------------------------------------------------------- queries
    @property
    def finished(self) -> bool:
        """Whether the mission has ended (with ``outcome``) or failed."""
        return self.outcome is not None or self.failed

    @property
    def knowledge_base(self) -> Any:
        if self._knowledge_base is None and self._runtime is not None:
            executive = self._executive_or_none()
            if executive is None:
                return None
            self._knowledge_base = getattr(executive, "knowledge_base", None) or getattr(
                executive, "kb", None)
        return self._knowledge_base

    def holds(self, condition: str) -> bool:
        kb = self.knowledge_base
        if kb is None:
            raise ConfigError(f"mission '{self.mission.name}' checks {condition!r} but there is "
                              f"no knowledge base: pass knowledge_base= or add an executive")
        return bool(kb.holds(condition))

    def active_states(self) -> list[str]:
        """Paths of the active states, outermost first."""
        return [state.path for state in self._contexts]

    def active_leaves(self) -> list[str]:
        """Paths of the innermost active states (one per parallel region)."""
        return [s.path for s in self._contexts if not any(c in self._contexts for c in s.children)]

    def context(self, state: State | str) -> StateContext | None:
        """The context of an active state (by object or path)."""
        if isinstance(state, str):
            state = self.mission.state(state)
        return self._contexts.get(state)

    # ----------------------------------------------------------------------- lifecycle
    def on_activate(self) -> None:
        self._check_components()
        self._configure_actions()
        self.outcome = None
        self.arcs_added = []
        self.blackboard.clear()
        self._unsubscribe.append(self.graph.subscribe(self._on_graph_event))
        self.log.record(self.now, "mission_started", self.mission.name)
        self._enter(self.mission.root)

    def step(self) -> None:
        if self.outcome is not None:
            return
        result = self._tick(self.mission.root)
        if isinstance(result, _Outcome):
            self._exit(self.mission.root)
            self.outcome = result.outcome
            self.log.record(self.now, "mission_finished", self.mission.name, result.outcome)
            for activator in self.runtime.activators(self.name):
                self.runtime.deactivate(self.name, activator)

    def on_deactivate(self) -> None:
        if self.mission.root in self._contexts:
            self._exit(self.mission.root)
            reason = self.failure_reason or "deactivated"
            self.log.record(self.now, "mission_stopped", self.mission.name, reason)
        for unsubscribe in self._unsubscribe:
            unsubscribe()
        self._unsubscribe.clear()
        self._watched.clear()

    def _check_components(self) -> None:
        """Fail fast, naming the state, on a component the runtime cannot provide."""
        from cogarch.errors import WiringError

        for state in self.mission.states():
            needed = [(name, "activate") for name in state.activate]
            if isinstance(state, GoalState):
                needed.append((state.executive, "executive"))
            if isinstance(state, ActionState):
                needed.append((state.component, "action"))
            for name, key in needed:
                try:
                    self.runtime.check_wiring(name)
                except WiringError as exc:
                    location = state.locations.get(key, state.location)
                    hint = " (add an Executive(kb, domain) to the runtime)" \
                        if key == "executive" else ""
                    raise ConfigError(f"state '{state.path}' needs component '{name}': {exc}{hint}",
                                      file=location.file, line=location.line,
                                      key=location.key or f"{state.path}.{key}") from None
            conditions = [t for t in state.transitions if t.when is not None]
            if conditions and self.knowledge_base is None:
                location = state.location
                raise ConfigError(f"state '{state.path}' checks {conditions[0].when!r} but there is "
                                  f"no knowledge base: pass knowledge_base= or add an executive",
                                  file=location.file, line=location.line,
                                  key=location.key or state.path)

    def _configure_actions(self) -> None:
        """Apply the mission's ``actions:`` parameter roles to the action components."""
        from cogarch.tier3_actions.symbols import ParameterRoles

        bindings = getattr(self._executive_or_none(), "bindings", {}) or {}
        for action, roles in self.mission.action_parameters.items():
            name = bindings.get(action, action)
            component = self.runtime.component(name)
            if not hasattr(component, "default_roles"):
                raise ConfigError(f"component '{name}' for action '{action}' takes no parameter "
                                  f"roles", file=self.mission.source, key=f"actions.{action}")
            component.roles = ParameterRoles(action, component.default_roles, roles)

    def _executive_or_none(self) -> Any:
        if self.executive_name in self.runtime.components:
            return self.runtime.components[self.executive_name]
        return None

    # ---------------------------------------------------------------------- services
    def say(self, text: str, to: str | None = None, state: str = "") -> None:
        """Speak through the dialogue skill when the runtime has one, else the robot adapter."""
        from cogarch.errors import WiringError

        try:
            dialogue = self.runtime.component("dialogue")
        except WiringError:
            dialogue = None
        if dialogue is not None and hasattr(dialogue, "say"):
            dialogue.say(text, to=to)
        elif self.runtime.robot is not None:
            self.runtime.robot.say(text, to)
        else:
            raise ConfigError(f"mission '{self.mission.name}' says {text!r} but the runtime has "
                              f"neither a dialogue skill nor a robot")
        self.log.record(self.now, "said", state, f"{text!r}" + (f" to {to}" if to else ""))

    def watch_executive(self, executive: Any) -> None:
        """Copy the executive's trace (plan, dispatch, replan, outcome) into the event log."""
        if id(executive) in self._watched or not hasattr(executive, "subscribe"):
            return
        self._watched.add(id(executive))
        self._unsubscribe.append(executive.subscribe(self._on_executive_event))

    def _on_executive_event(self, record: dict[str, Any]) -> None:
        """One executive trace record (``{"event": "replan", "time": .., "reason": ..}``)."""
        data = dict(record)
        kind = str(data.pop("event", "event"))
        data.pop("time", None)
        if isinstance(data.get("actions"), list):  # a plan: its actions, in order
            data["actions"] = "; ".join(str(a.get("action", a)) if isinstance(a, dict) else str(a)
                                        for a in data["actions"])
        detail = " ".join(f"{key}={value}" for key, value in data.items())
        self.log.record(self.now, f"executive:{kind}", self.executive_name, detail)

    def _on_graph_event(self, event: Any) -> None:
        if event.kind == "add" and event.element == "arc":
            self.arcs_added.append((self.now, event.source, event.target, event.label))

    # ----------------------------------------------------------------------- entering
    def _enter(self, state: State) -> None:
        ctx = StateContext(self, state, self.now)
        self._contexts[state] = ctx
        self.log.record(self.now, "state_entered", state.path)
        for name in state.activate:
            ctx.activate(name)
        if state.say:
            if "dialogue" in self.runtime.components or "dialogue" in self.runtime.registry:
                ctx.activate("dialogue")  # so that the answers to the line are heard
            ctx.say(state.say)
        if state.on_entry is not None:
            state.on_entry(ctx)
        state.enter(ctx)
        if isinstance(state, ParallelState):
            self._region_outcomes[state] = {}
            for region in state.regions.values():
                self._enter(region)
        elif isinstance(state, CompositeState):
            child = state.states[state.initial]
            self._current[state] = child
            self._enter(child)

    def _exit(self, state: State) -> None:
        ctx = self._contexts.get(state)
        if ctx is None:
            return
        if isinstance(state, ParallelState):
            for region in reversed(list(state.regions.values())):
                self._exit(region)
            self._region_outcomes.pop(state, None)
        elif isinstance(state, CompositeState):
            child = self._current.pop(state, None)
            if child is not None:
                self._exit(child)
        try:
            state.exit(ctx)
            if state.on_exit is not None:
                state.on_exit(ctx)
        finally:
            ctx.release_all()
            del self._contexts[state]
            reason = ctx.data.get("reason")
            self.log.record(self.now, "state_exited", state.path,
                            f"after {self.now - ctx.entered_at:.1f}s"
                            + (f": {reason}" if reason else ""))

    # ------------------------------------------------------------------------ ticking
    def _tick(self, state: State) -> _Outcome | _Jump | None:
        ctx = self._contexts[state]
        failed = self._failed_component(ctx)
        if failed is not None:
            ctx.data["reason"] = failed
            return _Outcome("failed")
        if isinstance(state, ParallelState):
            return self._tick_parallel(state)
        if isinstance(state, CompositeState):
            return self._tick_composite(state)
        outcome = state.step(ctx)
        if outcome is None:
            return None
        self.log.record(self.now, "outcome", state.path, outcome)
        return _Outcome(outcome)

    def _failed_component(self, ctx: StateContext) -> str | None:
        if not ctx.held:
            return None
        components = self.runtime.components
        for name in ctx.held:
            component = components.get(name)
            if component is not None and component.failed:
                return f"component '{name}' failed: {component.failure_reason}"
        return None

    def _tick_composite(self, state: CompositeState) -> _Outcome | _Jump | None:
        child = self._current[state]
        transition = self._triggered(child)
        if transition is None:
            result = self._tick(child)
            if result is None:
                return None
            if isinstance(result, _Jump):
                return self._take(state, child, result.transition, result.source)
            else:
                transition = child.transition_on(result.outcome)
                if transition is None:  # an unhandled outcome ends the enclosing state
                    return result
        jump = self._take(state, child, transition)
        if jump is None and isinstance(self._current[state], FinalState):
            return self._tick_composite(state)  # a final state ends its scope in the same tick
        return jump

    def _tick_parallel(self, state: ParallelState) -> _Outcome | _Jump | None:
        ended = self._region_outcomes[state]
        for region in state.regions.values():
            if region.name in ended:
                continue
            result = self._tick(region)
            if isinstance(result, _Jump):
                return result
            if isinstance(result, _Outcome):
                ended[region.name] = result.outcome
                self._exit(region)
                if state.end == "any":
                    return _Outcome(result.outcome)
        if len(ended) == len(state.regions):
            return _Outcome("done")
        return None

    def _take(self, scope: CompositeState, child: State, transition: Transition,
              source: State | None = None) -> _Jump | None:
        target = transition.target_state
        assert target is not None, "targets are resolved when the mission is built"
        source = source or child
        if target.parent is not scope:
            return _Jump(transition, source)  # an outer scope owns the target
        self.log.record(self.now, "transition", source.path,
                        f"{transition.describe()} -> {target.name}")
        self._exit(child)
        self._current[scope] = target
        self._enter(target)
        return None

    def _triggered(self, state: State) -> Transition | None:
        ctx = self._contexts[state]
        elapsed = self.now - ctx.entered_at
        new_arcs = self.arcs_added[ctx.arc_index:]
        for transition in state.transitions:
            kind = transition.trigger
            if kind == "after" and elapsed >= (transition.after or 0.0) - 1e-9:
                return transition
            if kind == "when" and self.holds(transition.when or ""):
                return transition
            if kind == "arc":
                for _, source, target, label in new_arcs:
                    if transition.matches_arc(source, target, label):
                        return transition
        ctx.arc_index = len(self.arcs_added)  # arcs seen once need no second look
        return None


def run_mission(runtime: Any, mission: Mission, *, duration: float | None = None,
                echo: TextIO | None | str = "stdout", **kwargs: Any) -> MissionMachine:
    """Add a mission to ``runtime``, activate it and run until it finishes (or ``duration``).

    Args:
        echo: where the live event log, and the timeline at the end, go: the current
            ``sys.stdout`` by default, None for silence.

    Raises:
        CogarchError: the mission cannot start (a component it needs is missing, an
            ``actions:`` entry names a component without parameter roles).
    """
    stream = sys.stdout if echo == "stdout" else echo
    machine = MissionMachine(mission, echo=stream, **kwargs)  # type: ignore[arg-type]
    runtime.add(machine)
    runtime.activate(machine.name)
    if machine.failed and isinstance(machine.error, CogarchError):
        raise machine.error  # bad wiring or configuration found on activation: say it now
    runtime.run(duration=duration, until=lambda: machine.finished)
    if stream is not None:
        print(machine.log.timeline(), file=stream, flush=True)
    return machine
