"""Knowledge-graph replication across two processes on zenoh loopback, beside raw zenoh.

The owner (this process) changes a node of its graph; a replica in a second process applies
the delta to its own graph. Latency is the time from ``update_node`` in the owner to the change
being in the replica's graph, measured with CLOCK_MONOTONIC, which both processes share. In the
same run and between the same two processes, raw zenoh ``put`` of a payload of the same size to
a plain subscriber is the reference, and everything is measured twice: plain TCP, and mutual TLS
with access control (a throw-away CA). Rows:

- latency at 1,000 updates/s (median, p99), graph and raw zenoh, TLS off and on: the replica
  applying each change on the transport's thread (``apply_on_arrival``), and applying it from
  its own thread woken by the arrival (``feed.wait`` then ``poll``: one thread hop more);
- where that time goes: a third process (the replica again, its follower's steps wrapped in
  ``perf_counter_ns`` stamps, so not the latency rows' process) and the owner stamp every
  update at each step, from ``update_node`` to the change in the replica's graph, both ways;
- no drops at a sustained 10,000 updates/s; throughput of a burst of 20,000 updates, each
  update its own message, beside raw zenoh puts of the same size sent as fast as they go;
- the same two with the updates of a tick sent as one message (``GraphPublisher.batch``):
  a burst of 20,000 in ticks of 100, and 10,000/s as 100 ticks/s of 100 updates;
- a late joiner syncing a 50,000-node graph (from creating the replica to the graph in place),
  with its steps, beside a raw zenoh query answered with a payload of the snapshot's size;
- JSON (orjson, and the json module) against msgpack for the deltas (size, encode + decode
  CPU time), in this process, interleaved, best of three rounds;
- CPU time per replicated update and for a 50,000-node late join over the in-process bus
  (owner and follower in this thread: no transport, no scheduling), each variant run in
  turn, three rounds, the best kept: one message per update against ticks of 100, orjson
  against the json module, beside the graph work alone (the floor). CPU time, interleaved,
  is what a loaded machine distorts least.
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from cogarch.knowledge_graph.graph import GraphEvent, KnowledgeGraph
from cogarch.transport.graph_replication import GraphPublisher, GraphReplica

NODE = "person_1"
RAW_KEY = "bench/raw"
BIG = 50_000
TICK = 100  # updates per tick in the batched rows
# Raw reference payloads: 8 bytes send time, 1 byte phase, padding to a real delta's size.
RAW_LATENCY, RAW_BURST, RAW_PUBLISHER = 0, 1, 2  # session.put; a burst; a declared publisher
RAW_QUERY_KEY = "bench/raw_snapshot"
#: The steps of one update, in the order they happen (owner: 0-2, replica: 3-7). Between
#: "checked" and "apply started": numbering (gap, duplicate, collision checks) and, applied
#: by the replica's own thread, the queue and the hop to that thread.
STEPS = ["update_node called", "put called", "put returned", "replica callback entered",
         "decoded", "header and change checked", "apply started", "in the replica's graph"]


class _Recorder:
    """Listens to the replica's graph: when each change to the benchmark node landed."""

    def __init__(self, graph: KnowledgeGraph) -> None:
        self.latencies_ns: dict[str, list[int]] = {}
        self.counts: dict[str, int] = {}
        self.last_ns: dict[str, int] = {}
        self.cpu: dict[str, list[float]] = {}  # phase -> [process CPU s at first, at last]
        self.done = False
        self.switched = False
        graph.subscribe(self._on_event)

    def _on_event(self, event: GraphEvent) -> None:
        if event.node != NODE or event.kind != "update":
            return
        now = time.monotonic_ns()
        phase = event.attrs["phase"]
        if phase == "end":
            self.done = True
            return
        if phase == "switch":
            self.switched = True
            return
        self.latencies_ns.setdefault(phase, []).append(now - event.attrs["sent_ns"])
        self.counts[phase] = self.counts.get(phase, 0) + 1
        self.last_ns[phase] = now
        cpu = time.process_time()  # this process, every thread: zenoh's and the applier's
        self.cpu.setdefault(phase, [cpu, cpu])[1] = cpu


def _change(graph: KnowledgeGraph, phase: str, i: int) -> None:
    # A realistic person update: what the people tracker writes every tick.
    graph.update_node(NODE, phase=phase, i=i, sent_ns=time.monotonic_ns(),
                      mood="negative", confidence=0.87, last_seen=i * 0.1,
                      velocity=[0.31, -0.12], mood_observed=True)


def _settings(port: int, tls_dir: str | None, name: str, listen: bool) -> Any:
    from cogarch.transport.settings import TlsFiles
    from cogarch.transport.zenoh_session import ZenohSettings

    scheme = "tls" if tls_dir else "tcp"
    locator = f"{scheme}/127.0.0.1:{port}"
    options: dict[str, Any] = {"listen": [locator] if listen else None,
                               "connect": [] if listen else [locator]}
    if tls_dir:
        d = Path(tls_dir)
        options["tls"] = TlsFiles(d / "ca.pem", d / f"{name}.pem", d / f"{name}-key.pem")
        options["peers"] = {"owner": ["**"], "replica": ["cogarch/heartbeat/**"],
                            "late": ["cogarch/heartbeat/**", RAW_QUERY_KEY]}
    return ZenohSettings(**options)


