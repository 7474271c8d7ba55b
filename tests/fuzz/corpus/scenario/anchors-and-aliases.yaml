# Refused (no anchors or aliases): a seed so that the fuzzer builds them.
dt: 0.01
duration: 1
camera: {fx: 500, width: 500, height: 500}
object:
  points: &pts [[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0.05]]
reference_pose: &ref {translation: [0, 0, 1], rotation_vector: [0, 0, 0]}
initial_pose: *ref
control: &c
  lambda: 1
settling: {<<: *c, position: 0.001}
