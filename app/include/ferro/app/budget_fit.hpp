#pragma once
// How the virtual budget (mpc::WorkCost) compares with the wall clock on this machine, from the
// solves of a bench (design §9): `ferro bench` runs the NMPC on the virtual budget, measures
// every solve's wall time and relates it to the work the solve did.

#include <vector>

#include <nlohmann/json.hpp>

#include "ferro/app/run_timings.hpp"
#include "ferro/mpc/nmpc_settings.hpp"

namespace ferro::app {

/// The JSON of one problem's solves against its virtual budget `budget_ms`:
///   `solves`; `fit_us` {setup_us, iteration_us, extra_trial_us, regularization_us}: the
///   least-squares WorkCost of this machine (compare with the settings' reference costs);
///   `iteration_ms` {p50, p99, max}: per solve with iterations, (wall − fitted setup) / iterations;
///   `slowdown` {p50, p99, max}: wall / virtual time per solve (1: as the reference machine);
///   `longest_permitted_solve_ms` {p99, max}: the wall time here of a solve that uses the
///   whole virtual budget, budget_ms × slowdown at p99 and at max; `budget_ms`.
/// Solves whose virtual time is not positive (none done) are left out; nulls when none remain.
nlohmann::json compareBudget(const std::vector<SolveSample>& solves, double budget_ms);

}  // namespace ferro::app
