"""The runtime: wires components, applies the BICA activation protocol and runs the scheduler."""

from __future__ import annotations

import traceback
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from cogarch.clock import Clock, SimClock
from cogarch.components import Component, ComponentState
from cogarch.errors import WiringError, closest
from cogarch.registry import Registry
from cogarch.scheduler import Scheduler

#: The activator recorded when a user (a script, the CLI, a test) activates a component.
USER = "<user>"

#: Every component the framework ships, by name. Third-party packages add theirs through the
#: ``cogarch.components`` entry-point group; a user adds one with ``COMPONENTS.register``.
BUILTIN_COMPONENTS: dict[str, str] = {
    "people_detector": "cogarch.tier4_skills.people.skill:PeopleDetectorSkill",
    "dialogue": "cogarch.tier4_skills.dialogue.skill:DialogueSkill",
    "move": "cogarch.tier3_actions.move:MoveAction",
    "cross": "cogarch.tier3_actions.move:CrossAction",
    "proxemic_move": "cogarch.tier3_actions.proxemic_move:ProxemicMoveAction",
    "guide": "cogarch.tier3_actions.guide:GuideAction",
    "open_door": "cogarch.tier3_actions.open_door:OpenDoorAction",
    "social_move": "cogarch.tier3_actions.social_move:SocialMoveAction",
    "simulator": "cogarch.sim.adapter:SimulatorComponent",
    "navigation": "cogarch.tier4_skills.navigation.skill:NavigationSkill",
}

COMPONENTS = Registry("component", "cogarch.components", BUILTIN_COMPONENTS)


@dataclass(frozen=True)
class LogLine:
    """One line a component logged (``self.log.info(...)``): when, how grave, who, what."""

    time: float
    level: str
    component: str
    message: str

    def line(self) -> str:
        return f"[{self.time:8.2f}s] {self.level:<7} {self.component}: {self.message}"


@dataclass(frozen=True)
class RuntimeEvent:
    """Something that happened to a component: activated, deactivated or failed."""

    time: float
    kind: str
    component: str
    detail: str = ""


