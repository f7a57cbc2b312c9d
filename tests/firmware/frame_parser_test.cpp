// The firmware's CRC, command-frame parser and reply frame (firmware/src/): the documented
// check value and example frames, every single-octet corruption rejected, noise and damaged
// frames skipped with the next good frame still found.

#include <array>
#include <cstdint>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "ferro_dsp/protocol.h"

namespace ferro::firmware {
namespace {

using Octets = std::vector<unsigned char>;

// docs/protocol.md's example frames.
const Octets kDocumentedCommand = {0xA5, 0x5A, 0x01, 0x00, 0x43, 0x0B, 0xE8, 0x03, 0x0C, 0xFE,
                                   0x00, 0x00, 0xC4, 0x09, 0x3C, 0xF6, 0x01, 0xFE, 0x29};
const Octets kDocumentedReply = {0xA5, 0x5A, 0x01, 0x00, 0x52, 0x0E, 0x01, 0x00, 0xE6, 0x03, 0x0B,
                                 0xFE, 0x00, 0x00, 0xC1, 0x09, 0x39, 0xF6, 0x00, 0x00, 0x01, 0xFB};

/// A valid command frame with these fields, built by hand from the documented layout.
Octets commandFrame(std::uint16_t seq, const std::array<int, FERRO_DSP_NUM_COILS>& ma, unsigned flags) {
  Octets f = {0xA5, 0x5A, static_cast<unsigned char>(seq & 0xFF), static_cast<unsigned char>(seq >> 8), 0x43, 0x0B};
  for (int value : ma) {
    const auto raw = static_cast<std::uint16_t>(value);
    f.push_back(static_cast<unsigned char>(raw & 0xFF));
    f.push_back(static_cast<unsigned char>(raw >> 8));
  }
  f.push_back(static_cast<unsigned char>(flags));
  const std::uint16_t crc = ferro_dsp_crc16(f.data() + 2, static_cast<unsigned int>(f.size() - 2));
  f.push_back(static_cast<unsigned char>(crc & 0xFF));
  f.push_back(static_cast<unsigned char>(crc >> 8));
  return f;
}

struct Parsed {
  std::vector<ferro_dsp_command> commands;
  ferro_dsp_parser parser{};
};

/// Feeds every octet, one at a time, as the UART delivers them.
void feed(Parsed& p, const Octets& octets) {
  for (unsigned char octet : octets) {
    ferro_dsp_command command{};
    if (ferro_dsp_parser_push(&p.parser, octet, &command)) p.commands.push_back(command);
  }
}

Parsed parse(const Octets& octets) {
  Parsed p;
  ferro_dsp_parser_init(&p.parser);
  feed(p, octets);
  return p;
}

Octets concat(Octets a, const Octets& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

TEST(FirmwareFrameTest, CrcHasTheStandardCheckValue) {
  const Octets check = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(ferro_dsp_crc16(check.data(), static_cast<unsigned int>(check.size())), 0x29B1);
  EXPECT_EQ(ferro_dsp_crc16(check.data(), 0), 0xFFFF);
}

TEST(FirmwareFrameTest, TheDocumentedCommandFrameParsesToItsFields) {
  const Parsed p = parse(kDocumentedCommand);
  ASSERT_EQ(p.commands.size(), 1u);
  const ferro_dsp_command& c = p.commands[0];
  EXPECT_EQ(c.seq, 1);
  const std::array<std::int16_t, FERRO_DSP_NUM_COILS> expected = {1000, -500, 0, 2500, -2500};
  for (int i = 0; i < FERRO_DSP_NUM_COILS; ++i) EXPECT_EQ(c.current_ma[i], expected[static_cast<size_t>(i)]) << i;
  EXPECT_TRUE(c.enable);
  EXPECT_EQ(p.parser.rejected_frames, 0u);
  EXPECT_EQ(p.parser.skipped_octets, 0u);
  EXPECT_EQ(p.parser.size, 0u);
}

TEST(FirmwareFrameTest, TheReplyFrameHasTheDocumentedBytes) {
  ferro_dsp_reply reply{};
  reply.seq = 1;
  reply.ack_seq = 1;
  const std::array<std::int16_t, FERRO_DSP_NUM_COILS> measured = {998, -501, 0, 2497, -2503};
  for (int i = 0; i < FERRO_DSP_NUM_COILS; ++i) reply.measured_ma[i] = measured[static_cast<size_t>(i)];
  Octets out(FERRO_DSP_REPLY_FRAME_SIZE + 3, 0xEE);
  EXPECT_EQ(ferro_dsp_encode_reply(&reply, out.data()), FERRO_DSP_REPLY_FRAME_SIZE);
  EXPECT_EQ(Octets(out.begin(), out.begin() + FERRO_DSP_REPLY_FRAME_SIZE), kDocumentedReply);
  EXPECT_EQ(out[FERRO_DSP_REPLY_FRAME_SIZE], 0xEE) << "wrote past the frame";
}

TEST(FirmwareFrameTest, ExtremeCurrentsSurviveTheWire) {
  const Parsed p = parse(commandFrame(0xFFFF, {-32768, 32767, -1, 1, 0}, 0));
  ASSERT_EQ(p.commands.size(), 1u);
  EXPECT_EQ(p.commands[0].seq, 0xFFFF);
  EXPECT_EQ(p.commands[0].current_ma[0], -32768);
  EXPECT_EQ(p.commands[0].current_ma[1], 32767);
  EXPECT_EQ(p.commands[0].current_ma[2], -1);
  EXPECT_FALSE(p.commands[0].enable);
}

TEST(FirmwareFrameTest, EverySingleOctetCorruptionIsRejectedAndTheNextFrameFound) {
  const Octets next = commandFrame(2, {1, 2, 3, 4, 5}, 1);
  int cases = 0;
  for (std::size_t at = 0; at < kDocumentedCommand.size(); ++at) {
    for (int delta = 1; delta < 256; ++delta) {
      Octets damaged = kDocumentedCommand;
      damaged[at] = static_cast<unsigned char>(damaged[at] ^ delta);
      const Parsed p = parse(concat(damaged, next));
      ASSERT_EQ(p.commands.size(), 1u) << "octet " << at << " xor " << delta;
      EXPECT_EQ(p.commands[0].seq, 2) << "octet " << at << " xor " << delta;
      EXPECT_EQ(p.commands[0].current_ma[4], 5);
      ++cases;
    }
  }
  EXPECT_EQ(cases, 19 * 255);
}

TEST(FirmwareFrameTest, NoiseFalseSyncsAndCutFramesAreSkipped) {
  const Octets good1 = commandFrame(7, {100, 0, 0, 0, -100}, 1);
  const Octets good2 = commandFrame(8, {0, 0, 0, 0, 0}, 0);
  Octets stream = {0x00, 0xFF, 0xA5, 0x00, 0x5A, 0xA5, 0xA5, 0x5A, 0x10};  // noise, false syncs
  stream = concat(stream, Octets(good1.begin(), good1.begin() + 11));      // a frame cut short
  stream = concat(stream, good1);
  stream = concat(stream, {0xA5});  // a lone sync octet
  stream = concat(stream, good2);
  const Parsed p = parse(stream);
  ASSERT_EQ(p.commands.size(), 2u);
  EXPECT_EQ(p.commands[0].seq, 7);
  EXPECT_EQ(p.commands[1].seq, 8);
  EXPECT_GT(p.parser.skipped_octets, 0u);
  EXPECT_GE(p.parser.rejected_frames, 2u);  // the false sync and the cut frame
}

TEST(FirmwareFrameTest, AReplyFrameIsNotACommand) {
  const Parsed p = parse(kDocumentedReply);
  EXPECT_TRUE(p.commands.empty());
  EXPECT_EQ(p.parser.rejected_frames, 1u);
}

TEST(FirmwareFrameTest, UnknownFlagBitsAreRejectedEvenWithAGoodCrc) {
  for (unsigned flags : {0x02u, 0x80u, 0x03u, 0xFFu}) {
    const Parsed p = parse(commandFrame(3, {0, 0, 0, 0, 0}, flags));
    EXPECT_TRUE(p.commands.empty()) << flags;
    EXPECT_EQ(p.parser.rejected_frames, 1u) << flags;
  }
}

TEST(FirmwareFrameTest, OnlyTheLowEightBitsOfAnOctetCount) {
  // A 16-bit char (TI C28x) may carry junk above the octet; the parser masks it.
  Parsed p;
  ferro_dsp_parser_init(&p.parser);
  for (unsigned char octet : kDocumentedCommand) {
    ferro_dsp_command command{};
    if (ferro_dsp_parser_push(&p.parser, 0x300u | octet, &command)) p.commands.push_back(command);
  }
  ASSERT_EQ(p.commands.size(), 1u);
  EXPECT_EQ(p.commands[0].current_ma[0], 1000);
}

TEST(FirmwareFrameTest, EveryCommandTakenFromRandomOctetsIsAWholeValidFrame) {
  std::mt19937 random(13);
  std::uniform_int_distribution<int> octet(0, 255);
  Octets stream;
  for (int i = 0; i < 200000; ++i) {
    // A command header now and then, so that frames start and are judged on their CRC.
    if (i % 50 == 0) stream.insert(stream.end(), {0xA5, 0x5A, 0x00, 0x00, 0x43, 0x0B});
    // A valid frame now and then, to be found among the rest.
    if (i % 997 == 0) {
      const Octets good = commandFrame(static_cast<std::uint16_t>(i), {i % 7, 0, 0, 0, 0}, 1);
      stream.insert(stream.end(), good.begin(), good.end());
    }
    stream.push_back(static_cast<unsigned char>(octet(random)));
  }
  ferro_dsp_parser parser;
  ferro_dsp_parser_init(&parser);
  int taken = 0;
  for (std::size_t i = 0; i < stream.size(); ++i) {
    ferro_dsp_command command{};
    if (!ferro_dsp_parser_push(&parser, stream[i], &command)) continue;
    ++taken;
    // Judged independently: the 19 octets ending here are a command frame with a good CRC.
    ASSERT_GE(i + 1, static_cast<std::size_t>(FERRO_DSP_COMMAND_FRAME_SIZE));
    const unsigned char* f = stream.data() + i + 1 - FERRO_DSP_COMMAND_FRAME_SIZE;
    EXPECT_EQ(f[0], 0xA5);
    EXPECT_EQ(f[1], 0x5A);
    EXPECT_EQ(f[4], 0x43);
    EXPECT_EQ(f[5], 0x0B);
    EXPECT_EQ(ferro_dsp_crc16(f + 2, 15), f[17] | (f[18] << 8)) << "at " << i;
    EXPECT_EQ(f[16] & ~1, 0);
    EXPECT_EQ(command.seq, f[2] | (f[3] << 8));
  }
  EXPECT_GE(taken, 200000 / 997);  // every planted frame at least
  EXPECT_GT(parser.rejected_frames, 3000u);
  EXPECT_LT(parser.size, static_cast<unsigned>(FERRO_DSP_COMMAND_FRAME_SIZE));
}

}  // namespace
}  // namespace ferro::firmware
