# Online adaptation on and off (issue 17; docs/estimation.md, "Adaptation"): the NMPC on the
# paper's circle and ball line with a droplet whose force coefficient and drag are 40 % off the
# paper profile's (drag 4e-4 N·s/m x0.6, x1, x1.4; susceptibility 0.8 → 0.3636, 0.8, 1.647, which
# is k x0.6, x1, x1.4). 2 scenarios x 2 settings x 2 seeds x 9 combinations = 72 runs.
#   build/app/ferro study --sweep scenarios/sweeps/adaptation.yaml --out runs/sweep-adaptation
scenarios: [scenarios/paper-circle-w02-tangential.yaml, scenarios/paper-transport-line.yaml]
controllers: [nmpc]
settings: [config/controllers.yaml, config/no-adaptation.yaml]
seeds: 2
vary:
  plant.true_rig.droplet.drag_n_s_per_m: [0.24e-3, 0.4e-3, 0.56e-3]
  plant.true_rig.droplet.susceptibility: [0.3636, 0.8, 1.647]
