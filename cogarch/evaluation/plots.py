"""Path plots in the style of the paper's Figures 9 and 10, and run animations."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from cogarch.evaluation.metrics import PERSONAL_ZONE_RADIUS

#: Zone colour per mood: the paper's traffic-light reading of a person.
MOOD_COLOURS = {"negative": "#d62728", "neutral": "#e0a800", "positive": "#2ca02c"}

#: Line style per navigation method.
METHOD_STYLES: dict[str, dict[str, Any]] = {
    "default": {"color": "#1f1f1f", "linestyle": "--", "label": "ROS default (inflation)"},
    "lu_smart": {"color": "#1f77b4", "linestyle": "-.", "label": "Lu & Smart proxemic layer"},
    "mood": {"color": "#9467bd", "linestyle": "-", "label": "mood-adaptive social layer"},
}


@dataclass(frozen=True)
class MapImage:
    """An occupancy grid to draw under the paths (row 0 at the bottom, as in ROS)."""

    occupied: np.ndarray
    bounds: tuple[float, float, float, float]  # xmin, ymin, xmax, ymax

    @classmethod
    def of(cls, floor_plan: Any) -> MapImage:
        """From anything with ``occupied`` and ``bounds`` (the simulator's FloorPlan)."""
        return cls(np.asarray(floor_plan.occupied, dtype=bool), tuple(floor_plan.bounds))


@dataclass(frozen=True)
class PersonMark:
    """A person as drawn: where they stood (or walked) and their mood."""

    id: str
    x: float
    y: float
    mood: str
    path: np.ndarray | None = None  # (N, 2) for people who walk


def _pyplot():  # type: ignore[no-untyped-def]
    import matplotlib

    matplotlib.use("Agg")  # files only; never open a window from a batch run
    import matplotlib.pyplot as plt

    return plt


def draw_scene(ax: Any, world_map: MapImage, people: Sequence[PersonMark],
               waypoints: Sequence[tuple[float, float]],
               waypoint_names: Sequence[str] | None = None) -> None:
    """Map, people with their mood-coloured personal zones, and waypoints (numbered, or
    labelled with ``waypoint_names``)."""
    xmin, ymin, xmax, ymax = world_map.bounds
    ax.imshow(world_map.occupied, origin="lower", extent=(xmin, xmax, ymin, ymax),
              cmap="Greys", vmin=0, vmax=1.4, interpolation="nearest")
    for person in people:
        _draw_person(ax, person, None, trail_alpha=0.6)
    for k, (wx, wy) in enumerate(waypoints, start=1):
        ax.plot(wx, wy, marker="*", color="#ff7f0e", ms=12, mec="k", mew=0.5)
        label = waypoint_names[k - 1] if waypoint_names is not None else str(k)
        ax.annotate(label, (wx, wy), fontsize=8 if waypoint_names is not None else 9,
                    fontweight="bold", xytext=(6, -12), textcoords="offset points")
    ax.set_xlim(xmin, xmax)  # zones drawn past the walls must not grow the axes
    ax.set_ylim(ymin, ymax)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def plot_paths(out: str | Path, world_map: MapImage, people: Sequence[PersonMark],
               waypoints: Sequence[tuple[float, float]], paths: Mapping[str, np.ndarray],
               title: str, start: tuple[float, float] | None = None,
               view: tuple[float, float, float, float] | None = None,
               waypoint_names: Sequence[str] | None = None) -> Path:
    """One path per method over the scene, saved as a PNG (the paper's Figures 9 and 10).

    Args:
        paths: method name -> (N, 2) robot positions.
        view: (xmin, ymin, xmax, ymax) to zoom on; the whole map by default.
        waypoint_names: label the waypoints by name instead of their number.
    """
    plt = _pyplot()
    xmin, ymin, xmax, ymax = view or world_map.bounds
    # Follow the map's shape so a corridor is not drawn as a strip in a square of white.
    height = min(max(7.0 * (ymax - ymin) / max(xmax - xmin, 1e-9) + 1.2, 3.0), 9.0)
    fig, ax = plt.subplots(figsize=(7, height), dpi=120)
    draw_scene(ax, world_map, people, waypoints, waypoint_names)
    for method, xy in paths.items():
        style = METHOD_STYLES.get(method, {"label": method})
        ax.plot(xy[:, 0], xy[:, 1], lw=1.8, **style)
    if start is not None:
        ax.plot(*start, marker="o", color="k", ms=6, label="start")
    if view is not None:
        ax.set_xlim(view[0], view[2])
        ax.set_ylim(view[1], view[3])
    ax.set_title(title, fontsize=10)
    ax.legend(loc="best", fontsize=7, framealpha=0.85)
    fig.tight_layout()
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out)
    plt.close(fig)
    return out


