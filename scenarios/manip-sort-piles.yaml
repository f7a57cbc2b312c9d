# Issue 15: the paper's sort (Fig. 1(f), Fig. 7(f), (g)) done automatically — eight cluttered
# objects of three colours and two sizes, some touching, pushed into three piles by colour. The
# task layer plans every push and the droplet's way round the other objects (docs/tasks.md).
name: manip-sort-piles
rig: paper
duration_s: 240
task:
  kind: sort
  goals:
    - {region: {center_mm: [-13, -9], radius_mm: 5}, select: {colour: red}}
    - {region: {center_mm: [13, -9], radius_mm: 5}, select: {colour: green}}
    - {region: {center_mm: [0, 13], radius_mm: 5}, select: {colour: blue}}
  speed_mm_s: 2.0
initial: {droplet_mm: [0, -14]}
objects:
  - {id: r1, shape: ball, diameter_mm: 2.0, colour: red,   at_mm: [-3, 2]}
  - {id: r2, shape: ball, diameter_mm: 3.0, colour: red,   at_mm: [4, -3]}
  - {id: r3, shape: disc, diameter_mm: 2.0, colour: red,   at_mm: [1, 6]}
  - {id: g1, shape: ball, diameter_mm: 2.0, colour: green, at_mm: [-5.5, -2]}
  - {id: g2, shape: disc, diameter_mm: 3.0, colour: green, at_mm: [6, 3]}
  - {id: g3, shape: ball, diameter_mm: 2.0, colour: green, at_mm: [-1, -5]}
  - {id: b1, shape: ball, diameter_mm: 3.0, colour: blue,  at_mm: [-0.5, 2]}
  - {id: b2, shape: disc, diameter_mm: 2.0, colour: blue,  at_mm: [-7, 5]}
plant: {seed: 1}
