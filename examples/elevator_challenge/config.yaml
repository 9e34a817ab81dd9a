# SciRoc 2019 E04 "take the elevator": `cogarch run examples/elevator_challenge [--seed N]`.
mission: mission.yaml            # the state machine (docs/missions.md)
problem: problem.pddl            # what the robot knows at the start (objects, links)
world: world.yaml                # the arena (docs/scenarios.md)
navigation: navigation.yaml      # navigation parameters over the defaults (Nav2 names)
shop_list: shop_list.json        # the data hub's shop list: the goal shop gives the floor
time_limit: 300                  # seconds, as in the competition
robot: tiago                     # PDDL instance names
elevator: main_elevator

passengers:                      # who rides the elevator, to which floor ("random": drawn per seed)
  rider: 0                       # in the cab at floor 1 when the mission starts
  waiting_left: random
  waiting_right: random
  upstairs_waiting: 0            # waits on floor 2 to go down

variation:                       # what changes from seed to seed
  position_jitter: 0.2           # m, standing people outside the cab
  moods: [waiting_left, waiting_right, waiting_back, rider, upstairs_waiting]
  mood_weights: {positive: 0.4, neutral: 0.4, negative: 0.2}
  response_delay: [0.5, 2.0]     # s before a person answers

faults: []                       # add with --fault: doors_stay_closed, door_blocked, no_press, no_answer
door_blocker: waiting_back       # who stands in the doorway in the door_blocked variant

# `--world less_helpful` makes the arena less helpful than a simulator needs to be (the
# helpful world, the default for now, has none of this; see the README for both rates):
less_helpful:
  varied_replies: true           # people answer in varied wording (cogarch/sim/replies.yaml)
  wrong_floor_rate: [0.0, 0.15]  # each seed draws how often people are wrong about the floor
  dont_know_rate: 0.1            # ... do not know which floor it is
  silence_rate: 0.05             # ... say nothing to one question
  mood_confusion: fer2013        # the camera misreads moods (~66 %, FER-2013 mini-Xception-like)
  riders_anywhere: true          # riders stand where they like in the cab
  late_exit_rate: 0.3            # riders who step out late at their floor
  late_exit_delay: [1.5, 5.0]    # s
  odometry_noise:                # the base's odometry drifts (docs/scenarios.md: per metre, per radian)
    linear: 0.02                 # m of distance error after 1 m driven
    angular: 0.03                # rad of heading error after turning 1 rad
    heading: 0.02                # rad of heading error after 1 m driven
  localization: particle_filter  # the robot localises from its laser (perfect: the simulator's pose)

localization:                    # the particle filter's parameters over its defaults (docs/localization.md)
  particles: 300
