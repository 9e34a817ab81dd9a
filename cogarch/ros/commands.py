"""``cogarch replay``: a robot's bag through the people and navigation skills."""

from __future__ import annotations

import argparse

from cogarch.ros.replay import ReplayTopics

_TOPIC_OPTIONS = {"scan": "laser scans (sensor_msgs/LaserScan)",
                  "odom": "odometry (nav_msgs/Odometry), used when tf has no odom -> base",
                  "tf": "transforms (tf2_msgs/TFMessage)", "tf_static": "static transforms",
                  "map": "the map (nav_msgs/OccupancyGrid)",
                  "image": "camera images (sensor_msgs/Image or CompressedImage)",
                  "depth": "depth registered to the images (16UC1 mm or 32FC1 m)",
                  "camera_info": "the depth-registered camera's sensor_msgs/CameraInfo"}


def register_replay(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "replay", help="replay a ROS bag (ROS 2 MCAP/sqlite3, ROS 1 .bag) through the people "
                       "detector, tracker and costmaps",
        description="Read a ROS 2 bag (MCAP or rosbag2 sqlite3 directory) or a ROS 1 .bag, "
                    "run the camera people pipeline (when it has images and depth), the "
                    "people tracker and the costmap layers on it, and write a new ROS 2 bag "
                    "(the original topics plus /people and both costmaps), trajectory.png "
                    "and summary.json. Needs pip install 'cogarch[ros]' (and the vision "
                    "models, 'cogarch models fetch', for images).")
    parser.add_argument("bag", help="the bag: a .mcap, a rosbag2 directory or a ROS 1 .bag")
    parser.add_argument("--out", default="out/replay", help="output directory")
    parser.add_argument("--method", default="mood",
                        help="the costmaps' people layer: mood (default), lu_smart or default")
    parser.add_argument("--base-frame", default="base_link", help="the robot's base frame")
    parser.add_argument("--no-people-detection", action="store_true",
                        help="copy camera images but do not run the people pipeline on them")
    parser.add_argument("--models-dir", default=None,
                        help="the vision models cache (default $COGARCH_MODELS_DIR or "
                             "~/.cache/cogarch/models)")
    defaults = ReplayTopics()
    for key, what in _TOPIC_OPTIONS.items():
        parser.add_argument(f"--{key.replace('_', '-')}-topic", default=getattr(defaults, key),
                            metavar="TOPIC", help=f"{what} (default {getattr(defaults, key)})")
    parser.set_defaults(handler=_run)


def _run(args: argparse.Namespace) -> int:
    from cogarch.errors import ConfigError, closest
    from cogarch.ros.replay import replay_bag
    from cogarch.tier4_skills.navigation.config import SOCIAL_MODES

    if args.method not in SOCIAL_MODES:
        raise ConfigError(f"unknown method {args.method!r}{closest(args.method, SOCIAL_MODES)}; "
                          f"expected one of {', '.join(SOCIAL_MODES)}", key="--method")
    topics = ReplayTopics(**{key: getattr(args, f"{key}_topic") for key in _TOPIC_OPTIONS})
    result = replay_bag(args.bag, args.out, topics=topics, method=args.method,
                        base_frame=args.base_frame,
                        detect_people=not args.no_people_detection,
                        models_dir=args.models_dir)
    s = result.summary
    print(f"replayed {s['duration_s']:.1f} s of {args.bag}: {s['people_seen']} people tracked, "
          f"{s['camera_frames_processed']} camera frames, robot moved "
          f"{s['robot_distance_m']:.1f} m")
    if s["topics_not_copied"]:
        for topic, why in s["topics_not_copied"].items():
            print(f"  not copied: {topic}: {why}")
    for path in result.files.values():
        print(f"wrote {path}")
    return 0
