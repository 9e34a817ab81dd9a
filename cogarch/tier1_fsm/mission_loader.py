"""Missions in YAML: parse, validate with key paths and line numbers, build the state machine."""

from __future__ import annotations

import importlib
import importlib.util
from collections.abc import Callable
from pathlib import Path
from typing import Any

import yaml

from cogarch.errors import ConfigError, closest
from cogarch.tier1_fsm.action_options import ActionOption
from cogarch.tier1_fsm.machine import Mission
from cogarch.tier1_fsm.mission_domain import DomainSignature, load_domain
from cogarch.tier1_fsm.states import (ActionState, CallbackState, CompositeState, FinalState,
                                      GoalState, ParallelState, State)
from cogarch.tier1_fsm.transitions import SourceLocation, Transition, parse_duration

MISSION_KEYS = ("mission", "description", "domain", "initial", "activate", "actions",
                "navigation", "states")
COMMON_STATE_KEYS = ("description", "activate", "say", "on_entry", "on_exit", "transitions")
KIND_KEYS = {
    "composite": ("states", "initial"),
    "parallel": ("regions", "end"),
    "goal": ("goals", "executive"),
    "callback": ("run", "outcomes"),
    "action": ("action", "component"),
    "final": ("final",),
}
TRANSITION_KEYS = ("to", "on", "when", "after", "arc", "arc_from", "arc_to", "response")
#: Keys of the mission's ``actions:`` section that say which PDDL parameter plays a role; any
#: other key is an option of the action component's constructor (``timeout: 40``), checked
#: against that constructor when the mission is wired (the component class is only known then).
ACTION_PARAMETER_KEYS = ("robot", "origin", "destination", "person", "door")


class _Reader:
    """Reads one YAML document node by node, so every error can name its key path and line."""

    def __init__(self, file: str | None) -> None:
        self.file = file
        self._constructor = yaml.SafeLoader("")

    def where(self, node: yaml.Node | None, key: str) -> SourceLocation:
        line = None if node is None else node.start_mark.line + 1
        return SourceLocation(self.file, line, key)

    def error(self, message: str, node: yaml.Node | None, key: str) -> ConfigError:
        location = self.where(node, key)
        return ConfigError(message, file=location.file, line=location.line, key=key)

    def mapping(self, node: yaml.Node, key: str, allowed: tuple[str, ...] | None = None,
                what: str = "mapping") -> dict[str, tuple[yaml.Node, yaml.Node]]:
        if not isinstance(node, yaml.MappingNode):
            raise self.error(f"expected a {what}, got {self._describe(node)}", node, key)
        self._constructor.flatten_mapping(node)  # apply '<<: *anchor' merge keys
        found: dict[str, tuple[yaml.Node, yaml.Node]] = {}
        for key_node, value_node in node.value:
            if not isinstance(key_node, yaml.ScalarNode):
                raise self.error("expected a plain key", key_node, key)
            # The raw text: YAML 1.1 would read keys such as 'on' or 'yes' as booleans.
            name = key_node.value
            path = f"{key}.{name}" if key else name
            if name in found:
                raise self.error(f"duplicate key '{name}'", key_node, path)
            if allowed is not None and name not in allowed:
                raise self.error(f"unknown key '{name}'{closest(name, allowed)}; expected one of: "
                                 f"{', '.join(allowed)}", key_node, path)
            found[name] = (key_node, value_node)
        return found

    def scalar(self, node: yaml.Node, key: str) -> Any:
        if not isinstance(node, yaml.ScalarNode):
            raise self.error(f"expected a single value, got {self._describe(node)}", node, key)
        return self._constructor.construct_object(node)

    def text(self, node: yaml.Node, key: str, what: str = "text") -> str:
        if not isinstance(node, yaml.ScalarNode):
            raise self.error(f"expected {what}, got {self._describe(node)}", node, key)
        # The raw text, so that 'on: yes' or 'say: no' stay the words written.
        value = node.value
        if node.tag == "tag:yaml.org,2002:null" or not value.strip():
            raise self.error(f"expected {what}, got nothing", node, key)
        return value.strip()

    def names(self, node: yaml.Node, key: str, what: str = "names") -> list[tuple[str, yaml.Node]]:
        """A list of texts, or one text standing for a list of one."""
        if isinstance(node, yaml.ScalarNode):
            return [(self.text(node, key, what), node)]
        if not isinstance(node, yaml.SequenceNode):
            raise self.error(f"expected a list of {what}, got {self._describe(node)}", node, key)
        return [(self.text(item, f"{key}[{i}]", what), item) for i, item in enumerate(node.value)]

    @staticmethod
    def _describe(node: yaml.Node) -> str:
        if isinstance(node, yaml.MappingNode):
            return "a mapping"
        if isinstance(node, yaml.SequenceNode):
            return "a list"
        return f"{node.value!r}"


