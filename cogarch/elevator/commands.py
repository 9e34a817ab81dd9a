"""``cogarch run``: run a challenge (the SciRoc elevator) on the simulator and score it."""

from __future__ import annotations

import argparse


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "run", help="run a challenge directory (e.g. examples/elevator_challenge) and score it")
    parser.add_argument("challenge", help="a challenge directory with config.yaml (or the file)")
    parser.add_argument("--seed", type=int, default=None,
                        help="varies people, moods and noise; the same seed gives the same run "
                             "(default 0; with --robot ros2/ros1 the served simulator's)")
    parser.add_argument("--out", default=None,
                        help="directory for report.json, trajectory.png, graph.png, transcript.txt")
    parser.add_argument("--fault", action="append", default=[], metavar="NAME",
                        help="inject a fault variant (repeatable): doors_stay_closed, "
                             "door_blocked, no_press, no_answer")
    parser.add_argument("--quiet", action="store_true", help="no live progress or score table")
    parser.add_argument("--split", action="store_true",
                        help="run the people detector in a second process (zenoh: loopback, or the "
                             "config's transport: section), "
                             "in lockstep: same score as in one process")
    # The helpful world stays the default until the less helpful one meets its success target
    # (examples/elevator_challenge/README.md gives both worlds' measured rates).
    parser.add_argument("--world", choices=("helpful", "less_helpful"), default="helpful",
                        help="helpful (default): fixed answers, always right, perfect moods; "
                             "less_helpful: varied and sometimes wrong answers, misread moods, "
                             "riders anywhere (see the challenge's README for both rates)")
    from cogarch.ros.options import add_ros_arguments

    add_ros_arguments(parser)
    from cogarch.ros.robot_link import add_adapter_arguments

    # The mission on a robot reached over ROS (the challenge served by cogarch sim DIR --ros2).
    add_adapter_arguments(parser, flag="--robot")
    parser.set_defaults(handler=_run)


def _run(args: argparse.Namespace) -> int:
    from cogarch.elevator.run import main_run
    from cogarch.ros.options import ros_options
    from cogarch.user_files import check_output_folder

    from cogarch.ros.robot_link import robot_link

    if args.out:
        check_output_folder(args.out)  # before the run, not after it
    link = robot_link(args)
    if link is not None:
        from cogarch.elevator.remote import main_run_on_robot
        from cogarch.errors import ConfigError

        # The people, the seed and the faults are the served simulator's, not the mission's.
        given = [flag for flag, used in (("--seed", args.seed is not None),
                                         ("--fault", bool(args.fault)),
                                         ("--world", args.world != "helpful"),
                                         ("--split", args.split)) if used]
        if given:
            raise ConfigError(f"{', '.join(given)}: the world is the robot's with --robot "
                              f"{link.kind} (give them to cogarch sim DIR --{link.kind})",
                              key=given[0])
        return main_run_on_robot(args.challenge, link, args.out, quiet=args.quiet,
                                 ros=ros_options(args))
    args.seed = 0 if args.seed is None else args.seed
    return main_run(args.challenge, args.seed, args.out, tuple(args.fault), quiet=args.quiet,
                    split=args.split, world=args.world, ros=ros_options(args))
