"""Write driverlog problems of a chosen size (deterministic for a seed).

    python tests/data/pddl_constructs/make_driverlog.py 60 8 8 72 0 > driverlog_large.pddl

Arguments: road locations, drivers, trucks, packages, seed. Road locations form a ring with
random chords (links, both ways); every neighbouring pair of road locations has a footpath
location between them (paths, both ways), as IPC driverlog instances do.
"""

from __future__ import annotations

import random
import sys


def problem(locations: int, drivers: int, trucks: int, packages: int, seed: int) -> str:
    rng = random.Random(seed)
    roads = [f"s{i}" for i in range(locations)]
    links = {(roads[i], roads[(i + 1) % locations]) for i in range(locations)}
    for _ in range(locations // 2):
        a, b = rng.sample(roads, 2)
        links.add((a, b))
    links |= {(b, a) for a, b in links}
    footpaths, paths = [], set()
    for i in range(locations):
        p = f"p{i}_{(i + 1) % locations}"
        footpaths.append(p)
        for road in (roads[i], roads[(i + 1) % locations]):
            paths |= {(road, p), (p, road)}
    names = {"driver": [f"driver{i}" for i in range(drivers)],
             "truck": [f"truck{i}" for i in range(trucks)],
             "package": [f"package{i}" for i in range(packages)]}
    init = [f"(link {a} {b})" for a, b in sorted(links)]
    init += [f"(path {a} {b})" for a, b in sorted(paths)]
    init += [f"(at {d} {rng.choice(roads)})" for d in names["driver"]]
    for t in names["truck"]:
        init += [f"(at {t} {rng.choice(roads)})", f"(empty {t})"]
    init += [f"(at {p} {rng.choice(roads)})" for p in names["package"]]
    goal = [f"(at {p} {rng.choice(roads)})" for p in names["package"]]
    goal += [f"(at {d} {rng.choice(roads)})" for d in names["driver"][: drivers // 2]]
    objects = [f"    {' '.join(roads + footpaths)} - location"]
    objects += [f"    {' '.join(v)} - {k}" for k, v in names.items()]
    return ("; Made by make_driverlog.py " + " ".join(map(str, (locations, drivers, trucks,
                                                               packages, seed))) + "\n"
            f"(define (problem driverlog_{locations}_{packages}_{seed})\n  (:domain driverlog)\n"
            "  (:objects\n" + "\n".join(objects) + "\n  )\n  (:init\n    "
            + "\n    ".join(init) + "\n  )\n  (:goal (and\n    " + "\n    ".join(goal)
            + "\n  ))\n)\n")


if __name__ == "__main__":
    sys.stdout.write(problem(*(int(a) for a in sys.argv[1:6])))
