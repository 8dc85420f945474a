# Reward presets: the weights of paper Table II (gait 1, 2, 3) as data.
# "Imitation" (Eq. 1 + Eq. 2, weight 5.0) is split into its two terms:
#   imitation_joints = Eq. 1 (joint positions), imitation_feet = Eq. 2 (feet relative to CoM).
# Gait 2 uses only the joint term (paper, Sec. "Search for the suboptimal balance of rewards").
# Term names are those of rl.rewards.TERMS; a missing term has weight 0.
#
# ``weights`` are the paper's (recipe "paper").  The default training recipe ("fast",
# docs/rl.md) adds ``shaping``: extra terms (and overrides) that make the policies walk
# within an hour on two CPU cores; each was measured with benchmarks/time_to_walk.py.
gait1:
  description: imitation only (joints + feet), no command tracking
  weights:
    imitation_joints: 5.0
    imitation_feet: 5.0
  shaping:
    # the fast recipe's terms that keep a robot up and stepping on the clock (as gait2's),
    # no velocity tracking: vx and vy come from imitating the library's gait for the
    # command (its joints, its feet and its CoM velocity). The library has no turning
    # gaits, so the yaw rate is the one command the imitation cannot carry: the yaw-rate
    # term alone is kept, at 5.0 (with 1.0 a run did not turn at all under 1 rad/s in 650
    # iterations; 3.0 turned until the CoM-velocity term below came in, then turned at
    # 0.7 rad/s; docs/rl.md "Recipes")
    tracking_ang_vel: 5.0
    # DeepMimic's centre-of-mass term: the library's CoM velocity at the phase (the stance
    # sole's motion). Without it a run walked at 0.58 of the command after 1500 iterations
    # (0.29 m/s under 0.5, 0.55 under 1.0; docs/rl.md "Recipes")
    imitation_com_vel: 2.0
    termination: -30.0
    orientation: -1.0
    lin_vel_z: -1.5
    alive: 1.5
    ang_vel_xy: -0.05
    base_height: -10.0
    feet_contact_phase: 1.0
    feet_swing_height: -20.0
    feet_slip: -0.2
    feet_distance: -1.0
    action_rate: -0.005
    # the second difference of the actions: without it every policy chattered (targets
    # alternating between 50 Hz control steps, 85 % of gait1's joint-velocity power at
    # >= 10 Hz); 200 iterations with it brought gait1 to 6 % and it still walked
    # (docs/rl.md "Recipes")
    action_smoothness: -0.02
    motor_position_limit: -5.0
gait2:
  description: balanced imitation (joints only) + command tracking + regularisation
  weights:
    imitation_joints: 5.0
    tracking_lin_vel: 1.5
    tracking_ang_vel: 1.5
    no_fly: 0.1
    feet_air_time: 3.0
    action_rate: -3.0e-3
    motor_velocity_limit: -0.01
    termination: -30.0
    motor_position_limit: -0.95
    orientation: -1.0
    lin_vel_z: -1.5
    torques: -8.0e-6
  shaping:
    # tracking and contact terms as gait3's fast recipe (measured there), with the
    # yaw-rate term tripled: against 5.0 of imitation, 1.0 left turning half learned
    # after 1900 iterations, 2.0 turned at the edge of the tolerance once the armature
    # was randomised, 3.0 passed (docs/rl.md "Recipes")
    tracking_lin_vel: 2.0
    tracking_ang_vel: 3.0
    no_fly: 0.0
    feet_air_time: 0.0
    alive: 1.5
    ang_vel_xy: -0.05
    base_height: -10.0
    feet_contact_phase: 1.0
    feet_swing_height: -20.0
    feet_slip: -0.2
    feet_distance: -1.0
    # no joint_deviation: the posture is the library's (imitation)
    action_rate: -0.005
    # as gait1's (against chatter)
    action_smoothness: -0.02
    motor_position_limit: -5.0
gait3:
  description: no imitation (no reference trajectories)
  weights:
    tracking_lin_vel: 0.4
    tracking_ang_vel: 0.3
    no_fly: 0.4
    feet_air_time: 3.0
    action_rate: -5.0e-4
    motor_velocity_limit: -0.01
    termination: -30.0
    motor_position_limit: -0.95
    orientation: -1.0
    lin_vel_z: -1.5
    torques: -8.0e-6
  shaping:
    tracking_lin_vel: 2.0
    tracking_ang_vel: 1.0
    no_fly: 0.0
    feet_air_time: 0.0
    alive: 1.5
    ang_vel_xy: -0.05
    base_height: -10.0
    feet_contact_phase: 1.0
    feet_swing_height: -20.0
    feet_slip: -0.2
    feet_distance: -1.0
    joint_deviation: -0.3
    action_rate: -0.005
    # as gait1's (against chatter)
    action_smoothness: -0.02
    motor_position_limit: -5.0
