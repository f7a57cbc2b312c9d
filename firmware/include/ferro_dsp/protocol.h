/* The DSP's end of the coil-driver protocol (docs/protocol.md): the CRC, the parser that finds
 * command frames among the octets the UART receives, and the reply frame.
 *
 * Portable C99 without a heap or a C library beyond <stdint.h>: an octet is held in an
 * unsigned char (16 bits wide on a TI C28x, where it still carries 0..255), and every value is
 * built from octets by masking and shifting, never by casting memory, so byte order and the
 * width of int do not matter. */
#ifndef FERRO_DSP_PROTOCOL_H
#define FERRO_DSP_PROTOCOL_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define FERRO_DSP_NUM_COILS 5

#define FERRO_DSP_SYNC0 0xA5u
#define FERRO_DSP_SYNC1 0x5Au
/* PC -> DSP: the currents to drive. */
#define FERRO_DSP_TYPE_COMMAND 0x43u
/* DSP -> PC: the answer to one command. */
#define FERRO_DSP_TYPE_REPLY 0x52u

#define FERRO_DSP_HEADER_SIZE 6u
#define FERRO_DSP_CRC_SIZE 2u
/* Five currents of two octets and the flags. */
#define FERRO_DSP_COMMAND_PAYLOAD_SIZE (2u * FERRO_DSP_NUM_COILS + 1u)
/* The acknowledged seq, five currents and the fault bits, two octets each. */
#define FERRO_DSP_REPLY_PAYLOAD_SIZE (2u + 2u * FERRO_DSP_NUM_COILS + 2u)
#define FERRO_DSP_COMMAND_FRAME_SIZE (FERRO_DSP_HEADER_SIZE + FERRO_DSP_COMMAND_PAYLOAD_SIZE + FERRO_DSP_CRC_SIZE)
#define FERRO_DSP_REPLY_FRAME_SIZE (FERRO_DSP_HEADER_SIZE + FERRO_DSP_REPLY_PAYLOAD_SIZE + FERRO_DSP_CRC_SIZE)

/* Command flag: the coils may carry current. Without it the DSP drives zero whatever the
 * currents say, disarms its watchdog and clears its latched faults. */
#define FERRO_DSP_FLAG_ENABLE 0x01u

/* Reply fault bits. Each one means the DSP has zeroed the coils and keeps them at zero until a
 * command without FERRO_DSP_FLAG_ENABLE clears it. */
#define FERRO_DSP_FAULT_WATCHDOG 0x0001u
#define FERRO_DSP_FAULT_OVER_CURRENT 0x0002u
#define FERRO_DSP_FAULT_OVER_TEMPERATURE 0x0004u
#define FERRO_DSP_FAULT_SUPPLY 0x0008u
#define FERRO_DSP_FAULT_COMMAND_LIMIT 0x0010u
#define FERRO_DSP_KNOWN_FAULTS 0x001Fu

typedef struct ferro_dsp_command {
  /* The PC's message counter, echoed as the reply's ack_seq. */
  uint16_t seq;
  /* Coil 1 first [mA]. */
  int16_t current_ma[FERRO_DSP_NUM_COILS];
  /* Nonzero: FERRO_DSP_FLAG_ENABLE was set. */
  int enable;
} ferro_dsp_command;

typedef struct ferro_dsp_reply {
  /* The DSP's own count of replies. */
  uint16_t seq;
  /* The seq of the command this answers. */
  uint16_t ack_seq;
  /* The coil currents measured after applying that command, coil 1 first [mA]. */
  int16_t measured_ma[FERRO_DSP_NUM_COILS];
  uint16_t faults;
} ferro_dsp_reply;

/* CRC-16/CCITT-FALSE: polynomial 0x1021, initial 0xFFFF, no reflection, no final xor (check
 * value 0x29B1 for the ASCII octets "123456789"). Only the low 8 bits of each element count. */
uint16_t ferro_dsp_crc16(const unsigned char* octets, unsigned int size);

/* Writes the reply frame into out[0 .. FERRO_DSP_REPLY_FRAME_SIZE - 1], one octet per element;
 * returns FERRO_DSP_REPLY_FRAME_SIZE. */
unsigned int ferro_dsp_encode_reply(const ferro_dsp_reply* reply, unsigned char* out);

/* Finds command frames in the received octets, one octet at a time (a UART's receive path):
 * skips noise up to the sync pattern; rejects a frame whose type is not a command or whose
 * length is not a command's as soon as those octets arrive, and a frame with a bad CRC or an
 * unknown flag bit once it is whole; after a rejection the search resumes one octet after the
 * frame's first sync octet, so that a good frame hidden behind a damaged one is still found. The
 * buffer holds one command frame: no heap, and at most FERRO_DSP_COMMAND_FRAME_SIZE octets
 * re-examined per octet received. */
typedef struct ferro_dsp_parser {
  unsigned char buffer[FERRO_DSP_COMMAND_FRAME_SIZE];
  unsigned int size;
  /* Frames that began with the sync pattern and were rejected. */
  uint32_t rejected_frames;
  /* Octets passed over outside frames (noise, or the rest of rejected frames). */
  uint32_t skipped_octets;
} ferro_dsp_parser;

void ferro_dsp_parser_init(ferro_dsp_parser* parser);
/* Takes one received octet (its low 8 bits). Returns 1 and fills *command when the octet
 * completes a valid command frame, else 0 (command untouched). */
int ferro_dsp_parser_push(ferro_dsp_parser* parser, unsigned int octet, ferro_dsp_command* command);

#ifdef __cplusplus
}
#endif

#endif /* FERRO_DSP_PROTOCOL_H */
