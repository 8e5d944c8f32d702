# A corridor lined with narrow alcoves (0.8 m wide, 1.8 m deep) on both sides.
name: trap_alcoves
walls:
  - {from: [0, 0], to: [16, 0]}
  - {from: [16, 0], to: [16, 8]}
  - {from: [16, 8], to: [0, 8]}
  - {from: [0, 8], to: [0, 0]}
  - {from: [0, 1.8], to: [16, 1.8], doors: [{at: 4.4, width: 0.8}, {at: 11.4, width: 0.8}]}
  - {from: [0, 6.2], to: [16, 6.2], doors: [{at: 8.4, width: 0.8}]}
  - {from: [4.0, 0], to: [4.0, 1.8]}
  - {from: [4.8, 0], to: [4.8, 1.8]}
  - {from: [11.0, 0], to: [11.0, 1.8]}
  - {from: [11.8, 0], to: [11.8, 1.8]}
  - {from: [8.0, 6.2], to: [8.0, 8]}
  - {from: [8.8, 6.2], to: [8.8, 8]}
regions:
  - {name: alcove a, kind: trap, min: [4.0, 0], max: [4.8, 1.8], heading_deg: -90}
  - {name: alcove b, kind: trap, min: [11.0, 0], max: [11.8, 1.8], heading_deg: -90}
  - {name: alcove c, kind: trap, min: [8.0, 6.2], max: [8.8, 8], heading_deg: 90}
