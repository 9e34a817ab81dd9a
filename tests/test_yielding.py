"""Yielding to walkers: the robot stands, for a bounded time, when a walker's zone is about to
cross its path (cogarch/tier4_skills/navigation/yielding.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cogarch.components import Component
from cogarch.errors import ConfigError
from cogarch.knowledge_graph.transforms import Transform
from cogarch.sim.adapter import make_sim_runtime
from cogarch.sim.scenario import parse_scenario
from cogarch.sim.world import World
from cogarch.tier4_skills.navigation.skill import NavigationSkill, NavigationStatus
from cogarch.tier4_skills.navigation.yielding import Walker, WalkerYield

PATH = np.stack([np.linspace(0.0, 6.0, 61), np.zeros(61)], axis=1)  # along +x from (0, 0)
POSE = (0.0, 0.0, 0.0)


def test_a_walker_about_to_cross_the_path_makes_the_robot_stand() -> None:
    decider = WalkerYield()
    # A negative walker 2.5 m to the left of the path, coming across it at 0.5 m/s.
    crossing = Walker("w", 2.0, 2.5, 0.0, -0.5, 1.6)
    conflict = decider.decide(POSE, PATH, 0.3, [crossing], 0.1)
    assert conflict is not None and conflict.person == "w"
    assert 0.0 < conflict.time_to_conflict < decider.horizon
    assert conflict.intrusion > 0 and not decider.in_lane(0.0, 0.0, crossing)
    assert decider.yielding_to == "w"


def test_a_walker_going_away_or_too_slow_or_coming_at_the_robot_is_not_waited_for() -> None:
    decider = WalkerYield()
    away = Walker("away", 2.0, -2.0, 0.0, -0.5, 1.6)      # walking off, behind the path
    slow = Walker("slow", 2.0, 1.0, 0.0, -0.1, 1.6)       # tracker noise, not a walker
    assert decider.decide(POSE, PATH, 0.3, [away, slow], 0.1) is None
    # Head-on along the path: standing is no better than going on (the planners go round).
    oncoming = Walker("oncoming", 3.0, 0.0, -0.5, 0.0, 0.6)
    assert decider.decide(POSE, PATH, 0.3, [oncoming], 0.1) is None


def test_the_wait_for_one_person_is_capped_and_the_reason_says_so() -> None:
    decider = WalkerYield(max_wait=2.0)
    stopped_on_path = Walker("w", 2.0, 0.9, 0.0, -0.3, 0.9)  # keeps coming, never passes
    stood = 0
    for _ in range(60):  # 6 s of cycles at 10 Hz, the walker's prediction unchanged
        if decider.decide(POSE, PATH, 0.3, [stopped_on_path], 0.1) is not None:
            stood += 1
    assert stood == 20  # 2 s, then on
    record = decider.records["w"]
    assert record.capped and record.seconds == pytest.approx(2.0)
    assert decider.notes() == [record.describe(2.0)]
    assert "yielded to w for 2.0 s" in decider.notes()[0]
    assert "then went on at the 2 s cap" in decider.notes()[0]
    decider.reset()
    assert decider.records == {} and decider.yielding_to is None


def test_max_wait_zero_never_yields() -> None:
    decider = WalkerYield(max_wait=0.0)
    assert decider.decide(POSE, PATH, 0.3, [Walker("w", 2.0, 2.5, 0.0, -0.5, 1.6)], 0.1) is None


def test_bad_yield_parameters_name_the_key() -> None:
    with pytest.raises(ConfigError, match="behavior_server.walker_yield.max_wait"):
        NavigationSkill(config={"behavior_server": {"walker_yield": {"max_wait": -1}}})
    with pytest.raises(ConfigError, match="behavior_server.walker_yield.horizn.*horizon"):
        NavigationSkill(config={"behavior_server": {"walker_yield": {"horizn": 5}}})
    with pytest.raises(ConfigError, match="expected a number"):
        NavigationSkill(config={"behavior_server": {"walker_yield": {"margin": "wide"}}})


ROOM = """
name: crossing
map:
  resolution: 0.05
  rooms: [[0.0, 0.0, 10.0, 7.0]]
robot:
  start: [1.0, 2.0, 0.0]
  max_linear_speed: 0.3
people:
  - id: walker
    position: [5.0, 6.2, -1.5708]
    mood: negative
    waypoints: [[5.0, 0.6], [5.0, 6.2]]
    speed: 0.5
"""


class TruePeople(Component):
    """The simulator's people, with their true velocity, written into the graph."""

    name = "true_people"
    rate_hz = 20.0

    def __init__(self, world: World) -> None:
        super().__init__()
        self.world = world

    def step(self) -> None:
        for p in self.world.people:
            self.graph.add_node(p.id, "person")
            self.graph.update_node(p.id, mood=p.mood, velocity=[p.vx, p.vy])
            self.graph.set_transform("map", p.id, Transform.from_2d(p.x, p.y, p.yaw), self.now)


def crossing_run(max_wait: float) -> tuple[NavigationSkill, list[tuple[float, float, float]]]:
    runtime, world = make_sim_runtime(World.from_scenario(parse_scenario(ROOM)))
    nav = NavigationSkill(occupancy_map=world.occupancy_map,
                          config={"social_mode": "mood",
                                  "behavior_server": {"walker_yield": {"max_wait": max_wait}}})
    runtime.add(nav)
    runtime.add(TruePeople(world))
    runtime.activate("true_people")
    runtime.activate("navigation")
    nav.set_goal(9.0, 2.0)
    trace = []
    while runtime.clock.now() < 120.0 and nav.status is NavigationStatus.ACTIVE:
        runtime.run(duration=0.1)
        walker = world.people[0]
        trace.append((math.hypot(world.robot.x - walker.x, world.robot.y - walker.y),
                      world.robot.v, float(nav.yielding_to is not None)))
    return nav, trace