def load_mission(path: str | Path, *, domain: DomainSignature | None = None) -> Mission:
    """Read a mission YAML file into a :class:`Mission`.

    Args:
        path: the mission file.
        domain: a PDDL signature to check against instead of the file's ``domain:`` entry.

    Raises:
        ConfigError: bad YAML, an unknown key, state, predicate or action, a transition to
            nowhere, a bad duration; each names the file, line and key path.
    """
    from cogarch.user_files import read_text

    path = Path(path)
    text = read_text(path, "mission file")
    return parse_mission(text, file=str(path), base_dir=path.parent, domain=domain)


def parse_mission(text: str, *, file: str | None = None, base_dir: Path | None = None,
                  domain: DomainSignature | None = None) -> Mission:
    """Build a :class:`Mission` from YAML text (see :func:`load_mission`)."""
    try:
        document = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.YAMLError as exc:
        from cogarch.user_files import yaml_error

        raise yaml_error(exc, text, file, "not valid YAML") from None
    reader = _Reader(file)
    if document is None:
        raise ConfigError("empty mission file; expected keys: " + ", ".join(MISSION_KEYS),
                          file=file)
    top = reader.mapping(document, "", MISSION_KEYS, "mission mapping")
    for required in ("mission", "states"):
        if required not in top:
            raise reader.error(f"missing key '{required}'", document, required)
    name = reader.text(top["mission"][1], "mission", "a mission name")
    if domain is None and "domain" in top:
        key_node, node = top["domain"]
        entries = reader.names(node, "domain", "PDDL files or fragment names")
        try:
            domain = load_domain([e for e, _ in entries], base_dir, file)
        except ConfigError as exc:
            if exc.file and exc.file.endswith(".pddl") and Path(exc.file).is_file():
                raise  # a problem inside a PDDL file: its own location says more
            raise reader.error(exc.message, node, "domain") from None
    builder = _StateBuilder(reader, base_dir)
    states = builder.states(top["states"][1], "states")
    activate = [n for n, _ in reader.names(top["activate"][1], "activate", "component names")] \
        if "activate" in top else []
    initial = None
    if "initial" in top:
        initial = reader.text(top["initial"][1], "initial", "a state name")
        if initial not in {s.name for s in states}:
            raise reader.error(f"initial state '{initial}' is not a top-level state"
                               f"{closest(initial, [s.name for s in states])}",
                               top["initial"][1], "initial")
    actions, options = _actions(reader, top["actions"][1], domain) if "actions" in top \
        else ({}, {})
    mission = Mission(name, states, initial=initial, activate=activate, domain=domain,
                      action_parameters=actions, action_options=options, source=file,
                      location=reader.where(document, ""))
    if "navigation" in top:
        mission.navigation = _navigation(reader, top["navigation"][1], base_dir)
    return mission


