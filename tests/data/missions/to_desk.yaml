# Drive to the desk of tests/data/scenarios/one_room.yaml: the smallest mission with a goal
# (tests of recording a mission and of running one over ROS 2 and ROS 1).
mission: to_desk
domain: [topological_navigation]
states:
  go:
    goals: "(robot_at tiago desk)"
    transitions:
      - {on: reached, to: succeeded}
      - {on: failed, to: failed}
  succeeded: {final: true}
  failed: {final: true}
