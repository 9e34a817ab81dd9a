"""Knowledge-base replication: the owner publishes its change stream, other processes mirror it.

The Tier 2 knowledge base has one writer (the process that runs the executive);
:class:`KnowledgePublisher` sends each :class:`~cogarch.tier2_planner.knowledge_base.KnowledgeEvent`
on the change feed ``kb/<name>`` and :class:`KnowledgeReplica` applies the feed to a knowledge
base on the same domain elsewhere (a mission monitor, a skill's process that reads facts).
A replica is a mirror: what is written to it locally is overwritten by the next snapshot.

Wire format (JSON), one change per delta::

    {"k": "inst", "n": name, "t": type}         {"k": "inst-", "n": name}
    {"k": "fact", "p": predicate, "a": [args]}  {"k": "fact-", "p": ..., "a": [...]}
    {"k": "fn", "n": name, "a": [args], "v": value}   {"k": "fn-", "n": ..., "a": [...]}
    {"k": "goals", "g": [condition text, ...]}
"""

from __future__ import annotations

import logging
import math
from typing import Any

from cogarch.components import Component
from cogarch.errors import CogarchError
from cogarch.transport.bus import Bus, check_name
from cogarch.transport.change_feed import ChangeFeed, FeedReplica
from cogarch.transport.graph_replication import to_json

log = logging.getLogger(__name__)


def kb_topic(name: str) -> str:
    """The change-feed topic of the knowledge base called ``name``."""
    return f"kb/{check_name(name, 'knowledge base name')}"


class KnowledgePublisher:
    """Publishes a knowledge base's changes on ``kb/<name>`` and answers snapshot queries.

    Args:
        bus: where to publish.
        kb: the knowledge base (a ``KnowledgeBase``).
        name: its name on the network (one key chunk).
    """

    def __init__(self, bus: Bus, kb: Any, name: str = "robot") -> None:
        self.kb = kb
        self.name = name
        # What the replicas hold; kept here because the snapshot is taken on a transport thread.
        self._instances: dict[str, str] = kb.instances()
        self._facts: set[tuple[str, tuple[str, ...]]] = {(f[0], tuple(f[1:])) for f in kb.facts()}
        self._functions: dict[tuple[str, tuple[str, ...]], float] = kb.function_values()
        self._goals: list[str] = kb.goals
        self.feed = ChangeFeed(bus, kb_topic(name), self._snapshot)
        self._unsubscribe = kb.subscribe(self._on_event)

    @property
    def seq(self) -> int:
        return self.feed.seq

    def batch(self) -> Any:
        """``with publisher.batch():`` sends the knowledge changes made inside as one message."""
        return self.feed.batch()

    def close(self) -> None:
        self._unsubscribe()
        self.feed.close()

    def _on_event(self, event: Any) -> None:
        removed = event.kind == "remove"
        with self.feed.lock:
            if event.element == "instance":
                if removed:
                    self._instances.pop(event.name, None)
                    change: dict[str, Any] = {"k": "inst-", "n": event.name}
                else:
                    self._instances[event.name] = event.type
                    change = {"k": "inst", "n": event.name, "t": event.type}
            elif event.element == "fact":
                fact = (event.name, tuple(event.arguments))
                (self._facts.discard if removed else self._facts.add)(fact)
                change = {"k": "fact-" if removed else "fact", "p": event.name,
                          "a": list(event.arguments)}
            elif event.element == "function":
                key = (event.name, tuple(event.arguments))
                if removed:
                    self._functions.pop(key, None)
                    change = {"k": "fn-", "n": event.name, "a": list(event.arguments)}
                else:
                    self._functions[key] = event.value
                    change = {"k": "fn", "n": event.name, "a": list(event.arguments),
                              "v": event.value}
            else:
                self._goals = self.kb.goals
                change = {"k": "goals", "g": self._goals}
            self.feed.send(to_json(change))

    def _snapshot(self) -> str:
        return to_json({
            "instances": self._instances,
            "facts": sorted([p, list(a)] for p, a in self._facts),
            "functions": sorted([n, list(a), v] for (n, a), v in self._functions.items()),
            "goals": self._goals,
        })


def _names(value: Any) -> bool:
    return isinstance(value, list) and all(isinstance(v, str) and 0 < len(v) <= 256 for v in value)


def _name(value: Any) -> bool:
    return isinstance(value, str) and 0 < len(value) <= 256


def check_kb_change(change: dict[str, Any]) -> str | None:
    """Why a received knowledge-base change is malformed, or None."""
    kind = change.get("k")
    if kind in ("inst", "inst-"):
        ok = _name(change.get("n")) and (kind == "inst-" or _name(change.get("t")))
    elif kind in ("fact", "fact-"):
        ok = _name(change.get("p")) and _names(change.get("a"))
    elif kind in ("fn", "fn-"):
        value = change.get("v")
        ok = _name(change.get("n")) and _names(change.get("a")) and (
            kind == "fn-" or (isinstance(value, (int, float)) and not isinstance(value, bool)
                              and math.isfinite(value)))
    elif kind == "goals":
        ok = _names(change.get("g"))
    else:
        return f"unknown change kind {kind!r}"
    return None if ok else f"a '{kind}' change with missing or mistyped fields"


