#include "ferro/model/actuation.hpp"

namespace ferro {

Actuation::Actuation(const FieldMap& map, double force_coefficient) : map_(map), k_(force_coefficient) {}

void Actuation::evaluate(const Vec2& p, const Currents& currents, int order, ActuationData& data) const {
  map_.evaluate(p, order + 1, data.jet);
  evaluateFromJet(currents, order, data);
}

void Actuation::evaluateFromJet(const Currents& I, int order, ActuationData& d) const {
  const FieldJet& jet = d.jet;
  const FieldMatrix& M = jet.b;
  d.b = M * I;
  for (int a = 0; a < 2; ++a) d.jb.col(a) = jet.d1[static_cast<size_t>(a)] * I;
  // F_r = k sum_a B_a dB_r/dp_a
  d.force = k_ * d.jb * d.b;
  if (order < 1) return;

  d.df_di = k_ * d.jb * M;
  for (int a = 0; a < 2; ++a) d.df_di += k_ * d.b(a) * jet.d1[static_cast<size_t>(a)];

  // hess_b[a](r, c) = d²B_r / (dp_a dp_c)
  std::array<Mat2, 2> hess_b;
  for (int a = 0; a < 2; ++a) {
    for (int c = 0; c < 2; ++c) hess_b[static_cast<size_t>(a)].col(c) = jet.second(a, c) * I;
  }
  d.df_dp = k_ * d.jb * d.jb;
  for (int a = 0; a < 2; ++a) d.df_dp += k_ * d.b(a) * hess_b[static_cast<size_t>(a)];
  if (order < 2) return;

  for (int r = 0; r < 2; ++r) {
    CurrentsMatrix q = CurrentsMatrix::Zero();
    for (int a = 0; a < 2; ++a) q += M.row(a).transpose() * jet.d1[static_cast<size_t>(a)].row(r);
    d.d2f_di2[static_cast<size_t>(r)] = k_ * (q + q.transpose());

    Mat2x5& dpi = d.d2f_dp_di[static_cast<size_t>(r)];
    for (int c = 0; c < 2; ++c) {
      Eigen::Matrix<double, 1, kNumCoils> row = Eigen::Matrix<double, 1, kNumCoils>::Zero();
      for (int a = 0; a < 2; ++a) {
        row += jet.d1[static_cast<size_t>(c)].row(a) * d.jb(r, a) + d.jb(a, c) * jet.d1[static_cast<size_t>(a)].row(r) +
               M.row(a) * hess_b[static_cast<size_t>(a)](r, c) + d.b(a) * jet.second(a, c).row(r);
      }
      dpi.row(c) = k_ * row;
    }

    Mat2& dpp = d.d2f_dp2[static_cast<size_t>(r)];
    for (int c = 0; c < 2; ++c) {
      for (int e = 0; e < 2; ++e) {
        double v = 0.0;
        for (int a = 0; a < 2; ++a) {
          v += hess_b[static_cast<size_t>(c)](a, e) * d.jb(r, a) + d.jb(a, c) * hess_b[static_cast<size_t>(a)](r, e) +
               d.jb(a, e) * hess_b[static_cast<size_t>(a)](r, c) + d.b(a) * jet.third(a, c, e).row(r).dot(I);
        }
        dpp(c, e) = k_ * v;
      }
    }
    for (int c = 0; c < 2; ++c) {
      for (int e = 0; e < 2; ++e) d.d2b_dp2[static_cast<size_t>(r)](c, e) = hess_b[static_cast<size_t>(c)](r, e);
    }
  }
}

GMatrix Actuation::gMatrix(const FieldJet& jet, const Vec2& field) const {
  GMatrix g;
  for (int r = 0; r < 2; ++r) {
    g.row(r) = k_ * (field(0) * jet.d1[0].row(r) + field(1) * jet.d1[1].row(r));
  }
  g.bottomRows<2>() = jet.b;
  return g;
}

}  // namespace ferro
