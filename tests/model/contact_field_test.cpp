// The field-driven contact the controllers plan with (FieldContact): the same force as
// contactForce() on the footprint the field makes, and exact first and second derivatives.

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "ferro/model/contact.hpp"
#include "ferro/model/rig.hpp"
#include "ferro/model/second_order_dual.hpp"

namespace ferro {
namespace {

constexpr double kR0 = 2.5e-3;
constexpr double kBallRadius = 1e-3;

DeformationSettings paperDeformation() {
  DeformationSettings s;
  s.sigma_per_t = 300.0;
  s.sigma_max = 4.0;
  return s;
}

ContactSettings contactSettings() {
  ContactSettings s;
  s.stiffness_n_per_m = 0.02;
  s.smoothing_m = 5e-5;
  return s;
}

FieldContact contact() { return FieldContact(paperDeformation(), kR0, kBallRadius, contactSettings()); }

/// A field of `mt` millitesla at `angle`.
Vec2 field(double mt, double angle) { return 1e-3 * mt * Vec2(std::cos(angle), std::sin(angle)); }

struct Case {
  Vec2 offset;
  Vec2 field;
};

/// Balls in firm contact, touching, overlapping deeply and a little apart, around deformed
/// droplets of several orientations.
std::vector<Case> cases() {
  std::vector<Case> out;
  const double angles[] = {0.3, 1.4, 2.6, -0.9};
  const double distances_mm[] = {2.9, 3.1, 3.4, 4.8};
  for (int i = 0; i < 4; ++i) {
    for (double d : distances_mm) {
      const double heading = 0.7 * i + 0.2;
      out.push_back({1e-3 * d * Vec2(std::cos(heading), std::sin(heading)), field(2.0 + 0.8 * i, angles[i])});
    }
  }
  return out;
}

TEST(FieldContact, IsContactForceOnTheFootprintTheFieldMakes) {
  const FieldContact c = contact();
  const DeformationLaw law(paperDeformation());
  for (const Case& k : cases()) {
    FieldContactJet jet;
    c.evaluate(k.offset, k.field, 0, jet);
    const Footprint f = Footprint::fromSigma(Vec2(0.004, -0.002), k.field, law.sigma(k.field.norm()), kR0);
    const ContactResult r = contactForce(f, f.center + k.offset, kBallRadius, contactSettings());
    EXPECT_NEAR(jet.gap_m, r.gap_m, 1e-15);
    EXPECT_NEAR((jet.force - r.force_on_ball).norm(), 0.0, 1e-12 * r.force_on_ball.norm() + 1e-24);
    // Higher orders give the same values.
    FieldContactJet second;
    c.evaluate(k.offset, k.field, 2, second);
    EXPECT_NEAR(second.gap_m, jet.gap_m, 1e-16);
    EXPECT_NEAR((second.force - jet.force).norm(), 0.0, 1e-12 * jet.force.norm() + 1e-24);
  }
}

TEST(FieldContact, FieldSignDoesNotMatter) {
  const FieldContact c = contact();
  for (const Case& k : cases()) {
    FieldContactJet plus, minus;
    c.evaluate(k.offset, k.field, 2, plus);
    c.evaluate(k.offset, -k.field, 2, minus);
    EXPECT_NEAR((plus.force - minus.force).norm(), 0.0, 1e-12 * plus.force.norm() + 1e-24);
  }
}

TEST(FieldContact, AStrongerFieldPushesHarderAlongTheLongAxis) {
  // Ball ahead of the long axis at a fixed distance: a longer droplet reaches further into it.
  const FieldContact c = contact();
  double previous = 0.0;
  for (double mt : {1.0, 2.0, 3.0, 4.0}) {
    FieldContactJet jet;
    c.evaluate(Vec2(4.2e-3, 0.0), field(mt, 0.0), 0, jet);
    EXPECT_GT(jet.force.x(), previous) << mt;
    EXPECT_NEAR(jet.force.y(), 0.0, 1e-20);
    previous = jet.force.x();
  }
}

/// Inputs w = (q, B) as a vector, and back.
Eigen::Vector4d inputs(const Case& k) { return Eigen::Vector4d(k.offset.x(), k.offset.y(), k.field.x(), k.field.y()); }

FieldContactJet at(const FieldContact& c, const Eigen::Vector4d& w, int order) {
  FieldContactJet jet;
  c.evaluate(Vec2(w(0), w(1)), Vec2(w(2), w(3)), order, jet);
  return jet;
}

/// Steps that change each input by a similar fraction of its scale: 1e-8 m, 1e-8 T.
constexpr double kStep = 1e-8;

TEST(FieldContact, JacobianMatchesFiniteDifferences) {
  const FieldContact c = contact();
  for (const Case& k : cases()) {
    const Eigen::Vector4d w = inputs(k);
    const FieldContactJet jet = at(c, w, 1);
    for (int i = 0; i < kFieldContactInputs; ++i) {
      Eigen::Vector4d plus = w, minus = w;
      plus(i) += kStep;
      minus(i) -= kStep;
      const FieldContactJet p = at(c, plus, 0), m = at(c, minus, 0);
      const Vec2 fd = (p.force - m.force) / (2.0 * kStep);
      const double scale = jet.jacobian.cwiseAbs().maxCoeff();
      for (int r = 0; r < 2; ++r) {
        EXPECT_NEAR(jet.jacobian(r, i), fd(r), 1e-6 * scale + 1e-18) << "force " << r << " input " << i;
      }
      const double gap_fd = (p.gap_m - m.gap_m) / (2.0 * kStep);
      EXPECT_NEAR(jet.gap_gradient(i), gap_fd, 1e-6 * jet.gap_gradient.cwiseAbs().maxCoeff()) << "gap input " << i;
    }
  }
}

TEST(FieldContact, HessianMatchesFiniteDifferencesOfTheJacobian) {
  const FieldContact c = contact();
  for (const Case& k : cases()) {
    const Eigen::Vector4d w = inputs(k);
    const FieldContactJet jet = at(c, w, 2);
    for (int i = 0; i < kFieldContactInputs; ++i) {
      Eigen::Vector4d plus = w, minus = w;
      plus(i) += kStep;
      minus(i) -= kStep;
      const FieldContactJet p = at(c, plus, 1), m = at(c, minus, 1);
      for (int r = 0; r < 2; ++r) {
        const FieldContactGradient fd = (p.jacobian.row(r) - m.jacobian.row(r)) / (2.0 * kStep);
        const double scale = jet.hessian[static_cast<size_t>(r)].cwiseAbs().maxCoeff();
        for (int j = 0; j < kFieldContactInputs; ++j) {
          EXPECT_NEAR(jet.hessian[static_cast<size_t>(r)](j, i), fd(j), 1e-5 * scale + 1e-15)
              << "force " << r << " inputs " << j << ", " << i;
        }
      }
      const FieldContactGradient gap_fd = (p.gap_gradient - m.gap_gradient) / (2.0 * kStep);
      const double gap_scale = jet.gap_hessian.cwiseAbs().maxCoeff();
      for (int j = 0; j < kFieldContactInputs; ++j) {
        EXPECT_NEAR(jet.gap_hessian(j, i), gap_fd(j), 1e-5 * gap_scale) << "gap inputs " << j << ", " << i;
      }
    }
    for (int r = 0; r < 2; ++r) {
      const FieldContactHessian& h = jet.hessian[static_cast<size_t>(r)];
      EXPECT_NEAR((h - h.transpose()).cwiseAbs().maxCoeff(), 0.0, 1e-9 * h.cwiseAbs().maxCoeff());
    }
  }
}

TEST(DeformationLaw, SecondDerivativeMatchesFiniteDifferences) {
  const DeformationLaw law(paperDeformation());
  const double h = 1e-7;
  for (double b : {1e-3, 3.3e-3, 6.5e-3, 0.02}) {
    const double fd = (law.sigmaDerivative(b + h) - law.sigmaDerivative(b - h)) / (2.0 * h);
    EXPECT_NEAR(law.sigmaSecondDerivative(b), fd, 1e-5 * std::abs(fd) + 1e-3) << "B = " << b;
  }
}

TEST(SecondOrderDual, CarriesExactGradientAndHessian) {
  // f(x, y) = tanh(x y) / sqrt(x + y²) + 1 / x at (0.7, 1.3), against finite differences.
  using D = SecondOrderDual<2>;
  const auto value = [](double x, double y) { return std::tanh(x * y) / std::sqrt(x + y * y) + 1.0 / x; };
  const D x = D::input(0, 0.7), y = D::input(1, 1.3);
  const D out = tanh(x * y) / sqrt(x + y * y) + reciprocal(x);
  EXPECT_NEAR(out.value, value(0.7, 1.3), 1e-15);
  const double h = 1e-5;
  EXPECT_NEAR(out.gradient(0), (value(0.7 + h, 1.3) - value(0.7 - h, 1.3)) / (2 * h), 1e-8);
  EXPECT_NEAR(out.gradient(1), (value(0.7, 1.3 + h) - value(0.7, 1.3 - h)) / (2 * h), 1e-8);
  const double hxx = (value(0.7 + h, 1.3) - 2 * value(0.7, 1.3) + value(0.7 - h, 1.3)) / (h * h);
  const double hyy = (value(0.7, 1.3 + h) - 2 * value(0.7, 1.3) + value(0.7, 1.3 - h)) / (h * h);
  const double hxy =
      (value(0.7 + h, 1.3 + h) - value(0.7 + h, 1.3 - h) - value(0.7 - h, 1.3 + h) + value(0.7 - h, 1.3 - h)) /
      (4 * h * h);
  EXPECT_NEAR(out.hessian(0, 0), hxx, 1e-4);
  EXPECT_NEAR(out.hessian(1, 1), hyy, 1e-4);
  EXPECT_NEAR(out.hessian(0, 1), hxy, 1e-4);
  EXPECT_NEAR(out.hessian(1, 0), hxy, 1e-4);
}

}  // namespace
}  // namespace ferro
