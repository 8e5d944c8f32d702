# A hall where people walk back and forth and one wanders at random.
name: people_hall
walls:
  - {from: [0, 0], to: [14, 0]}
  - {from: [14, 0], to: [14, 10]}
  - {from: [14, 10], to: [0, 10]}
  - {from: [0, 10], to: [0, 0]}
boxes:
  - {center: [4, 5], size: [0.8, 0.8]}
  - {center: [10, 5], size: [0.8, 0.8]}
movers:
  - {name: ana, radius: 0.25, speed: 0.5, path: [[1.5, 2], [12.5, 2]]}
  - {name: ben, radius: 0.25, speed: 0.4, path: [[7, 1], [7, 9]]}
  - {name: cai, radius: 0.3, speed: 0.35, random_walk: {min: [1, 6], max: [13, 9]}}
regions:
  - {name: hall, kind: start, min: [1, 3], max: [13, 8]}
