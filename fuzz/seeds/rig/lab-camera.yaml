# A lab rig: the paper rig with a registered camera and a tuned tracker (a fuzz seed).
name: lab-camera
coils:
  angles_deg: [0, 72, 144, 216, 288]   # five planar electromagnets, 72° apart
  resistance_ohm: 8.0
  supply_v: 20.0
  max_current_a: 2.5                   # 20 V / 8 Ω
  source_distance_mm: 65.0             # point monopole: |∇B| = 2|B|/r gives r = 2·6.5 mT / 0.2 T/m
  centre_field_mt: 6.5                 # one coil at max current, at the workspace centre
droplet:
  volume_ml: 0.02
  density_kg_m3: 1200                  # typical water-based ferrofluid
  susceptibility: 0.8                  # initial χ₀
  saturation_field_mt: 45              # saturates at 0.045 T applied
  drag_n_s_per_m: 1.0e-3               # effective drag k_d of eq. (7); see docs/rig.md
  footprint_radius_mm: 2.5             # flattened 0.02 ml drop on the dish floor
deformation:
  sigma_per_mt: 0.3                    # σ ≈ 2 near 3.3 mT (Fig. 2, Fig. 4)
  sigma_max: 4.0                       # smooth cap of the aspect ratio
ball:
  diameter_mm: 2.0
  drag_n_s_per_m: 2.0e-4               # sphere rolling on the dish floor in water
  friction_n: 5.0e-9                   # rolling friction of a glass bead under water
  contact_stiffness_n_per_m: 0.02      # soft contact: ≈ 10 µm indentation at 2e-7 N
  contact_smoothing_mm: 0.05
camera:
  width_px: 512
  height_px: 384
  fps: 50
  mm_per_px: 0.11
  centre_px: [250.5, 196.25]
  rotation_deg: 2.5
  lens: {focal_px: [820, 819.5], principal_px: [259, 189.5], distortion: [-0.21, 0.12, 0.0006, -0.0004, 0]}
tracker: {droplet_channel: blue, ball_colour: blue, droplet_contrast_threshold: 0.3, ball_threshold: 0.25, blur_sigma_px: 0.8, droplet_search_margin_mm: 3}
control:
  cycle_ms: 20
workspace:
  dish_diameter_mm: 70
field_map: {kind: analytic}            # what the controllers plan on: analytic | calibrated (+ file: FIELD.yaml)
