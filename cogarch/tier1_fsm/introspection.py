"""Looking into missions: the state tree, Mermaid and DOT exports, the live event log and timeline."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, TextIO

if TYPE_CHECKING:
    from cogarch.tier1_fsm.machine import Mission
    from cogarch.tier1_fsm.states import State


# ------------------------------------------------------------------------------ event log
@dataclass(frozen=True)
class LogEntry:
    """One thing that happened in a mission: a state entered, a goal set, a plan, an outcome."""

    time: float
    kind: str
    state: str
    detail: str = ""

    def line(self) -> str:
        return f"[{self.time:8.2f}s] {self.kind:<18} {self.state}" + (
            f"  {self.detail}" if self.detail else "")


class EventLog:
    """The mission's event log, optionally echoed to a stream as it grows.

    Args:
        echo: where to print each entry as it is recorded (None: keep silent).
    """

    def __init__(self, echo: TextIO | None = None) -> None:
        self.entries: list[LogEntry] = []
        self.echo = echo

    def record(self, time: float, kind: str, state: str, detail: str = "") -> LogEntry:
        entry = LogEntry(time, kind, state, detail)
        self.entries.append(entry)
        if self.echo is not None:
            print(entry.line(), file=self.echo, flush=True)
        return entry

    def of_kind(self, kind: str) -> list[LogEntry]:
        return [e for e in self.entries if e.kind == kind]

    def lines(self) -> list[str]:
        return [e.line() for e in self.entries]

    def write(self, path: str | Path) -> None:
        Path(path).write_text("\n".join(self.lines()) + "\n")

    def spans(self) -> list[tuple[str, float, float | None, str]]:
        """(state path, entered, exited or None, outcome or '') for every state visit."""
        open_spans: dict[str, list] = {}
        spans: list[list] = []
        for entry in self.entries:
            if entry.kind == "state_entered":
                span = [entry.state, entry.time, None, ""]
                open_spans[entry.state] = span
                spans.append(span)
            elif entry.kind == "outcome" and entry.state in open_spans:
                open_spans[entry.state][3] = entry.detail
            elif entry.kind == "state_exited" and entry.state in open_spans:
                open_spans.pop(entry.state)[2] = entry.time
        return [tuple(s) for s in spans]  # type: ignore[misc]

    def timeline(self, width: int = 40) -> str:
        """A text Gantt chart of the state visits, one line each, in entry order."""
        spans = self.spans()
        if not spans:
            return "(no states entered)"
        start = spans[0][1]
        end = max((s[2] if s[2] is not None else s[1]) for s in spans)
        end = max(end, self.entries[-1].time)
        scale = width / (end - start) if end > start else 0.0
        name_width = max(len(s[0]) for s in spans)
        lines = [f"{'state':<{name_width}}  {'from':>8} {'to':>8} {'took':>7}  outcome"]
        for path, entered, exited, outcome in spans:
            stop = end if exited is None else exited
            first = int((entered - start) * scale)
            length = max(1, int(round((stop - entered) * scale)))
            bar = " " * first + "#" * length
            to_text = "-" if exited is None else f"{exited:8.1f}"
            lines.append(f"{path:<{name_width}}  {entered:8.1f} {to_text:>8} "
                         f"{stop - entered:6.1f}s  {outcome:<10} |{bar:<{width}}|")
        return "\n".join(lines)


# ------------------------------------------------------------------------------ structure
def state_actions(mission: Mission, state: State) -> tuple[list[str], list[str]]:
    """PDDL actions the state may trigger: (those that achieve its goals, others a plan for
    them may also need); an action state's own action."""
    from cogarch.tier1_fsm.states import ActionState, GoalState

    if isinstance(state, ActionState):
        return [state.action_name], []
    if isinstance(state, GoalState) and mission.domain is not None:
        direct = mission.domain.achievers(state.goals)
        others = [a for a in mission.domain.relevant_actions(state.goals) if a not in direct]
        return direct, others
    return [], []


def _transition_lines(state: State) -> list[str]:
    return [f"{t.describe()} -> {t.target}" for t in state.transitions]


