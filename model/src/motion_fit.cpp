#include "ferro/model/motion_fit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <Eigen/Dense>
#include <fmt/format.h>

#include "ferro/model/deformation.hpp"
#include "ferro/model/droplet_dynamics.hpp"
#include "ferro/model/input_error.hpp"

namespace ferro {
namespace {

/// The fewest equations worth a fit: a few seconds of a log at 50 Hz.
constexpr int kMinEquations = 20;
/// A coil whose RMS current is below this fraction of the most driven coil's has no gain to find.
constexpr double kUndrivenCurrentFraction = 1e-3;
/// Forward-difference step of the Jacobian, in the parameters' logs.
constexpr double kJacobianStep = 1e-6;
/// Levenberg–Marquardt: the first damping, its factor, and when a step has stopped mattering.
constexpr double kInitialDamping = 1e-3;
constexpr double kDampingFactor = 10.0;
constexpr double kMinDamping = 1e-12;
constexpr double kMaxDamping = 1e12;
/// Damping is scaled by the curvature, at least this much: a parameter the residuals ignore
/// (a gain of a coil barely driven) gets no zero pivot.
constexpr double kMinDampedCurvature = 1e-30;
constexpr double kStepTolerance = 1e-9;
/// The drag's anisotropy exponent is searched within ±this: the plant's is 0.3, and σ^3 at σ = 4
/// is a factor of 64.
constexpr double kMaxAnisotropy = 3.0;
/// Points of the scan over the time constant's range that starts the fit (log-spaced).
constexpr int kTimeConstantScan = 60;
/// A log whose σ spans less than this has no shapes to tell the drag's anisotropy by.
constexpr double kMinSigmaSpread = 0.05;

using Vector = Eigen::VectorXd;
using Matrix = Eigen::MatrixXd;

/// The field map's matrix and its gradient at one logged position, and the droplet's shape there.
struct PositionJet {
  FieldMatrix b = FieldMatrix::Zero();
  std::array<FieldMatrix, 2> d1{};
  double sigma = 1.0;
  double axis_angle_rad = 0.0;
};

/// One cycle of a chain: both ends seen, of a regular length.
struct Interval {
  double h = 0.0;
  Vec2 delta = Vec2::Zero();
  /// The jets at the cycle's two ends (indices into the fit's jets). Within the cycle the
  /// droplet moves ≈ 0.05 mm along a nearly straight path, where jet and shape are interpolated.
  std::size_t start_jet = 0;
  /// The currents sent for the cycle, and those flowing in the coils as it began.
  Currents sent = Currents::Zero();
  Currents flowing = Currents::Zero();
};

/// The equation of intervals i and i + 1 (consecutive in one chain), in window `window`;
/// `follows` when the equation before it is of the intervals just before (it can be differenced).
struct Equation {
  std::size_t first = 0;
  int window = 0;
  bool follows = false;
};

/// What one cycle does, in units where k_d = 1 and m = τ: from the velocity v at its start, a
/// unit force input u held throughout and the magnetic force μ f (per unit mobility),
/// displacement = P v + μ g + Gc u, end velocity = A v + μ h + Hc u.
struct CycleResponse {
  Mat2 P = Mat2::Zero();
  Mat2 A = Mat2::Identity();
  Vec2 g = Vec2::Zero();
  Vec2 h = Vec2::Zero();
  Mat2 Gc = Mat2::Zero();
  Mat2 Hc = Mat2::Zero();
};

/// The parameters in the order of the fit's vector: ln τ, ln μ, the anisotropy exponent (when
/// fitted), then the free gains' logs.
struct Parameters {
  double log_time_constant = 0.0;
  double log_mobility = 0.0;
  double anisotropy = 0.0;
  Currents log_gains = Currents::Zero();
};

/// A 2 x 2 matrix diag(along, across) in the frame of the unit axis n.
Mat2 inAxisFrame(const Vec2& n, double along, double across) {
  const Vec2 m(-n.y(), n.x());
  return along * n * n.transpose() + across * m * m.transpose();
}

class Problem {
 public:
  Problem(std::vector<PositionJet> jets, std::vector<Interval> intervals, std::vector<Equation> equations, int windows,
          const MotionFitSettings& s, bool fit_anisotropy, const Eigen::Matrix<bool, kNumCoils, 1>& free_gain)
      : jets_(std::move(jets)),
        intervals_(std::move(intervals)),
        equations_(std::move(equations)),
        windows_(windows),
        settings_(s),
        fit_anisotropy_(fit_anisotropy),
        free_gain_(free_gain),
        response_(intervals_.size()),
        y_(2 * equations_.size()),
        x_(2 * equations_.size()),
        c_(equations_.size()) {}