def _wait_connected(bus: Any, timeout: float = 10.0) -> None:
    deadline = time.monotonic() + timeout
    while not list(bus.zenoh_session.info.peers_zid()):
        if time.monotonic() > deadline:
            raise RuntimeError("never connected to the owner")
        time.sleep(0.01)


def _follow(replica: Any, done: Any, switched: Any, timeout: float) -> None:
    """Apply the owner's changes until ``done()`` (at most ``timeout`` s): first the runtime's
    way, by this (main) thread woken by an arrival; once ``switched()``, on the transport's
    thread as each arrives."""
    deadline = time.monotonic() + timeout
    while not done() and time.monotonic() < deadline:
        if switched() and not replica.feed.apply_on_arrival:
            replica.poll()
            replica.feed.apply_on_arrival = True
        if replica.feed.apply_on_arrival:
            time.sleep(0.05)
        else:
            replica.feed.wait(0.05)
            replica.poll()


def replica_main(port: int, tls_dir: str | None) -> None:
    """The second process: mirror graph 'bench', take raw puts, report what was measured."""
    from cogarch.transport.zenoh_session import ZenohBus

    with ZenohBus("bench-replica", _settings(port, tls_dir, "replica", listen=False)) as bus:
        raw: list[int] = []
        raw_publisher: list[int] = []
        raw_burst: list[int] = []  # arrival times

        def on_raw(sample: Any) -> None:
            now, payload = time.monotonic_ns(), sample.payload.to_bytes()
            if payload[8] == RAW_BURST:
                raw_burst.append(now)
            else:
                (raw if payload[8] == RAW_LATENCY else raw_publisher).append(
                    now - int.from_bytes(payload[:8], "little"))

        bus.zenoh_session.declare_subscriber(RAW_KEY, on_raw)
        graph = KnowledgeGraph()
        recorder = _Recorder(graph)
        replica = GraphReplica(bus, graph, "bench")
        if not replica.wait_synced(timeout=20.0):
            print(json.dumps({"error": "replica never synced"}), flush=True)
            return
        print(json.dumps({"event": "synced"}), flush=True)
        _follow(replica, lambda: recorder.done, lambda: recorder.switched, 120.0)
        print(json.dumps({"event": "done", "latencies_ns": recorder.latencies_ns,
                          "counts": recorder.counts, "last_ns": recorder.last_ns,
                          "cpu": recorder.cpu,
                          "raw_ns": raw, "raw_publisher_ns": raw_publisher, "raw_burst": [len(raw_burst), raw_burst[-1]
                                                       if raw_burst else 0],
                          "snapshots": replica.feed.snapshots,
                          "gaps": replica.feed.gaps, "overflows": replica.feed.overflows,
                          "dropped": sum(replica.feed.dropped.values()),
                          "errors": list(replica.errors)}), flush=True)


def _stamp_follower(stamps: dict[str, Any]) -> None:
    """Wrap the follower's steps (this process only) to stamp them with perf_counter_ns.

    ``stamps["by_update"]["<phase>:<i>"]`` gets [callback entered, decoded, checked, apply
    started] of the benchmark's update number ``i``. Installed before the replica exists:
    it binds these methods when it is made.
    """
    from cogarch.transport import change_feed

    now = time.perf_counter_ns
    by_update: dict[str, list[int]] = stamps.setdefault("by_update", {})
    pending: dict[str, list[int]] = {}
    current: list[int] = [0, 0]  # entered, decoded (the transport's thread, one at a time)
    follower, replica = change_feed.FeedFollower, GraphReplica
    on_sample, apply = follower._on_sample, replica._apply
    check = replica._check_change
    decode = change_feed.from_json

    def update_of(change: Any) -> str | None:
        attrs = change.get("a") if isinstance(change, dict) else None
        return f"{attrs.get('phase')}:{attrs.get('i')}" if isinstance(attrs, dict) else None

    def stamped_on_sample(self: Any, key: str, payload: bytes) -> None:
        current[0] = now()
        on_sample(self, key, payload)

    def stamped_decode(payload: Any) -> Any:
        message = decode(payload)
        current[1] = now()
        return message

    def stamped_check(change: Any) -> Any:
        reason = check(change)
        key = update_of(change)
        if key is not None:
            pending[key] = [current[0], current[1], now()]
        return reason

    def stamped_apply(self: Any, change: Any) -> None:
        started = now()
        key = update_of(change)
        if key in pending:
            by_update[key] = pending.pop(key) + [started]
        apply(self, change)

    follower._on_sample = stamped_on_sample
    replica._apply, replica._check_change = stamped_apply, staticmethod(stamped_check)
    change_feed.from_json = stamped_decode


