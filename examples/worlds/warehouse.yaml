# Rows of shelves with aisles 1.5 m wide and a cross aisle.
name: warehouse
walls:
  - {from: [0, 0], to: [18, 0]}
  - {from: [18, 0], to: [18, 12]}
  - {from: [18, 12], to: [0, 12]}
  - {from: [0, 12], to: [0, 0]}
boxes:
  - {center: [3, 3.5], size: [0.8, 5]}
  - {center: [5.3, 3.5], size: [0.8, 5]}
  - {center: [7.6, 3.5], size: [0.8, 5]}
  - {center: [9.9, 3.5], size: [0.8, 5]}
  - {center: [12.2, 3.5], size: [0.8, 5]}
  - {center: [14.5, 3.5], size: [0.8, 5]}
  - {center: [3, 9], size: [0.8, 4]}
  - {center: [5.3, 9], size: [0.8, 4]}
  - {center: [7.6, 9], size: [0.8, 4]}
  - {center: [9.9, 9], size: [0.8, 4]}
  - {center: [12.2, 9], size: [0.8, 4]}
  - {center: [14.5, 9], size: [0.8, 4]}
movers:
  - {name: picker, radius: 0.3, speed: 0.3, random_walk: {min: [1, 6.2], max: [17, 6.8]}}
