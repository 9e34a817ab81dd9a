"""``cogarch mission``: run a mission YAML on a simulator scenario and print its event log."""

from __future__ import annotations

import argparse


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "mission", help="run a mission on a simulator scenario (all four tiers)",
        description="Load the mission and its domain fragments, put the scenario's robot and "
                    "waypoints into the knowledge base, run the mission on the simulator and "
                    "print the event log and the timeline. Exit 0 when the mission's outcome "
                    "is 'succeeded', 1 when it is not, 2 on invalid input (found before "
                    "anything runs: an unknown object in a goal, a PDDL action a state may "
                    "trigger that no component performs, a bad option).")
    parser.add_argument("mission", help="the mission YAML file")
    parser.add_argument("--scenario", required=True, help="the simulator scenario YAML file")
    parser.add_argument("--seed", type=int, default=None,
                        help="the world's seed (default: the scenario's)")
    parser.add_argument("--out", default=None,
                        help="directory for events.txt, transcript.txt, summary.json, "
                             "metrics.json, trace.json, trajectory.png")
    parser.add_argument("--time-limit", type=float, default=None, metavar="S",
                        help="simulated seconds (default: the scenario's simulation.duration, "
                             "else 300)")
    parser.add_argument("--robot", default="tiago",
                        help="the robot's instance name in the knowledge base (default tiago)")
    parser.add_argument("--problem", default=None, metavar="PDDL",
                        help="extra objects and facts (a PDDL problem) for the knowledge base")
    parser.add_argument("--navigation", default=None, metavar="YAML",
                        help="navigation parameters (Nav2 names, as the elevator challenge's "
                             "navigation.yaml) over the defaults; overrides the mission's "
                             "'navigation:'")
    parser.add_argument("--max-replans", type=int, default=5, metavar="N",
                        help="replans the executive may make after failures (default 5)")
    parser.add_argument("--gif", action="store_true",
                        help="also write run.gif, an animation of the run (needs --out)")
    parser.add_argument("--quiet", action="store_true", help="only the final outcome line")
    from cogarch.ros.options import add_ros_arguments

    add_ros_arguments(parser)
    from cogarch.ros.robot_link import add_adapter_arguments

    # --adapter, not --robot: here --robot is the robot's instance name in the knowledge base.
    add_adapter_arguments(parser)
    parser.set_defaults(handler=_run)


def _run(args: argparse.Namespace) -> int:
    from cogarch.mission_runner import main_mission
    from cogarch.ros.options import ros_options
    from cogarch.ros.robot_link import robot_link
    from cogarch.user_files import check_output_folder

    if args.out:
        check_output_folder(args.out)  # before the run, not after it
    return main_mission(args.mission, args.scenario, args.seed, args.out, args.time_limit,
                        args.robot, args.problem, args.quiet, navigation=args.navigation,
                        max_replans=args.max_replans, gif=args.gif, ros=ros_options(args),
                        link=robot_link(args))
