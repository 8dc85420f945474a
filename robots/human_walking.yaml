# Normative adult human level walking: figures and joint curves over the gait cycle, the
# reference that gaitopt.gaits.naturalness compares gaits and policy rollouts with.
#
# THESE ARE DIGITISED APPROXIMATIONS, written from the published norms cited with each entry
# (read off their figures and tables and rounded; curves smoothed to every 5 % of the cycle).
# They are good to a few degrees / a few per cent, which is the scale of the between-subject
# SDs; they are not a substitute for the original data sets.  Written for this project.
#
# Licence and terms: this file is part of gaitopt and distributed under its BSD-3-Clause
# licence (LICENSE).  The publications under `sources` stay under their authors' and
# publishers' copyright and terms, which that licence does not cover; no text, figure, table
# or data file of theirs is reproduced here, only numbers read off them (means, SDs, ranges,
# curves rounded and resampled), with the source of each entry named so that it can be cited.
# Cite those sources, not this file, for the human data; for exact values use the publications.
#
# Conventions (human, as in the clinical gait literature):
#   * gait cycle 0-100 % from heel strike (initial contact) of the SAME leg to its next heel
#     strike; toe-off at ~60 % at natural cadence (stance ~60 %, swing ~40 %);
#   * hip: flexion positive (thigh forward of the pelvis), extension negative;
#   * knee: flexion positive, 0 = straight;
#   * ankle: dorsiflexion positive (toes up), plantarflexion negative, 0 = foot at right angles
#     to the shank (neutral standing);
#   * shoulder: flexion positive (arm forward), abduction positive (arm out to the side);
#   * pelvis: obliquity = roll in the frontal plane, rotation = yaw in the transverse plane,
#     tilt = pitch in the sagittal plane; "range" = peak-to-peak over a cycle;
#   * angles in degrees, lengths in metres, cadence in steps per minute (one step = one foot
#     contact; a stride = two steps), speed in m/s.
# The robot's joint conventions differ (docs/robot.md: hip pitch < 0 is flexion, ankle pitch > 0
# is plantarflexion); gaitopt.gaits.naturalness converts (docs/naturalness.md).

version: 1

sources:
  winter1991: >-
    D. A. Winter (1991), The Biomechanics and Motor Control of Human Gait: Normal, Elderly and
    Pathological, 2nd ed., University of Waterloo Press: ensemble averages of young adults at
    natural cadence (n = 19), sagittal hip, knee and ankle angles over the stride; also
    D. A. Winter (2009), Biomechanics and Motor Control of Human Movement, 4th ed., Wiley.
  kadaba1990: >-
    M. P. Kadaba, H. K. Ramakrishnan, M. E. Wootten (1990), Measurement of lower extremity
    kinematics during level walking, J. Orthop. Res. 8(3):383-392 (40 adults, free speed):
    pelvis and hip ranges in all three planes, knee and ankle sagittal curves.
  perry1992: >-
    J. Perry (1992), Gait Analysis: Normal and Pathological Function, Slack: phase timing
    (toe-off at ~60-62 %), peak swing knee flexion ~60 deg, pelvic rotation and obliquity.
  murray1964: >-
    M. P. Murray, A. B. Drought, R. C. Kory (1964), Walking patterns of normal men, J. Bone
    Joint Surg. Am. 46(2):335-360: step length, cadence, stride width (~8 cm between heel
    centres), pelvic and thorax rotation.
  murray1970: >-
    M. P. Murray, R. C. Kory, S. B. Sepic (1970), Walking patterns of normal women, Arch. Phys.
    Med. Rehabil. 51(11):637-650: cadence and step length at free and fast speed.
  sekiya1998: >-
    N. Sekiya, H. Nagasaki (1998), Reproducibility of the walking patterns of normal young
    adults: test-retest reliability of the walk ratio (step-length/step-rate), Gait Posture
    7(3):225-227; also Sekiya, Nagasaki, Ito, Furuna (1997), J. Mot. Behav. 29(2):127-133:
    the walk ratio is nearly constant over slow to fast speeds.
  pietraszewski2012: >-
    B. Pietraszewski, S. Winiarski, S. Jaroszczuk (2012), Three-dimensional human gait pattern
    - reference data for normal men, Acta Bioeng. Biomech. 14(3):9-16: shoulder and elbow
    ranges of motion in walking.
  collins2009: >-
    S. H. Collins, P. G. Adamczyk, A. D. Kuo (2009), Dynamic arm swinging in human walking,
    Proc. R. Soc. B 276:3679-3688: normal arm swing is opposite to the same-side leg (in phase
    with the opposite leg).

