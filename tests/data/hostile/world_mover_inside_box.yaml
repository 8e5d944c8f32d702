name: hostile
walls:
  - {from: [0, 0], to: [10, 0]}
  - {from: [10, 0], to: [10, 10]}
  - {from: [10, 10], to: [0, 10]}
  - {from: [0, 10], to: [0, 0]}
boxes:
  - {center: [5, 5], size: [4, 4]}
movers:
  - {name: trapped, random_walk: {min: [4, 4], max: [6, 6]}}
