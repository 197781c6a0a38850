name: hospital-call-and-return
description: >
  A patient in a wheelchair at the far end of a hospital corridor calls the robot from 20 m
  (beckoning, confirmed with thumbs-up), lets it come to 3 m (where its camera sees the whole person), then sends it back 4 m
  (go-back, go-up twice, thumbs-up). The performer is drawn standing: the renderer has no seated
  pose.
seed: 1
duration_s: 75
map: ../../sim2d/maps/hospital_corridor.yaml
environment: corridor
lighting: indoor-controlled
robots:
  - {name: r1, pose: [1.5, 5.0, 0.0]}
people:
  - {name: patient, pose: [21.5, 5.0, 3.14159], performer: 3}
script:
  - {person: patient, gesture: beckoning, at_s: 2}
  - {gesture: thumbs-up, pause_s: 1.5}
  - {gesture: go-back, at_s: 38}
  - {gesture: go-up, pause_s: 1.5}
  - {gesture: go-up, pause_s: 1.5}
  - {gesture: thumbs-up, pause_s: 1.5}
expect:
  commands: [{action: approach, robot: r1}, {action: back_away, robot: r1}]
  robots:
    - {name: r1, near: [14.5, 5.0], within_m: 1.5, status: reached}
  max_time_s: 75
