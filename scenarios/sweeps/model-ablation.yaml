# What the plant effects the NMPC's prediction model leaves out cost it in closed loop (issue 17;
# docs/nmpc.md, "What the model leaves out"): each effect on (the plant's default) and off, the
# other four pooled — a 2^5 factorial. The NMPC's model has none of them: a point force with a
# linear magnetisation, the shape following the field at once, isotropic drag.
# 3 scenarios x 1 controller x 2 seeds x 32 combinations = 192 runs.
#   build/app/ferro study --sweep scenarios/sweeps/model-ablation.yaml --out runs/sweep-ablation
scenarios:
  - scenarios/paper-circle-w02-tangential.yaml
  - scenarios/paper-circle-w04-radial.yaml
  - scenarios/paper-transport-line.yaml
controllers: [nmpc]
seeds: 2
vary:
  plant.saturating_magnetisation: [true, false]
  plant.finite_size_force: [true, false]
  plant.shape_time_constant_ms: [60, 0]
  plant.axis_time_constant_ms: [40, 0]
  plant.drag_anisotropy_exponent: [0.3, 0.0]
