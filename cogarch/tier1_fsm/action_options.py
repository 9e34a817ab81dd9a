"""A mission's per-action options (``actions: hand_over: {timeout: 40}``) checked against the
action component's constructor and used to create it, as PlanSys2 gives each action node its
parameters."""

from __future__ import annotations

import inspect
from dataclasses import dataclass
from typing import Any

from cogarch.errors import CogarchError, ConfigError, closest
from cogarch.tier1_fsm.transitions import SourceLocation


@dataclass(frozen=True)
class ActionOption:
    """One option value for an action component's constructor, and where it was written."""

    value: Any
    location: SourceLocation = SourceLocation()


def constructor_options(cls: type) -> list[str]:
    """The keyword options a component class's constructor accepts (its own and its bases'
    keyword-only arguments, as far as each passes ``**kwargs`` on)."""
    names: list[str] = []
    for klass in inspect.getmro(cls):
        init = klass.__dict__.get("__init__")
        if init is None:
            continue
        parameters = inspect.signature(init).parameters.values()
        for p in parameters:
            if p.kind is p.KEYWORD_ONLY and p.name not in names and p.name != "parameters":
                names.append(p.name)
        if not any(p.kind is p.VAR_KEYWORD for p in parameters):
            break  # this constructor passes nothing further up
    return names


def create_action_components(runtime: Any, mission: Any,
                             bindings: dict[str, Any] | None = None) -> list[str]:
    """Create the action components the mission gives options for, with those options.

    Args:
        runtime: where the components are added (created from its registry by name).
        mission: a :class:`~cogarch.tier1_fsm.machine.Mission` with ``action_options``.
        bindings: PDDL action -> component name, when they differ.

    Returns:
        the names of the components created.

    Raises:
        ConfigError: an option the constructor does not take, or a value it rejects; the
            error names the mission file, the line and the key.
    """
    created = []
    for action, options in mission.action_options.items():
        name = (bindings or {}).get(action, action)
        first = next(iter(options.values()))
        location: SourceLocation = first.location
        if name in runtime.components:
            raise ConfigError(f"the action component '{name}' already exists, so the options "
                              f"of actions.{action} cannot be given to it", file=location.file,
                              line=location.line, key=f"actions.{action}")
        try:
            cls = runtime.registry.resolve(name)
        except CogarchError as exc:
            raise ConfigError(f"no component performs '{action}' to take these options: {exc}",
                              file=location.file, line=location.line,
                              key=f"actions.{action}") from None
        accepted = constructor_options(cls) if isinstance(cls, type) else None
        for option, given in options.items():
            if accepted is not None and option not in accepted:
                where = given.location
                raise ConfigError(f"{getattr(cls, '__name__', cls)} takes no option '{option}'"
                                  f"{closest(option, accepted)}; it takes: "
                                  f"{', '.join(accepted) or 'none'}", file=where.file,
                                  line=where.line, key=f"actions.{action}.{option}")
        kwargs = {option: given.value for option, given in options.items()}
        try:
            component = cls(name=name, **kwargs)
        except (ValueError, TypeError, ConfigError) as exc:
            message = exc.message if isinstance(exc, ConfigError) else str(exc)
            raise ConfigError(f"{getattr(cls, '__name__', cls)} rejects its options: {message}",
                              file=location.file, line=location.line,
                              key=f"actions.{action}") from None
        runtime.add(component)
        created.append(name)
    return created
