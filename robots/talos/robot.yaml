# PAL Robotics TALOS (example-robot-data's talos_reduced.urdf, 1.75 m): legs, torso and four
# arm joints a side; wrists, grippers and head locked.  Limits, masses, inertias and
# kinematics come from the URDF (docs/robot.md "Bring your own robot").
name: talos
urdf: {package: example-robot-data, path: robots/talos_data/robots/talos_reduced.urdf}
base: base_link
rename:                                   # TALOS numbers its joints: name them (re.sub, in order)
  - ["^leg_(left|right)_1_joint$", "\\1_hip_yaw"]
  - ["^leg_(left|right)_2_joint$", "\\1_hip_roll"]
  - ["^leg_(left|right)_3_joint$", "\\1_hip_pitch"]
  - ["^leg_(left|right)_4_joint$", "\\1_knee_pitch"]
  - ["^leg_(left|right)_5_joint$", "\\1_ankle_pitch"]
  - ["^leg_(left|right)_6_joint$", "\\1_ankle_roll"]
  - ["^torso_1_joint$", "torso_yaw"]
  - ["^torso_2_joint$", "torso_pitch"]
  - ["^arm_(left|right)_1_joint$", "\\1_shoulder_yaw"]   # about z at the shoulder
  - ["^arm_(left|right)_2_joint$", "\\1_shoulder_roll"]
  - ["^arm_(left|right)_3_joint$", "\\1_upper_arm_yaw"]
  - ["^arm_(left|right)_4_joint$", "\\1_elbow_pitch"]
lock: {"arm_(left|right)_[567]_joint|gripper_.*|head_[12]_joint": 0.0}
# The exact mirror image of the left side (the optimizer's mirrored domains need it).  Not
# round-off here: the URDF's right-arm inertials are the left ones, not reflected (its own
# "TODO: Missing reflects of inertias": CoM y of the wrong sign, up to 4.2 cm off), and the
# trunk CoM is 8.4 mm off the plane; the tolerances admit exactly that (docs/robot.md).
symmetrize: {tolerance: 0.05, inertia: 0.4}
sole:
  link: "leg_{side}_6_link"
  center: [0.0, 0.0, -0.107]              # the URDF's own sole frame
  size: [0.21, 0.13, 0.02]
frames:
  head_top: {parent: head_2_link, xyz: [0.0, 0.0, 0.24]}
  "{side}_hand": {parent: "gripper_{side}_base_link", xyz: [0.0, 0.0, -0.1]}
standing: {hip_pitch: -0.411, knee_pitch: 0.859, ankle_pitch: -0.448, shoulder_roll: 0.17, elbow_pitch: -0.525}
gains:                                    # kp N m/rad, kd N m s/rad
  knee_pitch: [600, 10]
  hip_pitch: [500, 8]
  ankle_pitch: [500, 8]
  "*_roll": [400, 6]                      # hips, ankles, shoulders (first match wins)
  "*": [200, 4]
armature: {"*": 0.1}                      # estimate (harmonic drives); the URDF has none
