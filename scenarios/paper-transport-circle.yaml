# Paper IV.D (Fig. 8(d)-(f)): the ball travels two laps of a 25 mm circle in 75 s (≈ 2.1 mm/s).
# Paper's result: the ball's error typically within 1 mm.
name: paper-transport-circle
rig: paper
duration_s: 120
task:
  kind: transport
  path: {kind: circle, center_mm: [0, 0], diameter_mm: 25, speed_mm_s: 2.094, laps: 2}
initial: {droplet_mm: [17, -5], ball_mm: [12.5, 0]}
ball: {diameter_mm: 2.0}
plant: {profile: paper, seed: 1, disabled_coils: []}
