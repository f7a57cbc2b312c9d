#include "ferro/mpc/nmpc_settings.hpp"

namespace ferro::mpc {

// These strings are the `--budget` values and summary.json's `budget.mode`; keep them stable.
const char* toString(BudgetMode mode) { return mode == BudgetMode::kVirtual ? "virtual" : "wall"; }

}  // namespace ferro::mpc
