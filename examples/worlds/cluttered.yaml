# Open space scattered with boxes and pillars of different sizes.
name: cluttered
walls:
  - {from: [0, 0], to: [16, 0]}
  - {from: [16, 0], to: [16, 14]}
  - {from: [16, 14], to: [0, 14]}
  - {from: [0, 14], to: [0, 0]}
boxes:
  - {center: [3, 3], size: [1.0, 1.0]}
  - {center: [7, 2.5], size: [0.6, 1.6], angle_deg: 30}
  - {center: [12, 3.5], size: [1.5, 0.7]}
  - {center: [4, 8], size: [0.8, 0.8], angle_deg: 15}
  - {center: [8.5, 7], size: [1.2, 1.2], angle_deg: 45}
  - {center: [13, 8.5], size: [0.5, 2.0]}
  - {center: [2.5, 12], size: [1.4, 0.5]}
  - {center: [7, 11.5], size: [0.7, 0.7]}
  - {center: [11, 12], size: [1.0, 0.6], angle_deg: -20}
polygons:
  - {points: [[10, 5.5], [11, 5.2], [10.6, 6.3]]}
  - {points: [[5.5, 5], [6.2, 4.6], [6.6, 5.4], [5.9, 5.9]]}
