"""The paper's claims are judged from measured numbers: each flips when its measurement does."""

from __future__ import annotations

import copy
from typing import Any

import pytest

from cogarch.errors import ConfigError
from cogarch.evaluation import experiments as ex
from cogarch.evaluation.findings import paper_findings
from cogarch.evaluation.paper_tables import PAPER_TABLES
from cogarch.evaluation.report import markdown_report, paper_comparison

PEOPLE = [{"id": "neg", "mood": "negative"}, {"id": "pos", "mood": "positive"},
          {"id": "neu", "mood": "neutral"}]

#: d_min per method and person, then Psi and d_t: numbers shaped like the paper's Table 2.
GOOD = {
    "default": {"d_min[neg]": 0.56, "d_min[pos]": 0.48, "d_min[neu]": 0.52, "psi": 12.0,
                "d_t": 14.0},
    "lu_smart": {"d_min[neg]": 1.24, "d_min[pos]": 1.10, "d_min[neu]": 1.08, "psi": 5.0,
                 "d_t": 16.0},
    "mood": {"d_min[neg]": 1.62, "d_min[pos]": 0.85, "d_min[neu]": 1.11, "psi": 0.0,
             "d_t": 17.0},
}


def experiment(figures: dict[str, dict[str, float]] = GOOD, seeds: int = 2,
               unreached: tuple[str, int] | None = None) -> dict[str, Any]:
    """A results.json experiment entry with every seed measuring the same numbers."""
    methods = {}
    for method, metrics in figures.items():
        runs = [{"seed": s, "reached": (method, s) != unreached, "reason": "time limit 300 s"
                 if (method, s) == unreached else ""} for s in range(seeds)]
        stats = {k: {"values": [v] * seeds, "mean": v, "std": 0.0, "n_finite": seeds}
                 for k, v in metrics.items()}
        stats["psi_person[neg]"] = stats["psi"]
        methods[method] = {"metrics": stats, "runs": runs}
    return {"people": PEOPLE, "methods": methods, "paper": True}


def verdicts(entry: dict[str, Any]) -> dict[str, bool | None]:
    return {f.claim: f.reproduced for f in paper_findings("exp2", entry)}


def changed(method: str, key: str, value: float) -> dict[str, Any]:
    figures = copy.deepcopy(GOOD)
    figures[method][key] = value
    return experiment(figures)


def claim(text: str) -> str:
    """The one claim whose wording contains ``text``."""
    matches = [c for c in verdicts(experiment()) if text in c]
    assert len(matches) == 1, matches
    return matches[0]


def test_every_claim_of_section_5_1_is_a_row_and_holds_on_the_papers_numbers() -> None:
    found = verdicts(experiment())
    assert len(found) == 9  # Psi, ROS, Lu & Smart, 3 x just outside, closer, alike, longer
    assert all(v is True for v in found.values()), found


@pytest.mark.parametrize("method, key, value, text", [
    ("mood", "psi", 0.4, "never enters a personal zone"),
    ("default", "d_min[pos]", 0.7, "ROS default navigation invades"),
    ("lu_smart", "d_min[neg]", 1.7, "Lu & Smart invade the negative person's zone"),
    ("mood", "d_min[neg]", 2.31, "just outside neg's"),          # far too far, as before #13
    ("mood", "d_min[pos]", 0.55, "just outside pos's"),          # inside the zone
    ("mood", "d_min[pos]", 1.15, "passes closer to the positive person"),
    ("lu_smart", "d_min[neu]", 0.70, "behave alike except near the negative person"),
    ("mood", "d_t", 13.0, "path is longer than ROS default's"),
])
def test_a_changed_measurement_flips_its_claim(method: str, key: str, value: float,
                                               text: str) -> None:
    name = claim(text)
    after = verdicts(changed(method, key, value))
    assert after[name] is False
    # Only that claim (and those sharing its number) turned.
    assert sum(v is False for v in after.values()) <= 2


