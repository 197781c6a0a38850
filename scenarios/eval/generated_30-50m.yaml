name: generated-30-50m
description: >
  A random command of 3 to 5 gestures from the assistive grammar, performed by one user standing
  30 to 50 m in front of the robot on an open field (distance and gestures drawn per seed).
  For sequence accuracy: the run ends 8 s after the last gesture.
seed: 1
duration_s: 80
end_after_script_s: 8
environment: street
lighting: overcast
map:
  name: field
  bounds: {min: [0, 0], max: [60, 10]}
robots:
  - {name: r1, pose: [2.0, 5.0, 0.0]}
people:
  - {name: user, place: {facing: r1, distance_m: [30, 50]}, performer: 31}
script: {generate: {person: user, min: 3, max: 5, start_s: 1.0, pause_s: 1.5}}
