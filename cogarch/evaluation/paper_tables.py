"""The paper's own numbers: Tables 1 and 2 of Ginés et al. (2019), as mean and std.

Sensors 19(23):5189, Section 5.1. Table 1 is experiment 1 (two neutral people; the proposed
method against ROS's default navigation), Table 2 experiment 2 (a negative, a positive and a
neutral person; ROS default, Lu & Smart and the proposed method). The people are numbered as
in the paper; an experiment in ``experiments.yaml`` maps its own person ids onto these numbers
(``paper_people``) so that each figure lands in the right row.

What can and cannot be compared is said in :data:`COMPARABILITY`: the lab's geometry is not
published, so absolute distances and times only make sense as ratios between methods, while
d_min measured against each person's radius R (the margin d_min - R) is geometry-free.
"""

from __future__ import annotations

from dataclasses import dataclass

from cogarch.proxemics import PERSONAL_ZONE_RADIUS


@dataclass(frozen=True)
class PaperTable:
    """One of the paper's result tables.

    Attributes:
        name: ``table_1`` or ``table_2``.
        caption: what the table measures, in the paper's words.
        moods: the mood of the paper's person 1, 2, ... in order.
        figures: method -> metric -> (mean, std). Metric keys are the project's (``d_t``,
            ``tau``, ``psi``) and ``d_min[N]`` for the paper's person N (1-based).
    """

    name: str
    caption: str
    moods: tuple[str, ...]
    figures: dict[str, dict[str, tuple[float, float]]]

    @property
    def methods(self) -> tuple[str, ...]:
        return tuple(self.figures)

    def radius(self, person: int) -> float:
        """Personal-zone radius (m) of the paper's person ``person`` (1-based)."""
        return PERSONAL_ZONE_RADIUS[self.moods[person - 1]]


PAPER_TABLES: dict[str, PaperTable] = {
    "table_1": PaperTable(
        "table_1", "Table 1: experiment 1, two neutral people (proposed vs ROS)",
        ("neutral", "neutral"),
        {"default": {"d_t": (38.67, 2.52), "tau": (8.84, 0.23), "d_min[1]": (0.57, 0.02),
                     "d_min[2]": (0.51, 0.03), "psi": (15.57, 0.39)},
         "mood": {"d_t": (47.0, 2.65), "tau": (8.96, 0.58), "d_min[1]": (1.19, 0.14),
                  "d_min[2]": (1.05, 0.07), "psi": (0.0, 0.0)}}),
    "table_2": PaperTable(
        "table_2", "Table 2: experiment 2, negative / positive / neutral person",
        ("negative", "positive", "neutral"),
        {"default": {"d_t": (87.33, 2.69), "tau": (11.80, 0.42), "d_min[1]": (0.56, 0.04),
                     "d_min[2]": (0.48, 0.04), "d_min[3]": (0.52, 0.05),
                     "psi": (12.49, 8.99)},
         "lu_smart": {"d_t": (104.00, 7.94), "tau": (11.96, 0.65), "d_min[1]": (1.24, 0.04),
                      "d_min[2]": (1.10, 0.01), "d_min[3]": (1.08, 0.12),
                      "psi": (5.75, 9.96)},
         "mood": {"d_t": (107.00, 7.55), "tau": (12.58, 0.71), "d_min[1]": (1.62, 0.01),
                  "d_min[2]": (0.85, 0.04), "d_min[3]": (1.11, 0.05), "psi": (0.0, 0.0)}}),
}

#: Which columns compare directly and which only as ratios, and why (for the report).
COMPARABILITY = """\
- **d_min and the margin d_min - R compare directly**: both are distances from the person,
  whatever the room looks like.
- **Psi compares directly** as a percentage of the navigation time, though it depends on how
  much of the route passes near people, which the reconstructed geometry only approximates.
- **d_t and tau do not compare in absolute terms.** The lab's layout is not published (only
  figures of it), and the paper's columns look swapped or in other units: experiment 1's
  proposed robot would have covered 47 m in 8.96 s, 5.2 m/s for a robot driven at 0.3 m/s.
  Ratios between methods within one table do not depend on the units, so the report compares
  the ratio of each method's d_t and tau to ROS default's (if the two columns are swapped in
  the paper, the d_t ratio here is the paper's tau ratio and the other way round).
"""


def paper_figure(table: PaperTable, method: str, metric: str) -> tuple[float, float] | None:
    """The paper's (mean, std) of ``metric`` for ``method``, or None when it did not report it."""
    return table.figures.get(method, {}).get(metric)
