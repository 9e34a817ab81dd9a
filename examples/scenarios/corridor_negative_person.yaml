# A trap for a wall-like personal zone (issue 13): a negative person (personal zone 1.6 m)
# stands beside the wall of a 2.4 m wide corridor, so no way past keeps 1.6 m from them (the
# robot's centre can get at most 1.38 m away). The
# robot takes the cheapest crossing (as far from them as the corridor allows, at the slowest
# safe speed) and reports the intrusion; it never fails for a zone alone.
#   cogarch sim examples/scenarios/corridor_negative_person.yaml --method mood --time-limit 60
name: corridor_negative_person
seed: 0
map:
  resolution: 0.05
  wall_thickness: 0.1
  rooms:
    - [0.0, 0.0, 12.0, 2.4]     # the corridor's outline
robot:
  start: start
  max_linear_speed: 0.3
waypoints:
  start: [1.0, 1.2, 0.0]
  end: [11.0, 1.2, 0.0]
people:
  - id: by_the_wall
    position: [6.0, 0.7, 3.1416]   # 0.65 m from the wall, facing the robot: at most 1.38 m
    mood: negative
goals: [end]
simulation:
  rate_hz: 20
  duration: 60
