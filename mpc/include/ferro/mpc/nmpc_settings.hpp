#pragma once
// Settings of the nonlinear MPC: the time grid, the cost weights and the solver's real-time
// limits. Loaded from the `nmpc` section of the controller settings file
// (config/controllers.yaml states every default); docs/nmpc.md explains each choice.

#include <string>
#include <utility>
#include <vector>

namespace ferro::mpc {

struct NmpcWeights {
  /// Position tracking [1/mm²], per 20 ms of horizon.
  double position_per_mm2 = 100.0;
  /// Velocity tracking [1/(mm/s)²], per 20 ms of horizon.
  double velocity_per_mm2_s2 = 0.5;
  /// Extra weight on the last predicted position [1/mm²].
  double terminal_position_per_mm2 = 200.0;
  /// Long-axis angle: q (B × n)² / |B_ref|² ≈ q sin²(angle error), per 20 ms.
  double axis = 500.0;
  /// Field magnitude (hence σ): q (|B|² − |B_ref|²)² / (4 |B_ref|²) ≈ q (|B| − |B_ref|)² [1/mT²].
  double field_magnitude_per_mt2 = 5.0;
  /// The axis tolerance's exact penalty ρ_a on e_a, the part of (B × n)²/|B_ref|² beyond
  /// sin²(tol)|B|²/|B_ref|², per 20 ms (docs/nmpc.md "Tolerances"): above the bound's
  /// multiplier, so that the tolerance holds wherever the coils can meet it.
  double axis_beyond_tolerance = 2e4;
  /// The σ tolerance's penalty ρ_m on how far |B|² leaves its band, in band widths, per 20 ms.
  double field_beyond_band = 2e3;
  /// Electrical power Σ R I² [1/W], per 20 ms.
  double power_per_w = 2e-3;
  /// Current rate between consecutive controls [1/A²].
  double current_rate_per_a2 = 0.5;
};

/// How a solve's time is counted against its budget (docs/nmpc.md, "The budget"). kWall: the
/// monotonic clock, the real constraint on the rig, so a solve gets as far as the machine lets
/// it. kVirtual: the modelled time of the work the solve has done (WorkCost), a function of
/// the solve alone, so a simulated run is the same on a quiet and on a busy machine.
enum class BudgetMode { kVirtual, kWall };
const char* toString(BudgetMode mode);

/// What a solve's work costs on the reference machine [s], the virtual budget's clock: a solve
/// that has done `iterations` iterations, evaluated `trial_points` line-search trial points and
/// regularised `regularized` KKT matrices (inertia corrections) has taken
///   setup + iterations · iteration + (trial_points − iterations) · extra_trial
///   + regularized · regularization.
/// `setup` holds the step's own work and Ipopt's start (iteration 0). Fitted to solve times
/// measured on the reference machine (docs/nmpc.md); `ferro bench` fits them again on the
/// machine it runs on and checks that the budget in these units fits the wall clock there.
struct WorkCost {
  double setup_s = 0.0;
  double iteration_s = 0.0;
  double extra_trial_s = 0.0;
  double regularization_s = 0.0;
  /// The modelled time of that much work [s].
  double seconds(int iterations, int trial_points, int regularized) const {
    return setup_s + iterations * iteration_s + (trial_points - iterations) * extra_trial_s +
           regularized * regularization_s;
  }
};

struct NmpcSettings {
  /// Length of each control interval [s]; the first is the control cycle (the command that is
  /// applied), later ones are longer (move blocking), so the horizon is long at little cost.
  std::vector<double> steps_s{0.02, 0.02, 0.02, 0.02, 0.04, 0.04, 0.04, 0.04, 0.06, 0.06, 0.06, 0.06, 0.06};
  NmpcWeights weights;
  /// The model's time constant of the long axis turning towards ±B [s] (the plant's default,
  /// docs/plant.md); 0: the axis is the field's direction.
  double axis_time_constant_s = 0.04;
  /// Budget per solve from the start of step() [s], on the clock of budget_mode; the solve
  /// stops before an iteration that would end past it.
  double time_budget_s = 0.0045;
  /// Which clock the budgets are counted on; `ferro rig` always uses kWall.
  BudgetMode budget_mode = BudgetMode::kVirtual;
  /// The tracking problem's work on the reference machine (the virtual budget's clock): the
  /// least-squares fit of the step's wall time over 5 150 solves on the 2-core reference VM,
  /// alone, scaled by 1.2 (the p99 of measured / fitted) so that 99 % of the solves take no
  /// longer there than modelled (docs/nmpc.md, "The budget").
  WorkCost work_cost{200e-6, 240e-6, 50e-6, 75e-6};
  /// A droplet predicted (when this cycle's currents take effect) faster than brake_speed_m_s
  /// plus brake_speed_factor times the speed its reference asks for is braked: zero currents
  /// for the cycle, no solve, the plan forgotten (the next solve starts cold). Drag stops it
  /// within m / k_d (60 ms on the paper rig). Without it a droplet that slipped off the floor's
  /// pinning or was pulled on by the iterates of solves that ran out of time sped up to 40–300
  /// mm/s, knocked objects and once left the dish (docs/nmpc.md, "Braking") [m/s], [1].
  double brake_speed_m_s = 10e-3;
  double brake_speed_factor = 2.0;
  /// Budget of a cold solve (no plan to warm-start from: the first cycle, or after a safe stop).
  /// The first solve happens before the droplet has moved, so it may take longer than a cycle.
  double cold_time_budget_s = 0.5;
  /// Iteration cap of every solve after the first.
  int max_iterations = 25;
  /// Iteration cap of the first (cold) solve.
  int max_iterations_cold = 60;
  double tolerance = 1e-6;
  double acceptable_tolerance = 1e-4;
  /// A solve stopped by the iteration cap or by the time budget (after at least one iteration)
  /// is used when its dynamics residual is below this [mm, mm/s]: its currents are within bounds
  /// and its plan is nearly consistent, and it starts from this cycle's state, which the shifted
  /// previous plan does not.
  double max_violation_to_accept = 0.05;
  /// Barrier parameter to start from: cold (Ipopt's default), continuing an unfinished solve,
  /// and warm from a converged plan.
  double cold_mu_init = 0.1;
  double resume_mu_init = 1e-2;
  double warm_mu_init = 1e-4;
  /// How far a warm start is pushed from the current bounds (absolute [A] and relative), and its
  /// bound multipliers from zero: room to slide along a saturated bound.
  double warm_bound_push = 1e-6;
  double warm_bound_frac = 1e-6;
  double warm_mult_bound_push = 1e-6;
  /// Cold guess: currents are scaled to this fraction of the limit, strictly inside the bounds.
  double cold_guess_current_fraction = 0.9;
  /// Field magnitude of the cold guess when the reference has no deformation [T].
  double cold_guess_field_t = 3e-3;
  /// KKT solver: "ldl" (SuiteSparse LDL behind Ipopt's MA27 interface, see ldl_ma27.hpp) or
  /// "mumps" (Debian's Ipopt default; every call pays a fixed cost that dominates these small
  /// systems).
  std::string linear_solver = "ldl";
  /// Ipopt's MUMPS workspace growth; 1000 (the default) is 15-30 % slower on these problems.
  int mumps_mem_percent = 5;
  /// Runs Ipopt's own second-order derivative checker before every solve and prints its report
  /// (slow: for tests and debugging only).
  bool derivative_check = false;
  /// Ipopt's print level (0 silent, 5 an iteration log per solve): for debugging.
  int ipopt_print_level = 0;
  /// Further Ipopt options passed through as they are (name, value), set after Ferro's own
  /// and so overriding them: for experiments. A value that parses as a whole number is an
  /// integer option, as a number a numeric one, else a string one.
  std::vector<std::pair<std::string, std::string>> ipopt_options;
};

}  // namespace ferro::mpc
