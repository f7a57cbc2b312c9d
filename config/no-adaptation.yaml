# Controller settings with online adaptation off: the NMPCs plan with the rig file's droplet.
# For comparisons (scenarios/sweeps/adaptation.yaml): `ferro sim ... --settings config/no-adaptation.yaml`.
adaptation:
  enabled: false
