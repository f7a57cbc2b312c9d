# The paper's line, with the ball starting 1.5 mm off its path: the first push must bring it
# back (the paper's lateral shift D, Fig. 4(d)).
name: transport-line-offset
rig: paper
duration_s: 45
task:
  kind: transport
  path: {kind: line, from_mm: [-10, 0], to_mm: [10, 0], speed_mm_s: 1.111}
initial: {droplet_mm: [-14, 6], ball_mm: [-10, 1.5]}
ball: {diameter_mm: 2.0}
plant: {seed: 1, disabled_coils: []}
