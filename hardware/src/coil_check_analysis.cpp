#include "ferro/hardware/coil_check_analysis.hpp"

#include <algorithm>
#include <limits>
#include <numeric>

namespace ferro::hardware {

RestLine fitRestLine(const std::vector<TimedPosition>& seen, double from_s, double to_s) {
  RestLine line;
  double t_sum = 0.0;
  Vec2 p_sum = Vec2::Zero();
  for (const TimedPosition& s : seen) {
    if (s.t_s < from_s || s.t_s >= to_s) continue;
    ++line.frames;
    t_sum += s.t_s;
    p_sum += s.position;
  }
  if (line.frames == 0) return line;
  line.t_mid_s = t_sum / line.frames;
  line.at = p_sum / line.frames;
  double tt = 0.0;
  Vec2 tp = Vec2::Zero();
  for (const TimedPosition& s : seen) {
    if (s.t_s < from_s || s.t_s >= to_s) continue;
    const double dt = s.t_s - line.t_mid_s;
    tt += dt * dt;
    tp += dt * (s.position - line.at);
  }
  if (tt > 0.0) line.rate = tp / tt;
  return line;
}

Vec2 pulseMotion(const RestLine& before, const RestLine& after, double pulse_mid_s) {
  return after.positionAt(pulse_mid_s) - before.positionAt(pulse_mid_s);
}

int closestDirection(const Vec2& motion, const std::array<Vec2, kNumCoils>& candidates, double& cosine) {
  int best = -1;
  cosine = -2.0;
  const double length = motion.norm();
  if (length == 0.0) return best;
  for (int c = 0; c < kNumCoils; ++c) {
    const double n = candidates[static_cast<size_t>(c)].norm();
    if (n == 0.0) continue;
    const double cos = motion.dot(candidates[static_cast<size_t>(c)]) / (length * n);
    if (cos > cosine) {
      cosine = cos;
      best = c;
    }
  }
  return best;
}

std::array<int, kNumCoils> assignCoils(const std::array<std::array<double, kNumCoils>, kNumCoils>& cosine,
                                       const std::array<bool, kNumCoils>& moved) {
  std::array<int, kNumCoils> coil_of{};
  std::iota(coil_of.begin(), coil_of.end(), 0);
  std::array<int, kNumCoils> best = coil_of;
  double best_sum = -std::numeric_limits<double>::infinity();
  // 5! = 120 assignments: all of them.
  do {
    double sum = 0.0;
    for (int c = 0; c < kNumCoils; ++c) {
      if (moved[static_cast<size_t>(c)])
        sum += cosine[static_cast<size_t>(c)][static_cast<size_t>(coil_of[static_cast<size_t>(c)])];
    }
    if (sum > best_sum) {
      best_sum = sum;
      best = coil_of;
    }
  } while (std::next_permutation(coil_of.begin(), coil_of.end()));
  return best;
}

std::vector<std::pair<int, int>> choosePairs(const std::array<std::array<double, kNumCoils>, kNumCoils>& strength,
                                             const std::array<bool, kNumCoils>& usable, int count) {
  std::vector<std::pair<int, int>> candidates;
  for (int a = 0; a < kNumCoils; ++a) {
    for (int b = a + 1; b < kNumCoils; ++b) {
      if (usable[static_cast<size_t>(a)] && usable[static_cast<size_t>(b)]) candidates.emplace_back(a, b);
    }
  }
  const auto weight = [&strength](const std::pair<int, int>& p) {
    return strength[static_cast<size_t>(p.first)][static_cast<size_t>(p.second)];
  };
  std::stable_sort(candidates.begin(), candidates.end(),
                   [&weight](const auto& x, const auto& y) { return weight(x) > weight(y); });
  // Kruskal on the strongest pairs: a pair joins the tree when it joins two groups.
  std::array<int, kNumCoils> group{};
  std::iota(group.begin(), group.end(), 0);
  const auto root = [&group](int c) {
    while (group[static_cast<size_t>(c)] != c) c = group[static_cast<size_t>(c)];
    return c;
  };
  std::vector<std::pair<int, int>> chosen;
  std::vector<std::pair<int, int>> rest;
  for (const auto& p : candidates) {
    const int ra = root(p.first);
    const int rb = root(p.second);
    if (ra != rb) {
      group[static_cast<size_t>(ra)] = rb;
      chosen.push_back(p);
    } else {
      rest.push_back(p);
    }
  }
  for (const auto& p : rest) chosen.push_back(p);
  if (static_cast<int>(chosen.size()) > count) chosen.resize(static_cast<std::size_t>(std::max(count, 0)));
  return chosen;
}

const char* toString(Polarity polarity) {
  switch (polarity) {
    case Polarity::kUnknown:
      return "unknown";
    case Polarity::kAsTheOthers:
      return "as the others";
    case Polarity::kInverted:
      return "inverted";
    case Polarity::kAmbiguous:
      return "ambiguous";
  }
  return "unknown";
}

PolaritySolution solvePolarity(const std::vector<PairVerdict>& verdicts) {
  PolaritySolution solution;
  std::array<int, kNumCoils> sign{};
  std::array<int, kNumCoils> component{};
  component.fill(-1);
  int components = 0;
  for (int start = 0; start < kNumCoils; ++start) {
    bool told = false;
    for (const PairVerdict& v : verdicts) told |= v.relative != 0 && (v.a == start || v.b == start);
    if (!told || component[static_cast<size_t>(start)] >= 0) continue;
    // Spread the signs through the pairs that told, from `start`.
    sign[static_cast<size_t>(start)] = 1;
    component[static_cast<size_t>(start)] = components;
    for (bool grew = true; grew;) {
      grew = false;
      for (const PairVerdict& v : verdicts) {
        if (v.relative == 0) continue;
        const int known = component[static_cast<size_t>(v.a)] == components   ? v.a
                          : component[static_cast<size_t>(v.b)] == components ? v.b
                                                                              : -1;
        const int other = known == v.a ? v.b : v.a;
        if (known < 0 || component[static_cast<size_t>(other)] >= 0) continue;
        sign[static_cast<size_t>(other)] = sign[static_cast<size_t>(known)] * v.relative;
        component[static_cast<size_t>(other)] = components;
        grew = true;
      }
    }
    ++components;
  }
  for (const PairVerdict& v : verdicts) {
    if (v.relative != 0 && sign[static_cast<size_t>(v.a)] * sign[static_cast<size_t>(v.b)] != v.relative) {
      solution.consistent = false;
    }
  }
  // Only channels joined by pairs that told can be compared: the largest such group is "the
  // others"; a channel outside it stays unknown.
  int largest = -1;
  int largest_size = 0;
  for (int g = 0; g < components; ++g) {
    const int size = static_cast<int>(std::count(component.begin(), component.end(), g));
    if (size > largest_size) {
      largest = g;
      largest_size = size;
    }
  }
  if (largest < 0) return solution;  // no pair told: every polarity unknown
  int plus = 0;
  int minus = 0;
  for (int c = 0; c < kNumCoils; ++c) {
    if (component[static_cast<size_t>(c)] == largest) (sign[static_cast<size_t>(c)] > 0 ? plus : minus) += 1;
  }
  for (int c = 0; c < kNumCoils; ++c) {
    if (component[static_cast<size_t>(c)] != largest) continue;
    const bool majority = sign[static_cast<size_t>(c)] > 0 ? plus > minus : minus > plus;
    solution.channel[static_cast<size_t>(c)] = plus == minus ? Polarity::kAmbiguous
                                               : majority    ? Polarity::kAsTheOthers
                                                             : Polarity::kInverted;
  }
  return solution;
}

}  // namespace ferro::hardware
