"""``cogarch costmap``: draw a map's global costmap with people's zones and a plan (for tuning)."""

from __future__ import annotations

import argparse
from pathlib import Path


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "costmap", help="draw the global costmap of a ROS map with people and a plan (PNG)")
    parser.add_argument("map_yaml", help="a ROS map_server YAML file")
    parser.add_argument("--config", help="navigation parameters YAML (over the defaults)")
    parser.add_argument("--mode", default=None,
                        help="social mode: default, lu_smart or mood (the config's by default)")
    parser.add_argument("--person", nargs=3, action="append", default=[],
                        metavar=("X", "Y", "MOOD"),
                        help="a still person at (X, Y) m with a mood; repeat for more")
    parser.add_argument("--plan", nargs=4, type=float, metavar=("X0", "Y0", "X1", "Y1"),
                        help="also plan from (X0, Y0) to (X1, Y1) and draw the path")
    parser.add_argument("--out", required=True, help="output PNG")
    parser.set_defaults(handler=_run)


def _run(args: argparse.Namespace) -> int:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from cogarch.errors import ConfigError
    from cogarch.tier4_skills.navigation.config import SOCIAL_MODES, default_config, load_config
    from cogarch.tier4_skills.navigation.occupancy_map import load_map
    from cogarch.tier4_skills.navigation.people import Person
    from cogarch.tier4_skills.navigation.proxemic_layer import ProxemicLayer
    from cogarch.tier4_skills.navigation.social_layer import SocialLayer
    from cogarch.observations import MOODS

    from cogarch.user_files import check_output_folder, check_writable

    if Path(args.out).is_dir():
        check_writable(args.out, "output PNG")  # names the folder given as the PNG
    check_output_folder(Path(args.out).parent)
    config = load_config(args.config) if args.config else default_config()
    mode = args.mode or config.social_mode
    if mode not in SOCIAL_MODES:
        raise ConfigError(f"unknown social mode {mode!r}; expected one of "
                          f"{', '.join(SOCIAL_MODES)}", key="--mode")
    people = []
    for i, (x, y, mood) in enumerate(args.person):
        if mood not in MOODS:
            raise ConfigError(f"unknown mood {mood!r}; expected one of {', '.join(MOODS)}",
                              key=f"--person[{i}]")
        try:
            person = Person(f"person_{i + 1}", float(x), float(y), mood=mood)
        except ValueError:
            raise ConfigError(f"X and Y must be numbers, got {x!r} {y!r}",
                              key=f"--person[{i}]") from None
        if person.problem() is not None:
            raise ConfigError(f"X and Y must be finite numbers, got {x!r} {y!r}",
                              key=f"--person[{i}]")
        people.append(person)
    occupancy = load_map(args.map_yaml)
    costmap = config.make_costmap("global_costmap", occupancy)
    for layer in costmap.layers:
        if isinstance(layer, SocialLayer):
            layer.enabled = mode == "mood"
        elif isinstance(layer, ProxemicLayer):
            layer.enabled = mode == "lu_smart"
        if isinstance(layer, (SocialLayer, ProxemicLayer)):
            layer.set_people(people)
    costmap.update(0.0, 0.0)
    master = costmap.master
    grid = master.grid
    counts = np.bincount(grid.ravel(), minlength=256)
    print(f"{occupancy.source}: {master.width} x {master.height} cells at {master.resolution} m, "
          f"mode {mode}, {len(people)} people")
    print(f"  free {counts[0]}, cost 1-252 {counts[1:253].sum()}, inscribed {counts[253]}, "
          f"lethal {counts[254]}, unknown {counts[255]}")
    path = None
    if args.plan:
        x0, y0, x1, y1 = args.plan
        result = config.make_global_planner().plan(master, (x0, y0), (x1, y1))
        if result.ok:
            path = np.asarray(result.path)
            length = float(np.hypot(*np.diff(path, axis=0).T).sum()) if len(path) > 1 else 0.0
            print(f"  plan: {length:.2f} m, cost {result.cost:.0f}, {result.expanded} cells expanded")
            for person in people:
                closest = float(np.hypot(path[:, 0] - person.x, path[:, 1] - person.y).min())
                print(f"    {person.id} ({person.mood}): closest approach {closest:.2f} m")
        else:
            print(f"  plan failed: {result.reason}")
    shown = np.ma.masked_equal(grid.astype(float), 255)
    figure, axes = plt.subplots(figsize=(7, 7 * master.height / max(master.width, 1)))
    extent = (master.origin_x, master.origin_x + master.size_m[0],
              master.origin_y, master.origin_y + master.size_m[1])
    image = axes.imshow(shown, origin="lower", extent=extent, cmap="viridis", vmin=0, vmax=254)
    figure.colorbar(image, ax=axes, label="cost (253 inscribed, 254 lethal)")
    for person in people:
        axes.plot(person.x, person.y, "r.", ms=6)
        if mode == "mood":
            radius = next(layer for layer in costmap.layers
                          if isinstance(layer, SocialLayer)).zone_radius(person)
            axes.add_patch(plt.Circle((person.x, person.y), radius, fill=False, color="r",
                                      ls="--", lw=0.8))
    if path is not None:
        axes.plot(path[:, 0], path[:, 1], "w-", lw=1.2)
    axes.set_xlabel("x (m)")
    axes.set_ylabel("y (m)")
    axes.set_title(f"{Path(args.map_yaml).name}: global costmap, mode {mode}")
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(out, dpi=120, bbox_inches="tight")
    plt.close(figure)
    print(f"wrote {out}")
    return 0 if path is not None or not args.plan else 1

