"""Remote activation over the in-process bus: BICA across runtimes, death, hang, failures."""

from __future__ import annotations

import time

import pytest

from cogarch.components import Component
from cogarch.runtime import Runtime
from cogarch.transport.bus import InProcessBus, InProcessNetwork
from cogarch.transport.remote_activation import RemoteComponent, serve_activations


class Tracker(Component):
    name = "people_tracker"
    rate_hz = 10.0

    def __init__(self, name: str | None = None, *, explode_at: int | None = None) -> None:
        super().__init__(name)
        self.ticks = 0
        self.explode_at = explode_at

    def step(self) -> None:
        self.ticks += 1
        if self.explode_at is not None and self.ticks >= self.explode_at:
            raise RuntimeError("camera unplugged")


class SocialMove(Component):
    name = "social_move"
    dependencies = ("people_tracker",)

    def __init__(self) -> None:
        super().__init__()
        self.failures: list[tuple[str, str]] = []
        self.lost: list[tuple[str, str]] = []
        self.restored: list[str] = []

    def on_dependency_failed(self, dependency: str, reason: str) -> None:
        self.failures.append((dependency, reason))

    def on_dependency_lost(self, dependency: str, reason: str) -> None:
        self.lost.append((dependency, reason))

    def on_dependency_restored(self, dependency: str) -> None:
        self.restored.append(dependency)


class Processes:
    """A host runtime ('tracker') and an activator runtime ('main') on one in-process network."""

    def __init__(self, lease: float = 5.0, explode_at: int | None = None) -> None:
        self.network = InProcessNetwork()
        self.host_bus = InProcessBus("tracker", self.network)
        self.main_bus = InProcessBus("main", self.network)
        self.host = Runtime()
        self.tracker = self.host.add(Tracker(explode_at=explode_at))
        self.server = serve_activations(self.host, self.host_bus, lease=lease)
        self.main = Runtime()
        self.proxy = self.main.add(RemoteComponent("people_tracker", host="tracker",
                                                   bus=self.main_bus))
        self.move = self.main.add(SocialMove())

    def tick(self, seconds: float = 0.2) -> None:
        """Let both runtimes run for ``seconds`` of simulated time."""
        self.host.run(duration=seconds)
        self.main.run(duration=seconds)


def test_activating_a_stand_in_activates_the_remote_component_and_deactivation_releases_it() -> None:
    p = Processes()
    p.main.activate("social_move")
    p.tick()
    assert p.host.is_active("people_tracker")
    assert p.host.activators("people_tracker") == [p.proxy.activator]
    assert p.proxy.activator.startswith("remote:main@")
    assert p.proxy.remote_state == "active"
    p.main.deactivate("social_move")
    p.tick()
    assert not p.host.is_active("people_tracker")
    assert p.server.held() == {}


def test_a_dead_activator_process_has_its_activations_released() -> None:
    p = Processes()
    p.host.activate("people_tracker")  # the host's user holds it too
    p.main.activate("social_move")
    p.tick()
    assert len(p.host.activators("people_tracker")) == 2
    p.main_bus.close()  # the main process dies: its liveliness token goes
    p.host.run(duration=0.1)
    assert p.host.activators("people_tracker") == ["<user>"]
    assert p.server.releases[0].activator == p.proxy.activator
    assert "left the network" in p.server.releases[0].reason


def test_a_hung_activator_is_released_when_its_heartbeats_stop_for_a_lease() -> None:
    p = Processes(lease=0.3)
    p.main.activate("social_move")
    p.tick()
    assert p.host.is_active("people_tracker")
    started = time.monotonic()
    while p.host.is_active("people_tracker") and time.monotonic() - started < 2.0:
        p.host.run(duration=0.05)  # the main runtime no longer ticks: no heartbeats
        time.sleep(0.02)
    assert not p.host.is_active("people_tracker")
    assert 0.3 <= time.monotonic() - started < 1.0
    assert "no heartbeat" in p.server.releases[0].reason
    p.main.run(duration=0.2)  # the stand-in learns it was released and fails
    assert p.proxy.failed and "released" in p.proxy.failure_reason
    assert p.move.failures and p.move.failures[0][0] == "people_tracker"


def test_a_live_activator_keeps_its_activation_past_the_lease() -> None:
    p = Processes(lease=0.4)
    p.main.activate("social_move")
    started = time.monotonic()
    while time.monotonic() - started < 1.0:
        p.tick(0.05)
        time.sleep(0.01)
    assert p.host.is_active("people_tracker") and p.proxy.active


def test_a_remote_failure_fails_the_stand_in_and_tells_its_activators() -> None:
    p = Processes(explode_at=3)
    p.main.activate("social_move")
    p.tick(1.0)
    assert p.tracker.failed
    assert p.proxy.failed and "camera unplugged" in p.proxy.failure_reason
    assert p.move.failures[0][0] == "people_tracker"
    p.tick()
    assert p.host.activators("people_tracker") == []  # the failed stand-in let go


def test_the_host_going_away_fails_the_stand_in_when_it_does_not_come_back() -> None:
    p = Processes()
    p.proxy.recovery_timeout = 0.2
    p.main.activate("social_move")
    p.tick()
    p.host_bus.close()
    p.main.run(duration=0.1)
    assert p.proxy.active and p.proxy.link == "lost"
    assert p.move.lost and "left the network" in p.move.lost[0][1]
    started = time.monotonic()
    while p.proxy.active and time.monotonic() - started < 2.0:
        p.main.run(duration=0.05)
        time.sleep(0.02)
    assert p.proxy.failed and "did not come back within 0.2 s" in p.proxy.failure_reason
    assert p.move.failures[0][0] == "people_tracker"


def test_with_no_recovery_time_the_host_going_away_fails_the_stand_in_at_once() -> None:
    p = Processes()
    p.proxy.recovery_timeout = 0
    p.main.activate("social_move")
    p.tick()
    p.host_bus.close()
    p.main.run(duration=0.2)
    assert p.proxy.failed and "left the network" in p.proxy.failure_reason


def test_unknown_remote_component_and_missing_host_are_reported() -> None:
    p = Processes()
    ghost = p.main.add(RemoteComponent("ghost", host="tracker", bus=p.main_bus))
    nowhere = p.main.add(RemoteComponent("people_tracker_2", host="nobody", bus=p.main_bus,
                                         request_timeout=0.2))
    p.main.activate("ghost")
    p.main.activate("people_tracker_2")
    p.tick()
    assert ghost.failed and nowhere.active  # still waiting for 'nobody' to show up
    started = time.monotonic()
    while nowhere.active and time.monotonic() - started < 2.0:
        p.main.run(duration=0.1)
        time.sleep(0.02)
    assert ghost.failed and "unknown component 'ghost'" in ghost.failure_reason
    assert nowhere.failed and "no activation host 'nobody' answered" in nowhere.failure_reason


def test_lease_must_be_positive() -> None:
    with pytest.raises(ValueError, match="lease"):
        serve_activations(Runtime(), InProcessBus("x", InProcessNetwork()), lease=0)


class Broken(Component):
    name = "broken"

    def __init__(self, name: str | None = None) -> None:
        raise ValueError("missing calibration file")


def test_a_component_that_cannot_be_built_fails_the_request_not_the_host() -> None:
    from cogarch.registry import Registry

    p = Processes()
    p.host.registry = Registry("component", None, {"broken": f"{__name__}:Broken"})
    stand_in = p.main.add(RemoteComponent("broken", host="tracker", bus=p.main_bus))
    p.main.activate("broken")
    p.tick()
    assert stand_in.failed and "missing calibration file" in stand_in.failure_reason
    assert p.server.active
