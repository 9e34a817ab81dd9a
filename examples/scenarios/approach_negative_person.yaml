# A trap for a wall-like personal zone (issue 13): the goal is 1.0 m in front of a negative
# person (personal zone 1.6 m) in an open 10 m x 10 m room, the robot 6 m from them. The
# mood-adaptive robot treats the goal as an approach: it stops at the edge of the 1.6 m zone,
# facing the goal, and succeeds with that reason; the other methods drive to the goal itself.
#   cogarch sim examples/scenarios/approach_negative_person.yaml --method mood --time-limit 60
name: approach_negative_person
seed: 0
map:
  resolution: 0.05
  wall_thickness: 0.1
  rooms:
    - [0.0, 0.0, 10.0, 10.0]
robot:
  start: start
  max_linear_speed: 0.3
waypoints:
  start: [2.0, 5.0, 0.0]
  in_front: [7.0, 5.0, 0.0]     # 1.0 m in front of the person: inside their 1.6 m zone
people:
  - id: person_3
    position: [8.0, 5.0, 3.1416]  # facing the robot, so the camera reads the mood
    mood: negative
goals: [in_front]
simulation:
  rate_hz: 20
  duration: 60
