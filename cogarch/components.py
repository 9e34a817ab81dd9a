"""The component base class: a named unit with a rate, dependencies and lifecycle hooks."""

from __future__ import annotations

import enum
import logging
from typing import TYPE_CHECKING, Any, ClassVar

if TYPE_CHECKING:
    from cogarch.knowledge_graph.graph import KnowledgeGraph
    from cogarch.runtime import Runtime


class ComponentState(enum.Enum):
    """Where a component is in its lifecycle."""

    INACTIVE = "inactive"
    ACTIVE = "active"
    FAILED = "failed"


#: The levels of :class:`ComponentLogger`, as Python's logging names them.
LOG_LEVELS = {"debug": logging.DEBUG, "info": logging.INFO, "warning": logging.WARNING,
              "error": logging.ERROR}


class ComponentLogger:
    """``self.log.info("reached %s", waypoint)`` from a component.

    A line carries the component's name and the clock's (simulated) time. It goes to the
    runtime's log (:meth:`~cogarch.runtime.Runtime.log_lines`, and whoever subscribed with
    :meth:`~cogarch.runtime.Runtime.subscribe_log`: ``cogarch mission`` writes it to the
    event log and the console) and to Python's ``logging`` as ``cogarch.<component>``.
    """

    def __init__(self, component: Component) -> None:
        self._component = component

    def debug(self, message: str, *args: Any) -> None:
        self._emit("debug", message, args)

    def info(self, message: str, *args: Any) -> None:
        self._emit("info", message, args)

    def warning(self, message: str, *args: Any) -> None:
        self._emit("warning", message, args)

    def error(self, message: str, *args: Any) -> None:
        self._emit("error", message, args)

    def _emit(self, level: str, message: str, args: tuple[Any, ...]) -> None:
        text = message % args if args else str(message)
        component = self._component
        runtime = component._runtime
        if runtime is not None:
            runtime.log_message(component.name, level, text)
        else:
            logging.getLogger(f"cogarch.{component.name}").log(LOG_LEVELS[level], text)


class _LoggerSlot:
    """``Component.log``: made on first use; a subclass that sets its own ``self.log``
    (the mission machine's event log) keeps it, as this is a non-data descriptor."""

    def __get__(self, instance: Component | None, owner: type) -> Any:
        if instance is None:
            return self
        logger = ComponentLogger(instance)
        instance.__dict__["log"] = logger
        return logger


class Component:
    """A skill, action or mission part that the runtime activates, ticks and deactivates.

    Subclasses override the hooks; everything else is the runtime's job. ``step`` must return
    quickly: long work is split across ticks so that no component blocks the scheduler.

    Class attributes give the defaults, constructor arguments override them per instance:

    Attributes:
        name: unique name in a runtime, used to activate it and to name it as a dependency.
        rate_hz: how often ``step`` runs while active (0 means never: an event-driven component).
        dependencies: names of components activated with this one and released with it.
    """

    name: ClassVar[str] = ""
    rate_hz: ClassVar[float] = 10.0
    dependencies: ClassVar[tuple[str, ...]] = ()

    def __init__(self, name: str | None = None, *, rate_hz: float | None = None,
                 dependencies: tuple[str, ...] | list[str] | None = None) -> None:
        # Instance attributes shadow the class defaults.
        self.name = name or type(self).name or type(self).__name__  # type: ignore[misc]
        self.rate_hz = float(type(self).rate_hz if rate_hz is None else rate_hz)  # type: ignore[misc]
        if self.rate_hz < 0:
            raise ValueError(f"component '{self.name}': rate_hz must be >= 0, got {self.rate_hz}")
        self.dependencies = tuple(  # type: ignore[misc]
            type(self).dependencies if dependencies is None else dependencies)
        self.state = ComponentState.INACTIVE
        self.error: BaseException | None = None
        self.failure_reason: str | None = None
        self._runtime: Runtime | None = None

    # ----------------------------------------------------------------- hooks a user overrides
    def on_activate(self) -> None:
        """Called once when the component becomes active, after its dependencies."""

    def step(self) -> None:
        """Called at ``rate_hz`` while active. Raising marks the component failed."""

    def on_deactivate(self) -> None:
        """Called once when the component stops (deactivated or failed)."""

    def on_dependency_failed(self, dependency: str, reason: str) -> None:
        """Called when a dependency this component activated has failed."""

    # ---------------------------------------------------------------- framework-provided API
    #: ``self.log.info(...)``: lines with this component's name and the clock's time
    #: (:class:`ComponentLogger`).
    log = _LoggerSlot()

    @property
    def runtime(self) -> Runtime:
        """The runtime this component is wired into."""
        if self._runtime is None:
            raise RuntimeError(f"component '{self.name}' is not added to a runtime")
        return self._runtime

    @property
    def graph(self) -> KnowledgeGraph:
        """The knowledge graph shared by every tier."""
        return self.runtime.graph

    @property
    def now(self) -> float:
        """Current time of the runtime's clock, in seconds."""
        return self.runtime.clock.now()

    @property
    def active(self) -> bool:
        return self.state is ComponentState.ACTIVE

    @property
    def failed(self) -> bool:
        return self.state is ComponentState.FAILED

    def dependency(self, name: str) -> Any:
        """Another component of the runtime by name (typically one this component depends on)."""
        return self.runtime.component(name)

    def fail(self, reason: str) -> None:
        """Mark this component failed (for example an action whose goal became unreachable)."""
        self.runtime.fail(self.name, reason)

    def __repr__(self) -> str:
        return f"<{type(self).__name__} '{self.name}' {self.state.value}>"
