#pragma once
// A board for the firmware on the host: coils that carry what they are driven with (a coil can
// be given an ADC reading of its own), power-stage fault lines the test sets, and the octets
// the firmware sends, kept for the test to parse.

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "ferro_dsp/device.h"

namespace ferro::firmware::testing {

struct FakeBoard {
  std::array<std::int16_t, FERRO_DSP_NUM_COILS> driven{};
  /// A reading that replaces the ADC's for a coil (a short, a broken sense line).
  std::array<std::optional<std::int16_t>, FERRO_DSP_NUM_COILS> adc_override{};
  std::uint16_t power_faults = 0;
  std::vector<unsigned char> sent;
  int set_calls = 0;

  ferro_dsp_hal hal() {
    ferro_dsp_hal h{};
    h.context = this;
    h.set_current = [](void* c, unsigned int coil, std::int16_t ma) {
      auto* board = static_cast<FakeBoard*>(c);
      board->driven.at(coil) = ma;
      ++board->set_calls;
    };
    h.read_current = [](void* c, unsigned int coil) -> std::int16_t {
      const auto* board = static_cast<const FakeBoard*>(c);
      return board->adc_override.at(coil).value_or(board->driven.at(coil));
    };
    h.read_power_faults = [](void* c) -> std::uint16_t { return static_cast<const FakeBoard*>(c)->power_faults; };
    h.send = [](void* c, const unsigned char* octets, unsigned int size) {
      auto* board = static_cast<FakeBoard*>(c);
      board->sent.insert(board->sent.end(), octets, octets + size);
    };
    return h;
  }
};

/// 2.5 A limit, trip at 3 A, 100 ms watchdog: the paper rig's DSP.
inline ferro_dsp_config paperConfig() {
  ferro_dsp_config config{};
  config.limit_ma = 2500;
  config.trip_ma = 3000;
  config.watchdog_us = 100000;
  return config;
}

}  // namespace ferro::firmware::testing
