"""Knowledge-base replication over the in-process bus: live changes, late joiner, restart."""

from __future__ import annotations

from pathlib import Path

import pytest

from cogarch.tier2_planner.fragments import load_domain
from cogarch.tier2_planner.knowledge_base import KnowledgeBase
from cogarch.transport.bus import InProcessBus, InProcessNetwork
from cogarch.transport.kb_replication import KnowledgePublisher, KnowledgeReplica

DATA = Path(__file__).parent / "data" / "pddl"
DOMAIN_FILES = [DATA / "delivery_navigation.pddl", DATA / "delivery_parcels.pddl"]


def new_kb(problem: bool = True) -> KnowledgeBase:
    kb = KnowledgeBase(load_domain(DOMAIN_FILES))
    if problem:
        kb.load_problem(DATA / "delivery_problem.pddl")
    return kb


def state(kb: KnowledgeBase) -> tuple:
    return kb.instances(), kb.facts(), kb.function_values(), kb.goals


@pytest.fixture()
def network() -> InProcessNetwork:
    return InProcessNetwork()


def test_late_joiner_mirrors_the_problem_then_follows_each_change(network: InProcessNetwork) -> None:
    owner, mirror = new_kb(), new_kb(problem=False)
    publisher = KnowledgePublisher(InProcessBus("executive", network), owner, "robot")
    replica = KnowledgeReplica(InProcessBus("monitor", network), mirror, "robot")
    assert replica.wait_synced(1.0)
    assert state(mirror) == state(owner)
    owner.add_fact("(robot_at tiago hall)")
    owner.remove_fact("(robot_at tiago kitchen)")
    owner.set_function("(battery tiago)", 42.5)
    owner.set_goals(["(robot_at tiago office)"])
    owner.remove_instance("box", cascade=True)
    assert replica.wait_for(publisher.seq, 1.0)
    assert state(mirror) == state(owner)
    assert mirror.holds("(robot_at tiago hall)") and mirror.function("(battery tiago)") == 42.5
    assert not replica.errors and replica.feed.duplicates == 0


def test_restarted_owner_replaces_the_mirror_contents(network: InProcessNetwork) -> None:
    mirror = new_kb(problem=False)
    bus = InProcessBus("executive", network)
    first = new_kb()
    KnowledgePublisher(bus, first, "robot")
    replica = KnowledgeReplica(InProcessBus("monitor", network), mirror, "robot")
    replica.wait_synced(1.0)
    bus.close()
    second = new_kb()
    second.remove_instance("box", cascade=True)
    second.add_fact("(robot_at tiago office)")
    KnowledgePublisher(InProcessBus("executive", network), second, "robot")
    assert replica.wait_synced(1.0)
    assert state(mirror) == state(second)
    assert replica.feed.snapshots == 2


def test_a_replica_on_another_domain_reports_what_it_cannot_apply(network: InProcessNetwork) -> None:
    owner = new_kb()
    mirror = KnowledgeBase(load_domain([DATA / "delivery_navigation.pddl"]))  # no parcels
    KnowledgePublisher(InProcessBus("executive", network), owner, "robot")
    replica = KnowledgeReplica(InProcessBus("monitor", network), mirror, "robot")
    replica.wait_synced(1.0)
    assert any("parcel" in e for e in replica.errors)
    assert mirror.holds("(robot_at tiago kitchen)")  # what the domain allows still arrives


def test_knowledge_replication_component_mirrors_inside_a_runtime(
        network: InProcessNetwork) -> None:
    from cogarch.runtime import Runtime
    from cogarch.transport.kb_replication import KnowledgeReplication

    owner_kb, mirror_kb = new_kb(), new_kb(problem=False)
    executive, monitor = Runtime(), Runtime()
    executive.add(KnowledgeReplication(InProcessBus("executive", network), owner_kb,
                                       publish_as="robot"))
    monitor.add(KnowledgeReplication(InProcessBus("monitor", network), mirror_kb,
                                     follow="robot"))
    executive.activate("knowledge_replication")
    monitor.activate("knowledge_replication")
    owner_kb.add_fact("(robot_at tiago office)")
    monitor.run(max_ticks=1)
    assert state(mirror_kb) == state(owner_kb)
    with pytest.raises(ValueError, match="exactly one"):
        KnowledgeReplication(InProcessBus("x", network), owner_kb)


def test_malformed_knowledge_changes_are_dropped_before_the_knowledge_base(
        network: InProcessNetwork) -> None:
    import json

    owner, mirror = new_kb(), new_kb(problem=False)
    publisher = KnowledgePublisher(InProcessBus("executive", network), owner, "robot")
    replica = KnowledgeReplica(InProcessBus("monitor", network), mirror, "robot")
    assert replica.wait_synced(1.0)
    attacker = InProcessBus("attacker", network)
    head = {"w": publisher.feed.run, "s": publisher.seq + 1}
    for change in ({"k": "fact", "p": "robot_at", "a": "tiago hall"},      # not a list
                   {"k": "fn", "n": "battery", "a": ["tiago"], "v": float("inf")},
                   {"k": "goals", "g": [3]}, {"k": "drop_table"}):
        attacker.publish("cogarch/feed/kb/robot/delta", json.dumps(dict(head, c=change)).encode())
    replica.poll()
    assert sum(replica.feed.dropped.values()) == 4 and replica.synced
    assert state(mirror) == state(owner) and not replica.errors


def test_knowledge_changes_of_one_batch_arrive_together(network: InProcessNetwork) -> None:
    owner, mirror = new_kb(), new_kb(problem=False)
    publisher = KnowledgePublisher(InProcessBus("executive", network), owner, "robot")
    replica = KnowledgeReplica(InProcessBus("monitor", network), mirror, "robot")
    assert replica.wait_synced(1.0)
    with publisher.batch():
        owner.add_fact("(robot_at tiago hall)")
        owner.remove_fact("(robot_at tiago kitchen)")
        owner.set_function("(battery tiago)", 42.5)
        replica.poll()
        assert not mirror.holds("(robot_at tiago hall)")  # not sent before the batch ends
    assert replica.wait_for(publisher.seq, 1.0)
    assert state(mirror) == state(owner) and replica.feed.gaps == 0
