# How the NMPC and the PID degrade when the true rig is not the one they know (issue 17;
# docs/benchmarks.md, "Sweeps"): the coils' calibration error, and the droplet's true drag and
# volume against the paper profile's nominal 4e-4 N·s/m and 0.02 ml (x0.6, x1, x1.6 and
# x0.8, x1, x1.3). 2 scenarios x 2 controllers x 4 seeds x 36 combinations = 576 runs.
#   build/app/ferro study --sweep scenarios/sweeps/mismatch.yaml --out runs/sweep-mismatch
scenarios: [scenarios/paper-circle-w02-tangential.yaml, scenarios/paper-transport-line.yaml]
controllers: [nmpc, pid]
seeds: 4
vary:
  plant.calibration_error: [0.0, 0.05, 0.1, 0.2]
  plant.true_rig.droplet.drag_n_s_per_m: [0.24e-3, 0.4e-3, 0.64e-3]
  plant.true_rig.droplet.volume_ml: [0.016, 0.02, 0.026]
