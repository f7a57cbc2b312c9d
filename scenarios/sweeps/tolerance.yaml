# What the axis tolerance buys and costs (issue 17; docs/benchmarks.md, "Tolerances"): the
# paper's deformation circles and the 0.6 rad/s radial one, each with the axis allowed 1, 2, 3
# and 5 degrees; the PID ignores the tolerance (its axis is the field's, set first) and is
# measured against it. 5 scenarios x 2 controllers x 2 seeds x 4 tolerances = 80 runs.
#   build/app/ferro study --sweep scenarios/sweeps/tolerance.yaml --out runs/sweep-tolerance
scenarios:
  - scenarios/paper-circle-w02-radial.yaml
  - scenarios/paper-circle-w02-tangential.yaml
  - scenarios/paper-circle-w04-radial.yaml
  - scenarios/paper-circle-w04-tangential.yaml
  - scenarios/fast-circle-w06-radial.yaml
controllers: [nmpc, pid]
seeds: 2
vary:
  task.deformation.tolerance_deg: [1, 2, 3, 5]
