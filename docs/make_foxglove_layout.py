"""Write docs/foxglove_layout.json, the Foxglove layout for cogarch's ROS topics (see docs/ros.md).

Built with foxglove-sdk's layout classes so it follows Foxglove's own layout schema:
``PYTHONPATH=. python docs/make_foxglove_layout.py``.
"""

from __future__ import annotations

from pathlib import Path

import foxglove.layouts as fl

OUT = Path(__file__).resolve().parent / "foxglove_layout.json"


def _text(title: str, topic: str, size: float) -> fl.StackItem:
    """A Raw Messages panel showing a std_msgs/String topic's text."""
    return fl.StackItem(size=size, panel=fl.RawMessagesPanel(
        title=title, config=fl.RawMessagesConfig(topic_path=f"{topic}.data")))


def layout() -> fl.Layout:
    """3D (map, both costmaps, the scan, people's zones, the plan, following the robot) beside
    the mission's state, plan, dispatches and speech."""
    scene = fl.ThreeDeePanel(title="map, costmaps, people, plan", config=fl.ThreeDeeConfig(
        follow_tf="base_link", fixed_frame="map",
        topics={
            "/map": fl.BaseRendererRosOccupancyGridTopicSettings(visible=True, color_mode="map"),
            "/global_costmap/costmap": fl.BaseRendererRosOccupancyGridTopicSettings(
                visible=True, color_mode="costmap", alpha=0.5),
            "/local_costmap/costmap": fl.BaseRendererRosOccupancyGridTopicSettings(
                visible=True, color_mode="costmap", alpha=0.7),
            "/scan": fl.BaseRendererLaserScanTopicSettings(visible=True, point_size=3,
                                                           color_mode="flat",
                                                           flat_color="#ff3030"),
            "/people": fl.BaseRendererRosMarkerTopicSettings(visible=True),
            "/plan": fl.BaseRendererPosesTopicSettings(visible=True, type="line",
                                                       line_width=0.05),
        }))
    side = fl.StackContainer(panels=[
        _text("mission state", "/mission/state", 1), _text("plan", "/mission/plan", 2),
        _text("dispatches", "/mission/dispatch", 1), _text("speech", "/speech", 1)])
    return fl.Layout(content=fl.SplitContainer(direction="row", items=[
        fl.SplitItem(proportion=3, content=scene), fl.SplitItem(proportion=1, content=side)]))


if __name__ == "__main__":
    OUT.write_text(layout().to_json() + "\n")
    print(f"wrote {OUT}")
