# A leader walks through three rooms joined by 1 m doors, turning before and after each door:
# following means going through the doors, not cutting across the walls beside them.
name: leader_doors
walls:
  - {from: [0, 0], to: [18, 0]}
  - {from: [18, 0], to: [18, 10]}
  - {from: [18, 10], to: [0, 10]}
  - {from: [0, 10], to: [0, 0]}
  - {from: [6, 0], to: [6, 10], doors: [{at: 2, width: 1.0}]}
  - {from: [12, 0], to: [12, 10], doors: [{at: 8, width: 1.0}]}
boxes:
  - {center: [3, 6.5], size: [1.5, 1.5]}
  - {center: [15, 4.5], size: [1.2, 1.2]}
leader:
  name: leader
  radius: 0.25
  speed: 0.3
  path: [[1.5, 8], [1.5, 2], [8.5, 2], [8.5, 8], [15.5, 8], [16.5, 2], [13, 1.5]]
movers:
  - {name: visitor, radius: 0.25, speed: 0.3, random_walk: {min: [3.5, 4], max: [5.5, 9.5]}}
