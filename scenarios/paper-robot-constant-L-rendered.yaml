# paper-robot-constant-L with real pixels (docs/vision.md): every 25 Hz image is rendered (one black disc of 1 cm
# radius per object point, ViSP's vpImageSimulator) with grey-level noise, and the law reads what
# ViSP's vpDot2 trackers find in it, two frames late. The robot's analytic pixel noise is replaced
# by the image's noise (a vision section refuses robot.pixel_noise); everything else is paper-robot-constant-L.yaml.
# The robot experiment of Section VI-A-1 (Fig. 6 against Fig. 7) on a robot rather than an ideal
# integrator: the PA-10 pushed off its reference pose (Fig. 5) while it servos with L constant
# (L(s*, Z*), computed off-line) and C as the paper writes it, C = (W* L*)^+ fixed at the reference
# (the text after Eq. 9). A 25 Hz camera, a measurement two frames late, an arm that follows the
# commanded twist with a lag and velocity and acceleration limits, pixel noise rounded to whole
# pixels. The object, the reference and the push are those of paper-constant-L. The settings come
# from the search of docs/simulate.md ("The robot experiment").
name: paper-robot-constant-L-rendered
description: >-
  Section VI-A-1 (Fig. 6 against Fig. 7) on a robot: constant L(s*, Z*), C = (W* L*)^+ fixed at the
  reference, a 25 Hz camera two frames late, actuator lag and limits, noisy sub-pixel tracking; a push
  makes a point leave the image and come back.
dt: 0.01        # s, control period (the arm's controller; the camera is slower, see robot)
duration: 10    # s
camera: {fx: 500, fy: 500, u0: 250, v0: 250, width: 500, height: 500}
object:
  # metres, object frame: four points on a plane and four off it (z up to 0.15 m). The invariant
  # law needs six points carrying weight for its six dof (L_q has rank at most 2n - 5), so eight
  # points let two of them leave.
  points:
    - [-0.10, -0.10,  0.00]
    - [ 0.10, -0.10,  0.00]
    - [ 0.10,  0.10,  0.00]
    - [-0.10,  0.10,  0.00]
    - [-0.05, -0.06,  0.15]
    - [ 0.07, -0.04,  0.10]
    - [ 0.06,  0.08,  0.12]
    - [ 0.36,  0.03, -0.05]   # P8, near the right border (u = 439 pixels at the reference)
reference_pose: {translation: [0, 0, 1.0], rotation_vector: [0, 0, 0]}   # cdMo
perturbations:
  - start: 1.0
    duration: 3.0
    twist: [0, 0, 0, 0, -0.2, 0.1]   # peak, m/s and rad/s: the camera is turned about -y and z
    frame: camera
    profile: bump
control:
  lambda: 1.0
  interaction: desired          # L(s*, Z*) computed once (Section VI-A-1)
  gain_matrix: fixed_at_reference   # C = (W* L*)^+, as the paper writes it
  depth: reference
  # The paper's n = m = 3 gives gamma = 0.84 at 20 % of the image from the border, short of its own
  # Eq. (2) with alpha = 0.1, beta = 0.2 (gamma >= 0.9 there, <= 0.1 at 10 %). n = m = 4 meets both:
  # gamma = 0.905 at 100 pixels from the border, 4.6e-5 at 50 pixels.
  weighting: {n: 4, m: 4}
laws: [ibvs, weighted-ibvs, invariant, weighted-invariant]
settling: {position: 0.001, orientation: 0.001}
robot:
  camera_period: 0.04        # s: 25 Hz video (JAI CM 536 on a Matrox Genesis board)
  latency_frames: 2          # the image of 80 ms ago reaches the law (grab, track, compute)
  time_constant: 0.05        # s, first-order lag of every axis of the arm's velocity loop
  max_velocity: [0.3, 0.3, 0.3, 0.8, 0.8, 0.8]        # m/s and rad/s
  max_acceleration: [2, 2, 2, 5, 5, 5]                # m/s^2 and rad/s^2
  pixel_noise: 0             # the image's noise is vision.image_noise
  round_pixels: false
  dropout_probability: 0     # the tracker does not lose points here
  seed: 1
vision:
  target: dots
  dot_radius: 0.01           # m: 5 pixels at 1 m and f = 500
  image_noise: 4             # grey levels (0..255) of Gaussian noise on every pixel of every image
  seed: 1
  min_area: 4                # pixels
  save_frames: true
