%YAML 1.2
---
dt: !!float 0.01
duration: !!int 1
camera: {fx: !!float 500, width: 500, height: 500}
name: !!str tagged
object: {points: [[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0.05]]}
reference_pose: !pose {translation: [0, 0, 1]}
? [complex, key]
: 1
...
---
dt: 0.02
