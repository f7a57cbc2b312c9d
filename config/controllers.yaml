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
