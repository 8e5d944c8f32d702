# A leader robot drives along a U-shaped corridor and back, past a person.
name: leader_corridor
walls:
  - {from: [0, 0], to: [18, 0]}
  - {from: [18, 0], to: [18, 9]}
  - {from: [18, 9], to: [0, 9]}
  - {from: [0, 9], to: [0, 0]}
  - {from: [0, 3], to: [14, 3]}
  - {from: [0, 6], to: [14, 6]}
leader:
  name: leader
  radius: 0.25
  speed: 0.3
  path: [[2, 1.5], [15.5, 1.5], [16, 7.5], [2, 7.5]]
movers:
  - {name: visitor, radius: 0.25, speed: 0.3, path: [[4, 4.5], [12, 4.5]]}
