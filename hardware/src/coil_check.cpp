#include "ferro/hardware/coil_check.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

namespace ferro::hardware {
namespace {

/// A pulse back towards the centre aims at this fraction of the way: the pull grows as the
/// droplet nears the coil that pulls, so the whole way would overshoot.
constexpr double kBackFraction = 0.8;
/// The droplet is back when within this many target motions of the centre.
constexpr double kBackWithinTargets = 1.0;
/// A ramped pulse reaches full strength after this share of its window, and holds it: a slow
/// ramp finds where a pinned droplet lets go, the hold moves it when it does so late.
constexpr double kRampShare = 0.5;

constexpr double kRadToDeg = 180.0 / M_PI;

std::string coilName(const Rig& rig, int coil) {
  return fmt::format("coil {} ({:.0f} deg)", coil + 1, rig.coils.angle_rad[static_cast<size_t>(coil)] * kRadToDeg);
}

}  // namespace

bool CoilCheckReport::numberingMatches() const {
  for (int c = 0; c < kNumCoils; ++c) {
    if (channels[static_cast<size_t>(c)].coil != c) return false;
  }
  return true;
}

bool CoilCheckReport::polarityMatches() const {
  if (!polarity_consistent) return false;
  for (const ChannelFinding& f : channels) {
    if (f.polarity != Polarity::kAsTheOthers) return false;
  }
  return true;
}

std::string CoilCheckReport::describe(const Rig& rig) const {
  std::string text;
  for (int c = 0; c < kNumCoils; ++c) {
    const ChannelFinding& f = channels[static_cast<size_t>(c)];
    text += fmt::format("channel {}: ", c + 1);
    if (f.dead) {
      text += "measures no current (an open winding, a loose connector or a dead driver stage)\n";
      continue;
    }
    if (!f.measured) {
      text += "not measured: the check stopped before its pulse and the rest after it were done\n";
      continue;
    }
    if (f.coil < 0) {
      text += f.moved ? fmt::format("moved the droplet {:.2f} mm, towards no coil clearly (best cos {:.2f})",
                                    f.motion_m * 1e3, f.cosine)
                      : fmt::format("did not move the droplet enough to tell ({:.2f} mm at up to {:.2f} A)",
                                    f.motion_m * 1e3, f.pulse_a);
    } else {
      text += fmt::format("moved the droplet {:.2f} mm towards {} at {:.2f} A, cos {:.2f}", f.motion_m * 1e3,
                          coilName(rig, f.coil), f.pulse_a, f.cosine);
      text += f.coil == c ? ": as the rig file says" : ": the rig file says " + coilName(rig, c);
    }
    text += fmt::format("; polarity {}\n", toString(f.polarity));
  }
  for (const PairFinding& p : pairs) {
    text += fmt::format("pair {}+{}: equal minus opposite signs {:.2f} mm, cos {:.2f} with the prediction: {}\n",
                        p.a + 1, p.b + 1, p.observed_m.norm() * 1e3, p.cosine,
                        p.relative > 0   ? "alike"
                        : p.relative < 0 ? "one of them reversed"
                                         : "not told");
  }
  if (!complete) text += "the check did not run to its end: the findings above are partial\n";
  if (!numberingMatches()) {
    std::vector<int> elsewhere;
    for (int c = 0; c < kNumCoils; ++c) {
      const int coil = channels[static_cast<size_t>(c)].coil;
      if (coil >= 0 && coil != c) elsewhere.push_back(c);
    }
    for (int c : elsewhere) {
      const int coil = channels[static_cast<size_t>(c)].coil;
      if (coil > c && channels[static_cast<size_t>(coil)].coil == c) {
        text += fmt::format(
            "numbering: channels {} and {} drive each other's coils: swap their cables, or their angles in the rig file\n",
            c + 1, coil + 1);
      } else if (!(coil < c && channels[static_cast<size_t>(coil)].coil == c)) {
        text += fmt::format(
            "numbering: channel {} drives {}: put its cable on that coil's connector, or change the rig file\n", c + 1,
            coilName(rig, coil));
      }
    }
    for (int c = 0; c < kNumCoils; ++c) {
      if (channels[static_cast<size_t>(c)].coil < 0 && channels[static_cast<size_t>(c)].measured) {
        text += fmt::format(
            "numbering: channel {} could not be placed: is its coil connected, the droplet free to move, the current high "
            "enough?\n",
            c + 1);
      }
    }
  }
  if (!polarity_consistent) {
    text +=
        "polarity: the pairs contradict one another (a disturbance, or too weak a pulse): run the check again, "
        "perhaps with a larger current\n";
  }
  for (int c = 0; c < kNumCoils; ++c) {
    if (channels[static_cast<size_t>(c)].polarity == Polarity::kInverted) {
      const int coil = channels[static_cast<size_t>(c)].coil;
      text += fmt::format(
          "polarity: the coil on channel {}{} is wired the other way round from the others: swap its two wires\n",
          c + 1, coil >= 0 ? fmt::format(" ({})", coilName(rig, coil)) : std::string());
    }
  }
  text += passed() ? "check passed: every channel drives the coil the rig file says, all wired alike\n"
                   : "check failed: do not close the loop on this rig until the check passes\n";
  return text;
}

CoilCheck::CoilCheck(const Rig& rig, const FieldMap& map, const CoilCheckSettings& settings)
    : rig_(rig),
      settings_(settings),
      actuation_(map, rig.droplet.forceCoefficient()),
      pulse_cycles_(std::lround(settings.pulse_s / rig.cycle_s)),
      rest_cycles_(std::lround(settings.rest_s / rig.cycle_s)),
      cycles_(rest_cycles_ + kSlots * (pulse_cycles_ + rest_cycles_)) {
  const auto require = [](bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument("CoilCheckSettings: " + what);
  };
  require(settings.current_a > 0.0 && settings.current_a <= rig.coils.max_current_a,
          fmt::format("the pulses' current must lie in (0, {:.3f}] A, the rig's limit; got {:.3f} A",
                      rig.coils.max_current_a, settings.current_a));
  require(pulse_cycles_ >= 1, "a pulse must last at least one cycle");
  require(settings.min_rest_frames >= 2, "a rest line needs at least two frames");
  require(settings.settle_s >= 0.0 && settings.settle_s < settings.rest_s &&
              (settings.rest_s - settings.settle_s) / rig.cycle_s >= settings.min_rest_frames,
          "a rest must leave at least min_rest_frames cycles after its settling");
  require(settings.min_motion_m > 0.0, "min_motion_m must be positive");
  require(settings.target_motion_m >= settings.min_motion_m, "target_motion_m must be at least min_motion_m");
  require(settings.min_cosine > 0.0 && settings.min_cosine < 1.0, "min_cosine must lie in (0, 1)");
  require(settings.min_pair_cosine > 0.0 && settings.min_pair_cosine < 1.0, "min_pair_cosine must lie in (0, 1)");
  seen_.reserve(static_cast<std::size_t>(cycles_));
  pairs_.reserve(static_cast<std::size_t>(kPairs));
  reset();
  command_.status = control::SolveStatus::kOk;
}

void CoilCheck::reset() {
  seen_.clear();
  dead_.fill(false);
  planned_ = false;
  mobility_ = 0.0;
  pairs_.clear();
  for (int c = 0; c < kNumCoils; ++c) coil_of_[static_cast<size_t>(c)] = c;
  placed_.fill(false);
  for (int s = 0; s < kSlots; ++s) {
    Slot& slot = slots_[static_cast<size_t>(s)];
    slot = Slot{};
    if (s < kSinglePulses) {
      slot.kind = SlotKind::kSingle;
      slot.index = s;
    } else {
      const int k = s - kSinglePulses;
      slot.kind = k % 3 == 0 ? SlotKind::kBack : k % 3 == 1 ? SlotKind::kAlike : SlotKind::kOpposite;
      slot.index = k / 3;
    }
  }
}

long CoilCheck::slotOfCycle(long cycle) const {
  if (cycle < rest_cycles_) return -1;
  return (cycle - rest_cycles_) / (pulse_cycles_ + rest_cycles_);
}

double CoilCheck::slotStartS(int slot) const {
  return static_cast<double>(rest_cycles_ + static_cast<long>(slot) * (pulse_cycles_ + rest_cycles_)) * rig_.cycle_s;
}

double CoilCheck::midPulseS(int slot) const {
  return slotStartS(slot) + 0.5 * static_cast<double>(slots_[static_cast<size_t>(slot)].pulse_cycles) * rig_.cycle_s;
}

RestLine CoilCheck::restBefore(int slot) const {
  // The rest before a slot lasts at least rest_s (a pulse may end before its window does).
  const double end = slotStartS(slot);
  return fitRestLine(seen_, end - settings_.rest_s + settings_.settle_s, end);
}

bool CoilCheck::positionBefore(int slot, Vec2& position) const {
  const RestLine line = restBefore(slot);
  if (line.frames < settings_.min_rest_frames) return false;
  position = line.positionAt(slotStartS(slot));
  return true;
}

long CoilCheck::cyclesFor(const Vec2& force, double distance_m) const {
  const double speed = mobility() * force.norm();
  if (!(speed > 0.0)) return 0;
  const long cycles = std::lround(distance_m / speed / rig_.cycle_s);
  return std::clamp(cycles, 1L, pulse_cycles_);
}

double CoilCheck::mobility() const {
  // Until a pulse has been measured, the rig file's drag says how fast the droplet moves.
  return mobility_ > 0.0 ? mobility_ : 1.0 / rig_.droplet.drag_n_s_per_m;
}

void CoilCheck::decide(int index) {
  Slot& slot = slots_[static_cast<size_t>(index)];
  slot.decided = true;
  slot.currents.setZero();
  slot.pulse_cycles = 0;
  const double i = settings_.current_a;
  Vec2 at = Vec2::Zero();
  const bool seen = positionBefore(index, at);
  slot.from = at;
  if (slot.kind == SlotKind::kSingle) {
    // Ramped up to the settings' current: however hard this channel's coil pulls here, and
    // however hard the floor holds the droplet, the pulse ends once it has moved.
    CoilCheckReport so_far;
    findNumbering(so_far);
    mobility_ = so_far.mobility_m_per_n_s;
    slot.currents(slot.index) = i;
    slot.ramped = true;
    slot.pulse_cycles = seen ? pulse_cycles_ : 0;
    slot.stop_motion_m = settings_.target_motion_m;
    return;
  }
  if (!planned_) {
    CoilCheckReport numbering;
    findNumbering(numbering);
    planPairs(numbering);
  }
  if (!seen || mobility_ <= 0.0) return;
  if (slot.kind == SlotKind::kBack) {
    // One placed coil alone, the one whose pull points closest to the centre, as strong as the
    // rig allows: its pull does not depend on any coil's polarity.
    const Vec2 home = -at;
    if (home.norm() < kBackWithinTargets * settings_.target_motion_m) return;
    const double strongest = rig_.coils.max_current_a;
    std::array<Vec2, kNumCoils> pulls{};
    for (int c = 0; c < kNumCoils; ++c) {
      if (!placed_[static_cast<size_t>(c)] || dead_[static_cast<size_t>(c)]) continue;
      Currents one = Currents::Zero();
      one(c) = strongest;
      pulls[static_cast<size_t>(c)] = force(at, one, coil_of_);
    }
    double cosine = 0.0;
    const int channel = closestDirection(home, pulls, cosine);
    if (channel < 0 || cosine < settings_.min_cosine) return;
    slot.currents(channel) = strongest;
    slot.pulse_cycles = cyclesFor(pulls[static_cast<size_t>(channel)], kBackFraction * home.norm());
    slot.stop_motion_m = kBackFraction * home.norm();
    return;
  }
  if (slot.index >= static_cast<int>(pairs_.size())) return;
  const auto [a, b] = pairs_[static_cast<size_t>(slot.index)];
  slot.pulse_cycles = pulse_cycles_;
  slot.stop_motion_m = settings_.target_motion_m;
  if (slot.kind == SlotKind::kOpposite) {
    // The currents of its pulse with equal signs, b's turned round: their difference is then
    // the cross term's alone (and the negative of the prediction when one coil is reversed).
    slot.currents = slots_[static_cast<size_t>(index) - 1].currents;
    slot.currents(b) = -slot.currents(b);
    slot.ramped = true;
    return;
  }
  // Ramped as a single pulse is: each of the two pulses moves the droplet target_motion_m, or
  // less when the window ends first.
  slot.currents(a) = i;
  slot.currents(b) = i;
  slot.ramped = true;
}

const control::Command& CoilCheck::step(const Estimate&, double t_s) {
  const long cycle = std::lround(t_s / rig_.cycle_s);
  const long slot = slotOfCycle(cycle);
  command_.currents.setZero();
  if (slot >= 0 && slot < kSlots) {
    if (!slots_[static_cast<size_t>(slot)].decided) decide(static_cast<int>(slot));
    Slot& s = slots_[static_cast<size_t>(slot)];
    const long into = cycle - rest_cycles_ - slot * (pulse_cycles_ + rest_cycles_);
    if (into < s.pulse_cycles) {
      const bool moved_far_enough = into > 0 && !seen_.empty() &&
                                    seen_.back().t_s >= slotStartS(static_cast<int>(slot)) &&
                                    (seen_.back().position - s.from).norm() >= s.stop_motion_m;
      if (moved_far_enough) {
        s.pulse_cycles = into;
      } else {
        s.last_share = shareAt(s, into);
        command_.currents = s.currents * s.last_share;
        s.full_strength_s += s.last_share * s.last_share * rig_.cycle_s;
      }
    }
  }
  return command_;
}

double CoilCheck::shareAt(const Slot& slot, long into) const {
  if (!slot.ramped) return 1.0;
  const double ramp_cycles = kRampShare * static_cast<double>(pulse_cycles_);
  return std::min(1.0, static_cast<double>(into + 1) / ramp_cycles);
}

void CoilCheck::takeOutCoil(int coil) {
  if (coil >= 0 && coil < kNumCoils) dead_[static_cast<size_t>(coil)] = true;
}

void CoilCheck::onCycle(const CycleReport& report) {
  const estimation::Observation& seen = report.seen;
  // A frame seen again (a camera that has not delivered a new one) adds nothing.
  if (seen.lost || (!seen_.empty() && seen.t_s <= seen_.back().t_s)) return;
  if (seen_.size() < seen_.capacity()) seen_.push_back(TimedPosition{seen.t_s, seen.droplet_position});
}

Vec2 CoilCheck::force(const Vec2& p, const Currents& channel_currents,
                      const std::array<int, kNumCoils>& coil_of) const {
  Currents coil_currents = Currents::Zero();
  for (int c = 0; c < kNumCoils; ++c) coil_currents(coil_of[static_cast<size_t>(c)]) += channel_currents(c);
  actuation_.evaluate(p, coil_currents, 0, data_);
  return data_.force;
}

void CoilCheck::findNumbering(CoilCheckReport& report) const {
  std::array<int, kNumCoils> identity{};
  for (int c = 0; c < kNumCoils; ++c) identity[static_cast<size_t>(c)] = c;
  std::array<std::array<double, kNumCoils>, kNumCoils> cosine{};
  std::array<std::array<double, kNumCoils>, kNumCoils> pull_n{};
  std::array<bool, kNumCoils> moved{};
  for (int c = 0; c < kNumCoils; ++c) {
    ChannelFinding& f = report.channels[static_cast<size_t>(c)];
    f.dead = dead_[static_cast<size_t>(c)];
    const Slot& slot = slots_[static_cast<size_t>(c)];
    const RestLine before = restBefore(c);
    const RestLine after = restBefore(c + 1);
    if (f.dead || !slot.decided || before.frames < settings_.min_rest_frames ||
        after.frames < settings_.min_rest_frames) {
      continue;
    }
    f.measured = true;
    f.pulse_a = slot.currents(c) * slot.last_share;
    const Vec2 motion = pulseMotion(before, after, midPulseS(c));
    f.motion_m = motion.norm();
    if (f.motion_m < settings_.min_motion_m) continue;
    f.moved = true;
    moved[static_cast<size_t>(c)] = true;
    // Each coil at the pulse's current: the channel's coil is one that pulls this way.
    const Vec2 start = before.positionAt(slotStartS(c));
    for (int coil = 0; coil < kNumCoils; ++coil) {
      Currents one = Currents::Zero();
      one(coil) = slot.currents(c);
      const Vec2 pull = force(start, one, identity);
      pull_n[static_cast<size_t>(c)][static_cast<size_t>(coil)] = pull.norm();
      cosine[static_cast<size_t>(c)][static_cast<size_t>(coil)] =
          pull.norm() > 0.0 ? motion.dot(pull) / (f.motion_m * pull.norm()) : -1.0;
    }
  }
  const std::array<int, kNumCoils> assigned = assignCoils(cosine, moved);
  std::array<double, kNumCoils> mobilities{};
  std::size_t measured = 0;
  for (int c = 0; c < kNumCoils; ++c) {
    if (!moved[static_cast<size_t>(c)]) continue;
    ChannelFinding& f = report.channels[static_cast<size_t>(c)];
    const int coil = assigned[static_cast<size_t>(c)];
    f.cosine = cosine[static_cast<size_t>(c)][static_cast<size_t>(coil)];
    if (f.cosine < settings_.min_cosine) continue;
    f.coil = coil;
    const double pull = pull_n[static_cast<size_t>(c)][static_cast<size_t>(coil)];
    const double impulse_s = slots_[static_cast<size_t>(c)].full_strength_s;
    if (pull > 0.0 && impulse_s > 0.0) mobilities[measured++] = f.motion_m / (pull * impulse_s);
  }
  // The median: one channel pulled off its line by a disturbance does not set the others' pulses.
  for (std::size_t k = 1; k < measured; ++k) {
    for (std::size_t j = k; j > 0 && mobilities[j - 1] > mobilities[j]; --j)
      std::swap(mobilities[j - 1], mobilities[j]);
  }
  if (measured > 0) report.mobility_m_per_n_s = mobilities[measured / 2];
}

void CoilCheck::planPairs(const CoilCheckReport& numbering) {
  planned_ = true;
  mobility_ = numbering.mobility_m_per_n_s;
  for (int c = 0; c < kNumCoils; ++c) {
    const int coil = numbering.channels[static_cast<size_t>(c)].coil;
    int claims = 0;
    for (const ChannelFinding& other : numbering.channels) claims += other.coil == coil ? 1 : 0;
    placed_[static_cast<size_t>(c)] = coil >= 0 && claims == 1;
    coil_of_[static_cast<size_t>(c)] = placed_[static_cast<size_t>(c)] ? coil : c;
  }
  // Chosen for the dish's centre, where the pulses back bring the droplet before each pair.
  const Vec2 at = Vec2::Zero();
  std::array<std::array<double, kNumCoils>, kNumCoils> strength{};
  const double i = settings_.current_a;
  for (int a = 0; a < kNumCoils; ++a) {
    for (int b = a + 1; b < kNumCoils; ++b) {
      Currents alike = Currents::Zero();
      alike(a) = i;
      alike(b) = i;
      Currents opposite = alike;
      opposite(b) = -i;
      Currents only_a = Currents::Zero();
      only_a(a) = i;
      Currents only_b = Currents::Zero();
      only_b(b) = i;
      const double single = 0.5 * (force(at, only_a, coil_of_).norm() + force(at, only_b, coil_of_).norm());
      const double difference = (force(at, alike, coil_of_) - force(at, opposite, coil_of_)).norm();
      strength[static_cast<size_t>(a)][static_cast<size_t>(b)] = single > 0.0 ? difference / single : 0.0;
      strength[static_cast<size_t>(b)][static_cast<size_t>(a)] =
          strength[static_cast<size_t>(a)][static_cast<size_t>(b)];
    }
  }
  pairs_ = choosePairs(strength, placed_, kPairs);
}

CoilCheckReport CoilCheck::report() const {
  CoilCheckReport report;
  findNumbering(report);
  // Complete once the last rest's fitted part has been seen.
  report.complete = planned_ && restBefore(kSlots).frames >= settings_.min_rest_frames;
  std::vector<PairVerdict> verdicts;
  for (std::size_t j = 0; j < pairs_.size(); ++j) {
    const int alike = kSinglePulses + 3 * static_cast<int>(j) + 1;
    const int opposite = alike + 1;
    PairFinding p;
    p.a = pairs_[j].first;
    p.b = pairs_[j].second;
    const Slot& sa = slots_[static_cast<size_t>(alike)];
    const Slot& so = slots_[static_cast<size_t>(opposite)];
    const RestLine r0 = restBefore(alike);
    const RestLine r1 = restBefore(opposite);
    const RestLine r2 = restBefore(opposite + 1);
    const int need = settings_.min_rest_frames;
    if (sa.pulse_cycles > 0 && so.pulse_cycles > 0 && r0.frames >= need && r1.frames >= need && r2.frames >= need) {
      p.observed_m = pulseMotion(r0, r1, midPulseS(alike)) - pulseMotion(r1, r2, midPulseS(opposite));
      // Each pulse ends when it has moved the droplet as far as it is meant to, and on a floor
      // that pins the droplet how far it goes is not proportional to the pull: the prediction
      // takes the directions of the two pulls, wired alike, at the observed lengths.
      const Vec2 alike_pull = force(r0.positionAt(slotStartS(alike)), sa.currents, coil_of_);
      const Vec2 opposite_pull = force(r1.positionAt(slotStartS(opposite)), so.currents, coil_of_);
      const Vec2 alike_motion = pulseMotion(r0, r1, midPulseS(alike));
      const Vec2 opposite_motion = pulseMotion(r1, r2, midPulseS(opposite));
      p.predicted_m =
          alike_motion.norm() * alike_pull.normalized() - opposite_motion.norm() * opposite_pull.normalized();
      const double lengths = p.observed_m.norm() * p.predicted_m.norm();
      p.cosine = lengths > 0.0 ? p.observed_m.dot(p.predicted_m) / lengths : 0.0;
      if (p.observed_m.norm() >= settings_.min_motion_m && std::abs(p.cosine) >= settings_.min_pair_cosine) {
        p.relative = p.cosine > 0.0 ? 1 : -1;
      }
    }
    verdicts.push_back(PairVerdict{p.a, p.b, p.relative});
    report.pairs.push_back(p);
  }
  const PolaritySolution polarity = solvePolarity(verdicts);
  report.polarity_consistent = polarity.consistent;
  for (int c = 0; c < kNumCoils; ++c)
    report.channels[static_cast<size_t>(c)].polarity = polarity.channel[static_cast<size_t>(c)];
  return report;
}

}  // namespace ferro::hardware
