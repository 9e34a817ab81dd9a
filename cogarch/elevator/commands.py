"""``cogarch run``: run a challenge (the SciRoc elevator) on the simulator and score it."""

from __future__ import annotations

import argparse


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "run", help="run a challenge directory (e.g. examples/elevator_challenge) and score it")
    parser.add_argument("challenge", help="a challenge directory with config.yaml (or the file)")
    parser.add_argument("--seed", type=int, default=0,
                        help="varies people, moods and noise; the same seed gives the same run")
    parser.add_argument("--out", default=None,
                        help="directory for report.json, trajectory.png, graph.png, transcript.txt")
    parser.add_argument("--fault", action="append", default=[], metavar="NAME",
                        help="inject a fault variant (repeatable): doors_stay_closed, "
                             "door_blocked, no_press, no_answer")
    parser.add_argument("--quiet", action="store_true", help="no live progress or score table")
    parser.add_argument("--split", action="store_true",
                        help="run the people detector in a second process (zenoh, loopback), "
                             "in lockstep: same score as in one process")
    # The helpful world stays the default until the less helpful one meets its success target
    # (examples/elevator_challenge/README.md gives both worlds' measured rates).
    parser.add_argument("--world", choices=("helpful", "less_helpful"), default="helpful",
                        help="helpful (default): fixed answers, always right, perfect moods; "
                             "less_helpful: varied and sometimes wrong answers, misread moods, "
                             "riders anywhere (see the challenge's README for both rates)")
    from cogarch.ros.options import add_ros_arguments

    add_ros_arguments(parser)
    parser.set_defaults(handler=_run)


def _run(args: argparse.Namespace) -> int:
    from cogarch.elevator.run import main_run
    from cogarch.ros.options import ros_options
    from cogarch.user_files import check_output_folder

    if args.out:
        check_output_folder(args.out)  # before the run, not after it
    return main_run(args.challenge, args.seed, args.out, tuple(args.fault), quiet=args.quiet,
                    split=args.split, world=args.world, ros=ros_options(args))