def test_the_robot_stands_for_a_negative_walker_crossing_its_path_then_goes_on() -> None:
    nav, trace = crossing_run(15.0)
    assert nav.status is NavigationStatus.SUCCEEDED, nav.failure_reason
    assert "yielded to walker" in nav.result_reason
    stood = [v for _, v, yielding in trace if yielding]
    assert stood and sorted(stood)[len(stood) // 2] < 0.01  # standing (after braking)
    assert sum(y for _, _, y in trace) * 0.1 <= 15.0 + 0.2  # the cap holds
    # It keeps much further from the walker than the same robot that never yields (measured
    # 1.48 against 1.11 m; the walker turns back at the end of its beat, which no constant-
    # velocity prediction foresees, so not the whole 1.6 m).
    _, never = crossing_run(0.0)
    assert min(d for d, _, _ in trace) >= min(d for d, _, _ in never) + 0.25


# ---------------------------------------------------------------- beats (walkers to and fro)
def _patrol(decider: WalkerYield, cycles: int = 1, rate: float = 10.0) -> float:
    """Feed a walker patrolling x = 3, y 1.0 .. 5.0 at 0.5 m/s (1 s stop at each end), seen as
    a new track each leg (the tracker loses walkers out of view); the time at the end."""
    t, leg = 0.0, 0
    for _ in range(cycles):
        for y0, y1 in ((5.0, 1.0), (1.0, 5.0)):
            steps = int(abs(y1 - y0) / 0.5 * rate)
            vy = 0.5 if y1 > y0 else -0.5
            for i in range(steps):
                y = y0 + vy * i / rate
                decider.observe([Walker(f"track_{leg}", 3.0, y, 0.0, vy, 1.6)], t)
                t += 1.0 / rate
            for _ in range(int(rate)):  # the stop at the end: standing
                decider.observe([Walker(f"track_{leg}", 3.0, y1, 0.0, 0.0, 1.6)], t)
                t += 1.0 / rate
            leg += 1
    return t


def test_a_beat_is_learned_from_tracks_whatever_their_ids() -> None:
    decider = WalkerYield()
    _patrol(decider)
    assert len(decider.beats) == 1
    beat = decider.beats[0]
    ends = sorted(float(v) for v in beat.point(np.array([beat.lo, beat.hi]))[:, 1])
    assert ends == pytest.approx([1.0, 5.0], abs=0.1)
    assert beat.lo_turn and beat.hi_turn and beat.speed == pytest.approx(0.5, abs=0.05)
    assert beat.waits and min(beat.waits) == pytest.approx(1.0, abs=0.2)


def test_a_beat_predicts_the_walker_back_from_its_far_end() -> None:
    decider = WalkerYield()
    now = _patrol(decider)
    # Seen last standing at y = 5 (the far end); then going down again.
    decider.observe([Walker("again", 3.0, 4.0, 0.0, -0.5, 1.6)], now)
    beat = decider.beats[0]
    y = beat.point(beat.predict(np.array([0.0, 4.0, 8.0, 12.0]), (1.0,)))[0, :, 1]
    # 4.0 -> 2.0 -> 1.0 (at the end at 6 s, stands 1 s, back up) -> 1.5 ... -> 3.5
    assert y == pytest.approx([4.0, 2.0, 1.5, 3.5], abs=0.15)


def test_the_robot_stands_for_a_walker_it_cannot_see_on_a_known_beat() -> None:
    decider = WalkerYield()
    now = _patrol(decider)
    decider.observe([Walker("again", 3.0, 4.5, 0.0, -0.5, 1.6)], now)
    # The robot's way crosses the beat at y = 2; the walker, out of view now, comes down.
    path = np.stack([np.linspace(0.0, 7.0, 71), np.full(71, 2.0)], axis=1)
    far = (0.0, 2.0, 0.0)  # 3 m off: it goes on while a second more leaves a safe place
    assert decider.decide(far, path, 0.3, [], 0.1, now=now + 0.5, people=[]) is None
    pose = (1.25, 2.0, 0.0)  # at the edge of the walker's zone round the beat: it stands
    conflict = decider.decide(pose, path, 0.3, [], 0.1, now=now + 0.5, people=[])
    assert conflict is not None and conflict.person == decider.beats[0].id
    assert conflict.look_at is not None and conflict.look_at[1] < 4.5  # where they are now
    (x0, y0, x1, y1, reach), = decider.lanes()  # and it is a lane to go round
    assert (x0, x1) == pytest.approx((3.0, 3.0), abs=0.1) and reach == pytest.approx(1.85)
    assert sorted((y0, y1)) == pytest.approx([0.7, 5.3], abs=0.15)


def test_a_standing_person_is_no_beat() -> None:
    decider = WalkerYield()
    rng = np.random.default_rng(0)
    for i in range(300):  # tracker noise round a standing person, up to ~0.25 m/s
        vx, vy = rng.normal(0.0, 0.15, 2)
        decider.observe([Walker("still", 2.0 + rng.normal(0, 0.05), 0.5 + rng.normal(0, 0.05),
                                float(vx), float(vy), 1.6)], i * 0.1)
    pose, path = (0.0, 0.0, 0.0), PATH
    assert decider.decide(pose, path, 0.3, [], 0.1, now=30.0, people=[]) is None
    assert decider.lanes() == []
