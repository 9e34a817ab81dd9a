# Default navigation parameters. Names follow Nav2 (costmaps, planner_server, controller_server,
# behavior_server) and dwa_local_planner (the FollowPath controller), so a Nav2 user knows them.
social_mode: mood            # default (inflation only) | lu_smart (Lu & Smart) | mood (this paper)
robot_radius: 0.27           # m (TIAGo, the paper's robot, and the simulator's); used without a footprint
footprint: []                # [[x, y], ...] in base_link; the inscribed radius comes from it

global_costmap:
  update_frequency: 1.0      # Hz
  # Inflation before the people layers: a zone already keeps the robot at its personal radius,
  # and the costs under a zone are then those of the map alone (to tell people from walls).
  track_unknown_space: true
  plugins: [static_layer, obstacle_layer, inflation_layer, social_layer, proxemic_layer]
  static_layer: {plugin: StaticLayer}
  obstacle_layer: {plugin: ObstacleLayer, obstacle_max_range: 2.5, raytrace_max_range: 3.0}
  social_layer:               # the paper's zones: one Gaussian per person, covariance by mood
    plugin: SocialLayer
    amplitude: 252            # cost at the person (a zone is a cost, never a wall)
    radius_cost: 50           # cost at the personal-zone radius (this sets each mood's covariance)
    edge_margin: 0.25         # m: written out to r + 0.25, the edge the planners ride
    body_radius: 0.25         # m, the person's body (LETHAL)
    factor: 5                 # front stretch per m/s of a walker (Lu & Smart's)
    personal_zone_radius: {positive: 0.6, neutral: 0.9, negative: 1.6}
    belief_level: 0.8         # a mood belief's radius: the largest of the moods holding 80 %
  proxemic_layer: {plugin: ProxemicLayer, amplitude: 77, covariance: 0.25, cutoff: 10, factor: 5}
  inflation_layer: {plugin: InflationLayer, inflation_radius: 0.55, cost_scaling_factor: 3.0}

local_costmap:
  update_frequency: 5.0      # Hz
  rolling_window: true
  width: 10                  # m
  height: 10                 # m
  resolution: 0.05           # m/cell
  track_unknown_space: true
  plugins: [static_layer, obstacle_layer, inflation_layer, social_layer, proxemic_layer]
  static_layer: {plugin: StaticLayer}
  obstacle_layer: {plugin: ObstacleLayer, obstacle_max_range: 2.5, raytrace_max_range: 3.0}
  social_layer:               # the paper's zones: one Gaussian per person, covariance by mood
    plugin: SocialLayer
    amplitude: 252            # cost at the person (a zone is a cost, never a wall)
    radius_cost: 50           # cost at the personal-zone radius (this sets each mood's covariance)
    edge_margin: 0.25         # m: written out to r + 0.25, the edge the planners ride
    body_radius: 0.25         # m, the person's body (LETHAL)
    factor: 5                 # front stretch per m/s of a walker (Lu & Smart's)
    personal_zone_radius: {positive: 0.6, neutral: 0.9, negative: 1.6}
    belief_level: 0.8         # a mood belief's radius: the largest of the moods holding 80 %
  proxemic_layer: {plugin: ProxemicLayer, amplitude: 77, covariance: 0.25, cutoff: 10, factor: 5}
  inflation_layer: {plugin: InflationLayer, inflation_radius: 0.55, cost_scaling_factor: 3.0}

planner_server:
  expected_planner_frequency: 1.0   # Hz: replan at least this often
  neutral_cost: 50.0
  cost_factor: 3.0
  tolerance: 0.5                    # m: a goal on an obstacle moves to a free cell this near
  allow_unknown: false
  # A costmap whose enterable cells all cost the same (a static layer alone) is searched by
  # jump point search, at the exact optimum whatever its size (11-19 ms CPU on Nav2's
  # 1006 x 1674 warehouse and a 1000 x 1700 office floor, against A*'s 70-250 ms);
  # false always uses the A* below.
  jump_points: true
  # Other grids up to this size are searched exactly. On larger ones the exact A* gets a budget of
  # expansions (4x the octile distance, at least 1/64 of the grid); past it the search goes
  # coarse-to-fine: A* on cells coarse_factor times bigger, then full resolution within
  # corridor_margin coarse cells of that path. On a 1000 x 1700 office floor with inflation the
  # exact A* expands half the grid (~540 ms against ~100 ms); on Nav2's warehouse (static layer
  # only) coarse-to-fine is 2-3x faster than exact but up to 11 % dearer on one pair of four:
  # raise this limit where the optimum matters more than the time (benchmarks/bench_navigation.py).
  exact_search_max_cells: 600000
  coarse_factor: 4
  corridor_margin: 1
  # Straighten the 8-connected cell path wherever a straight segment costs no more (any
  # angle, no zig-zag); false follows the cell path itself. Off by default: straightened, the
  # mood-adaptive robot passes people further out than the paper reports (2 of its 14
  # findings no longer reproduce: the "just outside the zone" margin grows from +0.23 to
  # +0.30 m and +0.25 to +0.34 m; docs/navigation.md), and the walker yield was tuned on
  # cell paths. Turn it on for smoother, up to 4 % shorter paths.
  smooth_path: false

controller_server:
  controller_frequency: 10.0        # Hz
  xy_goal_tolerance: 0.15           # m
  yaw_goal_tolerance: 0.25          # rad
  required_movement_radius: 0.1     # m the robot must move within movement_time_allowance
  movement_time_allowance: 8.0      # s, or it counts as stuck
  zone_max_vel_x: 0.15              # m/s while inside a standing person's personal zone (mood)
  approach_margin: 0.05             # m outside a person's zone where an approach stops
  FollowPath:
    max_vel_x: 0.3                  # m/s, the paper's experiments
    min_vel_x: 0.0
    max_vel_theta: 1.0
    acc_lim_x: 1.0
    acc_lim_theta: 3.0
    vx_samples: 6
    vtheta_samples: 21
    sim_time: 1.5
    sim_granularity: 0.1
    # TurtleBot3's DWA tuning: follow the global path (which already weighs the costs); with
    # melodic's 0.6 / 0.8 / 0.01 the robot stops in front of any costly passage.
    path_distance_bias: 32.0
    goal_distance_bias: 20.0
    occdist_scale: 0.02
    lookahead: 1.0
    zone_penalty: 100.0             # added to a rollout entering a personal zone from outside (mood)

behavior_server:
  max_recovery_attempts: 4          # then the goal fails and the executive replans
  people_wait_time: 15.0            # s to stand and wait when only people's zones block the way
  # Mood mode: stand still while a walker's zone is about to cross the path (yielding.py).
  walker_yield:
    max_wait: 15.0                  # s per person and goal at most, then go on (0: never yield)
    horizon: 5.0                    # s: robot (along its path) and walkers predicted this far
    margin: 0.1                     # m added to each zone (the people tracker's error)
    beat_horizon: 20.0              # s: the way checked this far against a learned beat's walker
    turn_wait: 3.0                  # s a walker may stand at a beat's end until one is watched
    beat_memory: 60.0               # s a beat is remembered after its walker was last seen
  recoveries: [clear_costmaps, spin, backup]
  spin: {angle: 6.283, speed: 1.0, time_allowance: 10.0}
  backup: {distance: 0.15, speed: 0.05, time_allowance: 10.0}
