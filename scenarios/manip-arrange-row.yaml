# Issue 15: four scattered objects arranged in a row, each within 0.3 mm of its place.
name: manip-arrange-row
rig: paper
duration_s: 160
task:
  kind: arrange
  targets:
    - {object: r1, to_mm: [-9, -8]}
    - {object: g1, to_mm: [-3, -8]}
    - {object: b1, to_mm: [3, -8]}
    - {object: y1, to_mm: [9, -8]}
  tolerance_mm: 0.3
  speed_mm_s: 2.0
initial: {droplet_mm: [0, 14]}
objects:
  - {id: r1, shape: ball, diameter_mm: 2.0, colour: red,    at_mm: [-6, 4]}
  - {id: g1, shape: ball, diameter_mm: 2.0, colour: green,  at_mm: [5, 6]}
  - {id: b1, shape: disc, diameter_mm: 3.0, colour: blue,   at_mm: [-2, -1]}
  - {id: y1, shape: ball, diameter_mm: 2.5, colour: yellow, at_mm: [8, 0]}
plant: {seed: 1}
