# Four times the paper's slower circle: 26.4 mm at 0.8 rad/s (10.6 mm/s), mode none.
name: fast-circle-w08-none
rig: paper
duration_s: 12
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
    omega_rad_s: 0.8
  deformation: {mode: none}
initial: {droplet_mm: [13.2, 0]}
plant: {seed: 1, disabled_coils: []}
