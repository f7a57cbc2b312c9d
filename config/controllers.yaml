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
    axis_beyond_tolerance: 2.0e4    # exact penalty on (B × n)²/|B_ref|² beyond the scenario's tolerance_deg, per 20 ms
    field_beyond_band: 2.0e3        # exact penalty on |B|² outside the sigma_tolerance band, in band widths, per 20 ms
    power_per_w: 2.0e-3             # Σ R I², per 20 ms
    current_rate_per_a2: 0.5        # |I_k − I_{k−1}|²
  axis_time_constant_ms: 40         # the model's lag of the long axis behind ±B (the plant's default; 0: none)
  time_budget_ms: 4.5               # per solve (clock: --budget virtual|wall); then the previous plan is used
  cold_time_budget_ms: 500          # the very first solve, before the droplet moves
  brake_speed_mm_s: 10.0            # zero currents for a cycle when the droplet runs faster than this ...
  brake_speed_factor: 2.0           # ... plus this times the speed it is asked for (both NMPCs)
  work_cost:                        # the virtual budget's clock: a solve's work on the reference machine
    setup_us: 200                   # the step and Ipopt's start
    iteration_us: 240               # per iteration
    extra_trial_us: 50              # per line-search trial point beyond the first of an iteration
    regularization_us: 75           # per iteration whose KKT matrix needed an inertia correction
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
transport:                          # automatic ball transport (task kind transport); see docs/transport.md
  approach:                         # both controllers: getting behind the ball, losing it
    push_sigma: 2.0                 # aspect ratio to push with
    approach_speed_mm_s: 4.0        # speed of the reference that leads the droplet round the ball
    staging_gap_mm: 1.0             # surface gap at the staging point behind the ball
    side_gap_mm: 1.0                # surface gap when passing beside the ball
    arrive_tolerance_mm: 0.3        # the approach ends this close to the staging point
    detach_gap_mm: 1.5              # the ball is lost beyond this gap (or when not ahead) ...
    detach_time_s: 0.2              # ... for this long: approach again
    done_tolerance_mm: 0.2          # done this close to the path's end
  pid:                              # the paper's state machine A/B/C
    step_mm: 1.0                    # one push of state C
    push_speed_factor: 1.5          # C moves at this multiple of the path speed
    hold_gap_mm: 0.3                # B waits this far from the ball (no push)
    position_tolerance_mm: 0.5      # B -> C once this close to the hold point ...
    align_tolerance_deg: 10.0       # ... and the long axis this close to theta
    adjust_timeout_s: 1.0           # ... or after this long
    dead_band_mm: 0.05              # |d| below this: push straight
    offset_gain: 2.0                # theta = theta_c1(offset_gain |d|) ...
    convergence_fraction: 0.8       # ... while offset_gain |d| <= this fraction of a - b
    shift_margin_mm: 0.5            # beyond: lateral shift D = d + margin, theta of the largest a - b
  nmpc:                             # contact-aware NMPC (grid and real-time limits: section nmpc)
    weights:
      ball_cross_track_per_mm2: 400.0
      ball_along_track_per_mm2: 40.0
      terminal_ball_per_mm2: 400.0
      contact_gap_per_mm2: 100.0    # keep in touch: q w² softplus((gap - contact_gap) / w)² per interval
      push_guide_per_mm2: 0.0       # droplet towards the point behind the ball's reference
      approach_per_mm2: 100.0       # droplet towards the approach carrot
      ball_hold_per_mm2: 400.0      # ball held still while approaching
      droplet_velocity_per_mm2_s2: 0.5
      field_magnitude_per_mt2: 5.0  # |B| towards the field of push_sigma
      axis_across_path: 100.0       # q sin²(long axis from the path normal): a soft preference
      power_per_w: 2.0e-3
      current_rate_per_a2: 0.5
      droplet_clearance_per_mm2: 1000.0  # footprint kept clear of other objects and obstacles: w s² softplus((margin - gap) / s)²
      ball_clearance_per_mm2: 1000.0     # the pushed object kept clear of the same
    staging_gap_mm: 0.3             # the NMPC's approach ends this close to the ball
    return_lookahead_mm: 2.0        # a ball d off its path is pushed at atan((|d| - band) / this) back towards it (0: along the path) ...
    return_dead_band_mm: 0.5        # ... once |d| exceeds this band
    reference_window_mm: 0.5        # the ball's reference runs at the path speed within this of the ball
    time_budget_ms: 7.0             # per transport solve (clock: --budget)
    work_cost: {setup_us: 285, iteration_us: 330, extra_trial_us: 45, regularization_us: 160}
    contact_gap_mm: 0.15            # the keep-in-touch cost starts beyond this surface gap ...
    contact_gap_width_mm: 0.05      # ... smoothed over this width
    contact_smoothing_mm: 0.1       # prediction model's contact smoothing (twice the rig's); 0 = the rig's
    droplet_clearance_mm: 0.5       # margins of the clearance costs (surface gaps) ...
    ball_clearance_mm: 0.5
    clearance_width_mm: 0.1         # ... and their smoothing s
