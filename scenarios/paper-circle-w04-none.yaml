# Paper IV.B (Fig. 6): the droplet follows a 26.4 mm circle at 0.4 rad/s, mode none.
# Paper's result on its rig: errors within ≈ 0.6 mm without deformation, ≈ 0.9 mm with.
name: paper-circle-w04-none
rig: paper
duration_s: 19
settle_s: 3
task:
  kind: track
  path:
    kind: circle
    center_mm: [0, 0]
    diameter_mm: 26.4
    omega_rad_s: 0.4
  deformation: {mode: none}
initial: {droplet_mm: [13.2, 0]}
plant: {profile: paper, seed: 1, disabled_coils: []}
