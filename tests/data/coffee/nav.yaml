# Navigation parameters over the shipped defaults (Nav2 names, like the elevator challenge's).
social_mode: mood               # the paper's mood-adaptive social layer
controller_server:
  FollowPath:
    max_vel_x: 0.6              # m/s: a cup of coffee is carried gently