def _navigation(reader: _Reader, node: yaml.Node, base_dir: Path | None) -> Any:
    """The ``navigation:`` entry: a Nav2-style parameter file (relative to the mission) or
    the parameters inline; returned as a :class:`NavigationConfig` so errors name lines."""
    from cogarch.tier4_skills.navigation import config as navigation_config

    if isinstance(node, yaml.ScalarNode):
        entry = reader.text(node, "navigation", "a navigation parameter file")
        path = Path(entry)
        if not path.is_absolute() and base_dir is not None:
            path = base_dir / path
        if not path.is_file():
            raise reader.error(f"no navigation parameter file '{entry}' (looked for {path})",
                               node, "navigation")
        return navigation_config.load_config(path)
    if not isinstance(node, yaml.MappingNode):
        raise reader.error("expected a navigation parameter file or a mapping of Nav2 "
                           "parameters", node, "navigation")
    lines: dict[str, int] = {}
    navigation_config._collect_lines(node, "", lines)
    data = yaml.SafeLoader("").construct_document(node)
    return navigation_config.NavigationConfig.from_dict(data, source=reader.file or "<mission>",
                                                        lines=lines)


def _actions(reader: _Reader, node: yaml.Node, domain: DomainSignature | None
             ) -> tuple[dict[str, dict[str, Any]], dict[str, dict[str, ActionOption]]]:
    """The ``actions:`` section: per PDDL action, which parameter is the destination, person...
    (roles) and the options for its component's constructor, with where each was written."""
    found: dict[str, dict[str, Any]] = {}
    options_found: dict[str, dict[str, ActionOption]] = {}
    for action, (key_node, value) in reader.mapping(node, "actions").items():
        key = f"actions.{action}"
        if domain is not None and action not in domain.actions:
            raise reader.error(f"unknown action '{action}'{closest(action, domain.actions)}; "
                               f"the domain has: {', '.join(sorted(domain.actions))}",
                               key_node, key)
        options: dict[str, Any] = {}
        constructor: dict[str, ActionOption] = {}
        for option, (option_key_node, option_node) in reader.mapping(value, key).items():
            option_key = f"{key}.{option}"
            if option not in ACTION_PARAMETER_KEYS:
                constructor[option] = ActionOption(
                    yaml.SafeLoader("").construct_document(option_node),
                    reader.where(option_key_node, option_key))
                continue
            index = reader.scalar(option_node, option_key)
            params = domain.actions[action].parameters if domain is not None else None
            if isinstance(index, str) and params is not None:
                if index not in params:
                    raise reader.error(f"'{index}' is not a parameter of {action} "
                                       f"({' '.join(params)})", option_node, option_key)
                index = params.index(index)
            if isinstance(index, bool) or not isinstance(index, int) or index < 0 or (
                    params is not None and index >= len(params)):
                count = "" if params is None else f" below {len(params)}"
                raise reader.error(f"expected a parameter index{count} or a parameter name "
                                   f"like '?to', got {index!r}", option_node, option_key)
            options[option] = index
        if options or not constructor:
            found[action] = options
        if constructor:
            options_found[action] = constructor
    return found, options_found


