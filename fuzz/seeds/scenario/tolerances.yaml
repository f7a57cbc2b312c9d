name: tolerances
rig: paper
duration_s: 4
settle_s: 1
task:
  kind: track
  path: {kind: circle, center_mm: [0, 0], diameter_mm: 26.4, omega_rad_s: 0.4}
  deformation: {mode: radial, sigma: 2.0, tolerance_deg: 2.5, sigma_tolerance: 0.2}
initial: {droplet_mm: [13.2, 0]}
plant: {profile: paper, seed: 1}
