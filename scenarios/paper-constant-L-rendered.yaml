# paper-constant-L with real pixels (docs/vision.md): the same experiment, but every image is rendered (one black
# disc of 1 cm radius per object point, ViSP's vpImageSimulator) and the law reads what ViSP's vpDot2
# trackers find in it: a dot touching the border is cut (its centroid pulled inwards), then lost.
# Everything else is paper-constant-L.yaml, line for line.
# Fig. 6 against Fig. 7 of the paper (Section VI-A-1): the interaction matrix is constant, computed
# once off-line from the desired features s* and the depths Z* at the reference pose. The camera
# holds its reference pose while a perturbation (a push of the end-effector, Fig. 5) turns it so that
# point P8 leaves the image and comes back. Unweighted, the laws jump when P8 leaves and when it
# returns; weighted, they are continuous. Both pairs run: image-based (Section III) and invariant
# (Section IV, the one the paper's experiments use). The push is a rotation: a pure translation
# would not show it, since with L constant its error stays (nearly) in the range of L*, and dropping
# rows then changes little.
name: paper-constant-L-rendered
description: >-
  Section VI-A-1 (Fig. 6 against Fig. 7): constant interaction matrix L(s*, Z*) computed off-line,
  a camera pushed away from its reference pose so that a point leaves the image and comes back.
dt: 0.01        # s, control period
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
  gain_matrix: recomputed       # C = (W L-hat)^+ each iteration
  depth: reference
  # The paper's n = m = 3 gives gamma = 0.84 at 20 % of the image from the border, short of its own
  # Eq. (2) with alpha = 0.1, beta = 0.2 (gamma >= 0.9 there, <= 0.1 at 10 %). n = m = 4 meets both:
  # gamma = 0.905 at 100 pixels from the border, 4.6e-5 at 50 pixels.
  weighting: {n: 4, m: 4}
laws: [ibvs, weighted-ibvs, invariant, weighted-invariant]
settling: {position: 0.001, orientation: 0.001}
vision:
  target: dots               # one black disc per object point on a white background
  dot_radius: 0.01           # m: 5 pixels at 1 m and f = 500
  image_noise: 0             # grey levels (0..255)
  min_area: 4                # pixels: a dot whose visible area falls below this is lost
  save_frames: true          # frames/<law>-t<time>.png at each visibility event