def animate_run(out: str | Path, world_map: MapImage, robot_xy: np.ndarray, times: np.ndarray,
                people: Sequence[PersonMark], people_xy: Sequence[np.ndarray],
                waypoints: Sequence[tuple[float, float]], robot_radius: float,
                fps: int = 10, speedup: float = 4.0) -> Path:
    """A GIF of one run: the robot and the people moving over the scene.

    Args:
        robot_xy, times: (N, 2) robot positions and their times.
        people_xy: per person, (N, 2) positions at ``times``.
        speedup: simulated seconds per real second of the GIF.
    """
    from matplotlib.animation import FuncAnimation, PillowWriter
    from matplotlib.patches import Circle

    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6, 5.5), dpi=80)
    draw_scene(ax, world_map, [PersonMark(p.id, p.x, p.y, p.mood) for p in people], waypoints)
    frame_times = np.arange(times[0], times[-1], speedup / fps)
    idx = np.clip(np.searchsorted(times, frame_times), 0, len(times) - 1)
    trail, = ax.plot([], [], color=METHOD_STYLES["mood"]["color"], lw=1.5)
    body = Circle(tuple(robot_xy[0]), robot_radius, color="#1f77b4")
    ax.add_patch(body)
    zones = []
    for person in people:
        colour = MOOD_COLOURS.get(person.mood, "#7f7f7f")
        zone = Circle((person.x, person.y), PERSONAL_ZONE_RADIUS.get(person.mood, 0.9),
                      facecolor=colour, alpha=0.25, edgecolor=colour)
        ax.add_patch(zone)
        zones.append(zone)
    label = ax.text(0.02, 0.97, "", transform=ax.transAxes, va="top", fontsize=8)

    def update(k: int) -> list[Any]:
        i = idx[k]
        trail.set_data(robot_xy[: i + 1, 0], robot_xy[: i + 1, 1])
        body.center = tuple(robot_xy[i])
        for zone, xy in zip(zones, people_xy):
            zone.center = tuple(xy[i])
        label.set_text(f"t = {times[i]:.1f} s")
        return [trail, body, label, *zones]

    animation = FuncAnimation(fig, update, frames=len(frame_times), blit=False)
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    animation.save(out, writer=PillowWriter(fps=fps))
    plt.close(fig)
    return out


# ------------------------------------------------------------------------------ one world run
@dataclass(frozen=True)
class _Tracks:
    """A world's history as arrays, read once per picture (a run has thousands of steps)."""

    t: np.ndarray  # (N,)
    robot: np.ndarray  # (N, 2)
    robot_floor: np.ndarray  # (N,), NaN where the robot's record has no floor
    people: np.ndarray  # (N, P, 3): x, y, floor

    @classmethod
    def of(cls, world: Any) -> _Tracks:
        history = world.history
        n, p = len(history), len(world.people)
        people = np.array([[(q.x, q.y, q.floor) for q in s.people[:p]] for s in history],
                          dtype=float).reshape(n, p, 3)
        return cls(np.array([s.t for s in history], dtype=float),
                   np.array([s.robot[:2] for s in history], dtype=float).reshape(n, 2),
                   np.array([s.robot[5] if len(s.robot) > 5 else np.nan for s in history],
                            dtype=float), people)


def nearest_approach(world: Any, floor: int | None = None,
                     tracks: _Tracks | None = None) -> dict[str, dict[str, Any]]:
    """Per person, where they were when the robot's centre came nearest to theirs (the
    ``d_min`` of docs/metrics.md, centre to centre, over the samples both were on ``floor``
    or on the same floor): ``{"t", "x", "y", "mood", "d"}``. The first such sample wins a tie."""
    tracks = tracks or _Tracks.of(world)
    out: dict[str, dict[str, Any]] = {}
    for i, person in enumerate(world.people):
        x, y, on = tracks.people[:, i, 0], tracks.people[:, i, 1], tracks.people[:, i, 2]
        together = (on == tracks.robot_floor) | np.isnan(tracks.robot_floor)
        if floor is not None:
            together &= on == floor
        if not together.any():
            continue
        d = np.where(together, np.hypot(x - tracks.robot[:, 0], y - tracks.robot[:, 1]),
                     np.inf)
        k = int(np.argmin(d))
        out[person.id] = {"t": float(tracks.t[k]), "x": float(x[k]), "y": float(y[k]),
                          "mood": world.history[k].people[i].mood, "d": float(d[k])}
    return out


