"""Scripted dialogue of simulated people: which requests they understand and how they answer."""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any

#: The requests a simulated person can understand, in the order they are matched.
INTENTS = ("confirm", "call_elevator", "press_button", "ask_floor", "make_way", "greet",
           "farewell")

#: Probability of doing what the robot asks, by mood, when a person has no explicit compliance.
COMPLIANCE_BY_MOOD = {"positive": 1.0, "neutral": 0.8, "negative": 0.3}

#: What a person says, by intent and outcome; ``{floor}`` is filled in.
DEFAULT_REPLIES = {
    "greet": "Hello robot!",
    "ask_floor": "This is floor {floor}.",
    "press_button": "Sure, I pressed the button for floor {floor}.",
    "press_button.no_floor": "Which floor do you want?",
    "press_button.out_of_reach": "Sorry, I can't reach the buttons from here.",
    "press_button.walk": "Sure, I'll go and press it.",
    "call_elevator": "Sure, I called the elevator.",
    "make_way": "Sure, go ahead.",
    "farewell": "Goodbye!",
    "refuse": "No, sorry.",
    "attention": "Hello robot!",
    "dont_know": "I don't know.",
    "confirm_yes": "Yes.",
    "confirm_no": "No, floor {n}.",
    "not_yours": "Not yours yet.",
}

#: The simulator's corpus of varied replies (one variant drawn per answer).
CORPUS_PATH = Path(__file__).with_name("replies.yaml")

_ORDINAL_WORDS = ["ground", "first", "second", "third", "fourth", "fifth", "sixth", "seventh",
                  "eighth", "ninth", "tenth"]
_CARDINAL_WORDS = ["zero", "one", "two", "three", "four", "five", "six", "seven", "eight",
                   "nine", "ten"]
_NTH = {1: "1st", 2: "2nd", 3: "3rd"}


@lru_cache(maxsize=4)
def load_reply_corpus(path: str | Path = CORPUS_PATH) -> dict[str, tuple[str, ...]]:
    """The reply variants by key (see replies.yaml).

    Raises:
        ConfigError: an unknown key or a key without variants.
    """
    from cogarch.sim.yaml_document import load_yaml

    doc = load_yaml(Path(path)).section()
    corpus: dict[str, tuple[str, ...]] = {}
    for key, node in doc:
        base = key.split(".ground")[0]
        if base not in DEFAULT_REPLIES:
            raise node.error(f"unknown reply '{key}'; expected one of {', '.join(DEFAULT_REPLIES)}")
        variants = tuple(item.text() for item in node.items())
        if not variants:
            raise node.error(f"reply '{key}' needs at least one variant")
        corpus[key] = variants
    return corpus


def floor_fields(floor: int) -> dict[str, Any]:
    """The ways a reply template names a floor: {n}, {word}, {ordinal}, {nth}, {floor}."""
    word = _CARDINAL_WORDS[floor] if 0 <= floor < len(_CARDINAL_WORDS) else str(floor)
    ordinal = _ORDINAL_WORDS[floor] if 0 <= floor < len(_ORDINAL_WORDS) else f"{floor}th"
    teen = floor % 100 in (11, 12, 13)
    nth = "ground" if floor == 0 else f"{floor}{'th' if teen else _NTH.get(floor % 10, 'th')[-2:]}"
    return {"n": floor, "word": word, "ordinal": ordinal, "nth": nth, "floor": floor}


_NUMBER_WORDS = {
    "ground": 0, "zero": 0, "one": 1, "first": 1, "two": 2, "second": 2, "three": 3, "third": 3,
    "four": 4, "fourth": 4, "five": 5, "fifth": 5, "six": 6, "sixth": 6, "seven": 7,
    "seventh": 7, "eight": 8, "eighth": 8, "nine": 9, "ninth": 9, "ten": 10, "tenth": 10,
}

_PATTERNS = {
    "confirm": re.compile(r"\bdid you say\b|\bis that (right|correct)\b"),
    "call_elevator": re.compile(r"\bcall (the |an )?(elevator|lift)\b"),
    "press_button": re.compile(r"\b(press|push|button)\b"),
    "ask_floor": re.compile(r"\b(which|what) floor\b|\bfloor is (this|it)\b|\bthis floor\b"),
    "make_way": re.compile(r"\blet me (out|in|exit|enter|pass|through)\b|\bexcuse me\b|"
                           r"\bmake (way|room)\b|\bstep aside\b|\bget (out|off)\b"),
    "greet": re.compile(r"\b(hello|hi|hey|good (morning|afternoon|evening))\b"),
    "farewell": re.compile(r"\b(bye|goodbye|thanks|thank you)\b"),
}


