// The serial protocol of docs/protocol.md: frames survive a round trip, every single corrupted
// byte is caught, and the parser finds valid frames among noise, split reads and wreckage.

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "ferro/hardware/coil_protocol.hpp"

namespace ferro::hardware::protocol {
namespace {

Command someCommand() {
  Command c;
  c.seq = 0xBEEF;
  c.current_ma = {2500, -2500, 0, 1234, -1};
  c.enable = true;
  return c;
}

Reply someReply() {
  Reply r;
  r.seq = 7;
  r.ack_seq = 0xBEEF;
  r.measured_ma = {2499, -2500, 3, 1230, 0};
  r.faults = kFaultOverCurrent | kFaultSupply;
  return r;
}

std::vector<std::uint8_t> bytesOf(const Command& c) {
  std::vector<std::uint8_t> b(kCommandFrameSize);
  EXPECT_EQ(encode(c, b.data()), kCommandFrameSize);
  return b;
}

std::vector<std::uint8_t> bytesOf(const Reply& r) {
  std::vector<std::uint8_t> b(kReplyFrameSize);
  EXPECT_EQ(encode(r, b.data()), kReplyFrameSize);
  return b;
}

/// Everything the parser accepts from `bytes`, in order.
std::vector<Parser::Kind> parse(Parser& parser, const std::vector<std::uint8_t>& bytes, Command* command = nullptr,
                                Reply* reply = nullptr) {
  parser.feed(bytes.data(), bytes.size());
  std::vector<Parser::Kind> kinds;
  Command c;
  Reply r;
  for (Parser::Kind k; (k = parser.next(c, r)) != Parser::Kind::kNone;) {
    kinds.push_back(k);
    if (command != nullptr && k == Parser::Kind::kCommand) *command = c;
    if (reply != nullptr && k == Parser::Kind::kReply) *reply = r;
  }
  return kinds;
}

TEST(CoilProtocolTest, CrcHasTheStandardCheckValue) {
  const char* text = "123456789";
  EXPECT_EQ(crc16(reinterpret_cast<const std::uint8_t*>(text), std::strlen(text)), 0x29B1);
}

// The example frames of docs/protocol.md, byte for byte.
TEST(CoilProtocolTest, FramesHaveTheDocumentedBytes) {
  Command command;
  command.seq = 1;
  command.current_ma = {1000, -500, 0, 2500, -2500};
  command.enable = true;
  EXPECT_EQ(bytesOf(command), (std::vector<std::uint8_t>{0xA5, 0x5A, 0x01, 0x00, 0x43, 0x0B, 0xE8, 0x03, 0x0C, 0xFE,
                                                         0x00, 0x00, 0xC4, 0x09, 0x3C, 0xF6, 0x01, 0xFE, 0x29}));
  Reply reply;
  reply.seq = 1;
  reply.ack_seq = 1;
  reply.measured_ma = {998, -501, 0, 2497, -2503};
  EXPECT_EQ(bytesOf(reply),
            (std::vector<std::uint8_t>{0xA5, 0x5A, 0x01, 0x00, 0x52, 0x0E, 0x01, 0x00, 0xE6, 0x03, 0x0B,
                                       0xFE, 0x00, 0x00, 0xC1, 0x09, 0x39, 0xF6, 0x00, 0x00, 0x01, 0xFB}));
  EXPECT_EQ(kCommandFrameSize, 19u);
  EXPECT_EQ(kReplyFrameSize, 22u);
}

TEST(CoilProtocolTest, CommandAndReplySurviveARoundTrip) {
  Parser parser;
  Command command;
  Reply reply;
  std::vector<std::uint8_t> both = bytesOf(someCommand());
  const std::vector<std::uint8_t> r = bytesOf(someReply());
  both.insert(both.end(), r.begin(), r.end());
  const auto kinds = parse(parser, both, &command, &reply);
  ASSERT_EQ(kinds, (std::vector<Parser::Kind>{Parser::Kind::kCommand, Parser::Kind::kReply}));
  EXPECT_EQ(command.seq, someCommand().seq);
  EXPECT_EQ(command.current_ma, someCommand().current_ma);
  EXPECT_TRUE(command.enable);
  EXPECT_EQ(reply.seq, someReply().seq);
  EXPECT_EQ(reply.ack_seq, someReply().ack_seq);
  EXPECT_EQ(reply.measured_ma, someReply().measured_ma);
  EXPECT_EQ(reply.faults, someReply().faults);
  EXPECT_EQ(parser.rejectedFrames(), 0u);
  EXPECT_EQ(parser.skippedBytes(), 0u);
}

TEST(CoilProtocolTest, EverySingleByteCorruptionIsRejected) {
  for (const std::vector<std::uint8_t>& good : {bytesOf(someCommand()), bytesOf(someReply())}) {
    for (std::size_t at = 0; at < good.size(); ++at) {
      for (int flip = 1; flip < 256; ++flip) {
        std::vector<std::uint8_t> bad = good;
        bad[at] ^= static_cast<std::uint8_t>(flip);
        Parser parser;
        ASSERT_TRUE(parse(parser, bad).empty()) << "byte " << at << " xor " << flip;
        // The next good frame behind the wreck is still found.
        ASSERT_EQ(parse(parser, good).size(), 1u) << "byte " << at << " xor " << flip;
      }
    }
  }
}

TEST(CoilProtocolTest, FramesAreFoundAmongNoiseAndSplitReads) {
  const std::vector<std::uint8_t> frame = bytesOf(someCommand());
  std::vector<std::uint8_t> stream = {0x00, kSync0, 0x13, kSync0, kSync1, 0xFF};
  stream.insert(stream.end(), frame.begin(), frame.end());
  stream.insert(stream.end(), frame.begin(), frame.begin() + 7);  // a frame cut short ...
  stream.insert(stream.end(), frame.begin(), frame.end());        // ... then a whole one
  Parser parser;
  int found = 0;
  Command c;
  Reply r;
  for (std::uint8_t byte : stream) {
    parser.feed(&byte, 1);
    while (parser.next(c, r) == Parser::Kind::kCommand) ++found;
  }
  EXPECT_EQ(found, 2);
  EXPECT_GE(parser.rejectedFrames(), 2u);
}

TEST(CoilProtocolTest, UnknownFlagOrFaultBitsAreRejectedEvenWithAGoodCrc) {
  std::vector<std::uint8_t> command = bytesOf(someCommand());
  command[kHeaderSize + 2 * kNumCoils] |= 0x80;
  const std::size_t crc_at = kHeaderSize + kCommandPayloadSize;
  const std::uint16_t crc = crc16(command.data() + 2, crc_at - 2);
  command[crc_at] = static_cast<std::uint8_t>(crc & 0xFF);
  command[crc_at + 1] = static_cast<std::uint8_t>(crc >> 8);
  Parser parser;
  EXPECT_TRUE(parse(parser, command).empty());

  Reply reply = someReply();
  reply.faults = 0x8000;
  EXPECT_TRUE(parse(parser, bytesOf(reply)).empty());
  EXPECT_EQ(parser.rejectedFrames(), 2u);
}

TEST(CoilProtocolTest, NoiseBeyondTheBufferIsDroppedAndParsingGoesOn) {
  Parser parser;
  const std::vector<std::uint8_t> noise(5000, 0x11);
  EXPECT_TRUE(parse(parser, noise).empty());
  EXPECT_EQ(parse(parser, bytesOf(someReply())).size(), 1u);
  EXPECT_EQ(parser.skippedBytes(), noise.size());
}

TEST(CoilProtocolTest, MilliampsAreRoundedAndNeverBeyondTheLimit) {
  Currents amps;
  amps << 1.2344, -1.2346, 3.0, -2.5004, std::numeric_limits<double>::quiet_NaN();
  const CoilMilliamps ma = toMilliamps(amps, 2.5);
  EXPECT_EQ(ma, (CoilMilliamps{1234, -1235, 2500, -2500, 0}));
  EXPECT_EQ(toMilliamps(Currents::Constant(2.4996), 2.4996)[0], 2499);
  EXPECT_DOUBLE_EQ(toAmps(ma)(1), -1.235);
  EXPECT_EQ(describeFaults(kFaultWatchdog | kFaultOverCurrent), "watchdog, over-current");
  EXPECT_EQ(describeFaults(0), "none");
}

}  // namespace
}  // namespace ferro::hardware::protocol