def test_a_run_that_never_arrives_fails_every_claim_its_method_takes_part_in() -> None:
    after = {f.claim: f for f in paper_findings("exp2", experiment(unreached=("lu_smart", 1)))}
    with_ls = [c for c in after if "Lu & Smart" in c]
    assert len(with_ls) == 3
    for name in with_ls:
        assert after[name].reproduced is False
        assert "Lu & Smart seed 1" in after[name].measured and "did not reach" in after[name].measured
    assert all(f.reproduced for c, f in after.items() if c not in with_ls)


def test_a_claim_whose_method_was_not_run_says_so() -> None:
    figures = {m: v for m, v in GOOD.items() if m != "lu_smart"}
    found = {f.claim: f for f in paper_findings("exp2", experiment(figures))}
    skipped = [f for f in found.values() if f.reproduced is None]
    assert len(skipped) == 3 and all("Lu & Smart not run" in f.measured for f in skipped)
    report = markdown_report({"experiments": {"exp2": experiment(figures)}})
    assert "6 of 6 reproduced (3 not run)" in report


def test_the_papers_figures_sit_beside_ours_with_the_difference() -> None:
    spec = ex.ExperimentSpec("exp2", "e", ex.PAPER_EXPERIMENTS, paper=True, paper_table="table_2",
                             paper_people=("neg", "pos", "neu"))
    entry = changed("mood", "d_min[neg]", 1.90)
    entry["paper_reference"] = ex.paper_reference(spec)
    rows = {(r["metric"], r["person"]): r for r in paper_comparison(entry)}
    neg = rows[("d_min (m)", "neg")]["methods"]["mood"]
    assert neg["paper"] == [1.62, 0.01] and neg["ours"][0] == 1.90
    assert neg["diff"] == pytest.approx(0.28)
    margin = rows[("d_min - R (m), R 1.6 m", "neg")]["methods"]["mood"]
    assert margin["paper"][0] == pytest.approx(0.02) and margin["ours"][0] == pytest.approx(0.30)
    # Absolute distance travelled is not comparable; its ratio to ROS default's is.
    assert rows[("d_t (m, absolute)", None)]["methods"]["mood"]["diff"] is None
    ratio = rows[("d_t / ROS default's d_t", None)]["methods"]["mood"]
    assert ratio["paper"][0] == pytest.approx(107.0 / 87.33)
    assert ratio["ours"][0] == pytest.approx(17.0 / 14.0)
    table = markdown_report({"experiments": {"exp2": entry}})
    assert "| d_min (m) | neg | 0.56 (0.04) | 0.56 (0.00) | +0.00 |" in table
    assert "n/c" in table


def test_the_paper_tables_hold_the_published_numbers() -> None:
    t1, t2 = PAPER_TABLES["table_1"], PAPER_TABLES["table_2"]
    assert t1.figures["mood"]["d_min[1]"] == (1.19, 0.14)
    assert t1.figures["default"]["psi"] == (15.57, 0.39)
    assert t2.moods == ("negative", "positive", "neutral")
    assert t2.figures["lu_smart"]["d_min[2]"] == (1.10, 0.01)
    assert t2.figures["mood"]["tau"] == (12.58, 0.71)


def test_the_committed_experiments_map_their_people_onto_the_papers() -> None:
    specs = ex.load_experiments()
    assert specs["exp1"].paper_table == "table_1"
    assert specs["exp2"].paper_people == ("negative_person", "positive_person", "neutral_person")
    assert specs["walking"].paper_table is None


@pytest.mark.parametrize("people, message", [
    ("[negative_person, positive_person]", "table_2 has 3 people"),
    ("[positive_person, negative_person, neutral_person]", "the paper's person 1 is negative"),
    ("[negative_person, positive_person, nobody]", "no person 'nobody'"),
])
def test_a_wrong_person_mapping_names_the_key(tmp_path, people: str, message: str) -> None:
    scenario = ex.PAPER_EXPERIMENTS.parent / "exp2_three_moods.yaml"
    path = tmp_path / "experiments.yaml"
    path.write_text(f"experiments:\n  e:\n    scenario: {scenario}\n    paper_table: table_2\n"
                    f"    paper_people: {people}\n")
    with pytest.raises(ConfigError, match=message) as info:
        ex.load_experiments(path)
    assert info.value.line == 5
