// The firmware's device logic (firmware/src/device.c) on a fake board: commands applied within
// the limit and answered with the ADC's readings, faults latched until a disabled command, the
// watchdog (also across a wrap of the microsecond counter), over-current and power faults.

#include <array>
#include <cstdint>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "ferro/hardware/coil_protocol.hpp"
#include "firmware/fake_board.hpp"

namespace ferro::firmware {
namespace {

using testing::FakeBoard;
using testing::paperConfig;
namespace protocol = hardware::protocol;

constexpr std::uint32_t kWatchdogUs = 100000;

class FirmwareDeviceTest : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_EQ(ferro_dsp_init(&device_, &config_, &hal_), FERRO_DSP_INIT_OK); }

  /// Sends a command frame (the host's encoder) and returns the replies it brought.
  std::vector<protocol::Reply> command(const std::array<std::int16_t, kNumCoils>& ma, bool enable,
                                       std::uint32_t now_us) {
    protocol::Command c;
    c.seq = ++seq_;
    c.enable = enable;
    for (int i = 0; i < kNumCoils; ++i) c.current_ma[static_cast<size_t>(i)] = ma[static_cast<size_t>(i)];
    std::array<std::uint8_t, protocol::kCommandFrameSize> frame{};
    protocol::encode(c, frame.data());
    int handled = 0;
    for (std::uint8_t octet : frame) handled += ferro_dsp_receive(&device_, octet, now_us);
    EXPECT_EQ(handled, 1);
    return replies();
  }
  std::vector<protocol::Reply> replies() {
    protocol::Parser parser;
    parser.feed(board_.sent.data(), board_.sent.size());
    board_.sent.clear();
    std::vector<protocol::Reply> out;
    protocol::Command ignored;
    protocol::Reply r;
    while (parser.next(ignored, r) == protocol::Parser::Kind::kReply) out.push_back(r);
    EXPECT_EQ(parser.rejectedFrames(), 0u);
    return out;
  }
  bool coilsAtZero() const {
    for (std::int16_t ma : board_.driven) {
      if (ma != 0) return false;
    }
    return true;
  }

  FakeBoard board_;
  ferro_dsp_hal hal_ = board_.hal();
  ferro_dsp_config config_ = paperConfig();
  ferro_dsp_device device_{};
  std::uint16_t seq_ = 0;
};

TEST_F(FirmwareDeviceTest, InitRefusesConfigurationsThatCannotWork) {
  FakeBoard board;
  const ferro_dsp_hal hal = board.hal();
  ferro_dsp_device device{};
  ferro_dsp_config c = paperConfig();
  c.limit_ma = 0;
  EXPECT_EQ(ferro_dsp_init(&device, &c, &hal), FERRO_DSP_INIT_BAD_LIMIT);
  c = paperConfig();
  c.trip_ma = 2499;
  EXPECT_EQ(ferro_dsp_init(&device, &c, &hal), FERRO_DSP_INIT_BAD_TRIP);
  c = paperConfig();
  c.watchdog_us = 0;
  EXPECT_EQ(ferro_dsp_init(&device, &c, &hal), FERRO_DSP_INIT_BAD_WATCHDOG);
  c = paperConfig();
  for (int missing = 0; missing < 3; ++missing) {
    ferro_dsp_hal h = hal;
    if (missing == 0) h.set_current = nullptr;
    if (missing == 1) h.read_current = nullptr;
    if (missing == 2) h.send = nullptr;
    EXPECT_EQ(ferro_dsp_init(&device, &c, &h), FERRO_DSP_INIT_MISSING_CALLBACK) << missing;
  }
  ferro_dsp_hal no_power_lines = hal;
  no_power_lines.read_power_faults = nullptr;
  EXPECT_EQ(ferro_dsp_init(&device, &c, &no_power_lines), FERRO_DSP_INIT_OK);
}

TEST_F(FirmwareDeviceTest, InitZeroesEveryCoil) {
  FakeBoard board;
  board.driven = {7, 7, 7, 7, 7};
  const ferro_dsp_hal hal = board.hal();
  ferro_dsp_device device{};
  ASSERT_EQ(ferro_dsp_init(&device, &config_, &hal), FERRO_DSP_INIT_OK);
  EXPECT_EQ(board.driven, (std::array<std::int16_t, kNumCoils>{}));
  EXPECT_FALSE(device.enabled);
}

