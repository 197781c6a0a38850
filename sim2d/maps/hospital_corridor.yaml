# A hospital corridor 30 m long and 3 m wide with three wards opening off it to the north
# (door gaps of 1.2 m), a nurses' station and a trolley. Metres; poses are x, y, yaw (rad).
name: hospital-corridor
bounds: {min: [0, 0], max: [30, 10]}
walls:
  # South wall of the corridor and the wards' wall with door gaps at x = 4..5.2, 14..15.2, 24..25.2.
  - {name: corridor-south, from: [0, 3.5], to: [30, 3.5], thickness: 0.2}
  - {name: ward-wall-1, from: [0, 6.5], to: [4, 6.5], thickness: 0.2}
  - {name: ward-wall-2, from: [5.2, 6.5], to: [14, 6.5], thickness: 0.2}
  - {name: ward-wall-3, from: [15.2, 6.5], to: [24, 6.5], thickness: 0.2}
  - {name: ward-wall-4, from: [25.2, 6.5], to: [30, 6.5], thickness: 0.2}
  - {name: ward-divider-1, from: [10, 6.5], to: [10, 10], thickness: 0.15}
  - {name: ward-divider-2, from: [20, 6.5], to: [20, 10], thickness: 0.15}
polygons:
  - {name: bed-a, vertices: [[1, 8], [3, 8], [3, 9], [1, 9]]}
  - {name: bed-b, vertices: [[12, 8], [14, 8], [14, 9], [12, 9]]}
  - {name: nurses-station, vertices: [[21, 7.5], [23.5, 7.5], [23.5, 8.2], [22.2, 8.2], [22.2, 9.2], [21, 9.2]]}
circles:
  - {name: trolley, center: [18, 6.0], radius: 0.25}
robots:
  - {name: r1, pose: [1.5, 5.0, 0.0]}
  - {name: r2, pose: [28.5, 5.0, 3.14159]}
people:
  - {name: nurse, pose: [16, 5.0, 3.14159]}
