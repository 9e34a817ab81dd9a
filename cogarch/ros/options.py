"""The ``--record`` / ``--live`` / ``--live-port`` / ``--realtime`` options the run commands share."""

from __future__ import annotations

import argparse
from typing import Any

from cogarch.ros.session import DEFAULT_LIVE_HOST, DEFAULT_LIVE_PORT, RosOptions


def add_ros_arguments(parser: argparse.ArgumentParser, live: bool = True,
                      record_help: str | None = None) -> None:
    """Add the ROS options to a run command's parser."""
    group = parser.add_argument_group("ROS 2 (needs pip install 'cogarch[ros]')")
    group.add_argument("--record", default=None, metavar="FILE.mcap",
                       help=record_help or "record the run as a ROS 2 bag (MCAP, CDR): /tf, "
                       "/odom, /scan, /map, costmaps, /plan, /cmd_vel, /people, mission text")
    if not live:
        return
    group.add_argument("--live", action="store_true",
                       help="serve the same topics to Foxglove (WebSocket) while the run goes on")
    group.add_argument("--live-host", default=DEFAULT_LIVE_HOST, metavar="HOST",
                       help=f"address the live server listens on (default {DEFAULT_LIVE_HOST}, "
                            "this machine only; 0.0.0.0 for every interface)")
    group.add_argument("--live-port", type=int, default=DEFAULT_LIVE_PORT, metavar="PORT",
                       help=f"the live server's port (default {DEFAULT_LIVE_PORT}; 0: any free)")
    group.add_argument("--realtime", action="store_true",
                       help="slow the simulation to real time (to watch it live)")


def ros_options(args: argparse.Namespace) -> RosOptions | None:
    """The RosOptions the parsed arguments ask for (None: none).

    Raises:
        ConfigError: a port out of range, or ``--live-port`` without ``--live``.
    """
    from cogarch.errors import ConfigError

    live = bool(getattr(args, "live", False))
    port: Any = getattr(args, "live_port", DEFAULT_LIVE_PORT)
    if not 0 <= int(port) <= 65535:
        raise ConfigError(f"expected a port 0..65535, got {port}", key="--live-port")
    options = RosOptions(record=args.record, live=live,
                         live_host=getattr(args, "live_host", DEFAULT_LIVE_HOST),
                         live_port=int(port), realtime=bool(getattr(args, "realtime", False)))
    if args.record is not None and not str(args.record).endswith(".mcap"):
        raise ConfigError(f"the bag to record must be a .mcap file, got '{args.record}'",
                          key="--record")
    return options if options.active else None