def recognise_intent(text: str) -> tuple[str | None, int | None]:
    """The intent of a robot utterance and the floor number it names, if any."""
    lowered = text.lower()
    floor = _floor_in(lowered)
    for intent in INTENTS:
        if _PATTERNS[intent].search(lowered):
            return intent, floor
    return None, floor


def _floor_in(text: str) -> int | None:
    match = re.search(r"floor\s+(?:number\s+)?(-?\d+)|(-?\d+)(?:st|nd|rd|th)?\s+floor", text)
    if match:
        return int(match.group(1) or match.group(2))
    match = re.search(r"\b(" + "|".join(_NUMBER_WORDS) + r")\b(?:\s+floor)?", text)
    if match and ("floor" in text):
        return _NUMBER_WORDS[match.group(1)]
    match = re.search(r"\b(-?\d+)\b", text)
    return int(match.group(1)) if match else None


#: What a person may do after answering a scenario's own intent (``then:``): take what the
#: robot hands over (recorded in ``World.handovers``), step out of the robot's way, or nothing.
THEN_ACTIONS = ("take_item", "make_way", "none")


@dataclass(frozen=True)
class CustomIntent:
    """An intent a scenario adds to one person (``understands:``): what they hear, what they
    answer and what they do then.

    Attributes:
        name: the intent's name (``take_cup``).
        hears: a regular expression searched in the robot's words (lower-cased); by default
            every word of the name must occur (``take`` and ``cup``).
        say: the answer.
        then: one of :data:`THEN_ACTIONS`.
    """

    name: str
    say: str
    then: str = "none"
    hears: str = ""

    def matches(self, text: str) -> bool:
        lowered = text.lower()
        if self.hears:
            return re.search(self.hears, lowered) is not None
        return all(re.search(rf"\b{re.escape(w)}", lowered) for w in self.name.split("_") if w)


@dataclass(frozen=True)
class DialogueBehaviour:
    """How one simulated person talks with the robot.

    Attributes:
        willing_to_interact: False makes the person ignore everything the robot says.
        attention_caller: says "Hello robot!" when the robot passes within
            ``attention_distance`` (once per approach).
        attention_distance: metres.
        compliance: probability of doing what is asked (press a button, make way); None uses
            COMPLIANCE_BY_MOOD for the person's mood.
        response_delay: seconds between hearing the robot and answering.
        intents: the built-in intents this person answers; others are ignored.
        replies: texts overriding DEFAULT_REPLIES, by the same keys.
        understands: the scenario's own intents for this person, matched before the
            built-in ones (so "please take the cup" is a ``take_cup``, never a greeting).
        varied: draw each reply from the simulator's corpus (replies.yaml) instead of the
            one fixed sentence per key (``replies`` still win).
        wrong_floor_rate: probability that the person is wrong about the floor (says the
            one above or below), drawn once per floor they are asked about.
        dont_know_rate: probability of not knowing which floor it is (once per floor).
        silence_rate: probability of not answering one question at all.
    """

    willing_to_interact: bool = True
    attention_caller: bool = False
    attention_distance: float = 2.0
    compliance: float | None = None
    response_delay: float = 1.0
    intents: tuple[str, ...] = INTENTS
    replies: dict[str, str] = field(default_factory=dict)
    understands: tuple[CustomIntent, ...] = ()
    varied: bool = False
    wrong_floor_rate: float = 0.0
    dont_know_rate: float = 0.0
    silence_rate: float = 0.0

    def custom_intent(self, text: str) -> CustomIntent | None:
        """The first of the person's own intents that the robot's words match."""
        return next((i for i in self.understands if i.matches(text)), None)

    def compliance_for(self, mood: str) -> float:
        return self.compliance if self.compliance is not None else COMPLIANCE_BY_MOOD[mood]

    def reply(self, key: str, draw: float = 0.0, **values: object) -> str:
        """The reply for ``key``; ``draw`` in [0, 1) picks the variant when ``varied``."""
        if key in self.replies or not self.varied:
            template = self.replies.get(key, DEFAULT_REPLIES[key])
        else:
            corpus = load_reply_corpus()
            floor = values.get("floor")
            variants = corpus.get(f"{key}.ground") if floor == 0 and f"{key}.ground" in corpus \
                else corpus.get(key)
            template = variants[int(draw * len(variants)) % len(variants)] if variants \
                else DEFAULT_REPLIES[key]
        if isinstance(values.get("floor"), int):
            values = {**floor_fields(int(values["floor"])), **values}  # type: ignore[arg-type]
        text = template.format(**values)
        return text[:1].upper() + text[1:]
