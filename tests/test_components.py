"""Activation semantics (BICA), rates, failure isolation and notification, wiring errors."""

from __future__ import annotations

import pytest

from cogarch.clock import SimClock
from cogarch.components import Component, ComponentState
from cogarch.errors import WiringError
from cogarch.registry import Registry
from cogarch.runtime import USER, Runtime


class Recorder(Component):
    """Counts ticks and remembers lifecycle calls."""

    def __init__(self, name: str, deps: tuple[str, ...] = (), rate_hz: float = 10.0,
                 log: list[str] | None = None) -> None:
        super().__init__(name, rate_hz=rate_hz, dependencies=deps)
        self.ticks = 0
        self.log = log if log is not None else []
        self.failures: list[tuple[str, str]] = []

    def on_activate(self) -> None:
        self.log.append(f"+{self.name}")

    def step(self) -> None:
        self.ticks += 1

    def on_deactivate(self) -> None:
        self.log.append(f"-{self.name}")

    def on_dependency_failed(self, dependency: str, reason: str) -> None:
        self.failures.append((dependency, reason))


class Exploding(Recorder):
    def step(self) -> None:
        super().step()
        if self.ticks == 3:
            raise ValueError("sensor unplugged")


def make_runtime(*components: Component) -> Runtime:
    runtime = Runtime(clock=SimClock(), registry=Registry("component"))
    for component in components:
        runtime.add(component)
    return runtime


def test_activating_a_component_activates_its_dependencies_first() -> None:
    log: list[str] = []
    runtime = make_runtime(Recorder("a", ("b",), log=log), Recorder("b", ("c",), log=log),
                           Recorder("c", log=log))
    runtime.activate("a")
    assert log == ["+c", "+b", "+a"]
    assert runtime.activators("b") == ["a"]
    assert runtime.activators("c") == ["b"]
    runtime.deactivate("a")
    assert log[3:] == ["-a", "-b", "-c"]
    assert runtime.active_components() == []


def test_diamond_keeps_shared_dependency_until_both_paths_release_it() -> None:
    runtime = make_runtime(Recorder("a", ("b", "c")), Recorder("b", ("d",)),
                           Recorder("c", ("d",)), Recorder("d"), Recorder("x", ("c",)))
    runtime.activate("a")
    assert sorted(runtime.activators("d")) == ["b", "c"]
    runtime.activate("x")  # a second activator of c
    runtime.deactivate("a")
    assert not runtime.is_active("b")
    assert runtime.is_active("c") and runtime.is_active("d")
    assert runtime.activators("d") == ["c"]
    runtime.deactivate("x")
    assert runtime.active_components() == []


def test_two_independent_activators_then_one_leaves() -> None:
    runtime = make_runtime(Recorder("move", ("navigation",)), Recorder("guide", ("navigation",)),
                           Recorder("navigation"))
    runtime.activate("move")
    runtime.activate("guide")
    runtime.deactivate("move")
    assert runtime.is_active("navigation")
    assert runtime.activators("navigation") == ["guide"]
    runtime.deactivate("guide")
    assert not runtime.is_active("navigation")


def test_user_and_component_activations_are_counted_separately() -> None:
    runtime = make_runtime(Recorder("a", ("b",)), Recorder("b"))
    runtime.activate("b")
    runtime.activate("a")
    runtime.deactivate("a")
    assert runtime.is_active("b")
    assert runtime.activators("b") == [USER]


def test_deactivated_dependency_stops_ticking() -> None:
    runtime = make_runtime(Recorder("a", ("b",), rate_hz=10), Recorder("b", rate_hz=10))
    runtime.activate("a")
    runtime.run(duration=1.0)
    b = runtime.component("b")
    ticks = b.ticks
    runtime.deactivate("a")
    runtime.run(duration=1.0)
    assert b.ticks == ticks


def test_rate_five_hz_ticks_fifty_times_in_ten_simulated_seconds() -> None:
    runtime = make_runtime(Recorder("five", rate_hz=5), Recorder("other", rate_hz=7))
    runtime.activate("five")
    runtime.activate("other")
    # Ticks fall on t = 0, 0.2, ..., 9.8: 50 in the half-open window [0, 10).
    runtime.run(duration=10.0)
    assert runtime.component("five").ticks == 50
    assert runtime.component("other").ticks == 70
    assert runtime.clock.now() == pytest.approx(10.0, abs=1e-6)


def test_failing_step_is_isolated_and_activators_are_notified() -> None:
    runtime = make_runtime(Recorder("action", ("detector", "navigation")),
                           Exploding("detector", ("camera",)), Recorder("camera"),
                           Recorder("navigation"))
    runtime.activate("action")
    runtime.run(duration=2.0)
    detector = runtime.component("detector")
    assert detector.state is ComponentState.FAILED
    assert isinstance(detector.error, ValueError)
    assert "sensor unplugged" in detector.failure_reason
    assert detector.ticks == 3
    action = runtime.component("action")
    assert action.failures and action.failures[0][0] == "detector"
    assert not runtime.is_active("camera")  # released by the failed detector
    assert runtime.is_active("navigation") and runtime.is_active("action")
    assert action.ticks == 20  # kept ticking at 10 Hz for the whole 2 s
    assert [e.kind for e in runtime.events if e.component == "detector"] == ["activated", "failed"]


