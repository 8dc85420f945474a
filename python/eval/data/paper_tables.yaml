# The paper's tables as data: a copy of shared/paper/tables.yaml (the paper's source folder), shipped
# with the eval package and read by eval.paper (the one copy in this repository).
# Terms: the paper is its authors' copyright; this file holds only its numbers and short
# descriptions, transcribed, as facts to compare with, under gaitopt's licence (LICENSE).
# Facts and figures from the paper in shared/paper/paper.tex
# ("Benchmarking the Full-Order Model Optimization Based Imitation in the
#  Humanoid Robot Reinforcement Learning Walk"), transcribed as data.
# Numbers here are the paper's; nothing in this file is a result of ours.

robot:
  height_m: 1.62
  mass_kg: 65.0
  dof_actuated: 23
  # The 23 motors, as the paper lists them (both sides for limb joints).
  joints:
    torso: [torso_yaw, torso_pitch, torso_roll]
    arm_each_side: [shoulder_pitch, shoulder_roll, shoulder_yaw, elbow_pitch]
    leg_each_side: [hip_yaw, hip_roll, hip_pitch, knee_pitch, ankle_pitch, ankle_roll]
  max_torque_Nm:          # Table I
    torso_yaw: 100
    torso_pitch: 125
    torso_roll: 100
    shoulder_yaw: 80
    shoulder_pitch: 100
    shoulder_roll: 80
    hip_yaw: 200
    hip_pitch: 360
    hip_roll: 200
    knee_pitch: 300
    ankle_pitch: 200
    ankle_roll: 200
    elbow_pitch: 80

control:
  policy_rate_hz: 50
  pd_rate_hz: 1000
  policy_output: target joint positions for all 23 motors
  observation: [clock (0..1), base linear velocity, base angular velocity,
                gravity vector, command (target CoM velocity),
                joint positions, joint velocities, previous actions]

gait_library:
  method: FROST, full-order model, HZD virtual constraints
  max_longitudinal_velocity_mps: 1.0
  max_lateral_velocity_mps: 0.4
  grid_step_mps: 0.1
  directions: all directions on a horizontal plane

imitation_rewards:
  joints: "w * exp(-sum_i ||q_i - q*_i||^2 / 0.2)"      # Eq. 1
  feet:   "w * exp(-sum_{i=0..1} |x_i - x*_i| / 0.1)"    # Eq. 2, foot position relative to CoM
  gait2_note: gait 2 uses only the joint term (no feet term), for robustness

rewards:   # Table II; weights per gait
  #                          equation                                   gait1  gait2   gait3
  imitation:              {eq: "Eq.1 + Eq.2",                          w: [5.0,  5.0,    0.0]}
  tracking_lin_vel:       {eq: "exp(-||V*_xy - V_xy|| / sigma)",       w: [0.0,  1.5,    0.4]}
  tracking_ang_vel:       {eq: "exp(-||w*_z - w_z|| / sigma)",         w: [0.0,  1.5,    0.3]}
  no_fly:                 {eq: "sum_i [F_i > 0.1] == 1",               w: [0.0,  0.1,    0.4]}
  feet_air_time:          {eq: "sum_i t_i * [F_i < 0]",                w: [0.0,  3.0,    3.0]}
  action_rate:            {eq: "||a_t - a_{t-1}||^2",                  w: [0.0, -3.0e-3, -5.0e-4]}
  motor_velocity_limit:   {eq: "sum_i ||qd_i - qd_max||",              w: [0.0, -0.01,  -0.01]}
  termination:            {eq: "t < t_max",                            w: [0.0, -30.0,  -30.0]}
  motor_position_limit:   {eq: "sum_i ||q_i - q_max||",                w: [0.0, -0.95,  -0.95]}
  orientation:            {eq: "||g_xy||^2",                           w: [0.0, -1.0,   -1.0]}
  lin_vel_z:              {eq: "V_z^2",                                w: [0.0, -1.5,   -1.5]}
  torques:                {eq: "||tau||^2",                            w: [0.0, -8.0e-6, -8.0e-6]}

ppo:       # Table III and the text
  num_agents: 4096
  steps_per_iteration: 24
  entropy_coef: 0.007
  value_loss_coef: 1.0
  clip: 0.2
  gamma: 0.99
  lambda: 0.95
  desired_kl: 0.01
  hidden_layers: [512, 256, 128]

results:   # what the paper measured, in PyBullet after sim-to-sim transfer
  push_recovery_percent:     # 300 samples per test, command velocity zero
    #            linear  angular  both
    gait1:      [25,     7,       9]
    gait2:      [29,     19,      30]
    gait3:      [58,     22,      52]
  cost_of_transport_J_per_kg_m:   # at 0.5 m/s forward on flat ground, Table IV
    C_et: {human: 0.2,  gait1: 0.59, gait2: 0.54, gait3: 0.91}
    C_mt: {human: 0.05, gait1: 0.33, gait2: 0.35, gait3: 0.62}
  max_yaw_rate_rad_s: {gait2: 2.1, gait3: 3.0}
  velocity_step_0_to_1_mps: "gait1 cannot reach 1 m/s; gait2 oscillates more around the target than gait3"
  user_study_median_likert_1to5:  # 51 raters
    naturalness:  {gait1: 4.0, gait2: 3.6, gait3: 2.3}
    coordination: {gait1: 3.6, gait2: 3.4, gait3: 2.2}