tasks:                              # the task layer (task kinds sort, arrange, separate); see docs/tasks.md
  route_clearance_mm: 1.5           # the round droplet's routes keep this from every object and obstacle
  push_clearance_mm: 0.6            # a pushed object's path keeps this from the others
  staging_gap_mm: 2.0               # a route ends this far (surface gap) behind the object to push
  route_speed_mm_s: 4.0             # the droplet's speed along a route
  arrive_tolerance_mm: 0.6          # a route or sweep has arrived this close to its end
  knock_distance_mm: 0.5            # an object nobody works on moved this far: plan again
  step_time_factor: 3.0             # a step is given up after factor x its planned time ...
  step_extra_s: 10.0                # ... plus this
  min_push_mm: 0.25                 # no shorter push is planned (more than transport.approach.done_tolerance_mm)
  push_stall_s: 4.0                 # a push in contact whose object came no nearer its end ...
  push_stall_progress_mm: 0.02      # ... by this in that long has stalled: done if in goal, else given up
  max_attempts: 4                   # pushes of one object (sweeps of one pair) before giving it up
  max_approaches: 4                 # a push is given up after this many approaches
  max_steps: 150                    # steps of the whole task before it is given up
  back_off_mm: 1.5                  # after a push the droplet backs off this far, keeping its shape
  arrange_done_fraction: 0.3        # an arrange's push is done with its object this fraction of the tolerance from the end
  arrange_aim_limit_mm: 1.0         # an arrange's push aims past the target by its object's last shortfall, up to this
  sweep_sigma: 3.0                  # a sweep's aspect ratio, long axis along its motion, tip first
  sweep_overrun_mm: 1.5             # a separating sweep ends this far past the objects' contact
  sweep_clearance_mm: 0.2           # the stretched droplet's sides keep this from obstacles in a sweep
  pile_gap_mm: 0.8                  # gap between neighbours in a sort pile
  pile_inset_mm: 0.5                # a pile's places lie this far inside its region's edge
  lost_wait_s: 2.0                  # hold still this long for a lost object worked on
  settle_speed_mm_s: 0.3            # after a knock, hold still until every object is slower than this ...
  settle_wait_s: 2.0                # ... or for this long
  route_cell_mm: 0.5                # the route planner's grid
adaptation:                         # online identification of the droplet's mobility (force / drag) and drag; see docs/estimation.md
  enabled: true                     # the NMPCs plan with them (the PID does not use a model)
  prior_std: 0.35                   # prior spread of ln(mobility gain) and ln(drag gain)
  mobility_random_walk_per_sqrt_s: 0.03   # how fast the true mobility may wander (a droplet losing volume)
  drag_random_walk_per_sqrt_s: 0.03       # ... and the drag
  min_gain: 0.4                     # bounds on both gains
  max_gain: 2.5
  mobility_excited_std: 0.2         # a gain is used once the spread of its logarithm is below this, else 1
  drag_excited_std: 0.2
  max_rate_per_s: 0.2               # the used gains' logarithms change by at most this per second
  contact_margin_mm: 1.0            # an object this close to the droplet's outline holds the estimates (a push looks like drag)
  coil_gains:                       # each coil's field as a multiple of the calibration's, learnt from the droplet's axis
    enabled: true
    prior_std: 0.15                 # prior spread of each ln(gain): the calibration's error
    random_walk_per_sqrt_s: 0.002   # how fast a coil's true gain may wander (it warms up)
    min_gain: 0.7                   # bounds on each gain
    max_gain: 1.3
    excited_std: 0.03               # a coil's gain is used once the spread of its logarithm (less the common part) is below this
    max_rate_per_s: 0.05            # the used gains' logarithms change by at most this per second
    min_sigma: 1.3                  # frames of a rounder droplet show too little of its axis
    restart_residual_deg: 20.0      # a model axis this far from the seen one has lost it (a push, a lost droplet): restart