def breakdown_main(port: int, tls_dir: str | None) -> None:
    """The replica again, its steps stamped: first applied by this thread, then on arrival."""
    from cogarch.transport.zenoh_session import ZenohBus

    stamps: dict[str, Any] = {}
    _stamp_follower(stamps)
    with ZenohBus("bench-replica", _settings(port, tls_dir, "replica", listen=False)) as bus:
        graph = KnowledgeGraph()
        applied: dict[str, list[list[int]]] = {}  # phase -> [i, in graph]
        state = {"done": False, "switched": False}

        def on_event(event: GraphEvent) -> None:
            if event.node != NODE or event.kind != "update":
                return
            at = time.perf_counter_ns()
            phase = event.attrs["phase"]
            if phase in ("end", "switch"):
                state["done" if phase == "end" else "switched"] = True
                return
            applied.setdefault(phase, []).append([event.attrs["i"], at])

        graph.subscribe(on_event)
        replica = GraphReplica(bus, graph, "bench")
        if not replica.wait_synced(timeout=20.0):
            print(json.dumps({"error": "replica never synced"}), flush=True)
            return
        print(json.dumps({"event": "synced"}), flush=True)
        _follow(replica, lambda: state["done"], lambda: state["switched"], 60.0)
        print(json.dumps({"by_update": stamps["by_update"], "applied": applied}), flush=True)


def late_main(port: int, tls_dir: str | None) -> None:
    """A late joiner: connect, time a raw query of the snapshot's size, then mirror 'big'."""
    from cogarch.transport import change_feed
    from cogarch.transport.zenoh_session import ZenohBus

    now = time.perf_counter_ns
    steps: dict[str, int] = {}
    parts = [0]
    follower, replica_class = change_feed.FeedFollower, GraphReplica
    originals = (follower._owner_alive, follower._on_snapshot_reply, follower._on_query_done,
                 replica_class._load_snapshot)

    def alive(self: Any, key: str) -> None:
        steps.setdefault("writer's token seen", now())
        originals[0](self, key)

    def reply(self: Any, key: str, payload: bytes) -> None:
        steps.setdefault("first part arrived", now())
        parts[0] += 1
        originals[1](self, key, payload)
        steps["last part decoded and checked"] = now()

    def done(self: Any) -> None:
        originals[2](self)
        steps.setdefault("query over, accepted", now())

    def load(self: Any, state: Any) -> None:
        steps.setdefault("loading started", now())
        originals[3](self, state)
        steps.setdefault("loaded into the graph", now())

    follower._owner_alive, follower._on_snapshot_reply = alive, reply
    follower._on_query_done, replica_class._load_snapshot = done, load
    opened = time.monotonic()
    with ZenohBus("bench-late", _settings(port, tls_dir, "late", listen=False)) as bus:
        _wait_connected(bus)
        raw_started = time.monotonic()
        raw_size = sum(len(r.ok.payload.to_bytes()) for r in bus.zenoh_session.get(
            RAW_QUERY_KEY, timeout=30.0) if r.ok is not None)
        raw_s = time.monotonic() - raw_started
        started, cpu = time.monotonic(), time.process_time()
        steps["replica created"] = now()
        graph = KnowledgeGraph()
        replica = GraphReplica(bus, graph, "big")
        synced = replica.wait_synced(timeout=30.0)
        took = time.monotonic() - started
        first = steps["replica created"]
        print(json.dumps({"synced": synced, "seconds": took, "nodes": len(graph.nodes()),
                          "cpu_s": time.process_time() - cpu, "raw_s": raw_s,
                          "raw_bytes": raw_size, "parts": parts[0],
                          "steps_ms": {k: (v - first) / 1e6 for k, v in sorted(
                              steps.items(), key=lambda kv: kv[1])},
                          "with_session_s": time.monotonic() - opened}), flush=True)
        replica.close()


def _wait_until(due_ns: int, rate: float) -> None:
    """Sleep until ``due_ns`` (CLOCK_MONOTONIC); above 2,000/s, spin the last 0.3 ms.

    At 1,000/s the sender sleeps between updates, as a runtime's thread does between ticks: a
    thread that spins instead has used its time slice when the update is made, and on a
    loaded machine is preempted in the middle of it (that was 70-90 us of the owner's step).
    """
    left = due_ns - time.monotonic_ns()
    if rate <= 2_000:
        if left > 0:
            time.sleep(left / 1e9)
        return
    if left > 400_000:
        time.sleep((left - 300_000) / 1e9)
    while time.monotonic_ns() < due_ns:
        pass


def _paced(graph: KnowledgeGraph, phase: str, rate: float, count: int) -> None:
    """``count`` updates at ``rate`` per second (sleep, then spin the last fraction of a ms)."""
    period = 1e9 / rate
    start = time.monotonic_ns()
    for i in range(count):
        due = start + int(i * period)
        _wait_until(due, rate)
        _change(graph, phase, i)


