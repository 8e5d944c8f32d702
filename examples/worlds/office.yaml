# Offices on both sides of a central corridor, each with a door; desks inside.
name: office
walls:
  - {from: [0, 0], to: [20, 0]}
  - {from: [20, 0], to: [20, 10]}
  - {from: [20, 10], to: [0, 10]}
  - {from: [0, 10], to: [0, 0]}
  - {from: [0, 4], to: [20, 4], doors: [{at: 2.5, width: 1.0}, {at: 7.5, width: 1.0}, {at: 12.5, width: 1.0}, {at: 17.5, width: 1.0}]}
  - {from: [0, 6], to: [20, 6], doors: [{at: 2.5, width: 1.0}, {at: 7.5, width: 1.0}, {at: 12.5, width: 1.0}, {at: 17.5, width: 1.0}]}
  - {from: [5, 0], to: [5, 4]}
  - {from: [10, 0], to: [10, 4]}
  - {from: [15, 0], to: [15, 4]}
  - {from: [5, 6], to: [5, 10]}
  - {from: [10, 6], to: [10, 10]}
  - {from: [15, 6], to: [15, 10]}
boxes:
  - {center: [1.5, 1.2], size: [1.6, 0.8]}
  - {center: [8, 1.5], size: [1.0, 1.4]}
  - {center: [13, 8.5], size: [1.6, 0.8]}
  - {center: [18, 8], size: [0.8, 1.6]}
movers:
  - {name: clerk, radius: 0.25, speed: 0.4, path: [[1, 5], [19, 5]]}
regions:
  - {name: offices, kind: start, min: [0.5, 0.5], max: [19.5, 3.5]}
  - {name: north offices, kind: goal, min: [0.5, 6.5], max: [19.5, 9.5]}