  int size() const { return 2 + (fit_anisotropy_ ? 1 : 0) + static_cast<int>(free_gain_.count()); }
  /// Where the first free gain sits in the fit's vector.
  int firstGain() const { return 2 + (fit_anisotropy_ ? 1 : 0); }
  Vector pack(const Parameters& p) const {
    Vector v(size());
    v(0) = p.log_time_constant;
    v(1) = p.log_mobility;
    if (fit_anisotropy_) v(2) = p.anisotropy;
    int k = firstGain();
    for (int i = 0; i < kNumCoils; ++i) {
      if (free_gain_[i]) v(k++) = p.log_gains[i];
    }
    return v;
  }
  Parameters unpack(const Vector& v) const {
    Parameters p;
    p.log_time_constant =
        std::clamp(v(0), std::log(settings_.min_time_constant_s), std::log(settings_.max_time_constant_s));
    p.log_mobility = v(1);
    p.anisotropy =
        fit_anisotropy_ ? std::clamp(v(2), -kMaxAnisotropy, kMaxAnisotropy) : settings_.drag_anisotropy_exponent;
    int k = firstGain();
    for (int i = 0; i < kNumCoils; ++i) {
      if (free_gain_[i]) p.log_gains[i] = v(k++);
    }
    return p;
  }

  /// The equations' residuals with the wandering force removed, for the mobility given.
  Vector residual(const Parameters& p) {
    prepare(p);
    return y_ - std::exp(p.log_mobility) * x_;
  }

  /// The mobility that fits best for the other parameters given (the linear least squares),
  /// and the sum of squares it leaves; a mobility <= 0 means the droplet moved against the force.
  double bestMobility(const Parameters& p, double& cost) {
    prepare(p);
    const double xx = x_.squaredNorm();
    const double xy = x_.dot(y_);
    cost = xx > 0.0 ? y_.squaredNorm() - xy * xy / xx : y_.squaredNorm();
    return xx > 0.0 ? xy / xx : 0.0;
  }

  /// RMS over the equations in use of what they explain (their left sides, as last prepared) [m].
  double explainedRms() const { return std::sqrt(y_.squaredNorm() / static_cast<double>(rows())); }

  std::size_t equations() const { return equations_.size(); }
  /// Residual rows in use: differencing drops each chain's first equation.
  Eigen::Index rows() const {
    if (!settings_.difference_equations) return y_.size();
    Eigen::Index used = 0;
    for (const Equation& e : equations_) used += e.follows ? 2 : 0;
    return used;
  }

 private:
  /// Fills y_, x_ for the time constant, anisotropy and gains of `p`.
  void prepare(const Parameters& p) {
    const double tau = std::exp(p.log_time_constant);
    const Currents gains = p.log_gains.array().exp().matrix();
    for (std::size_t i = 0; i < intervals_.size(); ++i) response_[i] = respond(intervals_[i], tau, p.anisotropy, gains);
    for (std::size_t e = 0; e < equations_.size(); ++e) {
      const std::size_t j = equations_[e].first;
      const CycleResponse& a = response_[j];
      const CycleResponse& b = response_[j + 1];
      // v_j from the first cycle's displacement, carried over into the second's.
      const Mat2 carry = b.P * a.A * a.P.inverse();
      const auto row = static_cast<Eigen::Index>(2 * e);
      y_.segment<2>(row) = intervals_[j + 1].delta - carry * intervals_[j].delta;
      x_.segment<2>(row) = b.g + b.P * a.h - carry * a.g;
      c_[e] = b.Gc + b.P * a.Hc - carry * a.Gc;
    }
    if (windows_ > 0) projectOutWindows();
    if (settings_.difference_equations) difference();
  }

