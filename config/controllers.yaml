# Controller settings: every value here is the built-in default (a test keeps them equal).
# Copy this file, change what you need, and pass it with `ferro sim --settings FILE`.
# Absent keys keep their defaults; unknown keys are errors. See docs/pid.md.
pid:
  derivative_drag_ratio: 0.25     # Kd / k_d
  bandwidth_rad_s: 4.0            # Kp / (k_d + Kd)
  integral_corner_rad_s: 1.0      # Ki / Kp
  integral_limit_n: 1.0e-5        # wind-up limit on |Ki ∫e|
  free_field_mt: 3.0              # |B| in deformation mode none, along the desired force
  saturation: reduce_force        # reduce_force | scale | clip
nmpc:
  steps_ms: [20, 20, 20, 20, 40, 40, 40, 40, 60, 60, 60, 60, 60]   # 0.54 s horizon, move-blocked
  weights:
    position_per_mm2: 100.0         # tracking, per 20 ms of horizon
    velocity_per_mm2_s2: 0.5
    terminal_position_per_mm2: 200.0
    axis: 500.0                     # q · sin²(axis error) per 20 ms, deformation modes only
    field_magnitude_per_mt2: 5.0    # q · (|B| − |B_ref|)², deformation modes only
    power_per_w: 2.0e-3             # Σ R I², per 20 ms
    current_rate_per_a2: 0.5        # |I_k − I_{k−1}|²
  time_budget_ms: 4.5               # wall clock per solve; then the previous plan is used
  cold_time_budget_ms: 500          # the very first solve, before the droplet moves
  max_iterations: 25
  max_iterations_cold: 60
  tolerance: 1.0e-6
  acceptable_tolerance: 1.0e-4
  max_violation_to_accept: 0.05     # mm, mm/s: an iterate at the cap this consistent is used
  cold_mu_init: 0.1
  resume_mu_init: 1.0e-2
  warm_mu_init: 1.0e-4
  warm_bound_push: 1.0e-6
  warm_bound_frac: 1.0e-6
  warm_mult_bound_push: 1.0e-6
  cold_guess_current_fraction: 0.9
  cold_guess_field_mt: 3.0
  linear_solver: ldl                # ldl | mumps
  mumps_mem_percent: 5
  derivative_check: false
  ipopt_print_level: 0
