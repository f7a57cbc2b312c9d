# A polyline with two 53° corners at the paper's line speed: at each corner the push direction
# turns at once, the droplet must get behind the ball again.
name: transport-polyline
rig: paper
duration_s: 60
task:
  kind: transport
  path: {kind: polyline, points_mm: [[-12, -5], [-2, -5], [4, 3], [12, 3]], speed_mm_s: 1.111}
initial: {droplet_mm: [-16, 0], ball_mm: [-12, -5]}
ball: {diameter_mm: 2.0}
plant: {seed: 1, disabled_coils: []}