def test_failed_component_is_cleared_when_released_and_can_restart() -> None:
    runtime = make_runtime(Exploding("detector"))
    runtime.activate("detector")
    runtime.run(duration=1.0)
    assert runtime.component("detector").failed
    runtime.deactivate("detector")
    assert runtime.component("detector").state is ComponentState.INACTIVE
    runtime.activate("detector")
    assert runtime.is_active("detector")
    assert runtime.component("detector").error is None


def test_unknown_dependency_names_who_needs_it_and_lists_known() -> None:
    runtime = make_runtime(Recorder("social_move", ("navigaton",)), Recorder("navigation"))
    with pytest.raises(WiringError) as excinfo:
        runtime.activate("social_move")
    message = str(excinfo.value)
    assert "social_move" in message and "navigaton" in message
    assert "did you mean 'navigation'" in message and "known:" in message
    assert runtime.active_components() == []


def test_dependency_cycle_is_a_wiring_error() -> None:
    runtime = make_runtime(Recorder("a", ("b",)), Recorder("b", ("c",)), Recorder("c", ("a",)))
    with pytest.raises(WiringError, match="dependency cycle: a -> b -> c -> a"):
        runtime.activate("a")
    assert runtime.active_components() == []


def test_duplicate_names_are_rejected() -> None:
    runtime = make_runtime(Recorder("navigation"))
    with pytest.raises(WiringError, match="duplicate component name 'navigation'"):
        runtime.add(Recorder("navigation"))
    registry = Registry("component", builtins={"navigation": "x:Y"})
    with pytest.raises(WiringError, match="duplicate component name 'navigation'"):
        registry.register("navigation", Recorder)


def test_registry_resolves_lazily_and_reports_broken_targets() -> None:
    registry = Registry("component", builtins={"recorder": f"{__name__}:Recorder",
                                               "broken": "no_such_module:Thing"})
    runtime = Runtime(registry=registry)
    assert registry.resolve("recorder") is Recorder
    with pytest.raises(WiringError, match="cannot be loaded"):
        registry.resolve("broken")
    with pytest.raises(WiringError, match="unknown component 'recordr'.*did you mean 'recorder'"):
        runtime.activate("recordr")


def test_same_seed_same_run_on_the_simulated_clock() -> None:
    import numpy as np

    class Noisy(Component):
        rate_hz = 13.0

        def __init__(self, name: str, seed: int) -> None:
            super().__init__(name)
            self.rng = np.random.default_rng(seed)
            self.samples: list[tuple[float, float]] = []

        def step(self) -> None:
            self.samples.append((self.now, float(self.rng.normal())))

    def run(seed: int) -> list[tuple[float, float]]:
        runtime = make_runtime(Noisy("n", seed), Recorder("other", rate_hz=3))
        runtime.activate("n")
        runtime.activate("other")
        runtime.run(duration=5.0)
        return runtime.component("n").samples

    assert run(4) == run(4)
    assert run(4) != run(5)


def test_third_party_component_found_through_entry_point(tmp_path, monkeypatch) -> None:
    # A minimal installed distribution: metadata with an entry point in the cogarch group.
    package = tmp_path / "beacon_skill.py"
    package.write_text("from cogarch.components import Component\n"
                       "class Beacon(Component):\n    rate_hz = 1.0\n")
    dist = tmp_path / "beacon_skill-0.1.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: beacon-skill\nVersion: 0.1\n")
    (dist / "entry_points.txt").write_text("[cogarch.components]\nbeacon = beacon_skill:Beacon\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    registry = Registry("component", "cogarch.components", {"navigation": f"{__name__}:Recorder"})
    runtime = Runtime(registry=registry)
    assert "beacon" in registry.names()
    assert runtime.activate("beacon").rate_hz == 1.0
    with pytest.raises(WiringError, match="entry point of beacon-skill"):
        registry.register("beacon", Recorder)


def test_a_component_logs_with_its_name_and_the_clock_time(caplog) -> None:
    class Greeter(Component):
        rate_hz = 2.0

        def step(self) -> None:
            self.log.info("hello number %d", len(seen) + 1)
            if self.now >= 0.5:
                self.log.warning("done")

    seen: list = []
    runtime = make_runtime(Greeter("greeter"))
    runtime.subscribe_log(seen.append)
    runtime.activate("greeter")
    with caplog.at_level("INFO", logger="cogarch"):
        runtime.run(duration=0.9)
    assert [(line.time, line.level, line.component, line.message) for line in seen] == [
        (0.0, "info", "greeter", "hello number 1"), (0.5, "info", "greeter", "hello number 2"),
        (0.5, "warning", "greeter", "done")]
    assert runtime.log_lines == seen
    assert seen[2].line() == "[    0.50s] warning greeter: done"
    assert ("cogarch.greeter", 30, "[0.50 s] done") in caplog.record_tuples
    # A component of its own with a `log` attribute keeps it (the recorder's list).
    assert Recorder("r").log == []
