# Three rooms in a row joined by 1 m doors, and a corridor along their south side.
name: rooms_doors
walls:
  - {from: [0, 0], to: [18, 0]}
  - {from: [18, 0], to: [18, 8]}
  - {from: [18, 8], to: [0, 8]}
  - {from: [0, 8], to: [0, 0]}
  # corridor wall with one door into each room
  - {from: [0, 2], to: [18, 2], doors: [{at: 3, width: 1.0}, {at: 9, width: 1.0}, {at: 15, width: 1.0}]}
  # walls between the rooms, each with a door
  - {from: [6, 2], to: [6, 8], doors: [{at: 4, width: 1.0}]}
  - {from: [12, 2], to: [12, 8], doors: [{at: 2, width: 1.0}]}
boxes:
  - {center: [2, 6.5], size: [1.2, 0.8]}
  - {center: [9, 5], size: [1.0, 1.0], angle_deg: 45}
  - {center: [15.5, 6.8], size: [2.0, 0.6]}
regions:
  - {name: corridor, kind: start, min: [0.5, 0.5], max: [17.5, 1.5]}
  - {name: rooms, kind: goal, min: [0.5, 2.5], max: [17.5, 7.5]}
