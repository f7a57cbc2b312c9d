# Issue 15: a ball poked out of a slot narrower than the undeformed droplet (the paper's Fig. 1(e),
# Fig. 7(g)): the droplet cannot get behind it round, so it stretches along the slot and sweeps in
# tip first from the slot's open end, pushing the ball out into the pile beyond its end.
name: manip-poke-slot
rig: paper
duration_s: 80
task:
  kind: sort
  goals:
    - {region: {center_mm: [11, 0], radius_mm: 3}}
  speed_mm_s: 2.0
initial: {droplet_mm: [-15, 8]}
objects:
  - {id: r1, shape: ball, diameter_mm: 2.0, colour: red, at_mm: [1, 0]}
obstacles:
  # A channel 3.4 mm wide inside (the droplet is 5 mm across; stretched to 3, 2.9 mm).
  - {kind: wall, from_mm: [-6, 2.2], to_mm: [6, 2.2], thickness_mm: 1.0}
  - {kind: wall, from_mm: [-6, -2.2], to_mm: [6, -2.2], thickness_mm: 1.0}
plant: {seed: 1}
