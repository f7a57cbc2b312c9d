#pragma once
// The bring-up check of a rig's coils (`ferro check-rig`, docs/bring-up.md): with the droplet in
// view, pulse each driver channel in turn and see where the droplet goes, to tell whether the
// channels drive the coils the rig file says, and whether any coil is wired the other way round.
//
// It runs inside the rig loop as its controller (the schedule of pulses) and its observer (the
// droplet positions the tracker saw), so that every interlock of a run holds: a droplet out of
// view, the dish's edge, a dead link, a DSP fault, a stop signal, a coil measuring nothing.
//
//   rest | pulse 1 | rest | ... | pulse 5 | rest                      numbering: each channel alone at +I
//        | back | rest | pair (+I, +I) | rest | pair (+I, -I) | rest   polarity: five pairs, each after the
//                                                                     droplet is brought back towards the centre
//
// Numbering: a channel's pulse moves the droplet towards the coil it drives; the coil of the rig
// file whose predicted pull at the droplet (the rig's field map) points closest to the motion is
// that channel's. Polarity (coil_check_analysis.hpp): for a pair of channels the motion with
// equal signs minus the motion with opposite signs points along the predicted difference when
// their coils are wired alike and against it when one is reversed. The pairs are chosen after
// the numbering, where the droplet then is, as those whose predicted difference is largest.
//
// A real droplet's contact line pins it to the floor (docs/plant.md): it does not move at all
// until the pull passes a threshold nobody knows beforehand, and then it slips. So a single pulse
// ramps its current up from zero and ends as soon as the tracked droplet has moved
// target_motion_m: it is as strong as this coil needs here and no stronger, whichever coil the
// channel drives. Every pulse ends once it has moved the droplet as far as it is meant to.
//
// The pull grows as the droplet nears a coil: left to themselves the pulses would carry the
// droplet out of the camera's view. So each pair pulse is ramped and ended as a single one is, a
// pair's polarity is read from the directions of its two motions (their lengths depend on how
// the floor holds the droplet, their directions on the pulls), and before each pair one coil
// alone, as strong as the rig allows — its pull does not depend on any polarity — brings the
// droplet back towards the dish's centre, where the pairs were chosen; how long that pulse needs
// the first phase tells, by how fast the droplet moved per newton of predicted pull (its
// mobility).

#include <array>
#include <string>
#include <utility>
#include <vector>

#include "ferro/control/controller.hpp"
#include "ferro/hardware/coil_check_analysis.hpp"
#include "ferro/hardware/rig_loop.hpp"
#include "ferro/model/actuation.hpp"
#include "ferro/model/field_map.hpp"
#include "ferro/model/rig.hpp"

namespace ferro::hardware {

struct CoilCheckSettings {
  /// The pulses' largest current [A] (a single pulse ramps up to it over pulse_s; a pair pulse
  /// that would move the droplet too far at it is weaker): 1.5 A moves the droplet ≈ 2 mm in
  /// half a second near the paper rig's centre (CoilCheckTest), ten times the ≈ 0.2 mm its
  /// disturbances move it over that time.
  double current_a = 1.5;
  double pulse_s = 0.5;
  /// Coils off between pulses; the first settle_s of each rest are left out of its line, while
  /// the droplet comes to rest and the coils' current decays.
  double rest_s = 0.6;
  double settle_s = 0.2;
  /// A pulse that moves the droplet less than this has not moved it [m].
  double min_motion_m = 0.2e-3;
  /// A motion counts as towards a coil only within acos(min_cosine) of its pull (0.8: 37°, half
  /// the 72° between the paper rig's coils).
  double min_cosine = 0.8;
  /// A pair's difference tells its polarity when within acos(min_pair_cosine) of its prediction
  /// or of the opposite (0.5: 60°): the two wirings predict opposite directions.
  double min_pair_cosine = 0.5;
  /// A rest needs this many frames with the droplet for its line.
  int min_rest_frames = 4;
  /// How far the difference a pair shows is meant to be, and half the most a single or pair
  /// pulse may move the droplet [m]: several times what its disturbances move it over a pulse,
  /// a thirtieth of the camera's view.
  double target_motion_m = 1.5e-3;
};

/// What one driver channel did.
struct ChannelFinding {
  /// Its pulse ran, with the droplet seen in the rests before and after it.
  bool measured = false;
  /// Its pulse moved the droplet at least min_motion_m.
  bool moved = false;
  /// Its pulse moved the droplet by this much [m], and the motion's direction pointed closest
  /// to the pull of coil `coil` of the rig file (0-based; -1 when it did not move the droplet,
  /// or not clearly towards any coil) with this cosine.
  double motion_m = 0.0;
  int coil = -1;
  /// The current the pulse had ramped up to when it ended [A].
  double pulse_a = 0.0;
  double cosine = 0.0;
  /// The rig loop found it measuring no current (an open winding).
  bool dead = false;
  Polarity polarity = Polarity::kUnknown;
};

/// One pair of channels with equal and with opposite signs.
struct PairFinding {
  int a = 0;
  int b = 0;
  /// Observed (equal-sign motion minus opposite-sign motion), and predicted for coils wired
  /// alike from the pulses' predicted forces and durations and the measured mobility [m].
  Vec2 observed_m = Vec2::Zero();
  Vec2 predicted_m = Vec2::Zero();
  double cosine = 0.0;
  /// +1 alike, -1 one of them reversed, 0 not told.
  int relative = 0;
};

struct CoilCheckReport {
  std::array<ChannelFinding, kNumCoils> channels{};
  /// The droplet's speed per newton of predicted force, from the single pulses [m/(N s)]; on a
  /// floor that pins the droplet, less than 1/k_d (part of the pull only holds it against the
  /// floor);
  /// 0 when no channel was placed.
  double mobility_m_per_n_s = 0.0;
  std::vector<PairFinding> pairs;
  /// Both phases ran to their end.
  bool complete = false;
  bool polarity_consistent = true;
  /// Every channel drives the coil of its own number, and no coil is reversed.
  bool numberingMatches() const;
  bool polarityMatches() const;
  bool passed() const { return complete && numberingMatches() && polarityMatches(); }
  /// A line per channel and per pair, and what to do about a mismatch; `rig` names the coils.
  std::string describe(const Rig& rig) const;
};

class CoilCheck final : public control::Controller, public CycleObserver {
 public:
  /// `map` (the rig's field map: what the controllers plan on) must outlive the check. Throws
  /// std::invalid_argument for settings that cannot work on this rig (a current beyond its
  /// limit, a rest shorter than its settling).
  CoilCheck(const Rig& rig, const FieldMap& map, const CoilCheckSettings& settings);

