#pragma once
// The intervals of a shooting problem's horizon and what depends only on them, shared by the
// shooting problems and their controllers: each interval's exact drag step (eq. (8), the force
// held over it), the time weights that make a stage's cost count by its length, and when each
// node lies after the horizon's start.

#include <string>
#include <vector>

#include "ferro/model/droplet_dynamics.hpp"
#include "ferro/model/rig.hpp"

namespace ferro::mpc {

class ShootingGrid {
 public:
  /// Throws std::invalid_argument, naming `owner`, for no interval or one that is not > 0 s.
  ShootingGrid(const Rig& rig, const std::vector<double>& steps_s, const std::string& owner);

  int intervals() const { return static_cast<int>(steps_s_.size()); }
  double step(int k) const { return steps_s_[static_cast<size_t>(k)]; }
  const DragStepCoefficients& drag(int k) const { return drag_[static_cast<size_t>(k)]; }
  /// The drag the steps are for [N s/m]; setting it recomputes them in place (no allocation).
  double dragNsPerM() const { return drag_n_s_per_m_; }
  void setDrag(double drag_n_s_per_m);
  /// Time weight of node k (k >= 1) and of interval k: its length over the first interval's.
  double nodeWeight(int k) const { return step(k - 1) / step(0); }
  double intervalWeight(int k) const { return step(k) / step(0); }
  /// Time of node k = 0..N after the horizon's start [s], and the horizon's length.
  double nodeOffset(int k) const { return offsets_s_[static_cast<size_t>(k)]; }
  double horizon() const { return offsets_s_.back(); }

 private:
  std::vector<double> steps_s_;
  std::vector<double> offsets_s_;
  std::vector<DragStepCoefficients> drag_;
  double mass_kg_;
  double drag_n_s_per_m_;
};

}  // namespace ferro::mpc
