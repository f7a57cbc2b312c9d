# The paper's circle at twice its speed: two laps of 25 mm in 37.5 s (≈ 4.2 mm/s).
name: transport-circle-fast
rig: paper
duration_s: 75
task:
  kind: transport
  path: {kind: circle, center_mm: [0, 0], diameter_mm: 25, speed_mm_s: 4.189, laps: 2}
initial: {droplet_mm: [17, -5], ball_mm: [12.5, 0]}
ball: {diameter_mm: 2.0}
plant: {seed: 1, disabled_coils: []}
