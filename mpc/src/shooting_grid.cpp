#include "ferro/mpc/shooting_grid.hpp"

#include <stdexcept>

namespace ferro::mpc {

ShootingGrid::ShootingGrid(const Rig& rig, const std::vector<double>& steps_s, const std::string& owner)
    : steps_s_(steps_s), offsets_s_{0.0} {
  if (steps_s_.empty()) throw std::invalid_argument(owner + ": the horizon needs at least one interval");
  for (double h : steps_s_) {
    if (!(h > 0.0)) throw std::invalid_argument(owner + ": every interval length must be > 0");
    drag_.push_back(dragStepCoefficients(rig.droplet.massKg(), rig.droplet.drag_n_s_per_m, h));
    offsets_s_.push_back(offsets_s_.back() + h);
  }
}

}  // namespace ferro::mpc
