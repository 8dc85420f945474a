# rabbit -- a planar five-link test biped (RABBIT-like), the single source of
# truth for robots/rabbit/rabbit.urdf and robots/rabbit/rabbit.xml:
#     python -m gaitopt.modelgen robots/rabbit
# Never edit the generated files by hand; `--check` fails CI if they drift.
#
# Purpose: validate the HZD gait optimizer on a small, well-known robot before
# the 3D humanoid (docs/robot.md, "Test robot: rabbit").  Same file format and
# conventions as robots/humanoid23/params.yaml (SI units; x forward, y left,
# z up; pitch joints turn about +y; the left side is written once and the
# right side is its x-z mirror image).
#
# The five links are RABBIT's (Chevallereau et al. 2003, "RABBIT: a testbed
# for advanced control theory", IEEE Control Systems Magazine 23(5):57-79):
#   torso 12 kg, 0.625 m; thigh (femur) 6.8 kg, 0.4 m; shank (tibia) 3.2 kg,
#   0.4 m; CoM 0.24 m above the hips (torso), 0.11 m below the hip (thigh),
#   0.24 m below the knee (shank); pitch inertias about the CoM 1.33, 0.47,
#   0.20 kg m^2 (the values usually tabulated for RABBIT, motors included).
# Additions (RABBIT has point feet and walks on a boom in the sagittal plane):
#   * a small flat foot (0.5 kg) on an ankle pitch joint at each shank end, so
#     that the optimizer's 6-D flat-foot contact, CoP and touchdown
#     constraints apply unchanged;
#   * the hips are 0.2 m apart (y = +-0.1 m) and each sole reaches inward on a
#     rigid bracket so that its centre is 0.02 m from the mid-plane: with only
#     pitch joints the robot cannot shift its CoM sideways (it stays in the
#     mid-plane), so a sole under the hip (0.1 m from the CoM, 0.04 m half
#     width) could not carry the robot without tipping sideways.  The soles
#     overlap laterally (self-collision is off in both models).
# Joint limits, torques, armature and gains are this repository's choices
# (generous torques, as for a test robot), not RABBIT's.

name: rabbit
target:
  height: 1.465         # head_top (torso top) z - sole bottom z at the zero configuration
  mass: 33.0            # sum of all link masses
base: torso
sides: [left, right]    # expansion order of "{side}" templates (left = +y)

# Canonical joint order = depth-first order of the body tree below.
joint_order:
  - left_hip_pitch
  - left_knee_pitch
  - left_ankle_pitch
  - right_hip_pitch
  - right_knee_pitch
  - right_ankle_pitch

# Per joint type (see robots/humanoid23/params.yaml for the meaning of each
# entry).  Sign conventions as humanoid23: hip pitch < 0 = flexion (thigh
# forward), knee pitch > 0 = flexion, ankle pitch > 0 = toes down.  kp, kd:
# MuJoCo position-actuator gains; one ankle's kp exceeds the gravitational
# stiffness m g h_com ~ 33 * 9.81 * 1.0 ~ 320 N m/rad.
joint_types:
  hip_pitch:   {axis: y, range: [-2.00, 1.00], velocity: 12.0, torque: 150.0, armature: 0.010, damping: 0.1, kp: 400.0, kd: 8.0}
  knee_pitch:  {axis: y, range: [ 0.00, 2.20], velocity: 12.0, torque: 150.0, armature: 0.010, damping: 0.1, kp: 400.0, kd: 8.0}
  ankle_pitch: {axis: y, range: [-0.80, 0.80], velocity: 12.0, torque: 150.0, armature: 0.005, damping: 0.1, kp: 600.0, kd: 8.0}

# Body tree, depth-first.  The torso (base) frame is at the hip axis, midway
# between the hips.  gyration: radii of gyration [kx, ky, kz] about the CoM
# (I = m k^2); ky = sqrt(I_pitch / m) from the RABBIT inertias, kx = ky, kz
# small (a slender link).
bodies:
  - name: torso
    mass: 12.0
    com: [0.000, 0.000, 0.240]
    gyration: [0.3329164, 0.3329164, 0.080]
    collision:
      - {capsule: {fromto: [0.0, 0.0, 0.06, 0.0, 0.0, 0.565], radius: 0.060}}
  - name: "{side}_thigh"
    parent: torso
    joint: {name: "{side}_hip_pitch", type: hip_pitch, origin: [0.0, 0.100, 0.0]}
    mass: 6.8
    com: [0.000, 0.000, -0.110]
    gyration: [0.2629024, 0.2629024, 0.050]
    collision:
      - {capsule: {fromto: [0.0, 0.0, -0.05, 0.0, 0.0, -0.35], radius: 0.040}}
  - name: "{side}_shank"
    parent: "{side}_thigh"
    joint: {name: "{side}_knee_pitch", type: knee_pitch, origin: [0.0, 0.0, -0.400]}
    mass: 3.2
    com: [0.000, 0.000, -0.240]
    gyration: [0.250, 0.250, 0.040]
    collision:
      - {capsule: {fromto: [0.0, 0.0, -0.04, 0.0, 0.0, -0.36], radius: 0.035}}
  - name: "{side}_foot"
    parent: "{side}_shank"
    joint: {name: "{side}_ankle_pitch", type: ankle_pitch, origin: [0.0, 0.0, -0.400]}
    mass: 0.5
    com: [0.030, -0.050, -0.030]
    gyration: [0.030, 0.045, 0.050]
    # collision: the sole box, generated from `sole` below

# Sole box under each foot; the {side}_sole frame is the centre of its bottom
# face.  Centred 0.03 m in front of the ankle (heel 0.05 m behind, toe 0.11 m
# in front) and 0.08 m medial of it (bracket, see the header).
sole:
  body: "{side}_foot"
  frame: "{side}_sole"
  bottom_center: [0.030, -0.080, -0.040]
  size: [0.160, 0.080, 0.020]

# Named frames.  head_top: the top of the torso (the CLI's height reference).
# No hands, no head.
frames:
  - {name: head_top, parent: torso, origin: [0.0, 0.0, 0.625]}

# Nominal standing pose (hip + knee + ankle = 0: soles parallel to the torso).
standing_pose:
  hip_pitch: -0.15
  knee_pitch: 0.30
  ankle_pitch: -0.15

contact:
  friction: [1.0, 0.005, 0.0001]  # sliding, torsional, rolling (MuJoCo); PyBullet uses sliding
  condim: 3
  solref: [0.005, 1.0]
  solimp: [0.9, 0.95, 0.001, 0.5, 2.0]
  restitution: 0.0
simulation:
  timestep: 0.001
  gravity: [0.0, 0.0, -9.81]
  integrator: implicitfast
