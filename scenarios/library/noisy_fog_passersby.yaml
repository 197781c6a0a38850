name: noisy-fog-passersby
description: >
  A foggy, cluttered warehouse aisle with two people walking back and forth doing nothing; the
  user 12 m away calls the robot. Only the user's command is carried out: the passers-by produce
  no tokens and no commands.
seed: 8
duration_s: 50
map: ../../sim2d/maps/warehouse.yaml
environment: corridor
lighting: overcast
clutter: moderate
degradation: moderate
robots:
  - {name: r1, pose: [2.0, 5.7, 0.0]}
people:
  - {name: user, pose: [14.0, 5.7, 3.14159], performer: 21}
  - name: walker-1
    pose: [20.0, 4.9, 3.14159]
    performer: 22
    loop: true
    route: [{to: [30.0, 4.9], speed: 1.1}, {to: [20.0, 4.9], speed: 1.1}]
  - name: walker-2
    pose: [24.0, 6.6, 0.0]
    performer: 23
    loop: true
    route: [{to: [34.0, 6.6], speed: 0.9}, {to: [24.0, 6.6], speed: 0.9}]
script:
  - {person: user, gesture: beckoning, at_s: 2}
  - {gesture: thumbs-up, pause_s: 1.5}
expect:
  tokens: [beckoning, thumbs-up]
  commands: [{action: approach, robot: r1}]
  robots: [{name: r1, near: [11.0, 5.7], within_m: 1.0, status: reached}]