class Runtime:
    """Holds the components of one robot and runs them.

    Activation is reference-counted per activator: ``activate(a)`` activates ``a``'s
    dependencies with ``a`` recorded as their activator; a component stays active while at
    least one of its activators is still active (or is the user); when the last one goes, it
    is deactivated and stops ticking. A component whose ``step`` raises is marked failed, its
    exception kept, its dependencies released and its activators notified; all other
    components keep running.

    Args:
        clock: the clock for every component; a fresh ``SimClock`` by default.
        graph: the knowledge graph shared by every tier; a fresh one by default.
        registry: where dependency names are resolved.
        robot: the robot adapter (simulated or real) the skills talk to.
    """

    def __init__(self, clock: Clock | None = None, graph: Any | None = None,
                 registry: Registry | None = None, robot: Any | None = None) -> None:
        from cogarch.knowledge_graph.graph import KnowledgeGraph

        self.clock: Clock = clock if clock is not None else SimClock()
        self.graph = graph if graph is not None else KnowledgeGraph()
        self.registry = registry if registry is not None else COMPONENTS
        self.robot = robot
        self.scheduler = Scheduler(self.clock, self._tick)
        self.events: list[RuntimeEvent] = []
        self._components: dict[str, Component] = {}
        self._activators: dict[str, list[str]] = {}  # component -> its activators, in order
        self._listeners: list[Callable[[RuntimeEvent], None]] = []
        self.log_lines: list[LogLine] = []
        self._log_listeners: list[Callable[[LogLine], None]] = []

    # ------------------------------------------------------------------------------- wiring
    def add(self, component: Component) -> Component:
        """Add a component instance; its dependencies are checked when it is activated.

        Raises:
            WiringError: another component already has this name.
        """
        if component.name in self._components:
            raise WiringError(
                f"duplicate component name '{component.name}': "
                f"{self._components[component.name]!r} is already added")
        component._runtime = self
        self._components[component.name] = component
        return component

    def component(self, name: str) -> Any:
        """The component called ``name``, created from the registry when not added yet."""
        found = self._components.get(name)
        if found is not None:
            return found
        if name not in self.registry:
            known = sorted(set(self._components) | set(self.registry.names()))
            raise WiringError(f"unknown component '{name}'{closest(name, known)}; "
                              f"known: {', '.join(known) or 'none'}")
        factory = self.registry.resolve(name)
        instance = factory(name=name)
        if not isinstance(instance, Component):
            raise WiringError(f"component '{name}' resolves to {factory!r}, which is not a Component")
        return self.add(instance)

    @property
    def components(self) -> dict[str, Component]:
        """Every component added so far, by name."""
        return dict(self._components)

    def check_wiring(self, name: str) -> list[str]:
        """Resolve ``name`` and all it depends on; return them in activation order.

        Raises:
            WiringError: an unknown dependency (naming who needs it) or a dependency cycle.
        """
        order: list[str] = []
        visiting: list[str] = []
        done: set[str] = set()

        def visit(current: str, needed_by: str | None) -> None:
            if current in done:
                return
            if current in visiting:
                cycle = visiting[visiting.index(current):] + [current]
                raise WiringError("dependency cycle: " + " -> ".join(cycle))
            try:
                component = self.component(current)
            except WiringError as exc:
                if needed_by is None:
                    raise
                raise WiringError(f"component '{needed_by}' depends on {exc}") from None
            visiting.append(current)
            for dep in component.dependencies:
                visit(dep, current)
            visiting.pop()
            done.add(current)
            order.append(current)

        visit(name, None)
        return order

    # --------------------------------------------------------------------------- activation
    def activate(self, name: str, activator: str = USER) -> Component:
        """Activate ``name`` on behalf of ``activator`` (and, first, its dependencies)."""
        self.check_wiring(name)
        return self._activate(name, activator)

    def deactivate(self, name: str, activator: str = USER) -> None:
        """Withdraw ``activator``'s activation of ``name``; deactivate it if none is left."""
        activators = self._activators.get(name)
        if not activators or activator not in activators:
            return
        activators.remove(activator)
        if not activators:
            del self._activators[name]
            component = self._components[name]
            if component.state is ComponentState.ACTIVE:
                self._stop(component, ComponentState.INACTIVE, "deactivated")
            else:  # a failed component is cleared once nobody holds it any more
                component.state = ComponentState.INACTIVE
                self._emit("cleared", name)

    def activators(self, name: str) -> list[str]:
        """Who currently holds ``name`` active."""
        return list(self._activators.get(name, ()))

    def is_active(self, name: str) -> bool:
        component = self._components.get(name)
        return component is not None and component.state is ComponentState.ACTIVE

    def active_components(self) -> list[str]:
        return [n for n, c in self._components.items() if c.state is ComponentState.ACTIVE]

    def fail(self, name: str, reason: str, error: BaseException | None = None) -> None:
        """Mark ``name`` failed, release what it activated and tell its activators."""
        component = self._components[name]
        if component.state is not ComponentState.ACTIVE:
            return
        component.error = error
        component.failure_reason = reason
        self._stop(component, ComponentState.FAILED, reason)
        for activator in list(self._activators.get(name, ())):
            holder = self._components.get(activator)
            if holder is not None and holder.state is ComponentState.ACTIVE:
                try:
                    holder.on_dependency_failed(name, reason)
                except Exception as exc:  # noqa: BLE001 - a hook that raises fails its owner
                    self.fail(holder.name, f"on_dependency_failed raised {exc!r}", exc)

    def _activate(self, name: str, activator: str) -> Component:
        component = self._components[name]
        activators = self._activators.setdefault(name, [])
        if activator not in activators:
            activators.append(activator)
        if component.state is ComponentState.ACTIVE:
            return component
        for dep in component.dependencies:
            self._activate(dep, name)
        component.state = ComponentState.ACTIVE
        component.error = None
        component.failure_reason = None
        self._emit("activated", name, f"by {activator}")
        try:
            component.on_activate()
        except Exception as exc:  # noqa: BLE001 - isolate the failure to this component
            self.fail(name, f"on_activate raised {exc!r}", exc)
            return component
        if component.state is ComponentState.ACTIVE:
            self.scheduler.schedule(component)
        return component

    def _stop(self, component: Component, state: ComponentState, detail: str) -> None:
        component.state = state
        self.scheduler.unschedule(component)
        self._emit("failed" if state is ComponentState.FAILED else "deactivated",
                   component.name, detail)
        try:
            component.on_deactivate()
        except Exception as exc:  # noqa: BLE001 - keep stopping; record what went wrong
            self._emit("error", component.name, f"on_deactivate raised {exc!r}")
        for dep in component.dependencies:
            self.deactivate(dep, component.name)

    # ------------------------------------------------------------------------------ running
    def _tick(self, component: Component) -> None:
        try:
            component.step()
        except Exception as exc:  # noqa: BLE001 - a failing step fails only its component
            detail = "".join(traceback.format_exception_only(type(exc), exc)).strip()
            self.fail(component.name, f"step raised {detail}", exc)

    def run(self, duration: float | None = None, until: Callable[[], bool] | None = None,
            max_ticks: int | None = None) -> float:
        """Tick components until ``duration`` seconds pass, ``until()`` is true or nothing is due.

        Returns:
            the clock time when the run stopped.
        """
        end = None if duration is None else self.clock.now() + duration
        ticks = 0
        while True:
            if until is not None and until():
                break
            if max_ticks is not None and ticks >= max_ticks:
                break
            if not self.scheduler.run_once(end):
                break
            ticks += 1
        return self.clock.now()

    # ------------------------------------------------------------------------------- events
    def subscribe(self, listener: Callable[[RuntimeEvent], None]) -> Callable[[], None]:
        """Call ``listener`` with every runtime event; returns a function that unsubscribes."""
        self._listeners.append(listener)
        return lambda: self._listeners.remove(listener) if listener in self._listeners else None

    def _emit(self, kind: str, name: str, detail: str = "") -> None:
        event = RuntimeEvent(self.clock.now(), kind, name, detail)
        self.events.append(event)
        for listener in list(self._listeners):
            listener(event)

    # ------------------------------------------------------------------------------ logging
    def log_message(self, component: str, level: str, message: str) -> LogLine:
        """Record a component's log line (what ``Component.log`` calls) and pass it on to the
        log subscribers and to Python's ``logging`` (``cogarch.<component>``)."""
        import logging

        from cogarch.components import LOG_LEVELS

        line = LogLine(self.clock.now(), level, component, message)
        self.log_lines.append(line)
        for listener in list(self._log_listeners):
            listener(line)
        logging.getLogger(f"cogarch.{component}").log(
            LOG_LEVELS.get(level, logging.INFO), "[%.2f s] %s", line.time, message)
        return line

    def subscribe_log(self, listener: Callable[[LogLine], None]) -> Callable[[], None]:
        """Call ``listener`` with every component log line; returns a function that
        unsubscribes."""
        self._log_listeners.append(listener)
        return lambda: (self._log_listeners.remove(listener)
                        if listener in self._log_listeners else None)
