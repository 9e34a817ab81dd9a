"""The claims of the paper's Section 5.1, each judged from measured numbers.

Every claim the paper makes about its two experiments is a :class:`Finding`: reproduced, not
reproduced, or not run (a method it compares was left out of the run). A claim is judged on
the mean over seeds, as the paper's tables are; a run that did not reach its goal fails every
claim its method takes part in, since a robot that never arrives has not shown anything about
how it arrives.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from cogarch.proxemics import PERSONAL_ZONE_RADIUS

#: How far outside a zone counts as "just outside" (m): the paper's margins d_min - R are
#: +0.29 and +0.15 m (Table 1) and +0.02, +0.25, +0.21 m (Table 2).
JUST_OUTSIDE_MARGIN = 0.30

#: How close two methods' d_min must be to count as "similar" (m): in Table 2 Lu & Smart and
#: the proposed method differ by 0.25 m at the positive person and 0.03 m at the neutral one,
#: against 0.38 m at the negative person.
SIMILAR_D_MIN = 0.30

METHOD_TITLES = {"default": "ROS default", "lu_smart": "Lu & Smart", "mood": "mood-adaptive"}


@dataclass(frozen=True)
class Finding:
    """One claim of the paper, judged on one experiment's measured numbers.

    Attributes:
        experiment: the experiment's key in results.json.
        claim: the claim, in the paper's terms.
        reproduced: True / False, or None when a method it needs was not run.
        measured: the numbers the verdict rests on.
        paper: what the paper reports for it.
    """

    experiment: str
    claim: str
    reproduced: bool | None
    measured: str
    paper: str = ""

    @property
    def verdict(self) -> str:
        return {True: "yes", False: "**not reproduced**", None: "not run"}[self.reproduced]

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


class _Measured:
    """Per-method metric values of one experiment, and which runs did not reach their goal."""

    def __init__(self, experiment: Mapping[str, Any]) -> None:
        self.methods: Mapping[str, Any] = experiment["methods"]

    def has(self, *methods: str) -> bool:
        return all(m in self.methods for m in methods)

    def values(self, method: str, key: str) -> list[float]:
        stat = self.methods.get(method, {}).get("metrics", {}).get(key)
        return [] if stat is None else [v for v in stat["values"] if v is not None]

    def mean(self, method: str, key: str) -> float:
        values = self.values(method, key)
        return float(np.mean(values)) if values else float("nan")

    def unreached(self, methods: Sequence[str]) -> str:
        """'' when every run of ``methods`` reached its goal, else which did not and why."""
        missed = [f"{METHOD_TITLES.get(m, m)} seed {r['seed']} ({r.get('reason') or 'no reason'})"
                  for m in methods for r in self.methods.get(m, {}).get("runs", [])
                  if not r.get("reached", True)]
        if not missed:
            return ""
        shown = "; ".join(missed[:3]) + (f"; and {len(missed) - 3} more" if len(missed) > 3 else "")
        return f"did not reach the goal: {shown}"


def _judge(name: str, measured: _Measured, claim: str, methods: Sequence[str], paper: str,
           verdict: Any) -> Finding:
    """A finding from ``verdict() -> (bool, text)``, after the not-run and not-reached rules."""
    if not measured.has(*methods):
        missing = ", ".join(METHOD_TITLES.get(m, m) for m in methods if m not in measured.methods)
        return Finding(name, claim, None, f"{missing} not run", paper)
    unreached = measured.unreached(methods)
    if unreached:
        return Finding(name, claim, False, unreached, paper)
    ok, text = verdict()
    return Finding(name, claim, bool(ok), text, paper)


def _paper_d_min(experiment: Mapping[str, Any], method: str, person: str) -> float | None:
    ref = experiment.get("paper_reference") or {}
    figure = ref.get("figures", {}).get(method, {}).get(f"d_min[{person}]")
    return None if figure is None else float(figure["mean"])


def _paper_text(experiment: Mapping[str, Any], pieces: Sequence[tuple[str, str]]) -> str:
    """'Lu & Smart 1.24 m, proposed 1.62 m' for the (method, person) d_min the paper reports."""
    out = []
    for method, person in pieces:
        value = _paper_d_min(experiment, method, person)
        if value is not None:
            out.append(f"{METHOD_TITLES.get(method, method)} {value:.2f} m")
    return ", ".join(out)


def paper_findings(name: str, experiment: Mapping[str, Any]) -> list[Finding]:
    """Every claim of Section 5.1 that applies to this experiment's people, judged.

    The claims: the proposed (mood-adaptive) method keeps Psi = 0; ROS's default navigation
    invades every person's personal zone; Lu & Smart invade the negative person's zone; the
    proposed robot keeps just outside each zone (0 <= d_min - R <= 0.30 m); it passes closer
    to the positive person than Lu & Smart; Lu & Smart and the proposed method behave alike
    except near the negative person; the proposed path is longer than ROS's.
    """
    m = _Measured(experiment)
    people = experiment["people"]
    found: list[Finding] = []

    def psi_zero() -> tuple[bool, str]:
        psi = m.values("mood", "psi")
        worst = max(psi, default=float("nan"))
        return bool(psi) and worst <= 1e-9, f"Psi max over {len(psi)} seeds {worst:.2f} %"

    found.append(_judge(name, m, "the proposed method never enters a personal zone (Psi = 0 on "
                        "every seed)", ["mood"], "Psi 0 (0) %", psi_zero))

    def ros_invades() -> tuple[bool, str]:
        parts, ok = [], bool(people)
        for p in people:
            d = m.mean("default", f"d_min[{p['id']}]")
            radius = PERSONAL_ZONE_RADIUS[p["mood"]]
            ok = ok and d < radius
            parts.append(f"{p['id']} {d:.2f} < {radius} m" if d < radius
                         else f"{p['id']} {d:.2f} >= {radius} m")
        return ok, "d_min mean: " + ", ".join(parts)

    paper = ", ".join(f"{p['id']} {d:.2f} m" for p in people
                      if (d := _paper_d_min(experiment, "default", p["id"])) is not None)
    found.append(_judge(name, m, "ROS default navigation invades every person's personal zone",
                        ["default"], paper and f"d_min {paper}", ros_invades))

    for p in people:
        if p["mood"] != "negative":
            continue
        pid, radius = p["id"], PERSONAL_ZONE_RADIUS["negative"]

        def ls_invades(pid: str = pid, radius: float = radius) -> tuple[bool, str]:
            d = m.mean("lu_smart", f"d_min[{pid}]")
            psi = m.mean("lu_smart", f"psi_person[{pid}]")
            return d < radius, f"d_min mean {d:.2f} m (R {radius} m), Psi({pid}) {psi:.2f} %"

        found.append(_judge(name, m, f"Lu & Smart invade the negative person's zone ({pid})",
                            ["lu_smart"], _paper_text(experiment, [("lu_smart", pid)]),
                            ls_invades))

    for p in people:
        pid, radius = p["id"], PERSONAL_ZONE_RADIUS[p["mood"]]

        def just_outside(pid: str = pid, radius: float = radius) -> tuple[bool, str]:
            margin = m.mean("mood", f"d_min[{pid}]") - radius
            return (0.0 <= margin <= JUST_OUTSIDE_MARGIN,
                    f"d_min - R mean {margin:+.2f} m (just outside: 0 to "
                    f"{JUST_OUTSIDE_MARGIN:.2f} m)")

        paper = _paper_d_min(experiment, "mood", pid)
        found.append(_judge(
            name, m, f"the proposed robot keeps just outside {pid}'s {p['mood']} zone "
                     f"(R {radius} m)", ["mood"],
            "" if paper is None else f"d_min - R {paper - radius:+.2f} m", just_outside))

    for p in people:
        if p["mood"] != "positive":
            continue
        pid = p["id"]

        def closer(pid: str = pid) -> tuple[bool, str]:
            mood, ls = m.mean("mood", f"d_min[{pid}]"), m.mean("lu_smart", f"d_min[{pid}]")
            return mood < ls, f"d_min mean: proposed {mood:.2f} m, Lu & Smart {ls:.2f} m"

        found.append(_judge(name, m, f"the proposed robot passes closer to the positive person "
                                     f"({pid}) than Lu & Smart", ["mood", "lu_smart"],
                            _paper_text(experiment, [("mood", pid), ("lu_smart", pid)]), closer))

    negatives = [p["id"] for p in people if p["mood"] == "negative"]
    if negatives and len(people) > len(negatives):
        def similar() -> tuple[bool, str]:
            diff = {p["id"]: m.mean("mood", f"d_min[{p['id']}]")
                    - m.mean("lu_smart", f"d_min[{p['id']}]") for p in people}
            others = [pid for pid in diff if pid not in negatives]
            ok = (all(abs(diff[o]) <= SIMILAR_D_MIN for o in others)
                  and all(abs(diff[n]) > max(abs(diff[o]) for o in others) for n in negatives))
            listed = ", ".join(f"{pid} {d:+.2f} m" for pid, d in diff.items())
            return ok, (f"d_min proposed - Lu & Smart: {listed} (alike: others within "
                        f"{SIMILAR_D_MIN:.2f} m and the largest at the negative person)")

        paper_diffs = []
        for p in people:
            a, b = _paper_d_min(experiment, "mood", p["id"]), _paper_d_min(experiment, "lu_smart",
                                                                         p["id"])
            if a is not None and b is not None:
                paper_diffs.append(f"{p['id']} {a - b:+.2f} m")
        found.append(_judge(name, m, "Lu & Smart and the proposed method behave alike except near "
                                     "the negative person", ["mood", "lu_smart"],
                            ", ".join(paper_diffs), similar))

    def longer() -> tuple[bool, str]:
        mood, ros = m.mean("mood", "d_t"), m.mean("default", "d_t")
        return mood > ros, f"d_t mean {mood:.2f} vs {ros:.2f} m ({(mood / ros - 1) * 100:+.1f} %)"

    ref = (experiment.get("paper_reference") or {}).get("figures", {})
    paper_dt = ""
    if "d_t" in ref.get("mood", {}) and "d_t" in ref.get("default", {}):
        a, b = ref["mood"]["d_t"]["mean"], ref["default"]["d_t"]["mean"]
        paper_dt = f"d_t {a:g} vs {b:g} ({(a / b - 1) * 100:+.1f} %)"
    found.append(_judge(name, m, "the proposed path is longer than ROS default's",
                        ["mood", "default"], paper_dt, longer))
    return found


def all_findings(results: Mapping[str, Any]) -> list[Finding]:
    """The findings of every experiment that the paper's claims apply to."""
    return [f for name, e in results["experiments"].items() if e.get("paper")
            for f in paper_findings(name, e)]
