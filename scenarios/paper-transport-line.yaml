# Paper IV.D (Fig. 8(a)-(c)): the droplet pushes a 2 mm ball 20 mm along a straight line in
# ≈ 18 s (t = 13 s to 31 s in the paper), after getting behind it. Paper's result: the ball's
# error typically within 0.6 mm. The path's speed is the ball's pace: 20 mm / 18 s.
name: paper-transport-line
rig: paper
duration_s: 45
task:
  kind: transport
  path: {kind: line, from_mm: [-10, 0], to_mm: [10, 0], speed_mm_s: 1.111}
initial: {droplet_mm: [-14, 6], ball_mm: [-10, 0]}
ball: {diameter_mm: 2.0}
plant: {profile: paper, seed: 1, disabled_coils: []}
