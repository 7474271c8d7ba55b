# Every section and key of the reader (docs/simulate.md), the ten laws, a robot.
name: every-section
description: every key once
dt: 0.01
duration: 2
camera: {fx: 500, fy: 510, skew: 0.5, u0: 250, v0: 240, width: 500, height: 480}
object:
  points:
    - [-0.10, -0.10,  0.00]
    - [ 0.10, -0.10,  0.00]
    - [ 0.10,  0.10,  0.00]
    - [-0.10,  0.10,  0.00]
    - [-0.05, -0.06,  0.15]
    - [ 0.07, -0.04,  0.10]
reference_pose: {translation: [0, 0, 1.0], rotation_vector: [0, 0, 0]}
initial_pose:
  translation: [0.01, -0.02, 1.1]
  rotation_vector: [0.01, 0.02, -0.03]
perturbations:
  - {start: 0.5, duration: 1.0, twist: [0, 0, 0, 0, -0.25, 0.1], frame: camera, profile: bump}
  - start: 1.0
    duration: 0.5
    twist: [0.01, 0, 0, 0, 0, 0]
    frame: world
    profile: constant
zoom: {start: 0.0, duration: 1.5, final_focal_scale: 1.2, principal_point_drift: [3, -2]}
control:
  lambda: {at_zero: 4, at_infinity: 0.4, slope_at_zero: 30}
  interaction: mean
  gain_matrix: fixed_at_reference
  depth: reference
  weighting: {n: 4, m: 4}
  smooth_start: {mu: 4}
  max_velocity: [0.3, 0.3, 0.3, 0.8, 0.8, 0.8]
  controlled_dof: [1, 1, 1, true, false, 0]
  inverse_damping: 0.02
  max_transition_points: 10
laws: [ibvs, weighted-ibvs, invariant, weighted-invariant, ibvs-graceful, weighted-ibvs-graceful,
       invariant-graceful, weighted-invariant-graceful, weighted-ibvs-continuous, weighted-invariant-continuous]
settling: {position: 0.001, orientation: 0.001}
robot:
  camera_period: 0.02
  latency_frames: 1
  time_constant: [0.05, 0.05, 0.05, 0.02, 0.02, 0.02]
  max_velocity: .inf
  max_acceleration: [2, 2, 2, 5, 5, 5]
  pixel_noise: 0.1
  round_pixels: true
  dropout_probability: 0.01
  seed: 7
arena:
  visibility: {margin: 10, band: 60, gain: 5}
  regularization: 1.0e-8
  slack_penalty: 1.0e+4
  predictive: {prediction_horizon: 8, control_horizon: 2, period: 0.04, velocity_weight: 1.0e-4, margin: 10,
               max_velocity: [0.5, 0.5, 0.5, 1, 1, 1], reference_trajectory: true}