def world_marks(world: Any, floor: int | None = None,
                tracks: _Tracks | None = None) -> list[PersonMark]:
    """Each person drawn where they were when the robot came nearest (with that moment's
    mood), and their trail on ``floor`` (all floors when None)."""
    tracks = tracks or _Tracks.of(world)
    nearest = nearest_approach(world, floor, tracks)
    marks = []
    for i, person in enumerate(world.people):
        xy = tracks.people[:, i, :2]
        if floor is not None:
            xy = xy[tracks.people[:, i, 2] == floor]
        if len(xy) == 0:
            continue
        moved = len(xy) > 1 and float(np.ptp(xy, axis=0).max()) > 0.2
        at = nearest.get(person.id)
        if at is None:  # never on the robot's floor: where they were last
            final = world.history[-1].people[i]
            at = {"x": final.x, "y": final.y, "mood": final.mood}
        marks.append(PersonMark(person.id, at["x"], at["y"], at["mood"],
                                xy if moved else None))
    return marks


#: draw_world_run's margins in inches (fixed: matplotlib's tight layout measured every label
#: once more, a third of the picture's time; the panels are maps of one aspect anyway).
_RUN_MARGINS = {"left": 0.62, "right": 0.15, "bottom": 0.5, "top": 0.62, "between": 0.7}


def draw_world_run(world: Any, out: str | Path, title: str) -> Path:
    """The run of a simulated world as a picture: one panel per floor the robot was on, the
    map, the waypoints by name, the robot's path, each person's faint trail and personal zone
    where the person was when the robot came nearest, labelled with that distance (the
    metrics' d_min, centre to centre)."""
    plt = _pyplot()
    history = world.history
    tracks = _Tracks.of(world)
    floors = sorted({s.robot[5] for s in history}) if history else [0]
    width, height = 6.5 * len(floors), 5.2
    fig, axes = plt.subplots(1, len(floors), figsize=(width, height), dpi=110, squeeze=False)
    m = _RUN_MARGINS
    panel = (width - m["left"] - m["right"] - m["between"] * (len(floors) - 1)) / len(floors)
    fig.subplots_adjust(left=m["left"] / width, right=1 - m["right"] / width,
                        bottom=m["bottom"] / height, top=1 - m["top"] / height,
                        wspace=m["between"] / panel)
    image = MapImage.of(world.floor_plan)
    names = list(world.waypoints)
    waypoints = [(x, y) for x, y, _ in world.waypoints.values()]
    for ax, floor in zip(axes[0], floors):
        marks = world_marks(world, floor, tracks)
        draw_scene(ax, image, [], waypoints, names)
        nearest = nearest_approach(world, floor, tracks)
        for mark in marks:
            _draw_person(ax, mark, nearest.get(mark.id))
        on_floor = tracks.robot_floor == floor
        xy = np.where(on_floor[:, None], tracks.robot, np.nan)
        ax.plot(xy[:, 0], xy[:, 1], color="#1f77b4", lw=1.8, label="robot")
        for mark in marks:
            at = nearest.get(mark.id)
            if at is not None:  # where the robot was at its nearest to this person
                k = int(np.argmin(np.abs(tracks.t - at["t"])))
                ax.plot([tracks.robot[k, 0], at["x"]], [tracks.robot[k, 1], at["y"]],
                        color="#555555", lw=0.7, ls=":")
        if len(floors) > 1:
            ax.set_title(f"floor {floor}", fontsize=10)
        ax.legend(loc="upper right", fontsize=7)
    fig.suptitle(title + "\n(zones: where each person was when the robot came nearest)",
                 fontsize=10)
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out)
    plt.close(fig)
    return out


