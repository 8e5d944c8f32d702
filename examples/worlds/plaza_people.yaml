# A plaza with benches, planters and several people walking at random.
name: plaza_people
walls:
  - {from: [0, 0], to: [15, 0]}
  - {from: [15, 0], to: [15, 15]}
  - {from: [15, 15], to: [0, 15]}
  - {from: [0, 15], to: [0, 0]}
boxes:
  - {center: [4, 4], size: [2.0, 0.5]}
  - {center: [11, 4], size: [2.0, 0.5]}
  - {center: [4, 11], size: [2.0, 0.5]}
  - {center: [11, 11], size: [2.0, 0.5]}
polygons:
  - {points: [[7, 6.5], [8, 6.5], [8.5, 7.5], [8, 8.5], [7, 8.5], [6.5, 7.5]]}
movers:
  - {name: p1, radius: 0.25, speed: 0.4, random_walk: {min: [1, 1], max: [14, 14]}}
  - {name: p2, radius: 0.25, speed: 0.5, random_walk: {min: [1, 1], max: [14, 14]}}
  - {name: p3, radius: 0.3, speed: 0.3, random_walk: {min: [1, 1], max: [14, 14]}}
laser: {noise_sigma: 0.02}
odometry: {noise: 0.02}
