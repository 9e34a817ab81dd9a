"""Understanding people's replies: intent, floor, confidence, on a corpus the tests hold."""

from __future__ import annotations

from pathlib import Path

import pytest

from cogarch.tier4_skills.dialogue.understanding import CONFIDENT, Reading, understand

CORPUS = Path(__file__).parent / "data" / "elevator_replies.tsv"


def corpus() -> list[tuple[str, str, str]]:
    rows = []
    for line in CORPUS.read_text().splitlines():
        if not line.strip() or line.startswith("#"):
            continue
        intent, floor, text = line.split("\t")
        rows.append((intent, floor, text))
    return rows


def correct(reading: Reading, intent: str, floor: str) -> bool:
    if reading.intent != intent:
        return False
    if floor == "next":
        return reading.relative == 1 and reading.floor is None
    if floor == "previous":
        return reading.relative == -1 and reading.floor is None
    return reading.floor == (None if floor == "-" else int(floor))


def measure(numbers: str) -> tuple[float, list[str], list[str]]:
    rows = corpus()
    wrong, confident_wrong_floor = [], []
    for intent, floor, text in rows:
        reading = understand(text, numbers=numbers)
        if not correct(reading, intent, floor):
            wrong.append(f"{text!r}: expected {intent}/{floor}, got {reading.intent}/"
                         f"{reading.floor}/{reading.relative} ({reading.confidence:.2f})")
        expected = int(floor) if floor.lstrip("-").isdigit() else None
        if reading.floor is not None and reading.confident and reading.floor != expected:
            confident_wrong_floor.append(f"{text!r} -> {reading.floor}")
    return 1.0 - len(wrong) / len(rows), wrong, confident_wrong_floor


def test_the_corpus_is_large_and_covers_every_intent() -> None:
    rows = corpus()
    assert len(rows) >= 200
    assert {r[0] for r in rows} == {"agree", "refuse", "dont_know", "answer", "question",
                                    "unclear"}


def test_accuracy_on_the_corpus_and_no_confident_wrong_floor() -> None:
    accuracy, wrong, confident_wrong = measure("lexicon")
    assert not confident_wrong, confident_wrong
    assert accuracy >= 0.95, f"{accuracy:.1%}:\n" + "\n".join(wrong)


def test_the_general_number_parser_does_worse_on_the_same_corpus() -> None:
    """Why the lexicon: text2num reads "no one knows" as "no 1 knows" and "you first" as
    a floor; measured on the same corpus it is less accurate and names confident wrong
    floors."""
    pytest.importorskip("text_to_num")
    lexicon, _, _ = measure("lexicon")
    general, _, confident_wrong = measure("text2num")
    assert general < lexicon
    assert confident_wrong


@pytest.mark.parametrize(("text", "intent", "floor"), [
    ("No one knows which floor this is", "dont_know", None),
    ("Sure, no problem", "agree", None),
    ("Not two, three.", "answer", 3),
    ("Just a second, I'll press it.", "agree", None),
])
def test_the_replies_keywords_got_wrong(text: str, intent: str, floor: int | None) -> None:
    reading = understand(text)
    assert (reading.intent, reading.floor) == (intent, floor)


def test_hedged_and_bare_answers_are_not_confident() -> None:
    assert not understand("I think it's two").confident
    assert not understand("Maybe three?").confident
    assert understand("This is floor 2.").confident
    assert understand("This is floor 2.").floor == 2
    assert understand("Either two or three").floor is None
    assert CONFIDENT > understand("Floor three?").confidence


@pytest.mark.parametrize(("text", "intent"), [
    ("Sure, I pressed the button for floor 2.", "agree"),
    ("Okay, floor three, done.", "agree"),
    ("No, sorry, I can't reach floor 2 from here.", "refuse"),
    ("Which floor do you want?", "question"),
    ("Just a second, I'll press it.", "agree"),
])
def test_replies_to_a_request(text: str, intent: str) -> None:
    assert understand(text, context="request").intent == intent