TEST_F(FirmwareDeviceTest, ACommandIsDrivenAndAnsweredWithWhatTheAdcReads) {
  board_.adc_override[2] = 17;  // coil 3's sense reads something else: the reply says so
  const auto r = command({1000, -500, 0, 2500, -2500}, true, 1000);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(board_.driven, (std::array<std::int16_t, kNumCoils>{1000, -500, 0, 2500, -2500}));
  EXPECT_EQ(r[0].ack_seq, seq_);
  EXPECT_EQ(r[0].seq, 1);
  EXPECT_EQ(r[0].measured_ma, (protocol::CoilMilliamps{1000, -500, 17, 2500, -2500}));
  EXPECT_EQ(r[0].faults, 0);
  EXPECT_TRUE(device_.enabled);
  const auto second = command({0, 0, 0, 0, 0}, true, 2000);
  ASSERT_EQ(second.size(), 1u);
  EXPECT_EQ(second[0].seq, 2) << "the DSP counts its replies";
  EXPECT_EQ(device_.commands, 2u);
  EXPECT_EQ(device_.replies, 2u);
}

TEST_F(FirmwareDeviceTest, ACommandBeyondTheLimitLatchesUntilADisabledCommand) {
  command({1000, 0, 0, 0, 0}, true, 0);
  auto r = command({0, 0, 2501, 0, 0}, true, 1000);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].faults, FERRO_DSP_FAULT_COMMAND_LIMIT);
  EXPECT_TRUE(coilsAtZero());
  EXPECT_EQ(r[0].measured_ma, protocol::CoilMilliamps{});
  r = command({1000, 0, 0, 0, 0}, true, 2000);  // latched: stays at zero
  EXPECT_EQ(r[0].faults, FERRO_DSP_FAULT_COMMAND_LIMIT);
  EXPECT_TRUE(coilsAtZero());
  r = command({1000, 0, 0, 0, 0}, false, 3000);  // disabled: clears, drives nothing
  EXPECT_EQ(r[0].faults, 0);
  EXPECT_TRUE(coilsAtZero());
  r = command({1000, 0, 0, 0, 0}, true, 4000);
  EXPECT_EQ(r[0].faults, 0);
  EXPECT_EQ(board_.driven[0], 1000);
  // The most negative value on the wire is beyond any limit, not a negative magnitude.
  r = command({std::numeric_limits<std::int16_t>::min(), 0, 0, 0, 0}, true, 5000);
  EXPECT_EQ(r[0].faults, FERRO_DSP_FAULT_COMMAND_LIMIT);
}

TEST_F(FirmwareDeviceTest, TheLimitItselfIsAllowed) {
  const auto r = command({2500, -2500, 2500, -2500, 2500}, true, 0);
  EXPECT_EQ(r[0].faults, 0);
  EXPECT_EQ(board_.driven[1], -2500);
}

TEST_F(FirmwareDeviceTest, TheWatchdogZeroesTheCoilsWhenCommandsStop) {
  command({1000, 0, 0, 0, 0}, true, 50);
  std::uint32_t deadline = 0;
  ASSERT_TRUE(ferro_dsp_watchdog_deadline(&device_, &deadline));
  EXPECT_EQ(deadline, 50 + kWatchdogUs);
  ferro_dsp_tick(&device_, 50 + kWatchdogUs);
  EXPECT_EQ(board_.driven[0], 1000) << "exactly the timeout is still in time";
  ferro_dsp_tick(&device_, 51 + kWatchdogUs);
  EXPECT_TRUE(coilsAtZero());
  EXPECT_FALSE(device_.enabled);
  EXPECT_EQ(device_.faults, FERRO_DSP_FAULT_WATCHDOG);
  EXPECT_EQ(device_.watchdog_trips, 1u);
  EXPECT_FALSE(ferro_dsp_watchdog_deadline(&device_, &deadline));
  EXPECT_TRUE(board_.sent.empty()) << "the tick sends nothing; the next reply tells";
  auto r = command({1000, 0, 0, 0, 0}, true, 200000);
  EXPECT_EQ(r[0].faults, FERRO_DSP_FAULT_WATCHDOG);
  EXPECT_TRUE(coilsAtZero());
  r = command({0, 0, 0, 0, 0}, false, 210000);
  EXPECT_EQ(r[0].faults, 0);
  ferro_dsp_tick(&device_, 900000);  // disabled: no watchdog
  EXPECT_EQ(device_.watchdog_trips, 1u);
}

