#include "ldl_ma27.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <vector>

#include <HSLLoader.h>
extern "C" {
#include <suitesparse/ldl.h>
}

namespace ferro::mpc {
namespace {

// MA27's INFO and workspace conventions, as Ipopt 3.11 reads them.
constexpr int kInfoFlag = 0;
constexpr int kInfoRecommendedLa = 4;
constexpr int kInfoRecommendedLiw = 5;
constexpr int kInfoNegativeEigenvalues = 14;
constexpr int kFlagSingular = 3;
constexpr int kFlagOutOfRange = 1;
constexpr int kCntlPivotTolerance = 0;
constexpr int kInfoLength = 20;

// Layout of the persistent integer workspace IW.
enum Header { kGeneration, kN, kNz, kNzA, kNzL, kHeaderSize };

/// The primal count of the solve running on this thread (LdlScope).
thread_local int t_primal_count = 0;
/// Numbers every analysis in the process, so that a factorisation knows whether IW still holds
/// its structure. Process-wide rather than per solver: a freshly allocated IW may hold an old IW
/// of another solver, whose number must not match. Atomic: solvers analyse on several threads.
std::atomic<int> g_next_analysis{1};

struct Offsets {
  // Integer arrays in IW.
  int ap, ai, lp, parent, lnz, flag, pattern, p, pinv, li, map_lower, map_upper, iw_end;
  // Double arrays in A after the NZ input values.
  int ax, lx, d, y, a_end;
};

Offsets offsets(int n, int nz, int nza, int nzl) {
  Offsets o{};
  o.ap = kHeaderSize;
  o.ai = o.ap + n + 1;
  o.lp = o.ai + nza;
  o.parent = o.lp + n + 1;
  o.lnz = o.parent + n;
  o.flag = o.lnz + n;
  o.pattern = o.flag + n;
  o.p = o.pattern + n;
  o.pinv = o.p + n;
  o.li = o.pinv + n;
  o.map_lower = o.li + nzl;
  o.map_upper = o.map_lower + nz;
  o.iw_end = o.map_upper + nz;
  o.ax = nz;
  o.lx = o.ax + nza;
  o.d = o.lx + nzl;
  o.y = o.d + n;
  o.a_end = o.y + n;
  return o;
}

/// Full symmetric CSC pattern of the triplets (1-based, either triangle, duplicates summed):
/// column pointers, row indices, and for each triplet its one or two positions.
struct Pattern {
  std::vector<int> ap, ai, map_lower, map_upper;
};

bool buildPattern(int n, int nz, const int* irn, const int* icn, Pattern& out) {
  std::vector<std::vector<int>> columns(static_cast<size_t>(n));
  for (int e = 0; e < nz; ++e) {
    const int i = irn[e] - 1, j = icn[e] - 1;
    if (i < 0 || j < 0 || i >= n || j >= n) return false;
    columns[static_cast<size_t>(j)].push_back(i);
    if (i != j) columns[static_cast<size_t>(i)].push_back(j);
  }
  out.ap.assign(static_cast<size_t>(n + 1), 0);
  out.ai.clear();
  for (int j = 0; j < n; ++j) {
    auto& c = columns[static_cast<size_t>(j)];
    std::sort(c.begin(), c.end());
    c.erase(std::unique(c.begin(), c.end()), c.end());
    out.ai.insert(out.ai.end(), c.begin(), c.end());
    out.ap[static_cast<size_t>(j + 1)] = static_cast<int>(out.ai.size());
  }
  auto position = [&](int row, int col) {
    const auto begin = out.ai.begin() + out.ap[static_cast<size_t>(col)];
    const auto end = out.ai.begin() + out.ap[static_cast<size_t>(col + 1)];
    return static_cast<int>(std::lower_bound(begin, end, row) - out.ai.begin());
  };
  out.map_lower.assign(static_cast<size_t>(nz), -1);
  out.map_upper.assign(static_cast<size_t>(nz), -1);
  for (int e = 0; e < nz; ++e) {
    const int i = irn[e] - 1, j = icn[e] - 1;
    out.map_lower[static_cast<size_t>(e)] = position(i, j);
    if (i != j) out.map_upper[static_cast<size_t>(e)] = position(j, i);
  }
  return true;
}

/// Pivot order: primal rows in order, each multiplier right after its last primal neighbour.
void stageOrder(int n, int primal, const Pattern& pattern, int* perm) {
  std::vector<std::vector<int>> after(static_cast<size_t>(primal + 1));
  for (int j = primal; j < n; ++j) {
    int last = -1;
    for (int q = pattern.ap[static_cast<size_t>(j)]; q < pattern.ap[static_cast<size_t>(j + 1)]; ++q) {
      if (pattern.ai[static_cast<size_t>(q)] < primal) last = std::max(last, pattern.ai[static_cast<size_t>(q)]);
    }
    after[static_cast<size_t>(last + 1)].push_back(j);
  }
  int k = 0;
  for (int j : after[0]) perm[k++] = j;
  for (int i = 0; i < primal; ++i) {
    perm[k++] = i;
    for (int j : after[static_cast<size_t>(i + 1)]) perm[k++] = j;
  }
}

/// Analysis into IW: pattern, order, symbolic factorisation. Returns false on bad input.
bool analyse(int n, int nz, const int* irn, const int* icn, const int* ikeep, int* iw, int liw, int la) {
  Pattern pattern;
  if (!buildPattern(n, nz, irn, icn, pattern)) return false;
  const int nza = static_cast<int>(pattern.ai.size());
  // The symbolic pass needs L's size for the layout; run it in scratch first.
  std::vector<int> lp(static_cast<size_t>(n + 1)), parent(static_cast<size_t>(n)), lnz(static_cast<size_t>(n)),
      flag(static_cast<size_t>(n)), pinv(static_cast<size_t>(n)), p(ikeep + 1, ikeep + 1 + n);
  ldl_symbolic(n, pattern.ap.data(), pattern.ai.data(), lp.data(), parent.data(), lnz.data(), flag.data(), p.data(),
               pinv.data());
  const int nzl = lp[static_cast<size_t>(n)];
  const Offsets o = offsets(n, nz, nza, nzl);
  if (o.iw_end > liw || o.a_end > la) return false;
  iw[kGeneration] = ikeep[0];
  iw[kN] = n;
  iw[kNz] = nz;
  iw[kNzA] = nza;
  iw[kNzL] = nzl;
  std::copy(pattern.ap.begin(), pattern.ap.end(), iw + o.ap);
  std::copy(pattern.ai.begin(), pattern.ai.end(), iw + o.ai);
  std::copy(lp.begin(), lp.end(), iw + o.lp);
  std::copy(parent.begin(), parent.end(), iw + o.parent);
  std::copy(lnz.begin(), lnz.end(), iw + o.lnz);
  std::copy(p.begin(), p.end(), iw + o.p);
  std::copy(pinv.begin(), pinv.end(), iw + o.pinv);
  std::copy(pattern.map_lower.begin(), pattern.map_lower.end(), iw + o.map_lower);
  std::copy(pattern.map_upper.begin(), pattern.map_upper.end(), iw + o.map_upper);
  return true;
}

}  // namespace
}  // namespace ferro::mpc

