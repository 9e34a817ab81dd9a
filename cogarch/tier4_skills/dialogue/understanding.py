"""Understanding a spoken reply to the robot's requests: intent, floor named, confidence.

The elevator mission asks three kinds of things: to do something (call the cab, press a
button, make room), which floor this is, and to confirm what it understood ("Did you say
the third floor?"). People answer in ordinary English: "Sure, no problem", "I'd rather
not", "No idea, sorry", "Third", "Ground floor", "I think it's two", "Not two, three", "the
one after this". :func:`understand` turns one reply into a :class:`Reading`:

- ``intent``: ``agree`` (yes / will do), ``refuse`` (no / will not), ``dont_know``,
  ``answer`` (names a floor, or says it is not the floor asked about), ``question`` (asks
  something back) or ``unclear`` (nothing the robot can use);
- ``floor``: the floor named, if exactly one is (digits, words, ordinals, "ground floor",
  "lobby", "basement"), with negated ones ("not two") left out;
- ``relative``: "the next one" / "the one after this" (+1), "the one before" (-1): the
  floor is not the one asked about, it is that many stops on;
- ``confidence`` in [0, 1]: low for hedged answers ("I think", "maybe"), for replies that
  name several floors, and for bare numbers without context.

Number words go through a small lexicon of the words people use for floors, not through a
general number parser: the general parsers we measured turn "No one knows" into "No 1
knows" (see tests/test_dialogue_understanding.py, which measures both on the same corpus).

Rules, not a learned model: the replies are short, the vocabulary is the elevator's, and a
wrong floor said with confidence is the one thing the robot must not do; every rule is
readable and tested on a corpus of replies kept by the tests.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass

#: The intents a reply can have.
INTENTS = ("agree", "refuse", "dont_know", "answer", "question", "unclear")

#: Below this confidence the robot asks to confirm what it understood.
CONFIDENT = 0.75

#: Floor words: cardinals, ordinals and names, to floor numbers.
FLOOR_WORDS: dict[str, int] = {
    "ground": 0, "lobby": 0, "zero": 0, "zeroth": 0, "basement": -1,
    "one": 1, "first": 1, "two": 2, "second": 2, "three": 3, "third": 3, "four": 4,
    "fourth": 4, "five": 5, "fifth": 5, "six": 6, "sixth": 6, "seven": 7, "seventh": 7,
    "eight": 8, "eighth": 8, "nine": 9, "ninth": 9, "ten": 10, "tenth": 10,
}

#: Words that are floors only next to the word floor (or alone as the whole answer): "one"
#: in "no one knows", "second" in "just a second", "first" in "you first".
_AMBIGUOUS = {"one", "first", "second"}

_HEDGES = re.compile(r"\b(i think|i guess|i believe|maybe|probably|perhaps|might be|could be|"
                     r"not (?:entirely |quite |completely )?sure|pretty sure|if i'?m not mistaken|"
                     r"i'?m not certain|i reckon|possibly|should be|must be|seems|looks like|"
                     r"or so|i suppose)\b")
_DONT_KNOW = re.compile(
    r"\b(i )?(do ?n[o']?t|dont|don't|do not) know\b|\bno idea\b|\bnot a clue\b|"
    r"\bhaven'?t (got )?(a|the (faintest|slightest)) (clue|idea)\b|\bno clue\b|\bdunno\b|"
    r"\bno one knows\b|\bnobody knows\b|\bcan'?t (tell|say|remember|see)\b|"
    r"\bcannot (tell|say|remember|see)\b|\blost (track|count)\b|\bnot sure (which|what)\b|"
    r"\bno clue\b|\bi wasn'?t (paying attention|looking)\b|\bhave no idea\b|\bbeats me\b|"
    r"\bi'?m (a visitor|new here)\b|\bask someone else\b")
_NO_PROBLEM = re.compile(r"\bno (problem|worries|bother|trouble)\b|\bnot a problem\b|"
                         r"\bwhy not\b|\bno reason not to\b|\bdon'?t mention it\b")
_AGREE = re.compile(
    r"\b(yes|yeah|yep|yup|yea|sure|ok|okay|alright|all right|of course|certainly|"
    r"absolutely|definitely|gladly|done|pressed|pushed|got it|right away|will do|"
    r"go ahead|there you go|there you are|no problem|no worries|happy to|glad to|"
    r"my pleasure|with pleasure|fine|right|correct|exactly|indeed|that's it|that's right|"
    r"you got it|i'?ll do it|i'?ll press|i can do that|let me (do|get|press)|on it|"
    r"consider it done|for sure|affirmative|uh huh|mm hmm|why not|it's pressed|"
    r"i've pressed|i pressed|i pushed|i called|called it|it's on its way|coming|"
    r"after you|sure thing|you bet|by all means|go on)\b")
_REFUSE = re.compile(
    r"\b(no|nope|nah|not now|never|sorry|can'?t|cannot|won'?t|will not|wouldn'?t|"
    r"rather not|not my problem|don'?t want|do not want|leave me alone|go away|not my job|busy|"
    r"in a hurry|do it yourself|i'?m not (going to|gonna)|not going to|no way|"
    r"wrong|incorrect|that's not|not what i said|i did ?n'?t say)\b")
_NEGATED_FLOOR = re.compile(r"\b(?:not|isn'?t|no longer|past|already passed|left)\s+"
                            r"(?:the\s+|on\s+|at\s+)?(?:floor\s+)?(-?\d+|[a-z]+)(?:st|nd|rd|th)?\b")
_NEXT = re.compile(r"\b(the )?(next|following)( one| floor| stop)?\b|\b(one|floor|stop) after "
                   r"(this|that|ours|here)\b|\bafter this( one)?\b|\bone more (stop|floor)\b|"
                   r"\bnot yet\b|\bnot yours\b|\b(is ?n'?t|not) your floor\b|\ba later one\b")
_PREVIOUS = re.compile(r"\b(one|floor|stop) before (this|that|here)\b|\bprevious (one|floor|"
                       r"stop)\b|\bthe last (one|stop)\b|\balready passed\b")
_TOKEN = re.compile(r"-?\d+(?:st|nd|rd|th)?|[a-z]+(?:'[a-z]+)?")


@dataclass(frozen=True)
class Reading:
    """What the robot understood of one reply.

    Attributes:
        intent: one of INTENTS.
        floor: the floor named (None: none, or several).
        confidence: how sure the reading is, 0..1 (``CONFIDENT`` and above: act on it).
        relative: +1 "the next one", -1 "the one before" (the floor asked about is not it).
        text: the reply.
    """

    intent: str
    floor: int | None = None
    confidence: float = 0.0
    relative: int | None = None
    text: str = ""

    @property
    def confident(self) -> bool:
        return self.confidence >= CONFIDENT


def _normalise(text: str) -> str:
    t = text.lower().replace("’", "'").replace("-", " ")
    t = re.sub(r"\bcan not\b", "cannot", t)
    return re.sub(r"\s+", " ", t).strip()


def lexicon_numbers(text: str) -> list[tuple[int, int, str]]:
    """(position, floor, token) of every floor number the lexicon finds in ``text`` (lower
    case). The ambiguous words ("one", "first", "second") count only beside "floor" or
    "level", after "on" / "number", or as the whole answer ("The second.")."""
    tokens = [(m.start(), m.group()) for m in _TOKEN.finditer(text)]
    words = [w for _, w in tokens]
    content = [w for w in words if w not in _FILLER]
    out = []
    for i, (pos, word) in enumerate(tokens):
        digits = re.fullmatch(r"(-?\d+)(?:st|nd|rd|th)?", word)
        if digits:
            out.append((pos, int(digits.group(1)), word))
            continue
        if word not in FLOOR_WORDS:
            continue
        if word in _AMBIGUOUS:
            before = words[i - 1] if i > 0 else ""
            after = words[i + 1] if i + 1 < len(words) else ""
            beside_floor = after in ("floor", "level") or before in ("floor", "level", "number")
            on_it = before == "on" and after not in ("of", "moment", "sec")
            if not (beside_floor or on_it or content == [word]):
                continue
        out.append((pos, FLOOR_WORDS[word], word))
    return out


_FILLER = {"the", "it", "is", "it's", "its", "this", "that", "floor", "level", "we", "are", "on",
           "uh", "um", "er", "oh", "well", "just", "here", "now", "number", "we're", "i", "am",
           "i'm", "at", "a"}


def text2num_numbers(text: str) -> list[tuple[int, int, str]]:
    """The same as :func:`lexicon_numbers` through the text2num library (measured, not used
    by default: it reads "no one knows" as "no 1 knows")."""
    from text_to_num import alpha2digit

    ground = [(m.start(), 0, m.group()) for m in re.finditer(r"\b(ground|lobby)\b", text)]
    converted = alpha2digit(text, "en", threshold=0)
    digits = [(m.start(), int(m.group(1)), m.group())
              for m in re.finditer(r"(-?\d+)(?:st|nd|rd|th)?\b", converted)]
    return sorted(ground + digits)


#: Number readers by name, for :func:`understand` and for measuring them.
NUMBER_READERS: dict[str, Callable[[str], list[tuple[int, int, str]]]] = {
    "lexicon": lexicon_numbers, "text2num": text2num_numbers}


def understand(text: str, numbers: str = "lexicon", context: str = "floor") -> Reading:
    """Read one reply (see the module docstring).

    Args:
        text: what the person said.
        numbers: the number reader (a key of NUMBER_READERS).
        context: what the robot asked: ``"floor"`` (which floor is this / did you say
            floor N) or ``"request"`` (do something): there "Sure, I pressed the button for
            floor 2" is a yes that names a floor, not an answer.
    """
    if context not in ("floor", "request"):
        raise ValueError(f"context must be 'floor' or 'request', got {context!r}")
    t = _normalise(text)
    if not t:
        return Reading("unclear", None, 0.0, None, text)
    hedged = bool(_HEDGES.search(t))
    negated: set[int] = set()
    for m in _NEGATED_FLOOR.finditer(t):
        word = m.group(1)
        digits = re.fullmatch(r"-?\d+", word)
        if digits:
            negated.add(int(word))
        elif word in FLOOR_WORDS:
            negated.add(FLOOR_WORDS[word])
    found = NUMBER_READERS[numbers](t)
    floors = [f for _, f, _ in found]
    named = list(dict.fromkeys(f for f in floors if f not in negated))
    relative = 1 if _NEXT.search(t) else (-1 if _PREVIOUS.search(t) else None)
    dont_know = bool(_DONT_KNOW.search(t))
    no_problem = bool(_NO_PROBLEM.search(t))
    agree = bool(_AGREE.search(t)) or no_problem
    # "no" that is part of "no problem", "no one", "no idea" is no refusal.
    refusal_text = _NO_PROBLEM.sub(" ", _DONT_KNOW.sub(" ", t))
    refusal_text = re.sub(r"\bno (one|1|body)\b|\bsorry,? (what|which|pardon)\b", " ", refusal_text)
    refuse = bool(_REFUSE.search(refusal_text))
    question = t.endswith("?") or bool(re.match(r"(which|what|where|pardon|sorry\?|huh|"
                                                r"come again|say again|excuse me\?)", t))

    if named and context == "request" and (agree or refuse):
        # A yes or no that mentions the floor ("I pressed the button for floor 2").
        if agree and not refuse:
            return Reading("agree", named[0] if len(named) == 1 else None,
                           0.6 if hedged else 0.9, None, text)
        if refuse and not agree:
            return Reading("refuse", None, 0.9, None, text)
    if named:
        if len(named) > 1:
            # "two or three", "either four or five": several floors, none for sure.
            return Reading("answer", None, 0.3, relative, text)
        floor = named[0]
        confidence = 0.95
        if hedged:
            confidence = 0.55
        if dont_know and not re.search(r"\bfloor\b", t):
            confidence = min(confidence, 0.4)
        if question and not hedged:
            # "Floor three?" back to the robot: perhaps an answer, perhaps a question.
            confidence = 0.5
        if relative is not None and not re.search(r"\b(this is|it is|it's|we're|we are)\b", t):
            # "two, then yours is the next one": the floor named is this one.
            confidence = min(confidence, 0.9)
        if _bare_number_only(t) and not any(w in t for w in ("floor", "level")):
            confidence = min(confidence, 0.9)
        return Reading("answer", floor, confidence, relative, text)
    if dont_know or re.fullmatch(r"(i'?m )?not (really |quite )?sure[,.!]*( sorry)?[.!]*", t):
        return Reading("dont_know", None, 0.9, None, text)
    if relative is not None and not question:
        return Reading("answer", None, 0.6 if hedged else 0.85, relative, text)
    if negated and not agree:
        # "Not two." / "It isn't the third": not the floor asked about, no floor named.
        return Reading("refuse", None, 0.8, None, text)
    if agree and refuse:
        # "Yes... no, sorry", "Sorry, yes": the later one wins, without confidence.
        last_agree = max(m.start() for m in _AGREE.finditer(t)) if _AGREE.search(t) else -1
        last_refuse = max(m.start() for m in _REFUSE.finditer(refusal_text))
        intent = "agree" if last_agree > last_refuse else "refuse"
        return Reading(intent, None, 0.5, None, text)
    if agree:
        return Reading("agree", None, 0.6 if hedged or question else 0.9, None, text)
    if refuse:
        return Reading("refuse", None, 0.6 if hedged else 0.9, None, text)
    if question:
        return Reading("question", None, 0.8, None, text)
    return Reading("unclear", None, 0.0, None, text)


def _bare_number_only(t: str) -> bool:
    return bool(re.fullmatch(r"[^a-z0-9]*(-?\d+|[a-z]+)[^a-z0-9]*", t))