class _StateBuilder:
    """Turns the ``states:`` mapping into state objects, kind by kind."""

    def __init__(self, reader: _Reader, base_dir: Path | None) -> None:
        self.reader = reader
        self.base_dir = base_dir

    def states(self, node: yaml.Node, key: str) -> list[State]:
        entries = self.reader.mapping(node, key, what="mapping of state names to states")
        if not entries:
            raise self.reader.error("expected at least one state", node, key)
        return [self.state(name, value, f"{key}.{name}", key_node)
                for name, (key_node, value) in entries.items()]

    def state(self, name: str, node: yaml.Node, key: str, key_node: yaml.Node) -> State:
        r = self.reader
        if isinstance(node, yaml.ScalarNode) and node.value in ("", "~", "null"):
            entries: dict[str, tuple[yaml.Node, yaml.Node]] = {}  # "name:" alone: a plain state
        else:
            all_keys = COMMON_STATE_KEYS + tuple(k for keys in KIND_KEYS.values() for k in keys)
            entries = r.mapping(node, key, all_keys, "state mapping")
        kinds = [kind for kind, keys in KIND_KEYS.items() if keys[0] in entries]
        if len(kinds) > 1:
            marks = ", ".join(f"'{KIND_KEYS[k][0]}'" for k in kinds)
            raise r.error(f"a state is one kind; {marks} cannot be combined", node, key)
        kind = kinds[0] if kinds else "state"
        for option in entries:
            if option in COMMON_STATE_KEYS or (kind != "state" and option in KIND_KEYS[kind]):
                continue
            owner = next(k for k, keys in KIND_KEYS.items() if option in keys)
            raise r.error(f"'{option}' belongs to a {owner} state (with "
                          f"'{KIND_KEYS[owner][0]}'), not to a {kind} state",
                          entries[option][0], f"{key}.{option}")
        common = self.common(entries, key, r.where(key_node, key))
        try:
            return self._build(kind, name, entries, key, common)
        except ValueError as exc:
            raise r.error(str(exc), node, key) from None

    def _build(self, kind: str, name: str, entries: dict, key: str,
               common: dict[str, Any]) -> State:
        r = self.reader
        if kind == "composite":
            children = self.states(entries["states"][1], f"{key}.states")
            initial = None
            if "initial" in entries:
                initial = r.text(entries["initial"][1], f"{key}.initial", "a state name")
                if initial not in {c.name for c in children}:
                    raise r.error(f"initial state '{initial}' is not one of its states"
                                  f"{closest(initial, [c.name for c in children])}",
                                  entries["initial"][1], f"{key}.initial")
            return CompositeState(name, children, initial=initial, **common)
        if kind == "parallel":
            regions_node = entries["regions"][1]
            regions = []
            for region, (region_key, region_node) in r.mapping(
                    regions_node, f"{key}.regions").items():
                region_path = f"{key}.regions.{region}"
                region_entries = r.mapping(region_node, region_path, ("states", "initial"))
                if "states" not in region_entries:
                    raise r.error("a region needs 'states'", region_node, region_path)
                built = self._build("composite", region, region_entries, region_path,
                                    {"location": r.where(region_key, region_path)})
                regions.append(built)
            end = r.text(entries["end"][1], f"{key}.end") if "end" in entries else "all"
            if end not in ("all", "any"):
                raise r.error(f"expected 'all' or 'any', got {end!r}", entries["end"][1],
                              f"{key}.end")
            return ParallelState(name, regions, end=end, **common)
        if kind == "goal":
            goals = [g for g, _ in r.names(entries["goals"][1], f"{key}.goals", "PDDL goals")]
            executive = r.text(entries["executive"][1], f"{key}.executive") \
                if "executive" in entries else "executive"
            return GoalState(name, goals, executive=executive, **common)
        if kind == "callback":
            callback = self.function(entries["run"][1], f"{key}.run")
            outcomes = [o for o, _ in r.names(entries["outcomes"][1], f"{key}.outcomes",
                                              "outcome names")] if "outcomes" in entries else None
            return CallbackState(name, callback, outcomes=outcomes, **common)
        if kind == "action":
            action = r.text(entries["action"][1], f"{key}.action", "a ground PDDL action")
            component = r.text(entries["component"][1], f"{key}.component") \
                if "component" in entries else None
            return ActionState(name, action, component=component, **common)
        if kind == "final":
            value = r.scalar(entries["final"][1], f"{key}.final")
            if value is True:
                value = name
            if not isinstance(value, str) or not value.strip():
                raise r.error(f"expected an outcome name or true, got {value!r}",
                              entries["final"][1], f"{key}.final")
            return FinalState(name, value.strip(), **common)
        return State(name, **common)

    def common(self, entries: dict, key: str, location: SourceLocation) -> dict[str, Any]:
        r = self.reader
        locations: dict[str, SourceLocation] = {}
        common: dict[str, Any] = {"location": location, "locations": locations}
        for part in ("goals", "action", "activate", "executive"):
            if part in entries:
                value = entries[part][1]
                locations[part] = r.where(value, f"{key}.{part}")
                if isinstance(value, yaml.SequenceNode):
                    for i, item in enumerate(value.value):
                        locations[f"{part}[{i}]"] = r.where(item, f"{key}.{part}[{i}]")
                else:
                    locations[f"{part}[0]"] = r.where(value, f"{key}.{part}")
        if "description" in entries:
            common["description"] = r.text(entries["description"][1], f"{key}.description")
        if "activate" in entries:
            common["activate"] = [n for n, _ in r.names(entries["activate"][1], f"{key}.activate",
                                                        "component names")]
        if "say" in entries:
            common["say"] = r.text(entries["say"][1], f"{key}.say", "a sentence")
        for hook in ("on_entry", "on_exit"):
            if hook in entries:
                common[hook] = self.function(entries[hook][1], f"{key}.{hook}")
        if "transitions" in entries:
            common["transitions"] = self.transitions(entries["transitions"][1],
                                                     f"{key}.transitions", locations)
        return common

    def transitions(self, node: yaml.Node, key: str,
                    locations: dict[str, SourceLocation]) -> list[Transition]:
        r = self.reader
        if not isinstance(node, yaml.SequenceNode):
            raise r.error("expected a list of transitions (each with 'to' and one of "
                          "on/when/after/arc/response)", node, key)
        found = []
        for i, item in enumerate(node.value):
            path = f"{key}[{i}]"
            entries = r.mapping(item, path, TRANSITION_KEYS, "transition mapping")
            if "to" not in entries:
                raise r.error("missing key 'to' (the state to go to)", item, path)
            triggers = [t for t in ("on", "when", "after", "arc", "response") if t in entries]
            if len(triggers) != 1:
                raise r.error(f"expected exactly one trigger of on/when/after/arc/response, "
                              f"got {', '.join(triggers) or 'none'}", item, path)
            trigger = triggers[0]
            value_node = entries[trigger][1]
            trigger_key = f"{path}.{trigger}"
            kwargs: dict[str, Any] = {}
            if trigger == "after":
                try:
                    kwargs["after"] = parse_duration(r.scalar(value_node, trigger_key))
                except ValueError as exc:
                    raise r.error(str(exc), value_node, trigger_key) from None
            elif trigger == "response":
                kwargs["arc"] = f"response: {r.text(value_node, trigger_key, 'a text pattern')}"
            else:
                kwargs[trigger] = r.text(value_node, trigger_key)
            for arc_filter, attribute in (("arc_from", "arc_source"), ("arc_to", "arc_target")):
                if arc_filter in entries:
                    if trigger not in ("arc", "response"):
                        raise r.error(f"'{arc_filter}' only goes with an arc or response trigger",
                                      entries[arc_filter][0], f"{path}.{arc_filter}")
                    kwargs[attribute] = r.text(entries[arc_filter][1], f"{path}.{arc_filter}")
            to_node = entries["to"][1]
            locations[f"transitions[{i}].{trigger}"] = r.where(value_node, trigger_key)
            found.append(Transition(r.text(to_node, f"{path}.to", "a state name"),
                                    location=r.where(to_node, f"{path}.to"), **kwargs))
        return found

    def function(self, node: yaml.Node, key: str) -> Callable[..., Any]:
        """A Python function named ``package.module:function`` or ``file.py:function``."""
        r = self.reader
        target = r.text(node, key, "'module:function'")
        module_name, sep, attribute = target.partition(":")
        if not sep or not module_name or not attribute:
            raise r.error(f"expected 'package.module:function' or 'file.py:function', "
                          f"got {target!r}", node, key)
        try:
            if module_name.endswith(".py"):
                file = Path(module_name)
                if not file.is_absolute() and self.base_dir is not None:
                    file = self.base_dir / file
                spec = importlib.util.spec_from_file_location(file.stem, file)
                if spec is None or spec.loader is None or not file.is_file():
                    raise ImportError(f"no file {file}")
                module = importlib.util.module_from_spec(spec)
                spec.loader.exec_module(module)
            else:
                module = importlib.import_module(module_name)
        except ImportError as exc:
            raise r.error(f"cannot import '{module_name}': {exc}", node, key) from None
        function = getattr(module, attribute, None)
        if not callable(function):
            known = [n for n in dir(module) if callable(getattr(module, n)) and not n.startswith("_")]
            raise r.error(f"'{module_name}' has no function '{attribute}'{closest(attribute, known)}",
                          node, key)
        return function
