# One 6 m x 3 m room with two waypoints: the smallest world a mission can drive in
# (tests of the mission runner and of recording a mission).
map: {rooms: [[0, 0, 6, 3]]}
robot: {start: [1.0, 1.5, 0.0]}
waypoints:
  entrance: [1.0, 1.5, 0.0]
  desk: [4.5, 1.5, 0.0]
