"""Experiment reports: per-method statistics, the paper's tables in Markdown, and finding checks."""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from cogarch.evaluation.findings import METHOD_TITLES, Finding, paper_findings
from cogarch.evaluation.metrics import PERSONAL_ZONE_RADIUS
from cogarch.evaluation.paper_tables import COMPARABILITY, PAPER_TABLES

#: Table column order and headings of the paper's metrics (per-person d_min columns are added).
PAPER_COLUMNS = [("d_t", "d_t (m)"), ("tau", "tau (s)"), ("psi", "Psi (%)")]

#: Metrics beyond the paper, named as HuNavSim's evaluator and SocNavBench name them.
HUNAV_COLUMNS = [
    ("time_to_reach_goal", "time_to_reach_goal (s)"), ("path_length_ratio", "path_length_ratio"),
    ("avg_closest_person", "avg_closest_person (m)"),
    ("minimum_distance_to_people", "minimum_distance_to_people (m)"),
    ("intimate_space_intrusions", "intimate_space_intrusions (%)"),
    ("personal_space_intrusions", "personal_space_intrusions (%)"),
    ("social_space_intrusions", "social_space_intrusions (%)"),
    ("time_not_moving", "time_not_moving (s)"),
    ("social_force_on_agents", "social_force_on_agents (m/s)")]

#: What people did about the robot, in a scenario whose people react (cogarch/sim/reactions.py).
REACTION_COLUMNS = [("reactions_scared", "scared reactions"),
                    ("reactions_blocking", "blocks (threatening)"),
                    ("reactions_total", "all reactions")]

#: Further metrics, beyond the paper's table.
EXTENDED_COLUMNS = [
    ("success", "success"), ("collisions", "collisions"), ("chc", "CHC (rad)"),
    ("ttc_min", "min TTC (s)"), ("jerk", "jerk (m/s^3)"), ("hall_intimate", "Hall intimate (%)"),
    ("hall_personal", "Hall personal (%)"), ("hall_social", "Hall social (%)")]



def summarise(values: Sequence[float | None]) -> dict[str, Any]:
    """Mean and sample standard deviation of one metric over seeds.

    Infinite values (a time to collision that never comes) and missing ones (a run that
    crashed) are stored as None and left out of the mean; ``n_finite`` says how many were used.
    """
    clean = [None if v is None or not math.isfinite(v) else float(v) for v in values]
    finite = np.array([v for v in clean if v is not None])
    mean = float(finite.mean()) if len(finite) else None
    std = float(finite.std(ddof=1)) if len(finite) > 1 else (0.0 if len(finite) else None)
    return {"mean": mean, "std": std, "values": clean, "n_finite": int(len(finite))}


def _cell(stat: Mapping[str, Any] | None, digits: int = 2) -> str:
    if stat is None or stat.get("mean") is None:
        return "inf" if stat is not None and stat.get("values") else "-"
    text = f"{stat['mean']:.{digits}f} ({stat['std']:.{digits}f})"
    if stat.get("n_finite", len(stat["values"])) < len(stat["values"]):
        text += f" [of {stat['n_finite']}/{len(stat['values'])} runs]"
    return text


