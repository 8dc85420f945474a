# Unitree G1 (example-robot-data's 29-DoF URDF) as Unitree's 23-DoF G1: the six wrist
# joints locked at 0.  Limits, masses, inertias and kinematics come from the URDF; the
# rest is said here (docs/robot.md "Bring your own robot").
name: g1
urdf: {package: example-robot-data, path: robots/g1_description/urdf/g1_29dof_rev_1_0.urdf}
base: pelvis
sides: [left, right]                 # name prefixes of the mirror rule (left = +y)
rename:                              # URDF joint names -> the toolkit's (re.sub, in order)
  - ["_joint$", ""]
  - ["knee$", "knee_pitch"]
  - ["elbow$", "elbow_pitch"]
  - ["^waist_", "torso_"]
lock: {"(left|right)_wrist_(roll|pitch|yaw)": 0.0}
symmetrize: true                     # CAD round-off (1e-5 m, 3e-4 m trunk CoM) made exact mirror
sole:                                # Unitree's four foot contact points span this rectangle
  link: "{side}_ankle_roll_link"
  center: [0.035, 0.0, -0.035]       # sole bottom centre in the foot link (left side)
  size: [0.17, 0.06, 0.02]           # length, width, thickness (m)
frames:                              # frames the URDF lacks (from the mesh bounding boxes)
  head_top: {parent: head_link, xyz: [0.004, 0.0, 0.531]}
  "{side}_hand": {parent: "{side}_rubber_hand", xyz: [0.07, 0.0, 0.0]}
standing: {hip_pitch: -0.1, knee_pitch: 0.3, ankle_pitch: -0.2, shoulder_roll: 0.1}
gains:                               # kp N m/rad, kd N m s/rad (unitree_rl_gym's legs)
  hip_*: [100, 2]
  knee_pitch: [150, 4]
  ankle_*: [40, 2]
  torso_*: [200, 5]
  "*": [40, 1]                       # shoulders, elbows
armature:                            # reflected rotor inertia (Unitree motor data), kg m^2
  hip_roll: 0.025101925              # N7520-22.5
  knee_pitch: 0.025101925
  hip_*: 0.01017752                  # N7520-14.3
  torso_yaw: 0.01017752
  ankle_*: 0.00721945                # two N5020-16 in parallel
  torso_*: 0.00721945
  "*": 0.003609725                   # N5020-16: shoulders, elbows
