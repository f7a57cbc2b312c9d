# The paper's line at twice its speed: 20 mm in 9 s.
name: transport-line-fast
rig: paper
duration_s: 30
task:
  kind: transport
  path: {kind: line, from_mm: [-10, 0], to_mm: [10, 0], speed_mm_s: 2.222}
initial: {droplet_mm: [-14, 6], ball_mm: [-10, 0]}
ball: {diameter_mm: 2.0}
plant: {seed: 1, disabled_coils: []}
