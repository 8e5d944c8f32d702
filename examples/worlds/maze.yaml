# A small maze of 2 m cells with one dead end that works as a trap.
name: maze
walls:
  - {from: [0, 0], to: [10, 0]}
  - {from: [10, 0], to: [10, 10]}
  - {from: [10, 10], to: [0, 10]}
  - {from: [0, 10], to: [0, 0]}
  - {from: [2, 0], to: [2, 6]}
  - {from: [4, 2], to: [4, 10]}
  - {from: [6, 0], to: [6, 4]}
  - {from: [6, 6], to: [6, 8]}
  - {from: [6, 6], to: [8, 6]}
  - {from: [8, 2], to: [8, 4]}
  - {from: [8, 8], to: [10, 8]}
  - {from: [0, 8], to: [2, 8]}
  # a dead end 0.8 m wide off the east side
  - {from: [8, 4.6], to: [10, 4.6]}
  - {from: [8, 5.4], to: [10, 5.4]}
regions:
  - {name: east dead end, kind: trap, min: [8.0, 4.6], max: [10, 5.4], heading_deg: 0}
