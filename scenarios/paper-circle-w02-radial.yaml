# Paper IV.B (Fig. 6): the droplet follows a 26.4 mm circle at 0.2 rad/s, mode radial.
# Paper's result on its rig: errors within ≈ 0.6 mm without deformation, ≈ 0.9 mm with.
name: paper-circle-w02-radial
rig: paper
duration_s: 34
settle_s: 3
task:
  kind: track
  path:
    kind: circle
    center_mm: [0, 0]
    diameter_mm: 26.4
    omega_rad_s: 0.2
  deformation: {mode: radial, sigma: 2.0}
initial: {droplet_mm: [13.2, 0]}
plant: {profile: paper, seed: 1, disabled_coils: []}
