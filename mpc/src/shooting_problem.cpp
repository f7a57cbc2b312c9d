#include "ferro/mpc/shooting_problem.hpp"

#include <algorithm>

namespace ferro::mpc {

ShootingProblem::ShootingProblem(const Rig& rig, const FieldMap& map, const std::vector<double>& steps_s,
                                 int state_size, double power_per_w, double current_rate_per_a2,
                                 const std::string& owner, int slack_size, int stage_rows)
    : actuation_(map, rig.droplet.forceCoefficient()),
      grid_(rig, steps_s, owner),
      nominal_force_coefficient_(rig.droplet.forceCoefficient()),
      nominal_drag_n_s_per_m_(rig.droplet.drag_n_s_per_m),
      state_size_(state_size),
      slack_size_(slack_size),
      stage_rows_(stage_rows),
      limit_(rig.coils.max_current_a),
      resistance_ohm_(rig.coils.resistance_ohm),
      power_per_w_(power_per_w),
      current_rate_per_a2_(current_rate_per_a2) {}

ShootingProblem::~ShootingProblem() = default;

void ShootingProblem::setDropletGains(double mobility_gain, double drag_gain) {
  actuation_.setForceCoefficient(nominal_force_coefficient_ * mobility_gain * drag_gain);
  grid_.setDrag(nominal_drag_n_s_per_m_ * drag_gain);
}

std::unique_ptr<ShootingData> ShootingProblem::createData() const {
  return std::make_unique<ShootingData>(intervals(), variableCount());
}

ShootingData& ShootingProblem::ownData() {
  if (!own_data_) own_data_ = createData();
  return *own_data_;
}

void ShootingProblem::setInitialDroplet(const Vec2& position_m, const Vec2& velocity_m_s) {
  initial_position_mm_ = position_m * kMmPerM;
  initial_velocity_mm_s_ = velocity_m_s * kMmPerM;
}

Vec2 ShootingProblem::positionMm(const double* z, int k) const {
  return k == 0 ? initial_position_mm_ : Vec2(Eigen::Map<const Vec2>(z + stateOffset(k)));
}

Vec2 ShootingProblem::velocityMmS(const double* z, int k) const {
  return k == 0 ? initial_velocity_mm_s_ : Vec2(Eigen::Map<const Vec2>(z + stateOffset(k) + 2));
}

void ShootingProblem::evaluate(ShootingData& data, const double* z, bool new_z, int order) const {
  if (data.order_ >= order && (!new_z || std::equal(data.z_.begin(), data.z_.end(), z))) return;
  std::copy(z, z + variableCount(), data.z_.begin());
  for (int k = 0; k < intervals(); ++k) {
    const Currents u = Eigen::Map<const Currents>(z + controlOffset(k));
    actuation_.evaluate(positionMm(z, k) * kMPerMm, u, order, data.actuation[static_cast<size_t>(k)]);
    evaluateStage(data, z, k, order);
  }
  data.order_ = order;
}

void ShootingProblem::evaluateStage(ShootingData&, const double*, int, int) const {}

void ShootingProblem::slackBounds(double*, double*) const {}

void ShootingProblem::variableBounds(double* lower, double* upper) const {
  std::fill(lower, lower + variableCount(), -kNoBound);
  std::fill(upper, upper + variableCount(), kNoBound);
  for (int k = 0; k < intervals(); ++k) {
    std::fill(lower + controlOffset(k), lower + controlOffset(k) + kNumCoils, -limit_);
    std::fill(upper + controlOffset(k), upper + controlOffset(k) + kNumCoils, limit_);
    if (slack_size_ > 0) slackBounds(lower + slackOffset(k), upper + slackOffset(k));
  }
}

void ShootingProblem::dragStep(int k, const Vec2& p, const Vec2& v, const Vec2& force_n, Vec2& p_next,
                               Vec2& v_next) const {
  const DragStepCoefficients& cf = grid_.drag(k);
  p_next = p + cf.pv * v + cf.pf * kMmPerM * force_n;
  v_next = cf.vv * v + cf.vf * kMmPerM * force_n;
}

Vec2 ShootingProblem::forceMultipliers(int k, const double* lambda) const {
  const DragStepCoefficients& cf = grid_.drag(k);
  const double* l = lambda + rowOffset(k);
  return kMmPerM * Vec2(l[0] * cf.pf + l[2] * cf.vf, l[1] * cf.pf + l[3] * cf.vf);
}

double ShootingProblem::controlCurvature(int k, double sigma) const {
  // u_k meets the rate cost twice, towards u_{k-1} and u_{k+1}; the last control once.
  const double rate_terms = k + 1 < intervals() ? 2.0 : 1.0;
  return sigma * (intervalWeight(k) * 2.0 * power_per_w_ * resistance_ohm_ + rate_terms * 2.0 * current_rate_per_a2_);
}

void ShootingProblem::addFieldCostGradient(const ActuationData& a, int k, const Vec2& g, double* gradient) const {
  Eigen::Map<Currents>(gradient + controlOffset(k)) += intervalWeight(k) * kMtPerT * a.jet.b.transpose() * g;
  // β [mT] over p [mm]: the unit factors cancel.
  if (k > 0) Eigen::Map<Vec2>(gradient + stateOffset(k)) += intervalWeight(k) * a.jb.transpose() * g;
}

double ShootingProblem::objective(ShootingData& data, const double* z, bool new_z) const {
  evaluate(data, z, new_z, 0);
  double cost = nodeCost(data, z);
  Currents previous = previous_currents_;
  for (int k = 0; k < intervals(); ++k) {
    const Currents u = Eigen::Map<const Currents>(z + controlOffset(k));
    double stage = power_per_w_ * resistance_ohm_ * u.squaredNorm();
    addStageCost(data, k, stage);
    cost += intervalWeight(k) * stage + current_rate_per_a2_ * (u - previous).squaredNorm();
    previous = u;
  }
  return cost;
}

void ShootingProblem::objectiveGradient(ShootingData& data, const double* z, bool new_z, double* gradient) const {
  evaluate(data, z, new_z, 1);
  std::fill(gradient, gradient + variableCount(), 0.0);
  addNodeGradient(data, z, gradient);
  for (int k = 0; k < intervals(); ++k) {
    const Currents u = Eigen::Map<const Currents>(z + controlOffset(k));
    const Currents previous =
        k == 0 ? previous_currents_ : Currents(Eigen::Map<const Currents>(z + controlOffset(k - 1)));
    Eigen::Map<Currents> gu(gradient + controlOffset(k));
    gu += intervalWeight(k) * 2.0 * power_per_w_ * resistance_ohm_ * u + 2.0 * current_rate_per_a2_ * (u - previous);
    if (k > 0) Eigen::Map<Currents>(gradient + controlOffset(k - 1)) -= 2.0 * current_rate_per_a2_ * (u - previous);
    addStageGradient(data, k, gradient);
  }
}

void ShootingProblem::constraints(ShootingData& data, const double* z, bool new_z, double* c) const {
  evaluate(data, z, new_z, 0);
  evaluateConstraints(data, z, c);
}

void ShootingProblem::jacobianValues(ShootingData& data, const double* z, bool new_z, double* values) const {
  evaluate(data, z, new_z, 1);
  evaluateJacobian(data, values);
}

void ShootingProblem::hessianValues(ShootingData& data, const double* z, bool new_z, double objective_factor,
                                    const double* lambda, double* values) const {
  evaluate(data, z, new_z, 2);
  evaluateHessian(data, objective_factor, lambda, values);
}

void ShootingProblem::rolloutStates(ShootingData& data, double* z) const {
  rollout(data, z);
  data.invalidate();
}

}  // namespace ferro::mpc