  /// Integrates one cycle over its sub-steps: the current lag, the path and the shape vary
  /// within it; each sub-step is the exact drag step per axis of the droplet, the axis frozen.
  CycleResponse respond(const Interval& in, double tau, double anisotropy, const Currents& gains) const {
    const int n = settings_.substeps;
    const double step = in.h / n;
    const PositionJet& from = jets_[in.start_jet];
    const PositionJet& to = jets_[in.start_jet + 1];
    const double turn = axialAngleDifference(to.axis_angle_rad, from.axis_angle_rad);
    CycleResponse r;
    for (int s = 0; s < n; ++s) {
      const double along = (s + 0.5) / n;
      const Currents current = coilCurrents(in, along * in.h).cwiseProduct(gains);
      const Vec2 field = ((1.0 - along) * from.b + along * to.b) * current;
      Mat2 jacobian;
      jacobian.col(0) = ((1.0 - along) * from.d1[0] + along * to.d1[0]) * current;
      jacobian.col(1) = ((1.0 - along) * from.d1[1] + along * to.d1[1]) * current;
      const Vec2 force = jacobian * field;
      const double sigma = (1.0 - along) * from.sigma + along * to.sigma;
      const double angle = from.axis_angle_rad + along * turn;
      const Vec2 axis(std::cos(angle), std::sin(angle));
      const double stretch = std::pow(sigma, anisotropy);
      const DragStepCoefficients a = dragStepCoefficients(tau, 1.0 / stretch, step);
      const DragStepCoefficients c = dragStepCoefficients(tau, stretch, step);
      const Mat2 pv = inAxisFrame(axis, a.pv, c.pv), pf = inAxisFrame(axis, a.pf, c.pf);
      const Mat2 vv = inAxisFrame(axis, a.vv, c.vv), vf = inAxisFrame(axis, a.vf, c.vf);
      // The position moves with the velocity at the sub-step's start, then the velocity.
      r.P += pv * r.A;
      r.g += pv * r.h + pf * force;
      r.Gc += pv * r.Hc + pf;
      r.A = vv * r.A;
      r.h = vv * r.h + vf * force;
      r.Hc = vv * r.Hc + vf;
    }
    return r;
  }

  /// The coil currents a time t into an interval, lagging the currents sent.
  Currents coilCurrents(const Interval& in, double t) const {
    if (settings_.coil_time_constant_s <= 0.0) return in.sent;
    return in.sent + std::exp(-t / settings_.coil_time_constant_s) * (in.flowing - in.sent);
  }

  /// Removes from y_ and x_ what a constant force per window explains: it enters each equation
  /// through that equation's c_.
  void projectOutWindows() {
    std::vector<Mat2> cc(static_cast<std::size_t>(windows_), Mat2::Zero());
    std::vector<Vec2> cy(static_cast<std::size_t>(windows_), Vec2::Zero()), cx(cy);
    for (std::size_t e = 0; e < equations_.size(); ++e) {
      const auto w = static_cast<std::size_t>(equations_[e].window);
      const auto row = static_cast<Eigen::Index>(2 * e);
      cc[w] += c_[e].transpose() * c_[e];
      cy[w] += c_[e].transpose() * y_.segment<2>(row);
      cx[w] += c_[e].transpose() * x_.segment<2>(row);
    }
    for (std::size_t w = 0; w < cc.size(); ++w) {
      if (!(std::abs(cc[w].determinant()) > 0.0)) continue;
      cy[w] = cc[w].inverse() * cy[w];
      cx[w] = cc[w].inverse() * cx[w];
    }
    for (std::size_t e = 0; e < equations_.size(); ++e) {
      const auto w = static_cast<std::size_t>(equations_[e].window);
      if (!(std::abs(cc[w].determinant()) > 0.0)) continue;
      const auto row = static_cast<Eigen::Index>(2 * e);
      y_.segment<2>(row) -= c_[e] * cy[w];
      x_.segment<2>(row) -= c_[e] * cx[w];
    }
  }

  /// Each equation less the one before it (when there is one in its chain; else it is dropped,
  /// zeroed): a force that stays nearly the same from cycle to cycle cancels.
  void difference() {
    for (std::size_t e = equations_.size(); e-- > 0;) {
      const auto row = static_cast<Eigen::Index>(2 * e);
      if (equations_[e].follows) {
        y_.segment<2>(row) -= y_.segment<2>(row - 2);
        x_.segment<2>(row) -= x_.segment<2>(row - 2);
      } else {
        y_.segment<2>(row).setZero();
        x_.segment<2>(row).setZero();
      }
    }
  }

