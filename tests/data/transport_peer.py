"""A second process for the two-process transport tests: a graph owner, a host or an activator.

Usage:
    transport_peer.py owner PORT RUN          publish graph 'robot'; stdin: "burst N",
                                              "stream" (change until "stop"), "quit"
    transport_peer.py follower PORT [LEASE]   mirror graph 'robot'; stdin: "state SEQ"
    transport_peer.py host PORT LEASE         run 'people_tracker' for remote activators
    transport_peer.py activator PORT LEASE    activate 'people_tracker' on host 'tracker'

Every line it prints is one JSON object, flushed, so the test can follow it.
"""

from __future__ import annotations

import json
import random
import sys
import threading
import time
import os

from cogarch.clock import WallClock
from cogarch.components import Component
from cogarch.knowledge_graph.graph import KnowledgeGraph
from cogarch.knowledge_graph.transforms import Transform
from cogarch.runtime import Runtime
from cogarch.transport.graph_replication import GraphPublisher
from cogarch.transport.remote_activation import RemoteComponent, serve_activations
from cogarch.transport.zenoh_session import ZenohBus, loopback


PARENT = os.getppid()


def say(**message: object) -> None:
    print(json.dumps(message), flush=True)


def graph_state(graph: KnowledgeGraph) -> dict:
    return {"nodes": {n: graph.node(n) for n in graph.nodes()},
            "arcs": sorted(graph.arcs()),
            "tfs": sorted((p, c, [round(v, 12) for v in t.matrix.ravel().tolist()], s)
                          for p, c, t, s in graph.transforms())}


def change_randomly(graph: KnowledgeGraph, rng: random.Random, i: int) -> None:
    """One of the changes a live robot makes: people move, appear, vanish; predicates flip."""
    people = graph.nodes("person")
    roll = rng.random()
    if roll < 0.1 or not people:
        person = f"person_{i}"
        graph.add_node(person, "person", mood=rng.choice(["positive", "neutral", "negative"]),
                       confidence=rng.random(), last_seen=i * 0.1)
        graph.set_transform("map", person, Transform.from_2d(rng.uniform(-5, 5), rng.uniform(-5, 5)))
    elif roll < 0.15 and len(people) > 3:
        graph.remove_node(rng.choice(people))
    elif roll < 0.25:
        person = rng.choice(people)
        label = rng.choice(["near", "facing"])
        if graph.has_arc("robot", person, label):
            graph.remove_arc("robot", person, label)
        else:
            graph.add_arc("robot", person, label)
    elif roll < 0.6:
        graph.update_node(rng.choice(people), last_seen=i * 0.1, confidence=rng.random())
    else:
        graph.set_transform("map", rng.choice(people),
                            Transform.from_2d(rng.uniform(-5, 5), rng.uniform(-5, 5),
                                              rng.uniform(-3, 3)), stamp=i * 0.1)


def owner(port: int, run: str) -> None:
    graph = KnowledgeGraph()
    graph.add_node("robot", "robot", run=run)
    graph.set_transform("map", "base_link", Transform.from_2d(1.0, 2.0, 0.5))
    with ZenohBus("owner", listen=[loopback(port)]) as bus:
        publisher = GraphPublisher(bus, graph, "robot")
        rng = random.Random(run)
        count = 0
        say(event="ready", seq=publisher.seq)
        stop = threading.Event()
        streaming: threading.Thread | None = None

        def stream() -> None:
            nonlocal count
            started = count
            while not stop.is_set():
                count += 1
                change_randomly(graph, rng, count)
                if count == started + 10:
                    say(event="streaming", seq=publisher.seq)
                time.sleep(0.0005)

        for line in sys.stdin:
            words = line.split()
            if words[:1] == ["burst"]:
                for _ in range(int(words[1])):
                    count += 1
                    change_randomly(graph, rng, count)
                say(event="done", seq=publisher.seq, state=graph_state(graph))
            elif words[:1] == ["stream"]:  # keep changing the graph until "stop"
                stop.clear()
                streaming = threading.Thread(target=stream)
                streaming.start()
            elif words[:1] == ["stop"] and streaming is not None:
                stop.set()
                streaming.join()
                say(event="done", seq=publisher.seq, state=graph_state(graph))
            elif words[:1] == ["quit"]:
                break


def follower(port: int, lease: float = 2.0) -> None:
    from cogarch.transport.graph_replication import GraphReplica

    with ZenohBus("follower", connect=[loopback(port)], lease=lease) as bus:
        graph = KnowledgeGraph()
        replica = GraphReplica(bus, graph, "robot")
        replica.wait_synced(timeout=120.0)
        say(event="synced", seq=replica.seq)
        for line in sys.stdin:
            if line.split()[:1] == ["state"]:  # "state SEQ": report once SEQ is applied
                replica.wait_for(int(line.split()[1]), timeout=120.0)
                say(event="state", seq=replica.seq, snapshots=replica.feed.snapshots,
                    state=graph_state(graph))


class PeopleTracker(Component):
    name = "people_tracker"
    rate_hz = 20.0


def host(port: int, lease: float) -> None:
    runtime = Runtime(clock=WallClock())
    runtime.add(PeopleTracker())
    with ZenohBus("tracker", listen=[loopback(port)], lease=lease) as bus:
        serve_activations(runtime, bus, lease=lease)
        runtime.subscribe(lambda e: say(event=e.kind, component=e.component, detail=e.detail))
        say(event="ready")
        while os.getppid() == PARENT:  # leave when the test goes away
            runtime.run(duration=0.05)


def activator(port: int, lease: float) -> None:
    runtime = Runtime(clock=WallClock())
    with ZenohBus("main", connect=[loopback(port)], lease=lease) as bus:
        proxy = runtime.add(RemoteComponent("people_tracker", host="tracker", bus=bus,
                                            rate_hz=20.0))
        runtime.activate("people_tracker")
        reported = None
        while os.getppid() == PARENT:  # leave when the test goes away
            runtime.run(duration=0.05)
            state = (proxy.state.value, proxy.remote_state)
            if state != reported:
                reported = state
                say(event="state", local=state[0], remote=state[1],
                    reason=proxy.failure_reason)


def main() -> None:
    role, port = sys.argv[1], int(sys.argv[2])
    if role == "owner":
        owner(port, sys.argv[3])
    elif role == "follower":
        follower(port, *map(float, sys.argv[3:4]))
    elif role == "host":
        host(port, float(sys.argv[3]))
    else:
        activator(port, float(sys.argv[3]))


if __name__ == "__main__":
    main()
