# Navigation parameters for the challenge, over the shipped defaults
# (cogarch/tier4_skills/navigation/navigation.yaml; Nav2 names).
robot_radius: 0.27              # TIAGo's base
local_costmap:
  update_frequency: 3.0         # Hz; the hall is small and people walk slowly
  width: 6                      # m
  height: 6
controller_server:
  FollowPath:
    max_vel_x: 0.5              # m/s: five minutes for the whole challenge
behavior_server:
  walker_yield:
    max_wait: 4.0               # s per walker and goal (default 15): people walking by in the
                                # lift hall are mostly boarding the cab; standing 13 s for one
                                # of them, the robot missed the cab (less helpful world,
                                # seeds 3, 13, 43, 62)
