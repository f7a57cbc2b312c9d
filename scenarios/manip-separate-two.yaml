# Issue 15: two touching balls separated (the paper's Fig. 1(d), Fig. 7(d)): the droplet, stretched
# along its motion, sweeps tip first through their contact, across the line of their centres.
name: manip-separate-two
rig: paper
duration_s: 40
task:
  kind: separate
  objects: [a, b]
  min_gap_mm: 2.0
  speed_mm_s: 2.0
initial: {droplet_mm: [0, 12]}
objects:
  - {id: a, shape: ball, diameter_mm: 2.0, colour: red,  at_mm: [-1, 0]}
  - {id: b, shape: ball, diameter_mm: 2.0, colour: blue, at_mm: [1, 0]}
plant: {seed: 1}
