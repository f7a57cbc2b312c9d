/* The command-frame parser: a state read off the buffered octets, re-examined after each octet
 * arrives and after each octet dropped. */
#include "ferro_dsp/protocol.h"
#include "octets.h"

#define SEQ_AT 2u
#define TYPE_AT 4u
#define LENGTH_AT 5u
#define FLAGS_AT (FERRO_DSP_HEADER_SIZE + 2u * FERRO_DSP_NUM_COILS)
#define CRC_AT (FERRO_DSP_HEADER_SIZE + FERRO_DSP_COMMAND_PAYLOAD_SIZE)

typedef enum verdict {
  /* A frame may still be forming: wait for more octets. */
  NEED_MORE,
  /* The first octet cannot start a frame. */
  NOISE,
  /* A frame began with the sync pattern but is not a valid command. */
  REJECTED,
  /* A whole, valid command frame. */
  VALID
} verdict;

static verdict examine(const unsigned char* b, unsigned int size) {
  if (size >= 1 && b[0] != FERRO_DSP_SYNC0) return NOISE;
  if (size >= 2 && b[1] != FERRO_DSP_SYNC1) return NOISE;
  if (size > TYPE_AT && b[TYPE_AT] != FERRO_DSP_TYPE_COMMAND) return REJECTED;
  if (size > LENGTH_AT && b[LENGTH_AT] != FERRO_DSP_COMMAND_PAYLOAD_SIZE) return REJECTED;
  if (size < FERRO_DSP_COMMAND_FRAME_SIZE) return NEED_MORE;
  if (ferro_dsp_get_u16(b + CRC_AT) != ferro_dsp_crc16(b + SEQ_AT, CRC_AT - SEQ_AT)) return REJECTED;
  if ((b[FLAGS_AT] & ~FERRO_DSP_FLAG_ENABLE & FERRO_DSP_OCTET_MASK) != 0) return REJECTED;
  return VALID;
}

static void drop_first(ferro_dsp_parser* parser) {
  unsigned int i;
  for (i = 1; i < parser->size; ++i) parser->buffer[i - 1] = parser->buffer[i];
  --parser->size;
  ++parser->skipped_octets;
}

static void decode(const unsigned char* b, ferro_dsp_command* command) {
  unsigned int coil;
  command->seq = ferro_dsp_get_u16(b + SEQ_AT);
  for (coil = 0; coil < FERRO_DSP_NUM_COILS; ++coil) {
    command->current_ma[coil] = ferro_dsp_get_i16(b + FERRO_DSP_HEADER_SIZE + 2 * coil);
  }
  command->enable = (b[FLAGS_AT] & FERRO_DSP_FLAG_ENABLE) != 0;
}

void ferro_dsp_parser_init(ferro_dsp_parser* parser) {
  parser->size = 0;
  parser->rejected_frames = 0;
  parser->skipped_octets = 0;
}

int ferro_dsp_parser_push(ferro_dsp_parser* parser, unsigned int octet, ferro_dsp_command* command) {
  /* The buffer is never full here: a whole frame is either taken or rejected below. */
  parser->buffer[parser->size++] = (unsigned char)(octet & FERRO_DSP_OCTET_MASK);
  while (parser->size > 0) {
    switch (examine(parser->buffer, parser->size)) {
      case NEED_MORE:
        return 0;
      case REJECTED:
        ++parser->rejected_frames;
        drop_first(parser);
        break;
      case NOISE:
        drop_first(parser);
        break;
      case VALID:
        decode(parser->buffer, command);
        parser->size = 0;
        return 1;
    }
  }
  return 0;
}
