# Section II-A (Fig. 2) against Section V (Fig. 4) of the paper: the camera zooms in while a
# perturbation pushes it away from its reference pose; the invariant law (Section IV) keeps it at the
# reference whatever the focal length. Zooming and the push make point P8 leave the image; it comes
# back once the camera is back. Unweighted, the invariant law jumps at each event (and its
# invariant space Q changes with the set of points); weighted, it is continuous. The image-based pair
# is run too, for comparison (it uses the current K to normalize, so the zoom does not bias it).
name: paper-zoom
description: >-
  Sections II-A and V (Fig. 2 against Fig. 4): a perturbed camera that zooms in (f from 500 to 800
  pixels); a point leaves the image and comes back.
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
    - [ 0.22,  0.03, -0.05]   # P8, near the right border once zoomed (u = 366 pixels at f = 500, 435 at 800)
reference_pose: {translation: [0, 0, 1.0], rotation_vector: [0, 0, 0]}   # cdMo
perturbations:
  - start: 1.5
    duration: 3.0
    twist: [0, 0, 0, 0, -0.25, 0.1]   # peak, m/s and rad/s: the camera is turned about -y and z
    frame: camera
    profile: bump
zoom:
  start: 0.0
  duration: 6.0
  final_focal_scale: 1.6        # f: 500 -> 800 pixels (smoothstep)
control:
  lambda: 1.0
  interaction: current          # L updated each iteration
  gain_matrix: recomputed       # C = (W L-hat)^+ each iteration
  depth: true                   # each point's true depth (the object's 3D model)
  # The paper's n = m = 3 gives gamma = 0.84 at 20 % of the image from the border, short of its own
  # Eq. (2) with alpha = 0.1, beta = 0.2 (gamma >= 0.9 there, <= 0.1 at 10 %). n = m = 4 meets both:
  # gamma = 0.905 at 100 pixels from the border, 4.6e-5 at 50 pixels.
  weighting: {n: 4, m: 4}
laws: [invariant, weighted-invariant, ibvs, weighted-ibvs]
settling: {position: 0.001, orientation: 0.001}
x: &a [*a]