  std::vector<PositionJet> jets_;
  std::vector<Interval> intervals_;
  std::vector<Equation> equations_;
  int windows_;
  MotionFitSettings settings_;
  bool fit_anisotropy_;
  Eigen::Matrix<bool, kNumCoils, 1> free_gain_;
  std::vector<CycleResponse> response_;
  Vector y_, x_;
  std::vector<Mat2> c_;
};

Matrix jacobianAt(Problem& problem, const Vector& v, const Vector& r0) {
  Matrix jacobian(r0.size(), v.size());
  for (int k = 0; k < v.size(); ++k) {
    Vector moved = v;
    moved(k) += kJacobianStep;
    jacobian.col(k) = (problem.residual(problem.unpack(moved)) - r0) / kJacobianStep;
  }
  return jacobian;
}

/// The covariance of least-squares parameters whose residuals are correlated in time
/// (Newey–West: Bartlett-weighted autocovariances of the equations' scores).
Matrix robustCovariance(const Matrix& jacobian, const Vector& residual) {
  const Eigen::Index equations = residual.size() / 2;
  const Eigen::Index p = jacobian.cols();
  Matrix scores(equations, p);
  for (Eigen::Index e = 0; e < equations; ++e) {
    scores.row(e) = residual.segment<2>(2 * e).transpose() * jacobian.middleRows(2 * e, 2);
  }
  const int lags = static_cast<int>(std::floor(4.0 * std::pow(static_cast<double>(equations) / 100.0, 2.0 / 9.0)));
  Matrix omega = scores.transpose() * scores;
  for (int l = 1; l <= lags && l < equations; ++l) {
    const double weight = 1.0 - static_cast<double>(l) / (lags + 1);
    const Matrix cross = scores.topRows(equations - l).transpose() * scores.bottomRows(equations - l);
    omega += weight * (cross + cross.transpose());
  }
  const Matrix bread = (jacobian.transpose() * jacobian).inverse();
  return bread * omega * bread;
}

double medianCycle(const std::vector<MotionSample>& samples) {
  std::vector<double> steps;
  for (std::size_t i = 0; i + 1 < samples.size(); ++i) steps.push_back(samples[i + 1].t_s - samples[i].t_s);
  if (steps.empty()) return 0.0;
  std::nth_element(steps.begin(), steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2), steps.end());
  return steps[steps.size() / 2];
}

}  // namespace