  /// Cycles of the whole check on the rig's cycle.
  long cycles() const { return cycles_; }

  /// The schedule's currents at t_s, ending a pulse once the droplet (as last seen) has moved as
  /// far as the pulse is meant to. Plans the pairs once, when the first pair's slot begins (a
  /// few small allocations); every other step allocates nothing.
  const control::Command& step(const Estimate& estimate, double t_s) override;
  void reset() override;
  void takeOutCoil(int coil) override;
  std::string name() const override { return "coil-check"; }
  void onCycle(const CycleReport& report) override;

  /// What the check found in the cycles run so far (call it after the loop).
  CoilCheckReport report() const;

 private:
  enum class SlotKind { kSingle, kAlike, kOpposite, kBack };
  /// A slot of the schedule: a pulse of at most the settings' pulse_s, then a rest. Its pulse is
  /// decided when the slot begins.
  struct Slot {
    SlotKind kind = SlotKind::kSingle;
    /// The channel (single) or the pair's index (alike, opposite, back).
    int index = 0;
    bool decided = false;
    /// At full strength; a ramped pulse reaches them at the end of its window.
    Currents currents = Currents::Zero();
    bool ramped = false;
    /// Cycles the pulse lasts, or lasted when it ended early.
    long pulse_cycles = 0;
    /// The pulse ends once the droplet is this far from where it was as the slot began [m];
    /// `from` is that place.
    double stop_motion_m = 0.0;
    Vec2 from = Vec2::Zero();
    /// The integral of (current / full strength)^2 over the pulse [s]: the force is quadratic in
    /// the currents, so the full-strength force times this is the pulse's impulse.
    double full_strength_s = 0.0;
    /// Its currents' share of full strength in its last cycle.
    double last_share = 0.0;
  };
  static constexpr int kSinglePulses = kNumCoils;
  /// A spanning tree of four pairs and one more that checks it.
  static constexpr int kPairs = kNumCoils;
  static constexpr int kSlots = kSinglePulses + 3 * kPairs;

  long slotOfCycle(long cycle) const;
  double slotStartS(int slot) const;
  /// The line of the rest before a slot (after the one before it).
  RestLine restBefore(int slot) const;
  /// Where the droplet is as the slot begins, by the rest before it; false when unseen.
  bool positionBefore(int slot, Vec2& position) const;
  /// Decides the slot's pulse: its currents and how long.
  void decide(int slot);
  /// A pulse as long as the droplet needs to move distance_m under `force` at the measured
  /// mobility, within the slot's window.
  long cyclesFor(const Vec2& force, double distance_m) const;
  /// The droplet's speed per newton: measured by the single pulses so far, else the rig file's
  /// 1/k_d [m/(N s)].
  double mobility() const;
  /// The share of full strength the slot's pulse has `into` cycles after it began.
  double shareAt(const Slot& slot, long into) const;
  /// The numbering from the single pulses, and the mobility.
  void findNumbering(CoilCheckReport& report) const;
  void planPairs(const CoilCheckReport& numbering);
  Vec2 force(const Vec2& p, const Currents& channel_currents, const std::array<int, kNumCoils>& coil_of) const;
  double midPulseS(int slot) const;

  Rig rig_;
  CoilCheckSettings settings_;
  Actuation actuation_;
  long pulse_cycles_;
  long rest_cycles_;
  long cycles_;
  std::array<Slot, kSlots> slots_{};
  std::vector<TimedPosition> seen_;
  std::array<bool, kNumCoils> dead_{};
  bool planned_ = false;
  double mobility_ = 0.0;
  std::vector<std::pair<int, int>> pairs_;
  /// The coil each channel drives, as the numbering found (identity until then), and whether
  /// the numbering placed it.
  std::array<int, kNumCoils> coil_of_{};
  std::array<bool, kNumCoils> placed_{};
  control::Command command_;
  mutable ActuationData data_;
};

}  // namespace ferro::hardware
