name: three-robots-pointing
description: >
  Three robots watch one user in an open hall. The user points at the east robot, beckons and
  confirms (pointing, beckoning, thumbs-up addresses the pointed robot): only r3 comes, and all
  three robots' recognitions are fused.
seed: 6
duration_s: 45
environment: indoor-room
map:
  name: hall
  bounds: {min: [0, 0], max: [20, 20]}
  circles: [{name: pillar, center: [14, 6], radius: 0.3}]
robots:
  - {name: r1, pose: [4.0, 10.0, 0.588]}
  - {name: r2, pose: [10.0, 4.0, 1.5708]}
  - {name: r3, pose: [16.0, 10.0, 2.554]}
people:
  - {name: user, pose: [10.0, 14.0, -0.088], performer: 1}
script:
  - {person: user, gesture: pointing, at_s: 2}
  - {gesture: beckoning, pause_s: 1.5}
  - {gesture: thumbs-up, pause_s: 1.5}
expect:
  commands: [{action: approach, robot: r3}]
  robots:
    - {name: r3, near: [12.50, 12.34], within_m: 1.0, status: reached}
    - {name: r1, near: [4.0, 10.0], within_m: 0.1, status: idle}
    - {name: r2, near: [10.0, 4.0], within_m: 0.1, status: idle}
