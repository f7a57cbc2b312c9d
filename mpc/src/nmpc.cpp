#include "ferro/mpc/nmpc.hpp"

#include <algorithm>
#include <memory>
#include <utility>

#include "pseudo_inverse.hpp"

namespace ferro::mpc {

Nmpc::Nmpc(const Rig& rig, const FieldMap& controller_map, control::Reference reference, const NmpcSettings& settings)
    : ShootingController(
          rig, controller_map, [&](const FieldMap& map) { return std::make_unique<NmpcProblem>(rig, map, settings); },
          settings, settings.time_budget_s, settings.work_cost, "Nmpc"),
      reference_(std::move(reference)),
      deformation_(rig.deformation),
      problem_(static_cast<NmpcProblem&>(shootingProblem())) {}

void Nmpc::setCycle(const Estimate&, double t_s, const DropletState& x0) {
  problem_.setInitialState(x0.position, x0.velocity);
  for (int k = 0; k <= problem_.intervals(); ++k) {
    const control::ReferenceSample r = reference_.sample(t_s + problem_.grid().nodeOffset(k));
    NodeReference& node = problem_.reference(k);
    node.position_mm = r.path.position * kMmPerM;
    node.velocity_mm_s = r.path.velocity * kMmPerM;
    node.has_deformation = r.has_deformation;
    node.field_axis = reference_.sample(t_s + problem_.grid().nodeOffset(k) + settings().axis_time_constant_s).axis;
    node.field_mt = r.has_deformation ? deformation_.fieldForSigma(r.sigma) * kMtPerT : 0.0;
    node.axis_tolerance_rad = r.has_deformation ? r.tolerance_rad : 0.0;
    const bool band = r.has_deformation && r.sigma_tolerance > 0.0;
    // Below σ = 1 the droplet is round whatever the field: the band starts at no field.
    node.field_low_mt = band ? deformation_.fieldForSigma(std::max(1.0, r.sigma - r.sigma_tolerance)) * kMtPerT : 0.0;
    node.field_high_mt = band ? deformation_.fieldForSigma(r.sigma + r.sigma_tolerance) * kMtPerT : 0.0;
  }
}

void Nmpc::coldGuess(const DropletState& x0, double* z) {
  // The paper's pseudo-inverse (11) for the reference's feed-forward force gives a start with
  // the right field and force directions.
  Vec2 previous_field = Vec2::UnitX();
  for (int k = 0; k < problem_.intervals(); ++k) {
    const NodeReference& node = problem_.reference(k);
    const Vec2 position = k == 0 ? x0.position : Vec2(node.position_mm / kMmPerM);
    const Vec2 feedforward = problem_.grid().dragNsPerM() * node.velocity_mm_s / kMmPerM;
    Vec2 field;
    if (node.has_deformation) {
      field = node.field_mt / kMtPerT * node.field_axis;
    } else {
      const Vec2 along = feedforward.squaredNorm() > 0.0 ? Vec2(feedforward.normalized()) : previous_field.normalized();
      field = settings().cold_guess_field_t * along;
    }
    if (field.dot(previous_field) < 0.0) field = -field;
    previous_field = field;
    problem_.actuation().map().evaluate(position, 1, jet_);
    const PseudoInverse g(problem_.actuation().gMatrix(jet_, field));
    Eigen::Map<Currents>(z + NmpcProblem::controlIndex(k)) = coldStartCurrents(g, feedforward, field, coldGuessLimit());
  }
}

double Nmpc::askedSpeed(double t_s) const { return reference_.sample(t_s).path.velocity.norm(); }

void Nmpc::follow(control::Reference reference) {
  reference_ = std::move(reference);
  // The old plan followed another reference: a cold start, on the cycle's budget (the droplet
  // is under control and the loop does not wait), as after a new push.
  forgetPlan();
}

}  // namespace ferro::mpc
