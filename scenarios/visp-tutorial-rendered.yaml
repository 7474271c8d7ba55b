# ViSP's tutorial-ibvs-4pts-image-tracking with wvs's laws: four black dots on a 20 cm square,
# rendered by vpImageSimulator into a 640 x 480 image, tracked by vpDot2, the classic law against
# the weighted one. The set-up is the tutorial's: K = (840, 840, 320, 240), cdMo = (0, 0, 0.75;
# 0, 0, 0), cMo = (0.15, -0.1, 1; 10, -10, 50 deg) (translation, theta-u), lambda = 0.5, 40 ms.
# No point leaves the image: the run shows the rendered loop converging as ViSP's does.
name: visp-tutorial-rendered
description: >-
  ViSP's tutorial-ibvs-4pts-image-tracking: four dots on a 20 cm square, 640 x 480, rendered and
  tracked by vpDot2; L current with the true depths, lambda 0.5, 40 ms.
dt: 0.04        # s, the tutorial's 40 ms
duration: 20    # s
camera: {fx: 840, fy: 840, u0: 320, v0: 240, width: 640, height: 480}
object:
  points:       # metres: the tutorial's 20 cm square (z = 0)
    - [-0.1, -0.1, 0]
    - [ 0.1, -0.1, 0]
    - [ 0.1,  0.1, 0]
    - [-0.1,  0.1, 0]
reference_pose: {translation: [0, 0, 0.75], rotation_vector: [0, 0, 0]}                 # cdMo
initial_pose: {translation: [0.15, -0.1, 1.0], rotation_vector: [0.17453293, -0.17453293, 0.87266463]}  # cMo: 10, -10, 50 deg
control:
  lambda: 0.5
  interaction: current          # vpServo::CURRENT, each point's depth from the pose
  gain_matrix: recomputed
  depth: true
  weighting: {n: 4, m: 4}
laws: [ibvs, weighted-ibvs]
settling: {position: 0.001, orientation: 0.001}
vision:
  target: dots
  dot_radius: 0.0125            # m: 14 pixels at 0.75 m and f = 840
  image_noise: 0
  min_area: 4
  save_frames: true
