# A leader robot drives a loop round a block of boxes in a large room: the follow task.
name: leader_loop
walls:
  - {from: [0, 0], to: [16, 0]}
  - {from: [16, 0], to: [16, 12]}
  - {from: [16, 12], to: [0, 12]}
  - {from: [0, 12], to: [0, 0]}
boxes:
  - {center: [8, 6], size: [6, 3]}
leader:
  name: leader
  radius: 0.25
  speed: 0.3
  loop: true
  path: [[3, 2.5], [13, 2.5], [13.5, 9.5], [3, 9.5], [2.5, 3]]