def render_tree(mission: Mission, performs: Callable[[str], bool] | None = None) -> str:
    """The state tree with what each state does, activates, may trigger and where it goes.

    Args:
        performs: is there a component of this name? (the component registry by default):
            actions a state may trigger that nothing performs are listed as missing.
    """
    from cogarch.tier1_fsm.load_checks import triggered_actions
    from cogarch.tier1_fsm.states import GoalState

    if performs is None:
        from cogarch.runtime import COMPONENTS

        def performs(name: str) -> bool:
            return name in COMPONENTS
    triggered = triggered_actions(mission)

    lines = [f"mission {mission.name}" + (f"  ({mission.source})" if mission.source else "")]
    if mission.root.activate:
        lines.append(f"  activates: {', '.join(mission.root.activate)}")
    if mission.domain is None and any(isinstance(s, GoalState) for s in mission.states()):
        lines.append("  (no domain given: the actions goals may need are not listed)")

    def visit(state: State, prefix: str, last: bool) -> None:
        branch = "└── " if last else "├── "
        initial = state.parent is not None and getattr(state.parent, "initial", None) == state.name
        marker = " (initial)" if initial else ""
        lines.append(f"{prefix}{branch}{state.name} [{state.kind}]{marker}  {state.summary()}".rstrip())
        inner = prefix + ("    " if last else "│   ")
        details = []
        if state.activate:
            details.append(f"activates: {', '.join(state.activate)}")
        if state.say:
            details.append(f"says: {state.say!r}")
        direct, others = state_actions(mission, state)
        if direct:
            details.append(f"may trigger actions: {', '.join(direct)}")
        if others:
            details.append(f"  plans may also need: {', '.join(others)}")
        missing = [a for a in triggered.get(state.path, []) if not performs(a)]
        if missing:
            declared = mission.domain.actions if mission.domain is not None else {}
            details.append("MISSING (no component performs it): " + ", ".join(
                a + (f" (declared at {declared[a].source})"
                     if a in declared and declared[a].source else "") for a in missing))
        details.extend(_transition_lines(state))
        pipe = "│   " if state.children else "    "
        for detail in details:
            lines.append(f"{inner}{pipe}{detail}")
        children = state.children
        for i, child in enumerate(children):
            visit(child, inner, i == len(children) - 1)

    children = mission.root.children
    for i, child in enumerate(children):
        visit(child, "", i == len(children) - 1)
    return "\n".join(lines)


def _node_id(state: State) -> str:
    return "s_" + "".join(c if c.isalnum() else "_" for c in state.path)


def _escape(text: str) -> str:
    return text.replace('"', "'")


def to_mermaid(mission: Mission) -> str:
    """A Mermaid ``stateDiagram-v2`` of the mission (nested states as nested blocks)."""
    from cogarch.tier1_fsm.states import FinalState, ParallelState

    lines = ["stateDiagram-v2"]

    def block(scope: State, indent: str) -> None:
        children = scope.children
        if isinstance(scope, ParallelState):
            for i, region in enumerate(children):
                if i:
                    lines.append(f"{indent}--")
                lines.append(f"{indent}state \"{region.name}\" as {_node_id(region)} {{")
                block(region, indent + "    ")
                lines.append(f"{indent}}}")
            return
        initial = getattr(scope, "initial", None)
        for child in children:
            label = _escape(f"{child.name}: {child.summary()}" if child.summary() else child.name)
            if child.children:
                lines.append(f"{indent}state \"{_escape(child.name)}\" as {_node_id(child)} {{")
                block(child, indent + "    ")
                lines.append(f"{indent}}}")
            else:
                lines.append(f"{indent}state \"{label}\" as {_node_id(child)}")
            if child.name == initial:
                lines.append(f"{indent}[*] --> {_node_id(child)}")
            if isinstance(child, FinalState):
                lines.append(f"{indent}{_node_id(child)} --> [*]")
        for child in children:
            for t in child.transitions:
                if t.target_state is not None:
                    lines.append(f"{indent}{_node_id(child)} --> {_node_id(t.target_state)} : "
                                 f"{_escape(t.describe()).replace(':', ' ')}")

    block(mission.root, "    ")
    return "\n".join(lines) + "\n"


def to_dot(mission: Mission) -> str:
    """A Graphviz digraph of the mission: clusters for nested states, edges for transitions."""
    from cogarch.tier1_fsm.states import FinalState

    lines = [f'digraph "{_escape(mission.name)}" {{', "    compound=true;", "    rankdir=LR;",
             '    node [shape=box, style=rounded, fontname="Helvetica"];']
    anchors: dict[State, str] = {}

    def node(state: State, indent: str) -> None:
        if state.children:
            anchor = _node_id(state) + "_start"
            anchors[state] = anchor
            lines.append(f"{indent}subgraph cluster_{_node_id(state)} {{")
            lines.append(f'{indent}    label="{_escape(state.name)} [{state.kind}]";')
            lines.append(f"{indent}    {anchor} [shape=point];")
            for child in state.children:
                node(child, indent + "    ")
            initial = getattr(state, "initial", None)
            if initial is not None:
                first = state.children[[c.name for c in state.children].index(initial)]
                lines.append(f"{indent}    {anchor} -> {_target(first)};")
            lines.append(f"{indent}}}")
        else:
            shape = ", shape=doublecircle" if isinstance(state, FinalState) else ""
            label = _escape(state.name + (f"\\n{state.summary()}" if state.summary() else ""))
            lines.append(f'{indent}{_node_id(state)} [label="{label}"{shape}];')

    def _target(state: State) -> str:
        return _node_id(state) + "_start" if state.children else _node_id(state)

    for child in mission.root.children:
        node(child, "    ")
    for state in mission.states():
        for t in state.transitions:
            if t.target_state is None:
                continue
            attrs = [f'label="{_escape(t.describe())}"']
            if state.children:
                attrs.append(f"ltail=cluster_{_node_id(state)}")
            if t.target_state.children:
                attrs.append(f"lhead=cluster_{_node_id(t.target_state)}")
            lines.append(f"    {_target(state)} -> {_target(t.target_state)} [{', '.join(attrs)}];")
    lines.append("}")
    return "\n".join(lines) + "\n"
