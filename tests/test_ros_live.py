"""`--live`: a Foxglove WebSocket client subscribes to /scan and /people while a run goes on."""

from __future__ import annotations

import json
import socket
import struct
import threading
import time
from dataclasses import replace
from pathlib import Path

import pytest

pytest.importorskip("foxglove")
websockets = pytest.importorskip("websockets.sync.client")

from cogarch.ros.session import RosOptions  # noqa: E402

EXP2 = Path(__file__).resolve().parents[1] / "examples" / "paper_experiments" / \
    "exp2_three_moods.yaml"


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def decoder(channel: dict):
    """A CDR decoder built by mcap_ros2 from the schema text the server advertised."""
    from mcap.records import Schema
    from mcap_ros2.decoder import DecoderFactory

    schema = Schema(id=channel["id"], name=channel["schemaName"],
                    encoding=channel["schemaEncoding"], data=channel["schema"].encode())
    return DecoderFactory().decoder_for("cdr", schema)


def test_a_client_decodes_scans_and_people_during_a_run():
    from cogarch.evaluation.experiments import RunTask, run_once

    port = free_port()
    task = replace(RunTask("exp2", EXP2, "mood", 0, time_limit=8.0),
                   ros=RosOptions(live=True, live_port=port, realtime=True))
    outcome: dict = {}
    run = threading.Thread(target=lambda: outcome.update(result=run_once(task)), daemon=True)
    run.start()
    deadline = time.monotonic() + 60
    connection = None
    while connection is None and time.monotonic() < deadline:
        try:
            connection = websockets.connect(f"ws://127.0.0.1:{port}",
                                            subprotocols=["foxglove.sdk.v1", "foxglove.websocket.v1"])
        except OSError:
            time.sleep(0.05)
    assert connection is not None, "the live server never accepted a connection"
    channels: dict[str, dict] = {}
    subscribed: dict[int, str] = {}
    advertised_at: dict[str, float] = {}
    got: dict[str, list] = {"/scan": [], "/people": []}
    with connection:
        while time.monotonic() < deadline and not (len(got["/scan"]) >= 3 and got["/people"]):
            # foxglove-sdk 0.30 can drop a subscription that arrives within moments of the
            # advertisement (it logs "unknown channel"); a viewer subscribes later than that,
            # and so does this client: half a second after, again if nothing came.
            now = time.monotonic()
            for topic, since in list(advertised_at.items()):
                if now - since >= 0.5 and not got[topic]:
                    subscription = len(subscribed) + 1
                    subscribed[subscription] = topic
                    connection.send(json.dumps({"op": "subscribe", "subscriptions": [
                        {"id": subscription, "channelId": channels[topic]["id"]}]}))
                    advertised_at[topic] = now + 2.0  # retry in 2.5 s unless data comes
            try:
                frame = connection.recv(timeout=0.2)
            except TimeoutError:
                continue
            except Exception:  # noqa: BLE001 - the run ended and the server closed
                break
            if isinstance(frame, str):
                message = json.loads(frame)
                if message["op"] == "advertise":
                    for channel in message["channels"]:
                        channels[channel["topic"]] = channel
                        if channel["topic"] in got:
                            advertised_at[channel["topic"]] = time.monotonic()
                continue
            assert frame[0] == 0x01  # message data
            subscription, log_time = struct.unpack_from("<IQ", frame, 1)
            topic = subscribed[subscription]
            got[topic].append((log_time, decoder(channels[topic])(frame[13:])))
            advertised_at.pop(topic, None)
    run.join(timeout=120)
    assert channels["/scan"]["schemaName"] == "sensor_msgs/msg/LaserScan"
    assert channels["/scan"]["encoding"] == "cdr"
    assert channels["/people"]["schemaEncoding"] == "ros2msg"
    assert len(got["/scan"]) >= 3, "no scans arrived"
    t, scan = got["/scan"][-1]
    assert scan.header.frame_id == "base_link" and len(scan.ranges) > 100
    assert t == scan.header.stamp.sec * 10**9 + scan.header.stamp.nanosec
    _, people = got["/people"][-1]
    zones = [m for m in people.markers if m.ns == "personal_zone"]
    assert zones and all(m.scale.x in (1.2, 1.8, 3.2) for m in zones)
    assert "result" in outcome


def test_the_foxglove_layout_is_generated_and_shows_published_topics():
    import importlib.util

    from cogarch.ros.run_topics import TOPICS

    path = Path(__file__).resolve().parents[1] / "docs" / "make_foxglove_layout.py"
    spec = importlib.util.spec_from_file_location("make_foxglove_layout", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    committed = json.loads(module.OUT.read_text())
    assert committed == json.loads(module.layout().to_json()), \
        "docs/foxglove_layout.json is stale: run python docs/make_foxglove_layout.py"
    scene, side = (item["content"] for item in committed["content"]["items"])
    assert scene["panelType"] == "ThreeDee"
    shown = set(scene["config"]["topics"]) | {
        p["panel"]["config"]["topicPath"].rsplit(".", 1)[0] for p in side["panels"]}
    assert shown <= set(TOPICS)
    assert {"/map", "/global_costmap/costmap", "/local_costmap/costmap", "/people", "/plan",
            "/mission/state", "/mission/plan"} <= shown


def test_realtime_pacing_keeps_simulated_stamps_and_waits_for_the_wall_clock():
    from cogarch.clock import PacedClock, SimClock

    paced = PacedClock(SimClock(5.0))
    started = time.monotonic()
    paced.wait_until(5.3)
    assert time.monotonic() - started >= 0.29
    assert paced.now() == 5.3  # the simulated time, not the wall's
    late = time.monotonic()
    paced.wait_until(5.0)  # the past: no wait
    assert time.monotonic() - late < 0.05 and paced.now() == 5.3
    with pytest.raises(ValueError, match="speed must be > 0"):
        PacedClock(SimClock(), speed=0)
