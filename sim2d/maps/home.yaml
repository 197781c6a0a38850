# A 12 x 9 m home: living room, kitchen and bedroom, doorways of 0.9 m, furniture.
name: home
bounds: {min: [0, 0], max: [12, 9]}
walls:
  - {name: living-kitchen, from: [7, 0], to: [7, 3.5], thickness: 0.12}
  - {name: living-kitchen-upper, from: [7, 4.4], to: [7, 5.5], thickness: 0.12}
  - {name: hall-bedroom, from: [0, 5.5], to: [3, 5.5], thickness: 0.12}
  - {name: hall-bedroom-east, from: [3.9, 5.5], to: [12, 5.5], thickness: 0.12}
polygons:
  # An L-shaped sofa (concave) and a kitchen counter.
  - {name: sofa, vertices: [[1, 1], [3.5, 1], [3.5, 1.8], [1.8, 1.8], [1.8, 3], [1, 3]]}
  - {name: counter, vertices: [[10.8, 0.5], [11.6, 0.5], [11.6, 4.5], [10.8, 4.5]]}
  - {name: bed, vertices: [[8, 6.5], [10, 6.5], [10, 8.6], [8, 8.6]]}
circles:
  - {name: dining-table, center: [9, 2.5], radius: 0.6}
  - {name: plant, center: [6.3, 0.6], radius: 0.25}
robots:
  - {name: r1, pose: [5, 3, 1.5708]}
people:
  - {name: resident, pose: [2.5, 4.2, 0]}