def _paced_stamped(bus: Any, publisher: GraphPublisher, graph: KnowledgeGraph, phase: str,
                   rate: float, count: int) -> dict[int, list[int]]:
    """Like :func:`_paced`, stamping each update: i -> [update_node called, put called,
    put returned, its sequence number] (perf_counter_ns: CLOCK_MONOTONIC, as the replica's)."""
    now = time.perf_counter_ns
    publish = bus.publish
    last = [0, 0]

    def stamped_publish(key: str, payload: bytes) -> None:
        called = now()
        publish(key, payload)
        if key.endswith("/delta"):
            last[0], last[1] = called, now()

    bus.publish = stamped_publish
    stamps: dict[int, list[int]] = {}
    period = 1e9 / rate
    start = time.monotonic_ns()
    try:
        for i in range(count):
            due = start + int(i * period)
            _wait_until(due, rate)
            called = now()
            _change(graph, phase, i)
            stamps[i] = [called, last[0], last[1], publisher.seq]
    finally:
        del bus.publish  # the instance attribute: back to the method
    return stamps


def _breakdown(owner: dict[int, list[int]], replica: dict[str, Any], phase: str
               ) -> tuple[list[float], list[float]]:
    """Median and p99 of each step (us) and of the total (ms, last), for one phase."""
    by_update = replica["by_update"]
    rows: list[list[int]] = []
    for i, applied in replica["applied"].get(phase, []):
        own = owner.get(i)
        middle = by_update.get(f"{phase}:{i}")
        if own and middle:
            rows.append(own[:3] + middle + [applied])
    if not rows:
        return [float("nan")] * len(STEPS), [float("nan")] * len(STEPS)
    medians, p99s = [], []
    for k in range(1, len(STEPS)):
        steps = [r[k] - r[k - 1] for r in rows]
        medians.append(_quantile(steps, 0.5) * 1e3)
        p99s.append(_quantile(steps, 0.99) * 1e3)
    totals = [r[-1] - r[0] for r in rows]
    medians.append(_quantile(totals, 0.5))
    p99s.append(_quantile(totals, 0.99))
    return medians, p99s


