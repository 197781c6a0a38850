name: two-users-own-robots
description: >
  Two people in the hospital corridor each call the robot nearest to them: Ann calls r1 from
  7.5 m at the west end, then Bob calls r2 from 6.5 m at the east end; each robot comes to its
  own user and the other stays put.
seed: 5
duration_s: 55
map: ../../sim2d/maps/hospital_corridor.yaml
environment: corridor
robots:
  - {name: r1, pose: [1.5, 5.0, 0.0]}
  - {name: r2, pose: [28.5, 5.0, 3.14159]}
people:
  - {name: ann, pose: [9.0, 5.0, 3.14159], performer: 11}
  - {name: bob, pose: [22.0, 5.0, 0.0], performer: 12}
script:
  - {person: ann, gesture: beckoning, at_s: 2}
  - {gesture: thumbs-up, pause_s: 1.5}
  - {person: bob, gesture: beckoning, at_s: 12}
  - {gesture: thumbs-up, pause_s: 1.5}
expect:
  commands: [{action: approach, robot: r1}, {action: approach, robot: r2}]
  robots:
    - {name: r1, near: [6.0, 5.0], within_m: 1.0, status: reached}
    - {name: r2, near: [25.0, 5.0], within_m: 1.0, status: reached}
