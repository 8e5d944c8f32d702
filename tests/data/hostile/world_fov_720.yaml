name: hostile
walls:
  - {from: [0, 0], to: [10, 0]}
  - {from: [10, 0], to: [10, 10]}
  - {from: [10, 10], to: [0, 10]}
  - {from: [0, 10], to: [0, 0]}
laser: {fov_deg: 720}
