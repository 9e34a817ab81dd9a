"""The ROS 1 bridge: a rospy node in its own process, driven over its stdin / stdout.

Run by :class:`cogarch.ros.ros1_robot.Ros1Node` on the interpreter that has rospy (Debian's
``python3-rospy`` lives in the system interpreter's dist-packages, not in a venv). This file
imports nothing of cogarch and nothing but the standard library and ROS 1's own packages, so
it runs on that interpreter as it is. Why a process and not the venv importing rospy: rospy
allows one node per process and takes over signal handling, and mixing Debian's packages
into the project's environment would pin numpy and friends to Debian's versions.

Frames, both ways: a 4-byte big-endian length and a JSON header, then a 4-byte length and
the payload (a message in ROS 1 serialisation, or nothing)::

    -> {"op": "advertise", "topic": "/scan", "type": "sensor_msgs/LaserScan", "latch": false}
    -> {"op": "subscribe", "topic": "/cmd_vel", "type": "geometry_msgs/Twist"}
       (a type no installed package has also carries "definition": its full .msg text)
    -> {"op": "publish", "topic": "/scan"} + payload
    -> {"op": "close"}
    <- {"op": "ready"} | {"op": "msg", "topic": "/cmd_vel"} + payload
    <- {"op": "error", "message": "..."}

``--record BAG TOPIC:TYPE ...`` instead records those topics into a ROS 1 bag with
rosbag's own API until SIGTERM / SIGINT (what ``rosbag record`` does).
"""

from __future__ import annotations

import io
import json
import struct
import sys
import threading


def read_frame(stream):  # type: ignore[no-untyped-def]
    """(header dict, payload bytes) of the next frame, or None at the end of the stream."""
    head = _read_exactly(stream, 4)
    text = None if head is None else _read_exactly(stream, struct.unpack(">I", head)[0])
    length = None if text is None else _read_exactly(stream, 4)
    if length is None:
        return None  # the other side went away (mid-frame or not)
    size = struct.unpack(">I", length)[0]
    payload = _read_exactly(stream, size) if size else b""
    return None if payload is None else (json.loads(text.decode()), payload)


def write_frame(stream, header, payload=b""):  # type: ignore[no-untyped-def]
    data = json.dumps(header).encode()
    stream.write(struct.pack(">I", len(data)) + data + struct.pack(">I", len(payload)) + payload)
    stream.flush()


def _read_exactly(stream, n):  # type: ignore[no-untyped-def]
    chunks, got = [], 0
    while got < n:
        chunk = stream.read(n - got)
        if not chunk:
            return None
        chunks.append(chunk)
        got += len(chunk)
    return b"".join(chunks)


def _message_class(type_name, definition=None):  # type: ignore[no-untyped-def]
    import roslib.message

    cls = roslib.message.get_message_class(type_name)
    if cls is None and definition:
        # A type no installed package has (cogarch_msgs): built from its full definition as
        # rosbag builds the types of a bag, so both ends agree on its md5sum.
        import genpy.dynamic

        cls = genpy.dynamic.generate_dynamic(type_name, definition).get(type_name)
    if cls is None:
        raise ValueError(f"no ROS 1 message type '{type_name}' on this machine (is its "
                         "Debian package, e.g. python3-sensor-msgs, installed?)")
    return cls


def serve(name):  # type: ignore[no-untyped-def]
    import rospy

    out = sys.stdout.buffer
    lock = threading.Lock()
    rospy.init_node(name, anonymous=True, disable_signals=True)
    publishers, subscribers = {}, []

    def send(header, payload=b""):  # type: ignore[no-untyped-def]
        with lock:
            write_frame(out, header, payload)

    def forward(topic):  # type: ignore[no-untyped-def]
        def callback(msg):  # type: ignore[no-untyped-def]
            buffer = io.BytesIO()
            msg.serialize(buffer)
            send({"op": "msg", "topic": topic}, buffer.getvalue())
        return callback

    send({"op": "ready", "uri": rospy.get_node_uri()})
    while True:
        frame = read_frame(sys.stdin.buffer)
        if frame is None:
            break
        header, payload = frame
        op = header.get("op")
        try:
            if op == "advertise":
                publishers[header["topic"]] = rospy.Publisher(
                    header["topic"], _message_class(header["type"], header.get("definition")),
                    latch=bool(header.get("latch")), queue_size=10)
            elif op == "subscribe":
                subscribers.append(rospy.Subscriber(header["topic"],
                                                    _message_class(header["type"],
                                                                   header.get("definition")),
                                                    forward(header["topic"]), queue_size=10))
            elif op == "publish":
                publisher = publishers[header["topic"]]
                msg = publisher.data_class()
                msg.deserialize(payload)
                publisher.publish(msg)
            elif op == "close":
                break
            else:
                raise ValueError(f"unknown op {op!r}")
        except Exception as exc:  # reported to the caller, who decides; the bridge goes on
            send({"op": "error", "message": f"{op} {header.get('topic', '')}: {exc}"})
    rospy.signal_shutdown("closed")


def record(bag_path, specs):  # type: ignore[no-untyped-def]
    """Record ``TOPIC:TYPE`` specs into a ROS 1 bag with rosbag's API until a signal."""
    import signal

    import rosbag
    import rospy

    rospy.init_node("cogarch_recorder", anonymous=True, disable_signals=True)
    bag = rosbag.Bag(bag_path, "w")
    lock = threading.Lock()
    stop = threading.Event()
    counts = {}

    def callback(topic):  # type: ignore[no-untyped-def]
        def write(msg):  # type: ignore[no-untyped-def]
            with lock:
                if not stop.is_set():
                    bag.write(topic, msg, rospy.Time.now())
                    counts[topic] = counts.get(topic, 0) + 1
        return write

    for spec in specs:
        topic, _, type_name = spec.rpartition(":")
        rospy.Subscriber(topic, _message_class(type_name), callback(topic), queue_size=100)
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    signal.signal(signal.SIGINT, lambda *_: stop.set())
    print("recording", flush=True)
    while not stop.wait(0.1):
        pass
    with lock:
        bag.close()
    print(json.dumps(counts), flush=True)
    rospy.signal_shutdown("done")


if __name__ == "__main__":
    if len(sys.argv) >= 4 and sys.argv[1] == "--record":
        record(sys.argv[2], sys.argv[3:])
    elif len(sys.argv) == 2:
        serve(sys.argv[1])
    else:
        sys.exit("usage: ros1_bridge.py NODE_NAME | ros1_bridge.py --record BAG TOPIC:TYPE ...")
