# A room with three narrow dead ends (0.8 m wide, 2 m deep) off its walls: the traps of the
# paper's leave_trap task.
name: traps
walls:
  - {from: [0, 0], to: [12, 0]}
  - {from: [12, 0], to: [12, 10]}
  - {from: [12, 10], to: [0, 10]}
  - {from: [0, 10], to: [0, 0]}
  # north trap: x 3.0-3.8, y 8-10
  - {from: [3.0, 10], to: [3.0, 8]}
  - {from: [3.8, 10], to: [3.8, 8]}
  # east trap: y 4.0-4.8, x 10-12
  - {from: [12, 4.0], to: [10, 4.0]}
  - {from: [12, 4.8], to: [10, 4.8]}
  # south trap: x 7.0-7.8, y 0-2
  - {from: [7.0, 0], to: [7.0, 2]}
  - {from: [7.8, 0], to: [7.8, 2]}
boxes:
  - {center: [6, 5.5], size: [1.0, 1.0]}
regions:
  - {name: north trap, kind: trap, min: [3.0, 8.0], max: [3.8, 10], heading_deg: 90}
  - {name: east trap, kind: trap, min: [10.0, 4.0], max: [12, 4.8], heading_deg: 0}
  - {name: south trap, kind: trap, min: [7.0, 0], max: [7.8, 2.0], heading_deg: -90}
  - {name: room, kind: start, min: [1, 1], max: [9, 7]}