def _batched(publisher: GraphPublisher, graph: KnowledgeGraph, phase: str, count: int,
             ticks_per_s: float | None) -> None:
    """``count`` updates in ticks of TICK, each tick one message; paced when ``ticks_per_s``."""
    start = time.monotonic_ns()
    for tick in range(count // TICK):
        if ticks_per_s is not None:
            due = start + int(tick * 1e9 / ticks_per_s)
            left = due - time.monotonic_ns()
            if left > 0:
                time.sleep(left / 1e9)
        with publisher.batch():
            for i in range(tick * TICK, (tick + 1) * TICK):
                _change(graph, phase, i)


def _raw_burst(session: Any, count: int, size: int) -> float:
    """Raw zenoh puts of ``size`` bytes as fast as they go; returns this process's CPU s."""
    payload = b"\0" * 8 + bytes([RAW_BURST]) + b"x" * max(0, size - 9)
    cpu = time.process_time()
    for _ in range(count):
        session.put(RAW_KEY, payload)
    return time.process_time() - cpu


def _raw_paced(session: Any, rate: float, count: int, size: int, declared: bool) -> None:
    """Raw zenoh puts at ``rate``: ``session.put``, or a declared publisher's (as the bus)."""
    period = 1e9 / rate
    start = time.monotonic_ns()
    pad = bytes([RAW_PUBLISHER if declared else RAW_LATENCY]) + b"x" * max(0, size - 9)
    publisher = session.declare_publisher(RAW_KEY) if declared else None
    put = publisher.put if publisher is not None else (lambda p: session.put(RAW_KEY, p))
    for i in range(count):
        due = start + int(i * period)
        _wait_until(due, rate)
        put(time.monotonic_ns().to_bytes(8, "little") + pad)
    if publisher is not None:
        publisher.undeclare()


def _big_graph() -> KnowledgeGraph:
    graph = KnowledgeGraph()
    for i in range(BIG):
        graph.add_node(f"person_{i}", "person", mood="neutral", confidence=0.5,
                       last_seen=i * 0.1, velocity=[0.0, 0.0])
    return graph


def _one_setting(tls_dir: str | None, quick: bool) -> dict[str, Any]:
    from cogarch.transport.zenoh_session import ZenohBus, pick_free_port

    latency_n = 1000 if quick else 3000
    sustained_n = 5000 if quick else 20000
    burst_n = 20000
    port = pick_free_port()
    graph = KnowledgeGraph()
    graph.add_node(NODE, "person", phase="setup")
    with ZenohBus("bench-owner", _settings(port, tls_dir, "owner", listen=True)) as bus:
        publisher = GraphPublisher(bus, graph, "bench")
        child = subprocess.Popen([sys.executable, __file__, "--replica", str(port),
                                  tls_dir or "-"], stdout=subprocess.PIPE, text=True)
        try:
            if json.loads(child.stdout.readline()).get("event") != "synced":  # type: ignore[union-attr]
                raise RuntimeError("the replica process did not sync")
            # The size of a real delta, for the raw reference.
            size = len(json.dumps({"w": publisher.feed.run, "s": 1, "c": {
                "k": "node", "id": NODE, "a": graph.node(NODE)}}))
            _raw_paced(bus.zenoh_session, 1000.0, latency_n, size, declared=False)
            _raw_paced(bus.zenoh_session, 1000.0, latency_n, size, declared=True)
            _paced(graph, "latency_poll", 1000.0, latency_n)
            graph.update_node(NODE, phase="switch")  # the replica now applies on arrival
            time.sleep(0.3)
            _paced(graph, "latency", 1000.0, latency_n)
            sustained_started = time.monotonic()
            _paced(graph, "sustained", 10_000.0, sustained_n)
            sustained_s = time.monotonic() - sustained_started
            time.sleep(0.2)
            raw_started = time.monotonic_ns()
            raw_cpu = _raw_burst(bus.zenoh_session, burst_n, size)
            time.sleep(0.5)
            batched_started = time.monotonic()
            _batched(publisher, graph, "batched_sustained", sustained_n, 10_000.0 / TICK)
            batched_sustained_s = time.monotonic() - batched_started
            time.sleep(0.2)
            batched_ns = time.monotonic_ns()
            cpu_started = time.process_time()
            _batched(publisher, graph, "batched", burst_n, None)
            batched_owner_cpu = time.process_time() - cpu_started
            time.sleep(0.5)
            started = time.monotonic_ns()
            cpu_started = time.process_time()
            for i in range(burst_n):
                _change(graph, "burst", i)
            published = time.monotonic_ns()
            owner_cpu = time.process_time() - cpu_started
            time.sleep(0.5)
            graph.update_node(NODE, phase="end")
            report = json.loads(child.stdout.readline())  # type: ignore[union-attr]
        finally:
            child.wait(60)
        # Where the time goes: the replica's steps stamped (another process: the wrappers
        # cost a few microseconds, kept out of the rows above).
        child = subprocess.Popen([sys.executable, __file__, "--breakdown", str(port),
                                  tls_dir or "-"], stdout=subprocess.PIPE, text=True)
        try:
            if json.loads(child.stdout.readline()).get("event") != "synced":  # type: ignore[union-attr]
                raise RuntimeError("the breakdown replica did not sync")
            owner_steps = _paced_stamped(bus, publisher, graph, "poll", 1000.0, latency_n)
            graph.update_node(NODE, phase="switch")
            time.sleep(0.3)
            owner_steps_arrival = _paced_stamped(bus, publisher, graph, "arrival", 1000.0,
                                                 latency_n)
            time.sleep(0.3)
            graph.update_node(NODE, phase="end")
            stamped = json.loads(child.stdout.readline())  # type: ignore[union-attr]
        finally:
            child.wait(60)
        breakdown = {"poll": _breakdown(owner_steps, stamped, "poll"),
                     "arrival": _breakdown(owner_steps_arrival, stamped, "arrival")}
        big = _big_graph()
        big_publisher = GraphPublisher(bus, big, "big")
        blob = b"x" * len(big_publisher.feed._snapshot())  # a raw reply of the snapshot's size
        raw_queryable = bus.zenoh_session.declare_queryable(
            RAW_QUERY_KEY, lambda query: query.reply(RAW_QUERY_KEY, blob))
        late = subprocess.run([sys.executable, __file__, "--late", str(port), tls_dir or "-"],
                              capture_output=True, text=True, timeout=120)
        raw_queryable.undeclare()
        big_publisher.close()
        publisher.close()
    report.update(started_ns=started, published_ns=published, latency_n=latency_n,
                  sustained_n=sustained_n, burst_n=burst_n, size=size,
                  sustained_rate=sustained_n / sustained_s, owner_cpu=owner_cpu,
                  raw_started_ns=raw_started, raw_cpu=raw_cpu, batched_ns=batched_ns,
                  batched_owner_cpu=batched_owner_cpu,
                  batched_sustained_rate=sustained_n / batched_sustained_s,
                  breakdown=breakdown,
                  late=json.loads(late.stdout.strip().splitlines()[-1]))
    return report


def _replicated(r: dict, phase: str, started_ns: int) -> tuple[int, float, float]:
    """A burst phase's updates the replica applied, their rate from ``started_ns`` to the
    last one, and the replica's CPU per update (us) between its first and last."""
    count = r["counts"].get(phase, 0)
    last = r["last_ns"].get(phase, started_ns)
    rate = count / max(1e-9, (last - started_ns) / 1e9)
    first, last_cpu = r["cpu"].get(phase, [0.0, 0.0])
    return count, rate, (last_cpu - first) / max(1, count - 1) * 1e6


def _quantile(values: list[int], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(q * len(ordered)))] / 1e6


