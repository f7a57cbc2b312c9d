# Issue 15: three touching balls in a row separated, one contact after the other.
name: manip-separate-three
rig: paper
duration_s: 80
task:
  kind: separate
  objects: [a, b, c]
  min_gap_mm: 2.0
  speed_mm_s: 2.0
initial: {droplet_mm: [0, 12]}
objects:
  - {id: a, shape: ball, diameter_mm: 2.0, colour: red,    at_mm: [-2, 0]}
  - {id: b, shape: ball, diameter_mm: 2.0, colour: green,  at_mm: [0, 0]}
  - {id: c, shape: ball, diameter_mm: 2.0, colour: yellow, at_mm: [2, 0]}
plant: {seed: 1}
