# Three times the paper's slower circle: 26.4 mm at 0.6 rad/s (7.9 mm/s), mode radial: the
# long axis turns with the droplet's bearing while the coils pull it around, the case where
# position and axis compete (issue 17; docs/benchmarks.md, "Tolerances").
name: fast-circle-w06-radial
rig: paper
duration_s: 14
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
  deformation: {mode: radial, sigma: 2.0}
initial: {droplet_mm: [13.2, 0]}
plant: {seed: 1, disabled_coils: []}
