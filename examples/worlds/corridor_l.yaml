# An L-shaped corridor, 2 m wide, with a small hall at each end.
name: corridor_l
walls:
  - {from: [0, 0], to: [14, 0]}
  - {from: [14, 0], to: [14, 12]}
  - {from: [14, 12], to: [10, 12]}
  - {from: [10, 12], to: [10, 4]}
  - {from: [10, 4], to: [4, 4]}
  - {from: [4, 4], to: [4, 6]}
  - {from: [4, 6], to: [0, 6]}
  - {from: [0, 6], to: [0, 0]}
boxes:
  - {center: [7, 1.2], size: [0.6, 0.6]}
  - {center: [12.6, 8], size: [0.5, 1.0], angle_deg: 20}
regions:
  - {name: west hall, kind: start, min: [0.5, 0.5], max: [3.5, 5.5]}
  - {name: north end, kind: goal, min: [10.5, 9], max: [13.5, 11.5]}
