# Eight times the paper's slower circle: 26.4 mm at 1.6 rad/s (21 mm/s), mode none. Beyond the
# rig's reach: at 2.5 A in every coil the droplet makes about 13 mm/s on this circle (the NMPC
# still follows 1.0 rad/s, not 1.2). What each controller does when the reference cannot be
# followed: the PID saturates and falls behind; see docs/benchmarks.md for the NMPC.
name: fast-circle-w16-none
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
    omega_rad_s: 1.6
  deformation: {mode: none}
initial: {droplet_mm: [13.2, 0]}
plant: {seed: 1, disabled_coils: []}
