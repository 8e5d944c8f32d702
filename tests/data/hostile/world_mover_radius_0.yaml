name: hostile
walls:
  - {from: [0, 0], to: [10, 0]}
  - {from: [10, 0], to: [10, 10]}
  - {from: [10, 10], to: [0, 10]}
  - {from: [0, 10], to: [0, 0]}
movers:
  - {name: ghost, radius: 0, path: [[2, 2], [4, 4]]}
