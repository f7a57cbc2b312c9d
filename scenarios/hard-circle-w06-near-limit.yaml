# The paper's circle at 0.6 rad/s (7.9 mm/s, three times the paper's slower speed), mode none:
# a reference that needs the coils near their 2.5 A limit (the NMPC peaks at ≈ 2.48 A, the
# PID saturates). Where planning within the hard bounds should beat clipping afterwards.
name: hard-circle-w06-near-limit
rig: paper
duration_s: 20
settle_s: 3
# The PID baseline falls several millimetres behind this reference (docs/benchmarks.md): the study
# measures how far, so the tracking interlock (default 5 mm for 1 s) is widened to 20 mm here;
# it still stops a run whose droplet has left the circle for good.
max_tracking_error_mm: 20
task:
  kind: track
  path:
    kind: circle
    center_mm: [0, 0]
    diameter_mm: 26.4
    omega_rad_s: 0.6
  deformation: {mode: none}
initial: {droplet_mm: [13.2, 0]}
plant: {seed: 1, disabled_coils: []}