MotionFit fitDropletMotion(const std::vector<MotionSample>& samples, const FieldMap& map, double mass_kg,
                           const MotionFitSettings& settings) {
  if (!(mass_kg > 0.0) || settings.substeps < 1 || !(settings.min_time_constant_s > 0.0) ||
      !(settings.max_time_constant_s > settings.min_time_constant_s) || settings.coil_time_constant_s < 0.0 ||
      settings.disturbance_window_s < 0.0) {
    throw std::invalid_argument("fitDropletMotion: settings that cannot work");
  }
  const double cycle = medianCycle(samples);
  if (!(cycle > 0.0)) throw InputError("the log's times do not increase");

  // The chains of regular cycles with both ends seen, and the coils' currents along the whole log.
  std::vector<PositionJet> jets;
  std::vector<Interval> intervals;
  std::vector<Equation> equations;
  Currents flowing = samples.empty() ? Currents::Zero() : samples.front().currents;
  FieldJet jet;
  const auto addJet = [&](const MotionSample& m) {
    map.evaluate(m.position, 1, jet);
    jets.push_back(PositionJet{jet.b, jet.d1, m.sigma, m.axis_angle_rad});
  };
  double lowest_sigma = std::numeric_limits<double>::infinity(), highest_sigma = 0.0;
  bool chained = false;
  const double t0 = samples.empty() ? 0.0 : samples.front().t_s;
  const double window = settings.disturbance_window_s;
  int windows = 0;
  for (std::size_t i = 0; i + 1 < samples.size(); ++i) {
    const MotionSample& a = samples[i];
    const MotionSample& b = samples[i + 1];
    const double h = b.t_s - a.t_s;
    Interval in;
    in.h = h;
    in.sent = a.currents;
    in.flowing = flowing;
    if (settings.coil_time_constant_s > 0.0 && h > 0.0) {
      flowing = a.currents + std::exp(-h / settings.coil_time_constant_s) * (flowing - a.currents);
    } else {
      flowing = a.currents;
    }
    const bool regular = std::abs(h - cycle) <= settings.cycle_tolerance * cycle;
    const auto usable = [](const MotionSample& m) {
      return m.seen && m.position.allFinite() && m.sigma >= 1.0 && std::isfinite(m.sigma) &&
             std::isfinite(m.axis_angle_rad);
    };
    if (!(usable(a) && usable(b) && regular && a.currents.allFinite())) {
      chained = false;
      continue;
    }
    in.delta = b.position - a.position;
    // A chain's jets follow each other: one per position, the next interval starting at this one's end.
    if (!chained) addJet(a);
    in.start_jet = jets.size() - 1;
    addJet(b);
    lowest_sigma = std::min({lowest_sigma, a.sigma, b.sigma});
    highest_sigma = std::max({highest_sigma, a.sigma, b.sigma});
    if (chained) {
      Equation e;
      e.first = intervals.size() - 1;
      e.follows = !equations.empty() && equations.back().first + 1 == e.first;
      e.window = window > 0.0 ? static_cast<int>(std::floor((a.t_s - t0) / window)) : 0;
      if (window > 0.0) windows = std::max(windows, e.window + 1);
      equations.push_back(e);
    }
    intervals.push_back(in);
    chained = true;
  }
  if (static_cast<int>(equations.size()) < kMinEquations) {
    throw InputError(
        fmt::format("the log has {} runs of three consecutive cycles with the droplet seen; expected at "
                    "least {}",
                    equations.size(), kMinEquations));
  }

  // Which coils were driven enough to have a gain of their own; the first of them is the
  // reference while fitting.
  Currents square_sum = Currents::Zero();
  for (const Interval& in : intervals) square_sum += in.sent.cwiseAbs2();
  const double most = square_sum.maxCoeff();
  if (!(most > 0.0)) throw InputError("the log's currents are all zero: nothing moved the droplet");
  Eigen::Matrix<bool, kNumCoils, 1> driven =
      (square_sum.array() > kUndrivenCurrentFraction * kUndrivenCurrentFraction * most).matrix();
  Eigen::Matrix<bool, kNumCoils, 1> free_gain = Eigen::Matrix<bool, kNumCoils, 1>::Constant(false);
  if (settings.per_coil_gains) {
    bool reference = true;
    for (int i = 0; i < kNumCoils; ++i) {
      if (!driven[i]) continue;
      free_gain[i] = !reference;
      reference = false;
    }
  }

  // The anisotropy shows only where the droplet's shape changes: a log without shapes (all σ = 1)
  // cannot tell it.
  const bool fit_anisotropy = settings.fit_drag_anisotropy && highest_sigma - lowest_sigma > kMinSigmaSpread;
  Problem problem(std::move(jets), std::move(intervals), equations, window > 0.0 ? windows : 0, settings,
                  fit_anisotropy, free_gain);
  // The time constant's start: the best of a scan over its range (the sum of squares can be
  // flat in it, when the log has few transients, and need not be convex).
  Parameters start;
  double start_cost = std::numeric_limits<double>::infinity();
  double best_mobility = 0.0;
  const double low = std::log(settings.min_time_constant_s), high = std::log(settings.max_time_constant_s);
  for (int k = 0; k <= kTimeConstantScan; ++k) {
    Parameters trial;
    trial.anisotropy = settings.drag_anisotropy_exponent;
    trial.log_time_constant = low + (high - low) * k / kTimeConstantScan;
    double trial_cost = 0.0;
    const double mobility = problem.bestMobility(trial, trial_cost);
    best_mobility = std::max(best_mobility, mobility);
    if (mobility > 0.0 && trial_cost < start_cost) {
      start = trial;
      start.log_mobility = std::log(mobility);
      start_cost = trial_cost;
    }
  }
  if (!(best_mobility > 0.0)) {
    throw InputError(
        "the droplet does not move the way the modelled force pulls it (no positive mobility fits): check the coils' "
        "numbering and polarity against the rig file, and that the log's currents were sent with the droplet in view");
  }

  Vector v = problem.pack(start);
  Vector r = problem.residual(problem.unpack(v));
  double cost = r.squaredNorm();
  double damping = kInitialDamping;
  MotionFit fit;
  for (fit.iterations = 0; fit.iterations < settings.max_iterations; ++fit.iterations) {
    const Matrix jacobian = jacobianAt(problem, v, r);
    const Matrix normal = jacobian.transpose() * jacobian;
    const Vector gradient = jacobian.transpose() * r;
    bool improved = false;
    Vector step;
    while (damping < kMaxDamping) {
      Matrix damped = normal;
      damped.diagonal() += damping * normal.diagonal().cwiseMax(kMinDampedCurvature);
      step = damped.ldlt().solve(-gradient);
      const Vector trial = problem.pack(problem.unpack(v + step));
      const Vector trial_r = problem.residual(problem.unpack(trial));
      if (trial_r.squaredNorm() < cost) {
        step = trial - v;
        v = trial;
        r = trial_r;
        cost = trial_r.squaredNorm();
        damping = std::max(damping / kDampingFactor, kMinDamping);
        improved = true;
        break;
      }
      damping *= kDampingFactor;
    }
    if (!improved || step.lpNorm<Eigen::Infinity>() < kStepTolerance) break;
  }

  // Uncertainty at the optimum, then the gains normalised to a geometric mean of one (their
  // common scale moved into μ, which multiplies the field squared).
  const Matrix jacobian = jacobianAt(problem, v, r);
  const Matrix raw = robustCovariance(jacobian, r);
  Matrix covariance = raw;
  const Parameters best = problem.unpack(v);
  Parameters reported = best;
  const int p = problem.size();
  Matrix transform = Matrix::Identity(p, p);
  Eigen::Matrix<int, kNumCoils, 1> column = Eigen::Matrix<int, kNumCoils, 1>::Constant(-1);
  if (settings.per_coil_gains) {
    int k = problem.firstGain();
    for (int i = 0; i < kNumCoils; ++i) {
      if (free_gain[i]) column[i] = k++;
    }
    const double count = static_cast<double>(driven.count());
    double mean = 0.0;
    for (int i = 0; i < kNumCoils; ++i) mean += driven[i] ? best.log_gains[i] / count : 0.0;
    for (int i = 0; i < kNumCoils; ++i) {
      if (driven[i]) reported.log_gains[i] = best.log_gains[i] - mean;
    }
    reported.log_mobility = best.log_mobility + 2.0 * mean;
    // d(mean)/d(free gain) = 1 / count.
    for (int i = 0; i < kNumCoils; ++i) {
      if (column[i] < 0) continue;
      transform(1, column[i]) += 2.0 / count;
      for (int j = 0; j < kNumCoils; ++j) {
        if (column[j] >= 0) transform(column[j], column[i]) -= 1.0 / count;
      }
    }
    covariance = transform * covariance * transform.transpose();
  }

  fit.time_constant_s = std::exp(reported.log_time_constant);
  fit.mobility = std::exp(reported.log_mobility);
  fit.time_constant_rel_error = std::sqrt(covariance(0, 0));
  fit.mobility_rel_error = std::sqrt(covariance(1, 1));
  fit.correlation = covariance(0, 1) / std::sqrt(covariance(0, 0) * covariance(1, 1));
  fit.drag_n_s_per_m = mass_kg / fit.time_constant_s;
  fit.force_coefficient = fit.mobility * fit.drag_n_s_per_m;
  fit.drag_rel_error = fit.time_constant_rel_error;
  fit.drag_anisotropy_exponent = reported.anisotropy;
  fit.drag_anisotropy_fitted = fit_anisotropy;
  fit.drag_anisotropy_error = fit_anisotropy ? std::sqrt(covariance(2, 2)) : 0.0;
  fit.force_rel_error = std::sqrt(std::max(0.0, covariance(0, 0) + covariance(1, 1) - 2.0 * covariance(0, 1)));
  if (settings.per_coil_gains) {
    // The reference coil's normalised gain is minus the mean of the others' logs.
    Vector reference_row = Vector::Zero(p);
    for (int i = 0; i < kNumCoils; ++i) {
      if (column[i] >= 0) reference_row(column[i]) = -1.0 / static_cast<double>(driven.count());
    }
    for (int i = 0; i < kNumCoils; ++i) {
      fit.gains[i] = std::exp(reported.log_gains[i]);
      fit.gain_fitted[i] = driven[i];
      if (column[i] >= 0) {
        fit.gain_rel_errors[i] = std::sqrt(covariance(column[i], column[i]));
      } else if (driven[i]) {
        fit.gain_rel_errors[i] = std::sqrt(reference_row.dot(raw * reference_row));
      }
    }
  }
  fit.residual_rms_m = std::sqrt(problem.residual(best).squaredNorm() / static_cast<double>(problem.rows()));
  fit.explained_rms_m = problem.explainedRms();
  fit.equations = static_cast<int>(problem.equations());
  fit.windows = window > 0.0 ? windows : 0;
  return fit;
}

}  // namespace ferro
