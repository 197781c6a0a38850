name: warehouse-stop-at-25m
description: >
  A picker 25 m down a warehouse aisle calls the robot; while it is driving towards them they
  raise the stop palm: the robot brakes and halts where it is, and the thumbs-up that follows
  the stop starts nothing (stop clears the pending input; no later command of the sequence runs).
seed: 3
duration_s: 50
map: ../../sim2d/maps/warehouse.yaml
environment: corridor
lighting: overcast
robots:
  - {name: r1, pose: [2.0, 5.7, 0.0]}
people:
  - {name: picker, pose: [27.0, 5.7, 3.14159], performer: 7}
script:
  - {person: picker, gesture: beckoning, at_s: 2}
  - {gesture: thumbs-up, pause_s: 1.5}
  - {gesture: stop, at_s: 19}
  - {gesture: thumbs-up, pause_s: 1.5}
expect:
  commands: [{action: approach, robot: r1}, {action: stop, robot: r1}]
  robots: [{name: r1, near: [9.0, 5.7], within_m: 6.0, status: stopped}]
