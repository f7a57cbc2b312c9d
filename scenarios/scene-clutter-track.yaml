# Issue 15, part A: the paper's cluttered scene (Fig. 7(f), (g)) — eight objects of four colours
# and two sizes, some touching, a wall and a post — while the droplet follows a circle through
# it, knocking some of them on its way. Exercises the plant's contacts, the renderer, the tracker's
# identities and the estimator with many objects; part B's sort task will start from such a scene.
name: scene-clutter-track
rig: paper
duration_s: 20
task:
  kind: track
  path: {kind: circle, center_mm: [0, 0], diameter_mm: 16, speed_mm_s: 2.5}
initial: {droplet_mm: [8, 0]}
objects:
  - {id: r1, shape: ball, diameter_mm: 2.0, colour: red,    at_mm: [-8, 4]}
  - {id: r2, shape: ball, diameter_mm: 3.5, colour: red,    at_mm: [-5.25, 4]}
  - {id: g1, shape: disc, diameter_mm: 2.0, colour: green,  at_mm: [0, 8.5]}
  - {id: g2, shape: disc, diameter_mm: 3.5, colour: green,  at_mm: [2.75, 8.5]}
  - {id: b1, shape: ball, diameter_mm: 2.0, colour: blue,   at_mm: [-4, -9]}
  - {id: b2, shape: ball, diameter_mm: 3.5, colour: blue,   at_mm: [4, -12]}
  - {id: y1, shape: disc, diameter_mm: 2.5, colour: yellow, at_mm: [13, 6]}
  - {id: w1, shape: ball, diameter_mm: 3.0, colour: white,  at_mm: [-14, -3]}
obstacles:
  - {kind: wall, from_mm: [16, -8], to_mm: [16, 8], thickness_mm: 1.0}
  - {kind: post, at_mm: [-12, -12], diameter_mm: 3.0}
plant: {seed: 1, camera_noise_mm: 0.05, latency_cycles: 1}
