"""The dialogue skill: say, ask and listen as knowledge-graph arcs, with a timed transcript."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from cogarch.components import Component
from cogarch.errors import ConfigError


@dataclass(frozen=True)
class TranscriptLine:
    """One line of the conversation: who spoke to whom, what, when."""

    time: float
    speaker: str
    listener: str | None
    kind: str  # "say", "ask" or "response"
    text: str
    speaker_label: str | None = None  # the name bound to a tracked person, with the track
    listener_label: str | None = None

    def line(self) -> str:
        listener = self.listener_label or self.listener
        to = f" -> {listener}" if listener else ""
        return (f"[{self.time:8.2f}s] {self.speaker_label or self.speaker}{to} "
                f"({self.kind}): {self.text}")


@dataclass(frozen=True)
class Heard:
    """A response heard by the robot, attributed to a graph node."""

    time: float
    speaker: str  # the graph node the words are attributed to
    text: str
    heard_as: str  # the speaker name the robot adapter gave


@dataclass
class Question:
    """A question the robot asked; ``answer`` is filled by the next response from ``to``."""

    text: str
    to: str | None
    asked_at: float
    answer: Heard | None = None

    @property
    def answered(self) -> bool:
        return self.answer is not None


class DialogueSkill(Component):
    """Talks for the robot and listens to the people around it.

    What the robot says becomes an arc ``say: <text>`` (``ask: <text>`` for a question) from the
    robot node to the person (a self arc when nobody is addressed); each utterance heard
    becomes an arc ``response: <text>`` from the person to the robot node. Only the latest
    arc of each kind between two nodes is kept (a repeat is removed and added again, so
    watchers see every utterance); the transcript keeps everything. In the simulator the
    people answer through their scripted behaviour; on a real robot the adapter's speech
    recogniser fills ``heard()``.

    A speaker the adapter names but the graph does not know (tracked people have their own
    ids) is attributed to the nearest tracked person within ``attribution_range`` of the robot,
    remembered for the next utterances; with nobody near, to a node of type ``speaker``.

    Args:
        robot_node: the robot's graph node; the first node of type ``robot``, else ``robot``.
        attribution_range: metres; how far a speaker heard may be from the robot.
    """

    name = "dialogue"
    rate_hz = 10.0

    def __init__(self, name: str | None = None, *, robot_node: str | None = None,
                 attribution_range: float = 3.0, **kwargs: Any) -> None:
        super().__init__(name, **kwargs)
        if attribution_range <= 0:
            raise ConfigError(f"attribution_range must be > 0 m, got {attribution_range}",
                              key="dialogue.attribution_range")
        self._robot_node = robot_node
        self.attribution_range = float(attribution_range)
        self.transcript: list[TranscriptLine] = []
        self.heard: list[Heard] = []
        self.questions: list[Question] = []
        self._speaker_nodes: dict[str, str] = {}
        self._listeners: list[Callable[[Heard], None]] = []

    # ------------------------------------------------------------------------ graph
    @property
    def robot_node(self) -> str:
        """The robot's node in the graph (created as type ``robot`` if missing)."""
        if self._robot_node is None:
            robots = self.graph.nodes("robot")
            self._robot_node = robots[0] if robots else "robot"
        if not self.graph.has_node(self._robot_node):
            self.graph.add_node(self._robot_node, "robot")
        return self._robot_node

    def _put_arc(self, source: str, target: str, kind: str, text: str) -> None:
        for _, old_target, label in self.graph.arcs(label=f"{kind}: *", source=source):
            if old_target == target:
                self.graph.remove_arc(source, target, label)
        self.graph.add_arc(source, target, f"{kind}: {text}")

    # ------------------------------------------------------------------------ speaking
    def say(self, text: str, to: str | None = None) -> None:
        """Speak ``text`` (to the person ``to`` when given)."""
        self._speak("say", text, to)

    def ask(self, text: str, to: str | None = None) -> Question:
        """Ask a question; the returned :class:`Question` is answered by the next response
        from ``to`` (from anybody when ``to`` is None)."""
        self._speak("ask", text, to)
        question = Question(text, to, self.now)
        self.questions.append(question)
        return question

    def _speak(self, kind: str, text: str, to: str | None) -> None:
        if not text or not text.strip():
            raise ValueError("the robot cannot say an empty sentence")
        robot = self.runtime.robot
        if robot is None:
            raise ConfigError("the dialogue skill needs a robot adapter (runtime.robot) to speak")
        if to is not None and not self.graph.has_node(to):
            raise ValueError(f"cannot speak to '{to}': no such node in the graph")
        robot.say(text, self._adapter_name(to))
        self._put_arc(self.robot_node, to or self.robot_node, kind, text)
        self.transcript.append(TranscriptLine(self.now, self.robot_node, to, kind, text,
                                              listener_label=self.label(to)))

    # ------------------------------------------------------------------------ listening
    def step(self) -> None:
        robot = self.runtime.robot
        if robot is None:
            return
        for utterance in robot.heard():
            speaker = self._attribute(utterance.speaker)
            heard = Heard(self.now, speaker, utterance.text, utterance.speaker)
            self.heard.append(heard)
            self.transcript.append(TranscriptLine(self.now, speaker, self.robot_node,
                                                  "response", utterance.text,
                                                  speaker_label=self.label(speaker)))
            self._put_arc(speaker, self.robot_node, "response", utterance.text)
            for question in self.questions:
                if not question.answered and question.to in (None, speaker):
                    question.answer = heard
            for listener in list(self._listeners):
                listener(heard)

    def listen(self, since: float = 0.0, speaker: str | None = None) -> list[Heard]:
        """Responses heard at or after ``since`` (from ``speaker`` only, when given)."""
        return [h for h in self.heard
                if h.time >= since and (speaker is None or h.speaker == speaker)]

    def subscribe(self, listener: Callable[[Heard], None]) -> Callable[[], None]:
        """Call ``listener`` with every response heard; returns a function that unsubscribes."""
        self._listeners.append(listener)
        return lambda: self._listeners.remove(listener) if listener in self._listeners else None

    def _adapter_name(self, node: str | None) -> str | None:
        """The name the robot adapter knows a graph node by: the speaker name it was heard as,
        or the node itself; None (speak to whoever is near) for a tracked person never heard,
        since the adapter does not know the tracker's ids."""
        if node is None:
            return None
        for speaker, known in self._speaker_nodes.items():
            if known == node:
                return speaker
        if self.graph.node_type(node) == "person" and self._tracked(node):
            return None
        return node

    def _tracked(self, node: str) -> bool:
        try:
            self.graph.pose2d(node)
        except Exception:  # noqa: BLE001 - no pose: not a tracked person
            return False
        return True

    def _attribute(self, speaker: str) -> str:
        # A track bound to the speaker's name (cogarch.sim.identities) is who spoke, even
        # when another track happens to carry the speaker's name as its id.
        named = self._track_named(speaker)
        if named is not None:
            return named
        if self.graph.has_node(speaker):
            return speaker
        known = self._speaker_nodes.get(speaker)
        if known is not None and self.graph.has_node(known):
            return known
        nearest = self._nearest_person()
        if nearest is not None and nearest not in self._speaker_nodes.values():
            self._speaker_nodes[speaker] = nearest
            return nearest
        self.graph.add_node(speaker, "speaker")
        return speaker

    def _track_named(self, name: str) -> str | None:
        for person in self.graph.nodes("person"):
            if self.graph.node(person).get("name") == name:
                return person
        return None

    def label(self, node: str | None) -> str | None:
        """How the transcript names a node: a tracked person by the name bound to the track
        (``alice [track person_1]``), anything else by its id."""
        if node is None or not self.graph.has_node(node):
            return node
        name = self.graph.node(node).get("name")
        return f"{name} [track {node}]" if name and name != node else node

    def _nearest_person(self) -> str | None:
        base = getattr(self.runtime.robot, "base_frame", "base_link")
        best, best_d = None, self.attribution_range
        for person in self.graph.nodes("person"):
            try:
                x, y, _ = self.graph.pose2d(person, in_frame=base)
            except Exception:  # noqa: BLE001 - a person without a pose cannot be the speaker
                continue
            d = math.hypot(x, y)
            if d <= best_d:
                best, best_d = person, d
        return best

    # ------------------------------------------------------------------------ transcript
    def transcript_lines(self) -> list[str]:
        return [t.line() for t in self.transcript]

    def write_transcript(self, path: str | Path) -> None:
        """Save the transcript, one line per utterance."""
        Path(path).write_text("\n".join(self.transcript_lines()) + "\n")