using namespace ferro::mpc;

extern "C" {

void ferro_ldl_ma27id(ipfint* icntl, double* cntl) {
  std::fill(icntl, icntl + 30, 0);
  std::fill(cntl, cntl + 5, 0.0);
  cntl[kCntlPivotTolerance] = 1e-8;
}

void ferro_ldl_ma27ad(ipfint* n, ipfint* nz, const ipfint* irn, const ipfint* icn, ipfint*, ipfint*, ipfint* ikeep,
                      ipfint*, ipfint* nsteps, ipfint*, ipfint*, double*, ipfint* info, double* ops) {
  std::fill(info, info + kInfoLength, 0);
  *ops = 0.0;
  *nsteps = 1;
  Pattern pattern;
  if (!buildPattern(*n, *nz, irn, icn, pattern)) {
    info[kInfoFlag] = kFlagOutOfRange;
    return;
  }
  ikeep[0] = g_next_analysis.fetch_add(1, std::memory_order_relaxed);
  stageOrder(*n, std::clamp(t_primal_count, 0, static_cast<int>(*n)), pattern, ikeep + 1);
  std::vector<int> lp(static_cast<size_t>(*n + 1)), parent(static_cast<size_t>(*n)), lnz(static_cast<size_t>(*n)),
      flag(static_cast<size_t>(*n)), pinv(static_cast<size_t>(*n));
  ldl_symbolic(*n, pattern.ap.data(), pattern.ai.data(), lp.data(), parent.data(), lnz.data(), flag.data(), ikeep + 1,
               pinv.data());
  const Offsets o = offsets(*n, *nz, static_cast<int>(pattern.ai.size()), lp[static_cast<size_t>(*n)]);
  info[kInfoRecommendedLa] = o.a_end;
  info[kInfoRecommendedLiw] = o.iw_end;
}

void ferro_ldl_ma27bd(ipfint* n, ipfint* nz, const ipfint* irn, const ipfint* icn, double* a, ipfint* la, ipfint* iw,
                      ipfint* liw, ipfint* ikeep, ipfint*, ipfint* maxfrt, ipfint*, ipfint*, double* cntl,
                      ipfint* info) {
  std::fill(info, info + kInfoLength, 0);
  *maxfrt = *n;  // ma27cd's W is our permutation workspace
  if (iw[kGeneration] != ikeep[0] || iw[kN] != *n || iw[kNz] != *nz) {
    if (!analyse(*n, *nz, irn, icn, ikeep, iw, *liw, *la)) {
      info[kInfoFlag] = kFlagOutOfRange;
      return;
    }
  }
  const Offsets o = offsets(*n, *nz, iw[kNzA], iw[kNzL]);
  double* ax = a + o.ax;
  std::fill(ax, ax + iw[kNzA], 0.0);
  for (int e = 0; e < *nz; ++e) {
    ax[iw[o.map_lower + e]] += a[e];
    if (iw[o.map_upper + e] >= 0) ax[iw[o.map_upper + e]] += a[e];
  }
  double* d = a + o.d;
  const int done = ldl_numeric(*n, iw + o.ap, iw + o.ai, ax, iw + o.lp, iw + o.parent, iw + o.lnz, iw + o.li, a + o.lx,
                               d, a + o.y, iw + o.pattern, iw + o.flag, iw + o.p, iw + o.pinv);
  if (done != *n) {
    info[kInfoFlag] = kFlagSingular;
    return;
  }
  // A pivot is too small against its own column of A (not the whole matrix: the barrier
  // terms of currents near their bounds are orders of magnitude above the rest).
  int negative = 0;
  const int* ap = iw + o.ap;
  for (int k = 0; k < *n; ++k) {
    const int column = iw[o.p + k];
    double column_size = 0.0;
    for (int q = ap[column]; q < ap[column + 1]; ++q) column_size = std::max(column_size, std::abs(ax[q]));
    if (!(std::abs(d[k]) > cntl[kCntlPivotTolerance] * column_size)) {
      info[kInfoFlag] = kFlagSingular;
      return;
    }
    negative += d[k] < 0.0 ? 1 : 0;
  }
  info[kInfoNegativeEigenvalues] = negative;
}

void ferro_ldl_ma27cd(ipfint* n, double* a, ipfint*, ipfint* iw, ipfint*, double* w, ipfint*, double* rhs, ipfint*,
                      ipfint*, ipfint*, double*) {
  const Offsets o = offsets(*n, iw[kNz], iw[kNzA], iw[kNzL]);
  const int* p = iw + o.p;
  // x = Pᵀ L⁻ᵀ D⁻¹ L⁻¹ P b, with w as the permuted vector.
  ldl_perm(*n, w, rhs, const_cast<int*>(p));
  ldl_lsolve(*n, w, iw + o.lp, iw + o.li, a + o.lx);
  ldl_dsolve(*n, w, a + o.d);
  ldl_ltsolve(*n, w, iw + o.lp, iw + o.li, a + o.lx);
  ldl_permt(*n, rhs, w, const_cast<int*>(p));
}

}  // extern "C"

namespace ferro::mpc {

void registerLdlAsMa27() {
  static const bool registered = [] {
    LSL_setMA27(&ferro_ldl_ma27ad, &ferro_ldl_ma27bd, &ferro_ldl_ma27cd, &ferro_ldl_ma27id);
    return true;
  }();
  (void)registered;
}

LdlScope::LdlScope(int primal_count) : previous_(t_primal_count) { t_primal_count = primal_count; }

LdlScope::~LdlScope() { t_primal_count = previous_; }

}  // namespace ferro::mpc