def check_kb_state(state: dict[str, Any]) -> str | None:
    """Why a received knowledge-base snapshot is malformed, or None."""
    instances, facts = state.get("instances"), state.get("facts")
    functions, goals = state.get("functions"), state.get("goals")
    if not isinstance(instances, dict) or not all(
            _name(k) and _name(v) for k, v in instances.items()):
        return "'instances' is not an object of names to types"
    if not isinstance(facts, list) or not all(
            isinstance(f, list) and len(f) == 2 and _name(f[0]) and _names(f[1]) for f in facts):
        return "'facts' is not a list of [predicate, [arguments]]"
    if not isinstance(functions, list) or not all(
            isinstance(f, list) and len(f) == 3 and check_kb_change(
                {"k": "fn", "n": f[0], "a": f[1], "v": f[2]}) is None for f in functions):
        return "'functions' is not a list of [name, [arguments], value]"
    if not _names(goals):
        return "'goals' is not a list of condition texts"
    return None


class KnowledgeReplica(FeedReplica):
    """Mirrors the knowledge base published as ``kb/<name>`` into a local one (same domain).

    Changes are applied by :meth:`poll` in the caller's thread. A change the local domain
    refuses (a different domain, an unknown object) is recorded in :attr:`errors`.

    Args:
        bus: where the owner publishes.
        kb: the local knowledge base, on the same domain as the owner's.
        name: the published knowledge base's name.
    """

    def __init__(self, bus: Bus, kb: Any, name: str = "robot", *,
                 retry_interval: float = 0.2) -> None:
        self.kb = kb
        self.name = name
        self.errors: list[str] = []
        super().__init__(bus, kb_topic(name), retry_interval=retry_interval)

    def _check_change(self, change: dict[str, Any]) -> str | None:
        return check_kb_change(change)

    def _check_state(self, state: dict[str, Any]) -> str | None:
        return check_kb_state(state)

    def _apply(self, change: dict[str, Any]) -> None:
        kb = self.kb
        kind = change.get("k")
        try:
            if kind == "inst":
                kb.add_instance(change["n"], change["t"])
            elif kind == "inst-":
                kb.remove_instance(change["n"], cascade=True)
            elif kind == "fact":
                kb.add_fact(change["p"], *change["a"])
            elif kind == "fact-":
                kb.remove_fact(change["p"], *change["a"])
            elif kind == "fn":
                kb.set_function([change["n"], *change["a"]], change["v"])
            elif kind == "fn-":
                # The knowledge base forgets a value only with its objects (or on clear), and
                # those removals arrive as their own changes; a value left over is reported.
                if kb.function_value(change["n"], tuple(change["a"])) is not None:
                    self._error(f"cannot forget the value of ({change['n']} "
                                f"{' '.join(change['a'])}) here: the knowledge base has no "
                                f"call for it")
            elif kind == "goals":
                kb.set_goals(change["g"])
            else:
                self._error(f"unknown change kind {kind!r}")
        except CogarchError as exc:
            self._error(f"change {change} not applied: {exc}")
        except (KeyError, TypeError, ValueError) as exc:
            self._error(f"malformed change {change}: {exc!r}")

    def _load_snapshot(self, state: dict[str, Any]) -> None:
        kb = self.kb
        instances: dict[str, str] = state["instances"]
        facts = {(p, tuple(a)) for p, a in state["facts"]}
        for name, type_name in list(kb.instances().items()):
            if instances.get(name) != type_name and name not in kb.domain.constants:
                kb.remove_instance(name, cascade=True)
        for name, type_name in instances.items():
            self._apply({"k": "inst", "n": name, "t": type_name})
        for fact in kb.facts():
            if (fact[0], tuple(fact[1:])) not in facts:
                kb.remove_fact(fact[0], *fact[1:])
        for predicate, args in sorted(facts):
            self._apply({"k": "fact", "p": predicate, "a": list(args)})
        for name, args, value in state["functions"]:
            self._apply({"k": "fn", "n": name, "a": args, "v": value})
        if kb.goals != state["goals"]:
            self._apply({"k": "goals", "g": state["goals"]})

    def _error(self, message: str) -> None:
        log.warning("knowledge replica '%s': %s", self.name, message)
        self.errors.append(message)


class KnowledgeReplication(Component):
    """Publishes a knowledge base from this process, or mirrors one into it, from a runtime.

    Args:
        bus: the bus to the other processes.
        kb: the knowledge base to publish or to write the mirror into.
        publish_as: publish ``kb`` under this name (the process that runs the executive).
        follow: mirror the knowledge base published under this name into ``kb``.
        name: component name (default ``knowledge_replication``).
        rate_hz: how often arrived changes are applied (when following).
    """

    name = "knowledge_replication"
    rate_hz = 20.0

    def __init__(self, bus: Bus, kb: Any, *, publish_as: str | None = None,
                 follow: str | None = None, name: str | None = None,
                 rate_hz: float | None = None) -> None:
        super().__init__(name, rate_hz=rate_hz)
        if (publish_as is None) == (follow is None):
            raise ValueError("knowledge_replication needs exactly one of publish_as and follow "
                             "(a knowledge base has one writer)")
        for kb_name in (publish_as, follow):
            if kb_name is not None:
                check_name(kb_name, "knowledge base name")
        self.bus = bus
        self.kb = kb
        self.publish_as = publish_as
        self.follow = follow
        self.publisher: KnowledgePublisher | None = None
        self.replica: KnowledgeReplica | None = None

    def on_activate(self) -> None:
        if self.publish_as is not None:
            self.publisher = KnowledgePublisher(self.bus, self.kb, self.publish_as)
        else:
            self.replica = KnowledgeReplica(self.bus, self.kb, str(self.follow))

    def step(self) -> None:
        if self.replica is not None:
            self.replica.poll()

    def on_deactivate(self) -> None:
        for part in (self.publisher, self.replica):
            if part is not None:
                part.close()
        self.publisher = self.replica = None
