name: home-bring-and-return
description: >
  At home a resident by the sofa starts to call the robot from 4.6 m across the living room,
  changes their mind (thumbs-down cancels the pending command: nothing moves), calls it again
  and confirms (it comes to 3 m, where its camera sees the whole person), then sends it back a
  metre with go-back and thumbs-up.
seed: 2
duration_s: 60
map: ../../sim2d/maps/home.yaml
environment: indoor-room
lighting: indoor-controlled
robots:
  - {name: r1, pose: [6.3, 1.6, 2.542]}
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
  robots: [{name: r1, near: [5.80, 1.94], within_m: 0.8, status: reached}]
