# The paper's tangential circle (26.4 mm, 0.2 rad/s, sigma 2) with coil 1 (at 0°) dead and
# neither controller told: the field that shapes the droplet and the force that moves it now
# come from four coils, on a model that still counts five.
name: hard-circle-w02-tangential-coil1-off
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
  deformation: {mode: tangential, sigma: 2.0}
initial: {droplet_mm: [13.2, 0]}
plant: {seed: 1, disabled_coils: [1]}