figures:
  pelvis_obliquity_range:   {mean: 8.0, sd: 3.0, unit: deg, source: kadaba1990, note: "frontal-plane pelvis roll, peak to peak over a cycle (Perry: ~+-4-5 deg)"}
  pelvis_rotation_range:    {mean: 9.0, sd: 4.0, unit: deg, source: kadaba1990, note: "transverse-plane pelvis yaw, peak to peak; Murray 1964 ~8 deg at free speed, larger when faster"}
  pelvis_tilt_range:        {mean: 4.0, sd: 1.5, unit: deg, source: kadaba1990, note: "sagittal pelvis pitch, peak to peak (two small oscillations per cycle about ~10 deg anterior tilt)"}
  thorax_rotation_range:    {mean: 8.0, sd: 3.0, unit: deg, source: murray1964, note: "thorax yaw relative to the ground, counter to the pelvis; thorax-pelvis relative rotation ~10 deg"}
  hip_rotation_range:       {mean: 12.0, sd: 5.0, unit: deg, source: kadaba1990, note: "hip internal/external rotation (yaw), peak to peak; the mean offset is a few degrees"}
  hip_abduction_range:      {mean: 12.0, sd: 4.0, unit: deg, source: kadaba1990, note: "hip ab/adduction, peak to peak"}
  step_width:               {mean: 0.08, sd: 0.035, range: [0.07, 0.12], unit: m, source: murray1964, note: "lateral distance between the heel (foot) centres of the two feet"}
  walk_ratio:               {mean: 0.0062, sd: 0.0008, unit: m per step/min, source: sekiya1998, note: "step length / cadence; nearly constant from slow to fast walking (men ~0.0064, women ~0.0060)"}
  swing_knee_peak_flexion:  {mean: 60.0, sd: 5.0, unit: deg, source: perry1992, note: "Winter 1991 ~63 deg at natural cadence; ~50-55 deg at slow speed (~0.5-0.7 m/s)"}
  stance_fraction:          {mean: 0.61, sd: 0.02, unit: fraction of the cycle, source: perry1992}
  shoulder_flexion_range:   {mean: 30.0, sd: 10.0, unit: deg, source: pietraszewski2012, note: "arm swing, shoulder flexion-extension peak to peak at free speed; ~15-20 deg at slow speed; opposite to the same-side hip (collins2009)"}
  shoulder_abduction_mean:  {mean: 8.0, sd: 4.0, unit: deg, source: pietraszewski2012, note: "arms hang near the sides; ab/adduction range ~5 deg"}
  elbow_flexion_mean:       {mean: 25.0, sd: 8.0, unit: deg, source: pietraszewski2012, note: "elbow range ~15-25 deg over a cycle"}
  free_speed:               {mean: 1.35, sd: 0.15, unit: m/s, source: murray1964}

# Cadence and step length against speed for adults of ~1.6-1.8 m (murray1964, murray1970,
# sekiya1998; the slow speeds from the walk-ratio relation, which holds down to ~0.5 m/s).
# With a constant walk ratio w: step length = sqrt(w v 60), cadence = sqrt(60 v / w).
speed_table:
  columns: [speed, cadence, step_length]
  units: [m/s, steps/min, m]
  source: "murray1964, murray1970, sekiya1998 (digitised / derived, approximate)"
  rows:
    - [0.50, 72, 0.42]
    - [0.75, 86, 0.52]
    - [1.00, 98, 0.61]
    - [1.25, 109, 0.69]
    - [1.50, 120, 0.75]

# Mean +- SD curves over the gait cycle of one leg (0 % = its heel strike), sagittal plane,
# human conventions above; every 5 % from 0 to 100 (100 % equals 0 % of the next cycle).
curves:
  percent: [0, 5, 10, 15, 20, 25, 30, 35, 40, 45, 50, 55, 60, 65, 70, 75, 80, 85, 90, 95, 100]
  hip_flexion:
    source: winter1991
    convention: "hip flexion positive (thigh forward relative to the pelvis), deg"
    mean: [21, 20, 18, 15, 11, 7, 3, 0, -3, -6, -10, -11, -7, 0, 8, 15, 20, 23, 24, 22, 21]
    sd:   [6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6]
  knee_flexion:
    source: winter1991
    convention: "knee flexion positive, 0 = straight, deg"
    mean: [4, 11, 17, 19, 18, 14, 10, 7, 5, 5, 8, 16, 30, 45, 57, 62, 58, 45, 27, 10, 4]
    sd:   [5, 5, 6, 6, 6, 6, 6, 5, 5, 5, 5, 6, 7, 7, 6, 6, 6, 6, 6, 5, 5]
  ankle_dorsiflexion:
    source: winter1991
    convention: "ankle dorsiflexion positive, plantarflexion negative, deg"
    mean: [0, -4, -3, 1, 4, 6, 8, 9, 10, 10, 8, 2, -9, -16, -12, -5, -1, 1, 1, 1, 0]
    sd:   [4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 5, 6, 6, 6, 5, 4, 4, 4, 4, 4]
