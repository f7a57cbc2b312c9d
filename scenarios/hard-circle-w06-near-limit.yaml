# The paper's circle at 0.6 rad/s (7.9 mm/s, three times the paper's slower speed), mode none:
# a reference that needs the coils near their 2.5 A limit (the NMPC peaks at ≈ 2.48 A, the
# PID saturates). Where planning within the hard bounds should beat clipping afterwards.
name: hard-circle-w06-near-limit
rig: paper
duration_s: 20
settle_s: 3
task:
  kind: track
  path:
    kind: circle
    center_mm: [0, 0]
    diameter_mm: 26.4
    omega_rad_s: 0.6
  deformation: {mode: none}
initial: {droplet_mm: [13.2, 0]}
plant: {seed: 1, camera_noise_mm: 0.05, latency_cycles: 1, disabled_coils: []}
