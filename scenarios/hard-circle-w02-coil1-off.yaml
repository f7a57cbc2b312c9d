# The paper's circle (26.4 mm, 0.2 rad/s, mode none) with coil 1 (at 0°) dead: the plant drives
# it with no current, and neither controller is told. Four coils remain, so the rig can still
# make any force; the controllers meet the failure as a large unmodelled disturbance.
name: hard-circle-w02-coil1-off
rig: paper
duration_s: 34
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
    omega_rad_s: 0.2
  deformation: {mode: none}
initial: {droplet_mm: [13.2, 0]}
plant: {seed: 1, disabled_coils: [1]}
