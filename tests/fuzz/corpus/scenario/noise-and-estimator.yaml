dt: 0.01
duration: 1
camera: {fx: 500, width: 500, height: 500}
object:
  points: [[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0.05]]
reference_pose: {translation: [0, 0, 1]}
noise: {sigma: 0.5, seed: 3}
control: {lambda: 0.5, interaction: current, gain_matrix: recomputed, depth: estimator}
laws: [weighted-ibvs-graceful]
