name: lost-sight-half-sequence
description: >
  A nurse beckons the robot from 10 m, then walks into a ward before confirming; the thumbs-up
  is given out of the robot's sight. The half sequence times out and the robot does not move.
seed: 7
duration_s: 40
map: ../../sim2d/maps/hospital_corridor.yaml
environment: corridor
robots:
  - {name: r1, pose: [1.5, 5.0, 0.0]}
people:
  - name: nurse
    pose: [11.5, 5.0, 3.14159]
    performer: 14
    route:
      - {to: [11.5, 5.0], pause_s: 8}
      - {to: [14.6, 5.0], speed: 1.2}
      - {to: [14.6, 8.5], speed: 1.2, yaw: 3.14159}
script:
  - {person: nurse, gesture: beckoning, at_s: 2}
  - {gesture: thumbs-up, at_s: 16}
expect:
  tokens: [beckoning]
  commands: []
  robots: [{name: r1, near: [1.5, 5.0], within_m: 0.1, status: idle}]