def metrics_table(experiment: Mapping[str, Any], columns: Sequence[tuple[str, str]],
                  per_person: Sequence[tuple[str, str]] = ()) -> str:
    """A Markdown table: one row per method, ``mean (std)`` per metric over seeds.

    Args:
        per_person: (metric key, heading) pairs expanded to one column per person, e.g.
            ("d_min", "d_min {id} ({mood}, R={radius} m)").
    """
    people = experiment["people"]
    heads: list[tuple[str, str]] = []
    for key, heading in per_person:
        for p in people:
            heads.append((f"{key}[{p['id']}]", heading.format(
                id=p["id"], mood=p["mood"], radius=PERSONAL_ZONE_RADIUS[p["mood"]])))
    heads += list(columns)
    lines = ["| method | " + " | ".join(h for _, h in heads) + " |",
             "|---" * (len(heads) + 1) + "|"]
    for method, result in experiment["methods"].items():
        cells = [_cell(result["metrics"].get(key)) for key, _ in heads]
        lines.append(f"| {METHOD_TITLES.get(method, method)} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _stat_text(mean: float | None, std: float | None, digits: int = 2) -> str:
    """``mean (std)``, or the mean alone for a figure without a spread (a ratio)."""
    if mean is None or not math.isfinite(mean):
        return "-"
    return f"{mean:.{digits}f}" + ("" if std is None else f" ({std:.{digits}f})")


def paper_comparison(experiment: Mapping[str, Any]) -> list[dict[str, Any]]:
    """Rows of the paper-vs-measured table: per metric (and person) and method.

    Each row has ``metric``, ``person``, ``comparable`` (False for absolute d_t and tau, see
    :data:`cogarch.evaluation.paper_tables.COMPARABILITY`) and per method ``paper`` and
    ``ours`` (mean, std) and ``diff`` (ours - paper, None where not comparable). Margins
    d_min - R and the d_t and tau ratios to ROS default are rows of their own.
    """
    ref = experiment.get("paper_reference")
    if not ref:
        return []
    figures = ref["figures"]
    methods = [m for m in figures if m in experiment["methods"]] or list(figures)
    radius = {p["id"]: PERSONAL_ZONE_RADIUS[p["mood"]] for p in experiment["people"]}

    def ours(method: str, key: str) -> tuple[float | None, float | None]:
        stat = experiment["methods"].get(method, {}).get("metrics", {}).get(key)
        if not stat or stat.get("mean") is None:
            return None, None
        return float(stat["mean"]), float(stat["std"] or 0.0)

    def row(metric: str, person: str | None, comparable: bool,
            paper: Callable[[str], tuple[float, float] | None],
            measured: Callable[[str], tuple[float | None, float | None]]) -> dict[str, Any]:
        out: dict[str, Any] = {"metric": metric, "person": person, "comparable": comparable,
                               "methods": {}}
        for method in methods:
            p = paper(method)
            o = measured(method)
            diff = (o[0] - p[0]) if comparable and p is not None and o[0] is not None else None
            out["methods"][method] = {"paper": None if p is None else list(p),
                                      "ours": None if o[0] is None else list(o), "diff": diff}
        return out

    def fig(method: str, key: str) -> tuple[float, float] | None:
        f = figures.get(method, {}).get(key)
        return None if f is None else (float(f["mean"]), float(f["std"]))

    rows = []
    for pid in ref["people"]:
        key = f"d_min[{pid}]"
        rows.append(row("d_min (m)", pid, True, lambda m, k=key: fig(m, k),
                        lambda m, k=key: ours(m, k)))
    for pid in ref["people"]:
        key, r = f"d_min[{pid}]", radius[pid]

        def paper_margin(m: str, k: str = key, r: float = r) -> tuple[float, float] | None:
            f = fig(m, k)
            return None if f is None else (f[0] - r, f[1])

        def our_margin(m: str, k: str = key, r: float = r) -> tuple[float | None, float | None]:
            mean, std = ours(m, k)
            return (None, None) if mean is None else (mean - r, std)

        rows.append(row(f"d_min - R (m), R {r} m", pid, True, paper_margin, our_margin))
    rows.append(row("Psi (%)", None, True, lambda m: fig(m, "psi"), lambda m: ours(m, "psi")))
    for key, unit in (("d_t", "m"), ("tau", "s")):
        def paper_ratio(m: str, key: str = key) -> tuple[float, float] | None:
            a, b = fig(m, key), fig("default", key)
            return None if a is None or b is None or not b[0] else (a[0] / b[0], None)

        def our_ratio(m: str, key: str = key) -> tuple[float | None, float | None]:
            a, b = ours(m, key)[0], ours("default", key)[0]
            return (None, None) if a is None or not b else (a / b, None)

        rows.append(row(f"{key} / ROS default's {key}", None, True, paper_ratio, our_ratio))
        rows.append(row(f"{key} ({unit}, absolute)", None, False,
                        lambda m, k=key: fig(m, k), lambda m, k=key: ours(m, k)))
    return rows


def paper_comparison_table(experiment: Mapping[str, Any]) -> str:
    """The paper's figures beside the measured ones (Markdown), one column group per method."""
    rows = paper_comparison(experiment)
    if not rows:
        return ""
    methods = list(rows[0]["methods"])
    head = "| metric | person | " + " | ".join(
        f"{METHOD_TITLES.get(m, m)}: paper | ours | diff" for m in methods) + " |"
    lines = [head, "|---|---|" + "---|---|---|" * len(methods)]
    for r in rows:
        cells = []
        for m in methods:
            c = r["methods"][m]
            paper = _stat_text(*c["paper"]) if c["paper"] else "-"
            mine = _stat_text(*c["ours"]) if c["ours"] else "-"
            diff = "n/c" if not r["comparable"] else (
                "-" if c["diff"] is None else f"{c['diff']:+.2f}")
            cells += [paper, mine, diff]
        lines.append(f"| {r['metric']} | {r['person'] or ''} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def findings_table(findings: Sequence[Finding]) -> list[str]:
    """The findings as Markdown lines: claim, what the paper reports, measured, verdict."""
    lines = ["### The paper's claims (Section 5.1), measured", "",
             "| claim | paper | measured | reproduced |", "|---|---|---|---|"]
    lines += [f"| {f.claim} | {f.paper or '-'} | {f.measured} | {f.verdict} |" for f in findings]
    return lines + [""]


def findings_verdict(findings: Sequence[Finding]) -> str:
    """One line: how many claims hold, which do not, and which were not run."""
    judged = [f for f in findings if f.reproduced is not None]
    held = [f for f in judged if f.reproduced]
    failed = [f for f in judged if not f.reproduced]
    text = f"**The paper's claims: {len(held)} of {len(judged)} reproduced"
    not_run = len(findings) - len(judged)
    text += f" ({not_run} not run)**" if not_run else ".**"
    if failed:
        text += " Not reproduced: " + "; ".join(
            f"{f.experiment}: {f.claim} ({f.measured})" for f in failed) + "."
    return text


def reactions_table(experiment: Mapping[str, Any], baseline: Mapping[str, Any] | None) -> str:
    """Reactions provoked per method and, with a baseline, the tau lost against it."""
    table = metrics_table(experiment, REACTION_COLUMNS).splitlines()
    table[0] += " time lost vs baseline (s) |"
    table[1] += "---|"
    for i, method in enumerate(experiment["methods"], start=2):
        lost = "-"
        if baseline is not None and method in baseline["methods"]:
            here = experiment["methods"][method]["metrics"].get("tau", {}).get("mean")
            there = baseline["methods"][method]["metrics"].get("tau", {}).get("mean")
            if here is not None and there is not None:
                lost = f"{here - there:+.2f}"
        table[i] += f" {lost} |"
    return "\n".join(table)


def experiment_section(name: str, experiment: Mapping[str, Any], check_paper: bool,
                       baseline: Mapping[str, Any] | None = None) -> str:
    """The Markdown section of one experiment: tables, findings, notes."""
    lines = [f"## {experiment.get('title', name)}", ""]
    if experiment.get("description"):
        lines += [experiment["description"].strip(), ""]
    seeds = max((len(m["runs"]) for m in experiment["methods"].values()), default=0)
    lines += [f"{seeds} seeds per method; mean (std) over seeds. d_min is centre to centre "
              "(compare with the mood radius R); see docs/metrics.md.", ""]
    lines += ["### Paper metrics", "",
              metrics_table(experiment, PAPER_COLUMNS,
                            per_person=[("d_min", "d_min {id} ({mood}, R={radius} m)")]), ""]
    lines += ["### Further metrics", "",
              metrics_table(experiment, EXTENDED_COLUMNS,
                            per_person=[("psi_person", "Psi {id} (%)"),
                                        ("d_min_surface", "surface gap {id} (m)")]), ""]
    lines += ["### Beyond the paper (HuNavSim / SocNavBench metrics)", "",
              metrics_table(experiment, HUNAV_COLUMNS), ""]
    if any("reactions_total" in res["metrics"] for res in experiment["methods"].values()):
        lines += ["### People's reactions to the robot", "",
                  "How often per run the robot made someone react (a reaction starts when it "
                  "comes within the person's trigger distance), and the time lost against the "
                  "baseline experiment where nobody reacts.", "",
                  reactions_table(experiment, baseline), ""]
    failures = [(m, r) for m, res in experiment["methods"].items() for r in res["runs"]
                if not r.get("reached", True)]
    if failures:
        lines += ["Runs that did not reach every waypoint: " + "; ".join(
            f"{METHOD_TITLES.get(m, m)} seed {r['seed']} ({r.get('reason', '')})"
            for m, r in failures), ""]
    if experiment.get("paper_reference"):
        ref = experiment["paper_reference"]
        lines += [f"### Beside the paper ({PAPER_TABLES[ref['table']].caption})", "",
                  "The paper's mean (std) next to ours and ours minus the paper's; n/c: not "
                  "comparable in absolute terms (see the top of this report).", "",
                  paper_comparison_table(experiment), ""]
    if check_paper:
        lines += findings_table(paper_findings(name, experiment))
    if experiment.get("notes"):
        lines += ["### Notes", "", experiment["notes"].strip(), ""]
    return "\n".join(lines)


#: How this reproduction's setup differs from the paper's, whatever the numbers say.
SETUP_DIFFERENCES = """\
### How this setup differs from the paper's

- **Simulated, not a real TIAGo.** The built-in 2D simulator stands in for the robot, its laser
  and its camera: people are seen by a simulated sensor (58 degree field of view, 6 m range,
  5 cm position noise, 5 % missed frames) whose mood reading is only available when the face is
  visible; the people tracker and the three costmap layers run unchanged in the loop.
- **Reconstructed geometry.** The paper gives its experiments' layout only as figures of its own
  lab; here a 10 m x 10 m room with waypoints 1 -> 2 -> 3 and people standing 0.45-0.5 m from the
  straight legs is used (examples/paper_experiments/). Each claim of the paper is judged from
  the measured numbers below, never assumed, and the paper's own figures stand beside ours.
- **Seeds.** Each method runs on N seeds (people-sensor noise and misses, start pose jitter of
  5 cm / 0.05 rad); the paper's tables give the mean (std) over its own repeated runs, ours
  the mean (std) over seeds.
- **People memory.** The camera cannot see a person the robot is turning away from; the
  people tracker counts a miss only while a person should be in the camera's view, so people
  out of view are remembered (up to 30 s, their velocity decaying to zero); see docs/people.md.
"""


#: What compares with the paper's tables and what does not.
COMPARING = "### What compares with the paper's numbers\n\n" + COMPARABILITY


def markdown_report(results: Mapping[str, Any]) -> str:
    """The whole table.md: a header, the setup differences, then one section per experiment."""
    config = results.get("config", {})
    lines = ["# Social navigation experiments (Ginés et al. 2019, Section 5)", ""]
    if config:
        lines += ["Run: " + ", ".join(f"{k} = {v}" for k, v in config.items()), ""]
    if any(e.get("paper") for e in results["experiments"].values()):
        lines += [SETUP_DIFFERENCES]
    if any(e.get("paper_reference") for e in results["experiments"].values()):
        lines += [COMPARING]
    findings = [f for name, e in results["experiments"].items() if e.get("paper")
                for f in paper_findings(name, e)]
    if findings:
        lines += [findings_verdict(findings), ""]
    for name, experiment in results["experiments"].items():
        baseline = results["experiments"].get(experiment.get("baseline") or "")
        lines.append(experiment_section(name, experiment, experiment.get("paper", False),
                                        baseline))
    return "\n".join(lines)
