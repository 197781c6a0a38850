name: home-bring-and-return
description: >
  At home a resident on the sofa starts to call the robot, changes their mind (thumbs-down
  cancels the pending command: nothing moves), calls it again and confirms (it comes to 1 m),
  then sends it back a metre with go-back and thumbs-up.
seed: 2
duration_s: 60
map: ../../sim2d/maps/home.yaml
environment: indoor-room
lighting: indoor-controlled
robots:
  - {name: r1, pose: [5.0, 3.0, 2.694]}
people:
  - {name: resident, pose: [2.5, 4.2, -0.448], performer: 5}
script:
  - {person: resident, gesture: beckoning, at_s: 2}
  - {gesture: thumbs-down, pause_s: 1.5}
  - {gesture: beckoning, pause_s: 3}
  - {gesture: thumbs-up, pause_s: 1.5}
  - {gesture: go-back, at_s: 30}
  - {gesture: thumbs-up, pause_s: 1.5}
expect:
  commands: [{action: approach, robot: r1}, {action: back_away, robot: r1}]
  robots: [{name: r1, near: [4.3, 3.33], within_m: 0.8, status: reached}]
