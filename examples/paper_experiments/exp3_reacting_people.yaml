# Experiment 3 (beyond the paper): experiment 2's room, route and people, who now react to the
# robot by mood (cogarch/sim/reactions.py, after HuNavSim's behaviours): the negative person
# is scared and backs away from a robot that comes within 2 m, the positive person is curious
# and comes up to it (stopping 1.2 m away), the neutral person goes on standing.
name: exp3_reacting_people
seed: 0
reactions: by_mood
map:
  resolution: 0.05
  wall_thickness: 0.1
  rooms:
    - [0.0, 0.0, 10.0, 10.0]
robot:
  start: wp1
  max_linear_speed: 0.3
waypoints:
  wp1: [1.5, 1.5, 0.0]
  wp2: [8.5, 1.5, 1.5708]
  wp3: [8.5, 8.5, 1.5708]
people:
  - id: negative_person
    position: [4.5, 2.0, 3.1416]   # 0.5 m from the wp1 -> wp2 line
    mood: negative
  - id: positive_person
    position: [8.0, 4.0, -1.5708]  # 0.5 m from the wp2 -> wp3 line
    mood: positive
  - id: neutral_person
    position: [8.95, 6.6, -1.5708] # 0.45 m on the other side of the wp2 -> wp3 line
    mood: neutral
goals: [wp1, wp2, wp3]
simulation:
  rate_hz: 20
  duration: 150
