"""Run the benchmarks: prints one table and writes JSON.

Usage: python benchmarks/run.py [--only NAME ...] [--quick] [--out DIR]

Each benchmark module in BENCHMARKS exposes ``run(quick: bool) -> list[dict]`` whose rows have
``benchmark``, ``measured``, ``unit``, ``target`` (text), ``passed`` (bool) and optionally
``reference`` (a figure measured in the same run, since this machine is shared and noisy).
"""

from __future__ import annotations

import argparse
import importlib
import json
import platform
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

#: Benchmark modules, in the order they run.
BENCHMARKS = [
    "bench_runtime",
    "bench_navigation",
    "bench_perception",
    "bench_people_distance",
    "bench_people_video",
    "bench_transport",
    "bench_fsm",
    "bench_sim",
    "bench_planner",
    "bench_portfolio",
    "bench_executive",
    "bench_simulation",
    "bench_elevator",
    "bench_ros",
    "bench_ros2",
    "bench_sim_camera",
]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", nargs="*", help="run only these modules (e.g. bench_runtime)")
    parser.add_argument("--quick", action="store_true", help="fewer repetitions (smoke run)")
    parser.add_argument("--out", default="out/benchmarks", help="directory for results.json")
    args = parser.parse_args(argv)
    names = args.only or BENCHMARKS
    unknown = [n for n in names if n not in BENCHMARKS]
    if unknown:
        parser.error(f"unknown benchmark module(s) {unknown}; known: {BENCHMARKS}")
    rows: list[dict] = []
    for name in names:
        started = time.perf_counter()
        print(f"== {name}", flush=True)
        module = importlib.import_module(name)
        for row in module.run(quick=args.quick):
            row = {"module": name, **row}
            rows.append(row)
            print(_format_row(row), flush=True)
        print(f"   ({time.perf_counter() - started:.1f} s)", flush=True)
    print()
    print(_table(rows))
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "results.json").write_text(json.dumps(
        {"machine": {"python": platform.python_version(), "platform": platform.platform()},
         "rows": rows}, indent=2))
    print(f"\nwrote {out / 'results.json'}")
    return 0 if all(r.get("passed", True) for r in rows) else 1


def _format_row(row: dict) -> str:
    mark = "ok  " if row.get("passed", True) else "MISS"
    ref = f"  [reference: {row['reference']}]" if row.get("reference") else ""
    return f"   {mark} {row['benchmark']}: {row['measured']:.4g} {row['unit']} (target {row['target']}){ref}"


def _table(rows: list[dict]) -> str:
    header = ("| benchmark | measured | target | reference | ok |\n"
              "|---|---|---|---|---|")
    lines = [header]
    for r in rows:
        lines.append(f"| {r['benchmark']} | {r['measured']:.4g} {r['unit']} | {r['target']} | "
                     f"{r.get('reference', '')} | {'yes' if r.get('passed', True) else 'NO'} |")
    return "\n".join(lines)


if __name__ == "__main__":
    sys.exit(main())