def _draw_person(ax: Any, person: PersonMark, nearest: dict[str, Any] | None,
                 trail_alpha: float = 0.3) -> None:
    """One person: their trail, mood-coloured personal zone, body and label (with the
    nearest approach when ``nearest`` is given)."""
    from matplotlib.patches import Circle

    colour = MOOD_COLOURS.get(person.mood, "#7f7f7f")
    radius = PERSONAL_ZONE_RADIUS.get(person.mood, 0.9)
    if person.path is not None and len(person.path) > 1:
        ax.plot(person.path[:, 0], person.path[:, 1], color=colour, lw=0.8, alpha=trail_alpha)
    ax.add_patch(Circle((person.x, person.y), radius, facecolor=colour, alpha=0.18,
                        edgecolor=colour, lw=1.0))
    ax.add_patch(Circle((person.x, person.y), 0.22, color=colour))
    text = f"{person.id}\n{person.mood}"
    if nearest is not None:
        text += f"\nd_min {nearest['d']:.2f} m at {nearest['t']:.0f} s"
    ax.annotate(text, (person.x, person.y), fontsize=7, ha="center", va="bottom",
                xytext=(0, 9), textcoords="offset points")


def animate_world_run(world: Any, out: str | Path, fps: int = 10,
                      speedup: float = 4.0) -> Path:
    """A GIF of a simulated world's run on the robot's first floor (:func:`animate_run`)."""
    history = world.history
    times = np.array([s.t for s in history])
    robot_xy = np.array([(s.robot[0], s.robot[1]) for s in history]).reshape(-1, 2)
    marks = [PersonMark(p.id, p.x, p.y, p.mood) for p in world.people]
    people_xy = [np.array([(s.people[i].x, s.people[i].y) for s in history]).reshape(-1, 2)
                 for i in range(len(world.people))]
    waypoints = [(x, y) for x, y, _ in world.waypoints.values()]
    return animate_run(out, MapImage.of(world.floor_plan), robot_xy, times, marks, people_xy,
                       waypoints, world.robot.radius, fps=fps, speedup=speedup)


@dataclass(frozen=True)
class MarginBar:
    """One person's d_min - R per method: measured (mean, std) and the paper's mean."""

    label: str
    measured: Mapping[str, tuple[float, float]]
    paper: Mapping[str, float]


def plot_margins(out: str | Path, panels: Sequence[tuple[str, Sequence[MarginBar]]]) -> Path:
    """How far outside (> 0) or inside (< 0) each personal zone the robot came, per method.

    One panel per experiment, one group of bars per person; a bar is the mean d_min - R over
    seeds with its std, a black diamond the paper's value where the paper reports one.
    """
    plt = _pyplot()
    fig, axes = plt.subplots(1, len(panels), figsize=(5.2 * len(panels), 4.2), dpi=120,
                             squeeze=False)
    for ax, (title, people) in zip(axes[0], panels):
        methods = [m for m in METHOD_STYLES if any(m in p.measured for p in people)]
        width = 0.8 / max(len(methods), 1)
        for i, method in enumerate(methods):
            style = METHOD_STYLES[method]
            xs = [k + (i - (len(methods) - 1) / 2) * width for k in range(len(people))]
            means = [p.measured.get(method, (np.nan, 0.0))[0] for p in people]
            stds = [p.measured.get(method, (np.nan, 0.0))[1] for p in people]
            ax.bar(xs, means, width * 0.9, yerr=stds, capsize=2, color=style.get("color"),
                   label=style.get("label", method), alpha=0.85)
            paper = [(x, p.paper[method]) for x, p in zip(xs, people) if method in p.paper]
            if paper:
                ax.plot([x for x, _ in paper], [v for _, v in paper], "kD", ms=5,
                        label="paper" if i == 0 else None)
        ax.axhline(0.0, color="k", lw=0.8)
        ax.set_xticks(range(len(people)), [p.label for p in people], fontsize=8)
        ax.set_ylabel("d_min - R (m): < 0 inside the personal zone")
        ax.set_title(title, fontsize=9)
    seen: dict[str, Any] = {}
    for ax in axes[0]:
        for handle, label in zip(*ax.get_legend_handles_labels()):
            seen.setdefault(label, handle)
    # One legend under the panels, where it hides no bar or marker.
    fig.legend(list(seen.values()), list(seen.keys()), loc="lower center", ncol=len(seen),
               fontsize=7, frameon=False)
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out)
    plt.close(fig)
    return out
