name: true-rig-seed
duration_s: 4
task:
  kind: transport
  path: {kind: line, from_mm: [0, 0], to_mm: [10, 0], speed_mm_s: 2}
initial: {droplet_mm: [-5, 0], ball_mm: [0, 0]}
objects:
  - {id: g1, shape: disc, diameter_mm: 3.0, colour: green, at_mm: [-10, 10]}
plant:
  seed: 3
  true_rig:
    droplet: {drag_n_s_per_m: 1.5e-3, volume_ml: 0.026}
    coils: {angles_deg: [1, 73, 142, 217, 289], centre_field_mt: 6.2}
    deformation: {sigma_per_mt: 0.25}
    ball: {drag_n_s_per_m: 3.0e-4}
    camera: {mm_per_px: 0.112, rotation_deg: 0.5}