def _encodings() -> list[dict]:
    """JSON against msgpack for graph deltas: bytes and encode + decode CPU time per delta."""
    import msgpack

    codecs = [("json module", lambda d: json.dumps(d, separators=(",", ":")).encode(),
               json.loads), ("msgpack", msgpack.packb, msgpack.unpackb)]
    try:
        import orjson

        codecs.insert(0, ("orjson", orjson.dumps, orjson.loads))
    except ImportError:
        pass

    graph = KnowledgeGraph()
    graph.add_node(NODE, "person", mood="negative", confidence=0.87, last_seen=12.3,
                   velocity=[0.31, -0.12], mood_observed=True)
    deltas = [{"w": "0123456789abcdef", "s": 1234, "c": {"k": "node", "id": NODE,
                                                          "a": graph.node(NODE)}},
              {"w": "0123456789abcdef", "s": 1235, "c": {
                  "k": "tf", "p": "map", "c": NODE, "st": 12.3,
                  "m": [1.0, 0.0, 0.0, 3.2, 0.0, 1.0, 0.0, 1.4, 0.0, 0.0, 1.0, 0.0,
                        0.0, 0.0, 0.0, 1.0]}}]
    best: dict[str, float] = {}
    n = 20000
    for _ in range(3):
        for name, encode, decode in codecs:
            started = time.process_time()
            for _ in range(n // len(deltas)):
                for d in deltas:
                    decode(encode(d))
            per = (time.process_time() - started) / n * 1e6
            best[name] = min(best.get(name, float("inf")), per)
    return [{"encoding": name, "bytes": [len(encode(d)) for d in deltas], "us": best[name]}
            for name, encode, _ in codecs]


def _in_process_update_us(batched: bool, n: int) -> float:
    """CPU us per update, owner and follower both in this thread on the in-process bus."""
    from cogarch.transport.bus import InProcessBus, InProcessNetwork

    network = InProcessNetwork()
    graph, mirror = KnowledgeGraph(), KnowledgeGraph()
    graph.add_node(NODE, "person", phase="setup")
    publisher = GraphPublisher(InProcessBus("owner", network), graph, "cpu")
    replica = GraphReplica(InProcessBus("mirror", network), mirror, "cpu")
    replica.wait_synced(5.0)
    mirror.subscribe(lambda event: None)  # a listener, as a runtime's graph has
    started = time.process_time()
    for tick in range(n // TICK):
        if batched:
            with publisher.batch():
                for i in range(TICK):
                    _change(graph, "cpu", i)
        else:
            for i in range(TICK):
                _change(graph, "cpu", i)
        replica.poll()
    took = time.process_time() - started
    replica.close()
    publisher.close()
    return took / n * 1e6


def _graph_only_us(n: int) -> float:
    """The floor: the same update made in the owner's graph and in the mirror's, no transport."""
    graph, mirror = KnowledgeGraph(), KnowledgeGraph()
    for g in (graph, mirror):
        g.add_node(NODE, "person", phase="setup")
        g.subscribe(lambda event: None)
    started = time.process_time()
    for i in range(n):
        _change(graph, "cpu", i)
        mirror.update_node(NODE, **{k: v for k, v in graph.node(NODE).items() if k != "type"})
    return (time.process_time() - started) / n * 1e6


def _in_process_late_join_s() -> float:
    """CPU s for a replica to sync a 50,000-node graph over the in-process bus."""
    from cogarch.transport.bus import InProcessBus, InProcessNetwork

    network = InProcessNetwork()
    publisher = GraphPublisher(InProcessBus("owner", network), _big_graph(), "big")
    started = time.process_time()
    replica = GraphReplica(InProcessBus("late", network), KnowledgeGraph(), "big")
    assert replica.wait_synced(30.0)
    took = time.process_time() - started
    replica.close()
    publisher.close()
    return took


def _graph_build_s() -> float:
    started = time.process_time()
    _big_graph()
    return time.process_time() - started


def _cpu_rows(quick: bool) -> list[dict]:
    from cogarch.transport import wire_json

    n = 5000 if quick else 20000
    have_orjson = wire_json.orjson is not None
    codecs = {"orjson": wire_json.orjson, "json module": None} if have_orjson \
        else {"json module": None}
    best: dict[str, float] = {}

    def keep(name: str, value: float) -> None:
        best[name] = min(best.get(name, float("inf")), value)

    try:
        for _ in range(3):
            keep("graph", _graph_only_us(n))
            keep("build", _graph_build_s())
            for codec, module in codecs.items():
                wire_json.orjson = module
                for batched in (False, True):
                    keep(f"{codec} {batched}", _in_process_update_us(batched, n))
                keep(f"{codec} late", _in_process_late_join_s())
    finally:
        wire_json.orjson = codecs.get("orjson")
    chosen = "orjson" if have_orjson else "json module"
    rows = [{
        "benchmark": f"CPU per replicated update, owner + follower, in-process bus, ticks of "
                     f"{TICK} as one message, {chosen}",
        "measured": best[f"{chosen} True"], "unit": "us", "target": "<= 50 us (20,000/s, both sides on one core)",
        "passed": best[f"{chosen} True"] <= 50,
        "reference": "; ".join(f"{codec}: {best[f'{codec} False']:.1f} us one message each, "
                               f"{best[f'{codec} True']:.1f} us batched" for codec in codecs)
                     + f"; the graph work alone (both graphs) {best['graph']:.1f} us"}]
    rows.append({
        "benchmark": f"CPU of a late join, 50,000 nodes, in-process bus, {chosen}",
        "measured": best[f"{chosen} late"], "unit": "s", "target": "<= 1 s",
        "passed": best[f"{chosen} late"] <= 1.0,
        "reference": "; ".join(f"{codec} {best[f'{codec} late']:.2f} s" for codec in codecs)
                     + f"; building the 50,000 nodes alone {best['build']:.2f} s"})
    return rows


def run(quick: bool = False) -> list[dict]:
    from cogarch.transport.certificates import make_test_ca

    results: dict[str, dict[str, Any]] = {"tcp": _one_setting(None, quick)}
    with tempfile.TemporaryDirectory() as tls_dir:
        make_test_ca(tls_dir, ["owner", "replica", "late"])
        results["mTLS+ACL"] = _one_setting(tls_dir, quick)
    rows: list[dict] = []
    for label, r in results.items():
        raw = r["raw_ns"]
        raw_median, raw_p99 = _quantile(raw, 0.5), _quantile(raw, 0.99)
        pub_median = _quantile(r["raw_publisher_ns"], 0.5)
        pub_p99 = _quantile(r["raw_publisher_ns"], 0.99)
        rows.append({
            "benchmark": f"raw zenoh latency at 1,000/s across processes, {label}, a declared "
                         f"publisher's put (the bus's way) (median)",
            "measured": pub_median, "unit": "ms",
            "target": "reference: the floor of the graph rows", "passed": True,
            "reference": f"p99 {pub_p99:.3f} ms; session.put: median {raw_median:.3f} ms, p99 "
                         f"{raw_p99:.3f} ms; {r['size']} B, "
                         f"{len(r['raw_publisher_ns'])} of {r['latency_n']} arrived; raw zenoh "
                         f"alone {'meets' if pub_median <= 0.3 else 'misses'} the 0.3 ms median "
                         f"and {'meets' if pub_p99 <= 1.0 else 'misses'} the 1 ms p99"})
        for phase, how in (("latency", "applied on arrival"),
                           ("latency_poll", "applied by the replica's own thread")):
            lat = r["latencies_ns"].get(phase, [])
            median, p99 = _quantile(lat, 0.5), _quantile(lat, 0.99)
            rows.append({
                "benchmark": f"graph update latency at 1,000/s across processes, {label}, "
                             f"{how} (median)",
                "measured": median, "unit": "ms", "target": "<= 0.3 ms",
                "passed": median <= 0.3,
                "reference": f"raw zenoh {r['size']} B at 1,000/s, declared publisher: median "
                             f"{pub_median:.3f} ms, p99 {pub_p99:.3f} ms (session.put "
                             f"{raw_median:.3f} / {raw_p99:.3f} ms); overhead over the "
                             f"publisher {(median - pub_median) * 1e3:.0f} us ({len(lat)} of "
                             f"{r['latency_n']} updates arrived)"})
            rows.append({
                "benchmark": f"graph update latency at 1,000/s across processes, {label}, "
                             f"{how} (p99)",
                "measured": p99, "unit": "ms", "target": "<= 1 ms", "passed": p99 <= 1.0,
                "reference": f"raw zenoh p99 {pub_p99:.3f} ms (declared publisher), "
                             f"{raw_p99:.3f} ms (session.put)"})
        for mode, how in (("arrival", "applied on arrival"),
                          ("poll", "applied by the replica's own thread")):
            medians, p99s = r["breakdown"][mode]
            rows.append({
                "benchmark": f"where an update's time goes at 1,000/s, {label}, {how} "
                             f"(steps stamped in both processes; median total)",
                "measured": medians[-1], "unit": "ms", "target": "reference", "passed": True,
                "reference": "; ".join(f"{STEPS[k]} -> {STEPS[k + 1]}: {medians[k]:.0f} us "
                                       f"(p99 {p99s[k]:.0f})" for k in range(len(STEPS) - 1))
                             + f"; total p99 {p99s[-1]:.3f} ms; raw zenoh put -> callback: "
                               f"median {pub_median * 1e3:.0f} us (declared publisher), "
                               f"{raw_median * 1e3:.0f} us (session.put)"})
        sustained = r["counts"].get("sustained", 0)
        lost = r["sustained_n"] - sustained
        rows.append({
            "benchmark": f"updates lost at a sustained 10,000/s, {label}",
            "measured": lost, "unit": "updates", "target": "0 (at >= 9,500/s achieved)",
            "passed": lost == 0 and r["sustained_rate"] >= 9_500,
            "reference": f"owner kept up {r['sustained_rate']:.0f}/s; "
                         f"{sustained} of {r['sustained_n']} applied one by one; latency "
                         f"median {_quantile(r['latencies_ns'].get('sustained', [0]), 0.5):.3f}"
                         f" ms; {r['snapshots'] - 1} resync(s) in the whole run"})
        burst, rate, replica_us = _replicated(r, "burst", r["started_ns"])
        publish_rate = r["burst_n"] / ((r["published_ns"] - r["started_ns"]) / 1e9)
        owner_us = r["owner_cpu"] / r["burst_n"] * 1e6
        rows.append({
            "benchmark": f"graph updates replicated per second (burst of 20,000), {label}",
            "measured": rate, "unit": "updates/s", "target": ">= 20000 updates/s",
            "passed": rate >= 20_000 and burst == r["burst_n"],
            "reference": f"owner publishes {publish_rate:.0f}/s; {r['burst_n'] - burst} of "
                         f"{r['burst_n']} dropped under congestion (recovered by resync); CPU "
                         f"per update: owner {owner_us:.0f} us, replica {replica_us:.0f} us "
                         f"(= {1e6 / max(owner_us, replica_us):.0f}/s on one free core)"})
        raw_count, raw_last = r["raw_burst"]
        raw_rate = raw_count / max(1e-9, (raw_last - r["raw_started_ns"]) / 1e9)
        raw_us = r["raw_cpu"] / r["burst_n"] * 1e6
        rows[-1]["reference"] += (f"; raw zenoh puts of {r['size']} B: {raw_rate:.0f}/s received "
                                  f"({raw_count} of {r['burst_n']}), owner CPU {raw_us:.0f} us"
                                  f" per put")
        batched, b_rate, b_replica_us = _replicated(r, "batched", r["batched_ns"])
        b_owner_us = r["batched_owner_cpu"] / r["burst_n"] * 1e6
        rows.append({
            "benchmark": f"graph updates replicated per second, ticks of {TICK} as one message "
                         f"(burst of 20,000), {label}",
            "measured": b_rate, "unit": "updates/s", "target": ">= 20000 updates/s",
            "passed": b_rate >= 20_000 and batched == r["burst_n"],
            "reference": f"{r['burst_n'] - batched} of {r['burst_n']} lost; CPU per update: "
                         f"owner {b_owner_us:.0f} us, replica {b_replica_us:.0f} us (unbatched "
                         f"above: {owner_us:.0f} / {replica_us:.0f} us; a raw put {raw_us:.0f} "
                         f"us); raw zenoh {raw_rate:.0f} puts/s"})
        b_sustained = r["counts"].get("batched_sustained", 0)
        b_lost = r["sustained_n"] - b_sustained
        rows.append({
            "benchmark": f"updates lost at a sustained 10,000/s in ticks of {TICK}, {label}",
            "measured": b_lost, "unit": "updates", "target": "0 (at >= 9,500/s achieved)",
            "passed": b_lost == 0 and r["batched_sustained_rate"] >= 9_500,
            "reference": f"owner kept up {r['batched_sustained_rate']:.0f}/s; latency median "
                         f"{_quantile(r['latencies_ns'].get('batched_sustained', [0]), 0.5):.3f}"
                         f" ms (the first update of a tick waits for its end)"})
        late = r["late"]
        rows.append({
            "benchmark": f"late joiner in sync with a 50,000-node graph, {label}",
            "measured": late["seconds"], "unit": "s", "target": "<= 1 s",
            "passed": late["synced"] and late["seconds"] <= 1.0 and late["nodes"] >= BIG,
            "reference": f"{late['nodes']} nodes in {late['parts']} part(s); CPU "
                         f"{late['cpu_s']:.2f} s in the joiner; "
                         f"raw zenoh query answered with {late['raw_bytes'] / 1e6:.1f} MB "
                         f"(the snapshot's size): {late['raw_s']:.2f} s; steps (ms after the "
                         f"replica was created): " + ", ".join(
                             f"{k} {v:.0f}" for k, v in late["steps_ms"].items())
                         + f"; {late['with_session_s']:.2f} s including opening the session "
                           f"and connecting"})
    rows += _cpu_rows(quick)
    enc = {row["encoding"]: row for row in _encodings()}
    chosen = "orjson" if "orjson" in enc else "json module"
    rows.append({
        "benchmark": f"graph delta encode+decode CPU, JSON by {chosen} (chosen) vs msgpack",
        "measured": enc[chosen]["us"], "unit": "us/delta", "target": "reference",
        "passed": True,
        "reference": "; ".join(f"{name} {row['us']:.2f} us/delta" for name, row in enc.items()
                               if name != chosen)
                     + f"; bytes JSON {enc[chosen]['bytes']} vs msgpack {enc['msgpack']['bytes']}"})
    return rows


if __name__ == "__main__":
    if sys.argv[1:2] == ["--replica"]:
        replica_main(int(sys.argv[2]), None if sys.argv[3] == "-" else sys.argv[3])
    elif sys.argv[1:2] == ["--breakdown"]:
        breakdown_main(int(sys.argv[2]), None if sys.argv[3] == "-" else sys.argv[3])
    elif sys.argv[1:2] == ["--late"]:
        late_main(int(sys.argv[2]), None if sys.argv[3] == "-" else sys.argv[3])
    else:
        for row in run(quick="--quick" in sys.argv):
            print(row)
