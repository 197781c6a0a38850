# A 40 x 25 m warehouse: six rows of shelving with 3 m aisles, pillars, a loading dock.
name: warehouse
bounds: {min: [0, 0], max: [40, 25]}
walls:
  - {name: dock-wall-west, from: [0, 21], to: [15, 21], thickness: 0.3}
  - {name: dock-wall-east, from: [20, 21], to: [40, 21], thickness: 0.3}
polygons:
  - {name: shelf-1, vertices: [[5, 3], [35, 3], [35, 4.2], [5, 4.2]]}
  - {name: shelf-2, vertices: [[5, 7.2], [35, 7.2], [35, 8.4], [5, 8.4]]}
  - {name: shelf-3, vertices: [[5, 11.4], [35, 11.4], [35, 12.6], [5, 12.6]]}
  - {name: shelf-4, vertices: [[5, 15.6], [35, 15.6], [35, 16.8], [5, 16.8]]}
circles:
  - {name: pillar-1, center: [2.5, 10], radius: 0.3}
  - {name: pillar-2, center: [37.5, 10], radius: 0.3}
  - {name: pillar-3, center: [20, 19], radius: 0.3}
robots:
  - {name: r1, pose: [2, 1.5, 0]}
  - {name: r2, pose: [2, 5.7, 0]}
  - {name: r3, pose: [2, 13.9, 0]}
  - {name: r4, pose: [38, 18.5, 3.14159]}
people:
  - {name: picker, pose: [20, 5.7, 3.14159]}
  - {name: supervisor, pose: [17, 23, -1.5708]}
