name: "quoted \u00e9 name"
description: |
  a literal
  block
dt: 1e-2
duration: 0x1
camera:
  fx: 5e2
  width: 500
  height: 500
object:
  points:
  - - -0.1
    - -0.1
    - 0
  - [0.1, -0.1, 0]
  - [0.1, 0.1, 0]
  - [-0.1, 0.1, 0.05]
reference_pose:
  translation: [0, 0, 1]
laws: []
