# Issue 15: a sort with a wall and a post in the way — the pushes and the droplet's routes go round
# them, and no pile place lies where an obstacle reaches.
name: manip-sort-obstacles
rig: paper
duration_s: 200
task:
  kind: sort
  goals:
    - {region: {center_mm: [-16, -10], radius_mm: 5}, select: {colour: red}}
    - {region: {center_mm: [16, -10], radius_mm: 5}, select: {diameter_mm: [2.5, 4.0]}}
  speed_mm_s: 2.0
initial: {droplet_mm: [0, 14]}
objects:
  - {id: r1, shape: ball, diameter_mm: 2.0, colour: red,    at_mm: [-2, 3]}
  - {id: r2, shape: disc, diameter_mm: 2.0, colour: red,    at_mm: [3, -1]}
  - {id: y1, shape: ball, diameter_mm: 3.0, colour: yellow, at_mm: [-4, -3]}
  - {id: w1, shape: disc, diameter_mm: 3.0, colour: white,  at_mm: [2, 5]}
  - {id: g1, shape: ball, diameter_mm: 2.0, colour: green,  at_mm: [8, 8]}
obstacles:
  - {kind: wall, from_mm: [-9, -16], to_mm: [-9, -2], thickness_mm: 1.0}
  - {kind: post, at_mm: [9, -5], diameter_mm: 3.0}
plant: {seed: 1}
