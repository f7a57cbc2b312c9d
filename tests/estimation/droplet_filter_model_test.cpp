// The estimator's droplet model: its Jacobian, the gains included, against central finite
// differences; and the gains' meaning.

#include "ferro/estimation/droplet_filter_model.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "ferro/model/monopole_field_map.hpp"
#include "ferro/model/rig.hpp"

namespace ferro::estimation {
namespace {

using I = DropletFilterIndex;

class DropletFilterModelTest : public ::testing::Test {
 protected:
  DropletFilterModelTest()
      : rig_(loadRig("paper")),
        map_(MonopoleFieldMap::fromRig(rig_)),
        actuation_(map_, rig_.droplet.forceCoefficient()),
        model_(actuation_, rig_.droplet.massKg(), rig_.droplet.drag_n_s_per_m, 1.0) {}

  DropletFilterState state(double log_mobility, double log_drag = 0.0) const {
    DropletFilterState x;
    x << 3e-3, -2e-3, 1.5e-3, 0.8e-3, 2e-7, -4e-7, log_mobility, log_drag;
    return x;
  }

  Rig rig_;
  MonopoleFieldMap map_;
  Actuation actuation_;
  DropletFilterModel model_;
  ActuationData data_;
};

TEST_F(DropletFilterModelTest, TheJacobianMatchesFiniteDifferences) {
  Currents currents;
  currents << 1.2, -0.4, 0.9, -1.5, 0.3;
  // Steps scaled to each state's size: metres, m/s, newtons, logarithms.
  const double scale[8] = {1e-7, 1e-7, 1e-6, 1e-6, 1e-10, 1e-10, 1e-6, 1e-6};
  for (const double h : {0.005, rig_.cycle_s}) {
    for (const auto& [log_mobility, log_drag] : {std::pair{0.0, 0.0}, std::pair{0.5, -0.3}}) {
      const DropletFilterState x = state(log_mobility, log_drag);
      DropletFilterStep at, up, down;
      model_.step(x, currents, h, data_, at);
      for (int j = 0; j < 8; ++j) {
        DropletFilterState plus = x, minus = x;
        plus(j) += scale[j];
        minus(j) -= scale[j];
        model_.step(plus, currents, h, data_, up);
        model_.step(minus, currents, h, data_, down);
        const DropletFilterState numeric = (up.next - down.next) / (2.0 * scale[j]);
        for (int i = 0; i < 8; ++i) {
          const double exact = at.jacobian(i, j);
          EXPECT_NEAR(exact, numeric(i), 1e-5 * (std::abs(exact) + std::abs(numeric(i))) + 1e-12)
              << "d next(" << i << ") / d x(" << j << "), h " << h << ", ln mu " << log_mobility << ", ln r "
              << log_drag;
        }
      }
    }
  }
}

TEST_F(DropletFilterModelTest, TheMobilityScalesTheSpeedAForceGives) {
  Currents currents;
  currents << 1.0, 0.5, -0.5, -1.0, 0.2;
  const auto displacement = [&](double log_mobility) {
    DropletFilterState x = state(log_mobility);
    x.segment<4>(I::kVelocity).setZero();
    DropletFilterStep out;
    model_.step(x, currents, rig_.cycle_s, data_, out);
    return Vec2(out.next.segment<2>(I::kPosition) - x.segment<2>(I::kPosition));
  };
  const Vec2 nominal = displacement(0.0);
  const Vec2 doubled = displacement(std::log(2.0));
  EXPECT_GT(nominal.norm(), 1e-6);
  EXPECT_NEAR((doubled - 2.0 * nominal).norm(), 0.0, 1e-9 * nominal.norm());
}

TEST_F(DropletFilterModelTest, TheDragGainChangesHowFastTheSpeedIsTakenUpNotTheSpeed) {
  Currents currents;
  currents << 1.0, 0.5, -0.5, -1.0, 0.2;
  const auto speedAfter = [&](double log_drag, double t) {
    DropletFilterState x = state(0.0, log_drag);
    x.segment<4>(I::kVelocity).setZero();
    DropletFilterStep out;
    constexpr int kSteps = 10;
    for (int k = 0; k < kSteps; ++k) {
      model_.step(x, currents, t / kSteps, data_, out);
      out.next.segment<2>(I::kPosition) = x.segment<2>(I::kPosition);  // the force of one place
      x = out.next;
    }
    return x.segment<2>(I::kVelocity).norm();
  };
  const double tau = rig_.droplet.massKg() / rig_.droplet.drag_n_s_per_m;
  EXPECT_NEAR(speedAfter(std::log(1.5), 100.0 * tau) / speedAfter(0.0, 100.0 * tau), 1.0, 1e-9);
  // At first m dv/dt = mu r F: 1.5 times the force.
  EXPECT_NEAR(speedAfter(std::log(1.5), 1e-3 * tau) / speedAfter(0.0, 1e-3 * tau), 1.5, 1e-3);
}

}  // namespace
}  // namespace ferro::estimation
