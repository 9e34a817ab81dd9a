# The paper's experiments (Ginés et al. 2019, Section 5) and two beyond it, run by
# `cogarch experiment paper`. Each experiment is a simulator scenario (same folder) whose
# `goals` are the waypoints visited in order, compared over the three navigation methods.
defaults:
  seeds: 10
  methods: [default, lu_smart, mood]
  start_jitter_xy: 0.05      # m, std of the start position (per axis)
  start_jitter_yaw: 0.05     # rad, std of the start heading
  goal_tolerance: 0.3        # m: how close counts as having visited a waypoint (metrics)
  # The people tracker runs on its defaults: a person out of the camera's view is remembered,
  # not missed (docs/people.md). `people_tracker: {...}` takes its options where needed.
  # The DWA looks sim_time 1.5 s x 0.3 m/s = 0.45 m ahead: a 4 m rolling local costmap holds
  # everything it can reach (Nav2's bringup uses 3 m) at a fraction of the 10 m window's cost.
  # Same metrics as with 10 m on Experiment 2, seeds 0-1, every method (measured).
  navigation: {local_costmap: {width: 4.0, height: 4.0}}
experiments:
  exp1:
    title: "Experiment 1: two neutral people, waypoints 1 -> 2 -> 3"
    scenario: exp1_two_neutral.yaml
    paper: true
    paper_table: table_1            # the paper's figures, shown beside the measured ones
    paper_people: [person_1, person_2]
    description: >
      Two people of neutral mood (personal radius 0.9 m) stand 0.45 m from the straight lines
      between the waypoints, facing the approaching robot. Robot speed 0.3 m/s.
    notes: >
      Lu & Smart's layer also keeps out of the neutral 0.9 m zones here: with its defaults
      (amplitude 77, covariance 0.25, cutoff 10) a still person's zone reaches about 1 m, wider
      than 0.9 m, so experiment 1 alone cannot separate the two social layers; the
      mood-dependent radii make the difference in experiment 2. How far outside the personal
      zone the mood-adaptive robot passes is set by where the social layer's Gaussian ends
      (cost 33 at 1.12 r, the edge the planners ride; docs/social_layer.md), less the
      controller's and the people tracker's errors.
  exp2:
    title: "Experiment 2: negative, positive and neutral people"
    scenario: exp2_three_moods.yaml
    paper: true
    paper_table: table_2            # the paper's person 1 negative, 2 positive, 3 neutral
    paper_people: [negative_person, positive_person, neutral_person]
    description: >
      A negative (1.6 m), a positive (0.6 m) and a neutral (0.9 m) person stand 0.45-0.5 m from
      the route, facing the approaching robot so that their faces (and moods) can be read.
    notes: >
      The mood-adaptive detour is largest at the negative person, who stands 0.5 m from the
      first leg with the wall 1.5 m behind them: keeping 1.6 m away leaves only the way round
      the far side (see paths_exp2.png), hence the longer d_t and tau. Lu & Smart's fixed
      ~1 m zone is the same for all three people, so it passes the negative person at about
      1 m, inside the 1.6 m zone, which is the paper's point. Every method keeps more than
      0.6 m from the positive person here; the mood-adaptive robot, whose zone for a positive
      person is the smallest, passes them closest, as in the paper (its Table 2: 0.85 m
      against Lu & Smart's 1.10 m).
  exp3:
    title: "Experiment 3 (beyond the paper): people who react to the robot by mood"
    scenario: exp3_reacting_people.yaml
    paper: false
    baseline: exp2                  # the same route with people who do not react
    description: >
      Experiment 2's layout, but the people react to the robot when it comes within 2 m of
      them, by mood (HuNavSim's behaviours): the negative person is scared and backs away
      until the robot is 2.5 m off, the positive person is curious and walks up to it,
      stopping 1.2 m away, for 6 s; the neutral person goes on standing. The report counts
      the reactions each method provokes and the time it loses against experiment 2.
  walking:
    title: "Beyond the paper: walking people"
    scenario: walking_people.yaml
    paper: false
    description: >
      A negative-mood person crosses the first leg back and forth, a positive-mood person walks
      towards the robot along the second leg, a neutral person stands by the first leg.
    notes: >
      The crossing walker (0.5 m/s) is faster than the robot (0.3 m/s). The mood-adaptive
      layer stretches a walker's Gaussian ahead of them (variance x (1 + 5 v), as Lu & Smart
      do) on top of the mood's covariance, so the planners keep out of where a walker is
      going. The robot also learns the crossing walker's beat from the tracks (where they walk
      to and fro, where they turn, how long they stand there), checks its way against where
      they may be over the next 20 s (seen or not: the camera sees them only once they are
      crossing), stands turned to watch them while going on would meet them, and plans round
      the far end of a beat that crossed its way (docs/social_layer.md, "Walking people"). It
      yields to a walker whose face it never read as to the largest zone (1.6 m), while the
      costmaps keep the paper's neutral zone for them. The detour is what the longer d_t and
      tau of the mood-adaptive robot pay for.
  group:
    title: "Beyond the paper: a conversation group"
    scenario: group.yaml
    paper: false
    description: >
      A three-person F-formation (negative, positive and neutral members) beside the first leg
      and a neutral bystander beside the second.
    notes: >
      The members face the group's centre, so the negative member (nearest the route) has their
      back to the robot: the camera never sees their face and the tracker gives them the
      paper's default mood, neutral (checked on seed 0: the track at the negative member's
      place carries mood "neutral"). The mood-adaptive layer then keeps the neutral 0.9 m, not
      1.6 m, from them, which is what d_min and Psi for member_negative measure. This is a
      limit of reading moods from faces, not of the layer. No layer models the group's
      o-space: only the members' own zones keep the robot out of the group.
