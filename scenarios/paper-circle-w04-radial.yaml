# Paper IV.B (Fig. 6): the droplet follows a 26.4 mm circle at 0.4 rad/s, mode radial.
# Paper's result on its rig: errors within ≈ 0.6 mm without deformation, ≈ 0.9 mm with.
name: paper-circle-w04-radial
rig: paper
duration_s: 19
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
    omega_rad_s: 0.4
  deformation: {mode: radial, sigma: 2.0}
initial: {droplet_mm: [13.2, 0]}
plant: {profile: paper, seed: 1, disabled_coils: []}
