# Training world for follow: a leader that turns right, right and left within its first 10 m
# and then goes through a 1 m door between two rooms, so that demonstrations behind it hold
# turns both ways (leader_loop's first leg is 10 m straight and it only turns left).
name: leader_turns
walls:
  - {from: [0, 0], to: [14, 0]}
  - {from: [14, 0], to: [14, 10]}
  - {from: [14, 10], to: [0, 10]}
  - {from: [0, 10], to: [0, 0]}
  - {from: [7, 0], to: [7, 10], doors: [{at: 2.5, width: 1.0}]}
boxes:
  - {center: [3.5, 4.2], size: [1.0, 1.0]}
leader:
  name: leader
  radius: 0.25
  speed: 0.3
  path: [[2.5, 8.5], [5, 8.5], [5, 6], [2, 6], [2, 2.5], [10, 2.5], [10, 6], [12.5, 6], [12.5, 8.5], [9, 8.5]]
