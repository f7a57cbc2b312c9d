# Issue 15, part B: the paper's line among a scene of ten objects (Fig. 7's clutter), a wall and
# a post. The red ball (object 0) is pushed 16 mm along y = 0 between objects beside its way
# (within the reach of the pushing droplet's long axis across the path, 3.5 mm each side); the
# NMPC keeps its footprint and the ball clear of them all (docs/nmpc.md, "Clearance"). The
# bench's many-object case: every solve carries nine other objects and two obstacles.
name: many-objects-transport
rig: paper
duration_s: 40
task:
  kind: transport
  path: {kind: line, from_mm: [-8, 0], to_mm: [8, 0], speed_mm_s: 1.111}
initial: {droplet_mm: [-13, 3], ball_mm: [-8, 0]}
ball: {diameter_mm: 2.0}
objects:
  - {id: g1, shape: disc, diameter_mm: 2.0, colour: green,  at_mm: [-4, 4.3]}
  - {id: b1, shape: ball, diameter_mm: 2.0, colour: blue,   at_mm: [-1, -4.2]}
  - {id: y1, shape: disc, diameter_mm: 2.5, colour: yellow, at_mm: [3, 4.6]}
  - {id: w1, shape: ball, diameter_mm: 3.0, colour: white,  at_mm: [-2, -9.5]}
  - {id: r2, shape: ball, diameter_mm: 2.0, colour: red,    at_mm: [9, 7]}
  - {id: g2, shape: disc, diameter_mm: 3.5, colour: green,  at_mm: [-10, -7]}
  - {id: b2, shape: ball, diameter_mm: 3.5, colour: blue,   at_mm: [12, -5]}
  - {id: y2, shape: disc, diameter_mm: 2.0, colour: yellow, at_mm: [5, -4.4]}
  - {id: w2, shape: ball, diameter_mm: 2.0, colour: white,  at_mm: [-13, 9]}
obstacles:
  - {kind: wall, from_mm: [-7, 9.5], to_mm: [6, 9.5], thickness_mm: 1.0}
  - {kind: post, at_mm: [13, 2], diameter_mm: 3.0}
plant: {seed: 1, disabled_coils: []}