TEST_F(FirmwareDeviceTest, TheWatchdogCountsAcrossAWrapOfTheClock) {
  const std::uint32_t before_wrap = 0xFFFFFF00u;
  command({0, 700, 0, 0, 0}, true, before_wrap);
  ferro_dsp_tick(&device_, 0x00000100u);  // 512 us later, past the wrap
  EXPECT_EQ(board_.driven[1], 700);
  EXPECT_EQ(device_.faults, 0);
  ferro_dsp_tick(&device_, before_wrap + kWatchdogUs + 1);  // wraps too
  EXPECT_EQ(device_.faults, FERRO_DSP_FAULT_WATCHDOG);
  EXPECT_TRUE(coilsAtZero());
}

TEST_F(FirmwareDeviceTest, AnOverCurrentLatchesAndZeroesTheCoils) {
  command({2000, 0, 0, 0, 0}, true, 0);
  board_.adc_override[0] = 3000;  // at the trip level: still fine
  ferro_dsp_tick(&device_, 10);
  EXPECT_EQ(device_.faults, 0);
  board_.adc_override[0] = -3001;
  ferro_dsp_tick(&device_, 20);
  EXPECT_EQ(device_.faults, FERRO_DSP_FAULT_OVER_CURRENT);
  EXPECT_TRUE(coilsAtZero());
  board_.adc_override[0].reset();
  const auto r = command({2000, 0, 0, 0, 0}, true, 30);
  EXPECT_EQ(r[0].faults, FERRO_DSP_FAULT_OVER_CURRENT);
  EXPECT_TRUE(coilsAtZero());
}

TEST_F(FirmwareDeviceTest, AnOverCurrentRightAfterACommandIsInItsReply) {
  board_.adc_override[4] = 3500;
  const auto r = command({0, 0, 0, 0, 2000}, true, 0);
  EXPECT_EQ(r[0].faults, FERRO_DSP_FAULT_OVER_CURRENT);
  EXPECT_TRUE(coilsAtZero());
}

TEST_F(FirmwareDeviceTest, APowerStageFaultThatStaysCannotBeCleared) {
  command({500, 0, 0, 0, 0}, true, 0);
  board_.power_faults = FERRO_DSP_FAULT_OVER_TEMPERATURE | 0x0100;  // an unknown line is ignored
  ferro_dsp_tick(&device_, 10);
  EXPECT_EQ(device_.faults, FERRO_DSP_FAULT_OVER_TEMPERATURE);
  EXPECT_TRUE(coilsAtZero());
  auto r = command({0, 0, 0, 0, 0}, false, 20);  // clears the latch, but the line is still set
  EXPECT_EQ(r[0].faults, FERRO_DSP_FAULT_OVER_TEMPERATURE);
  board_.power_faults = 0;
  r = command({0, 0, 0, 0, 0}, false, 30);
  EXPECT_EQ(r[0].faults, 0);
  board_.power_faults = FERRO_DSP_FAULT_SUPPLY;
  r = command({800, 0, 0, 0, 0}, true, 40);
  EXPECT_EQ(r[0].faults, FERRO_DSP_FAULT_SUPPLY);
  EXPECT_TRUE(coilsAtZero());
}

TEST_F(FirmwareDeviceTest, InvalidFramesGetNoReplyAndChangeNothing) {
  command({1200, 0, 0, 0, 0}, true, 0);
  protocol::Command c;
  c.seq = 99;
  c.enable = true;
  c.current_ma = {2000, 2000, 2000, 2000, 2000};
  std::array<std::uint8_t, protocol::kCommandFrameSize> frame{};
  protocol::encode(c, frame.data());
  frame[9] ^= 0x40;  // one octet of the payload damaged
  for (std::uint8_t octet : frame) EXPECT_EQ(ferro_dsp_receive(&device_, octet, 10), 0);
  EXPECT_TRUE(board_.sent.empty());
  EXPECT_EQ(board_.driven[0], 1200);
  EXPECT_EQ(device_.commands, 1u);
  EXPECT_EQ(device_.parser.rejected_frames, 1u);
}

TEST_F(FirmwareDeviceTest, EveryValidCommandGetsExactlyOneReplyInOrder) {
  for (int k = 0; k < 300; ++k) {
    const auto r = command({static_cast<std::int16_t>(k), 0, 0, 0, static_cast<std::int16_t>(-k)}, k % 3 != 0,
                           static_cast<std::uint32_t>(k) * 20000u);
    ASSERT_EQ(r.size(), 1u) << k;
    EXPECT_EQ(r[0].ack_seq, seq_);
    EXPECT_EQ(r[0].measured_ma[4], k % 3 != 0 ? -k : 0);
  }
  EXPECT_EQ(device_.replies, 300u);
  EXPECT_EQ(device_.last_command.seq, seq_);
  EXPECT_TRUE(device_.has_command);
}

}  // namespace
}  // namespace ferro::firmware
