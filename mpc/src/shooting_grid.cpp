#include "ferro/mpc/shooting_grid.hpp"

#include <stdexcept>

namespace ferro::mpc {

ShootingGrid::ShootingGrid(const Rig& rig, const std::vector<double>& steps_s, const std::string& owner)
    : steps_s_(steps_s), offsets_s_{0.0}, mass_kg_(rig.droplet.massKg()), drag_n_s_per_m_(rig.droplet.drag_n_s_per_m) {
  if (steps_s_.empty()) throw std::invalid_argument(owner + ": the horizon needs at least one interval");
  for (double h : steps_s_) {
    if (!(h > 0.0)) throw std::invalid_argument(owner + ": every interval length must be > 0");
    drag_.push_back(dragStepCoefficients(mass_kg_, drag_n_s_per_m_, h));
    offsets_s_.push_back(offsets_s_.back() + h);
  }
}

void ShootingGrid::setDrag(double drag_n_s_per_m) {
  if (drag_n_s_per_m == drag_n_s_per_m_) return;
  drag_n_s_per_m_ = drag_n_s_per_m;
  for (std::size_t k = 0; k < drag_.size(); ++k)
    drag_[k] = dragStepCoefficients(mass_kg_, drag_n_s_per_m_, steps_s_[k]);
}

}  // namespace ferro::mpc
