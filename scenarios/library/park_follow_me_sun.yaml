name: park-follow-me-sun
description: >
  Outdoors in a park under bright sun a walker asks the robot to follow (follow-me, thumbs-up)
  and walks 12 m north across the lawn; the robot keeps about 1.5 m behind them.
seed: 4
duration_s: 50
environment: park
lighting: bright-sunlight
map:
  name: park
  bounds: {min: [0, 0], max: [40, 30]}
  circles:
    - {name: oak, center: [6, 22], radius: 0.6}
    - {name: elm, center: [22, 10], radius: 0.5}
    - {name: bench, center: [30, 19], radius: 0.4}
robots:
  - {name: r1, pose: [5.0, 15.0, 0.0]}
people:
  - name: walker
    pose: [12.0, 15.0, 3.14159]
    performer: 9
    route:
      - {to: [12.0, 15.0], pause_s: 16, yaw: 3.14159}
      - {to: [12.0, 27.0], speed: 0.6}
script:
  - {person: walker, gesture: follow-me, at_s: 2}
  - {gesture: thumbs-up, pause_s: 1.5}
expect:
  commands: [{action: follow, robot: r1}]
  robots: [{name: r1, near: [12.0, 25.5], within_m: 2.0}]
