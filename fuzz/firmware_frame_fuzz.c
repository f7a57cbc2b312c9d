/* Fuzz target: the reference firmware (firmware/), its command-frame parser and the device
 * behind it, fed the input octet by octet as a UART delivers them while its clock runs. Whatever
 * the octets: every command it takes is a whole valid frame (sync, type, length, CRC and flags
 * judged here, apart from the parser), every valid frame that does not overlap one taken
 * before is taken, every command gets exactly one well-formed reply
 * acknowledging it, nothing else is answered, and no coil is ever driven beyond the limit or
 * while a fault is latched. Any violation aborts (a finding for libFuzzer). */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

#include "ferro_dsp/device.h"

#define LIMIT_MA 2500
#define WATCHDOG_US 100000u

typedef struct board {
  int16_t driven[FERRO_DSP_NUM_COILS];
  unsigned int sends;
  unsigned char reply[FERRO_DSP_REPLY_FRAME_SIZE];
} board;

static void set_current(void* context, unsigned int coil, int16_t milliamps) {
  board* b = (board*)context;
  if (coil >= FERRO_DSP_NUM_COILS || milliamps > LIMIT_MA || milliamps < -LIMIT_MA) abort();
  b->driven[coil] = milliamps;
}

static int16_t read_current(void* context, unsigned int coil) { return ((board*)context)->driven[coil]; }

static void send(void* context, const unsigned char* octets, unsigned int size) {
  board* b = (board*)context;
  unsigned int i;
  if (size != FERRO_DSP_REPLY_FRAME_SIZE) abort();
  for (i = 0; i < size; ++i) b->reply[i] = octets[i];
  ++b->sends;
}

static unsigned int u16(const unsigned char* p) { return (unsigned int)p[0] | ((unsigned int)p[1] << 8); }

/* The 19 octets ending at `last` judged as a command frame, without the parser. The stream
 * starts at data[1] (data[0] sets the clock). */
static int is_valid_command(const uint8_t* data, size_t last) {
  const uint8_t* f;
  unsigned char copy[FERRO_DSP_COMMAND_FRAME_SIZE];
  unsigned int i;
  if (last < FERRO_DSP_COMMAND_FRAME_SIZE) return 0;
  f = data + last + 1 - FERRO_DSP_COMMAND_FRAME_SIZE;
  for (i = 0; i < FERRO_DSP_COMMAND_FRAME_SIZE; ++i) copy[i] = f[i];
  return copy[0] == 0xA5 && copy[1] == 0x5A && copy[4] == 0x43 && copy[5] == 11 && (copy[16] & 0xFE) == 0 &&
         ferro_dsp_crc16(copy + 2, 15) == u16(copy + 17);
}

static int is_reply_to(const unsigned char* r, unsigned int seq) {
  return r[0] == 0xA5 && r[1] == 0x5A && r[4] == 0x52 && r[5] == 14 && u16(r + 6) == seq &&
         ferro_dsp_crc16(r + 2, 18) == u16(r + 20) && (u16(r + 18) & ~FERRO_DSP_KNOWN_FAULTS) == 0;
}

int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  board b = {{0}, 0, {0}};
  ferro_dsp_device device;
  ferro_dsp_config config;
  ferro_dsp_hal hal;
  uint32_t now_us = 0xFFFF0000u; /* wraps during long inputs */
  uint32_t step_us;
  size_t i;
  /* One past the last octet of the last frame taken (the stream starts at data[1]). */
  size_t taken_end = 1;
  unsigned int c;
  if (size == 0) return 0;
  config.limit_ma = LIMIT_MA;
  config.trip_ma = 3000;
  config.watchdog_us = WATCHDOG_US;
  hal.context = &b;
  hal.set_current = set_current;
  hal.read_current = read_current;
  hal.read_power_faults = 0;
  hal.send = send;
  if (ferro_dsp_init(&device, &config, &hal) != FERRO_DSP_INIT_OK) abort();
  /* The first octet sets how fast the clock runs between octets: up to 25 ms, so that some
   * inputs trip the watchdog. */
  step_us = (uint32_t)data[0] * 100u;
  for (i = 1; i < size; ++i) {
    const unsigned int sends_before = b.sends;
    const int taken = ferro_dsp_receive(&device, data[i], now_us);
    const int valid = is_valid_command(data, i);
    if (taken && !valid) abort();
    if (valid && !taken && i + 1 - FERRO_DSP_COMMAND_FRAME_SIZE >= taken_end) abort();
    if (taken) taken_end = i + 1;
    if (b.sends != sends_before + (unsigned int)taken) abort();
    if (taken && !is_reply_to(b.reply, device.last_command.seq)) abort();
    now_us += step_us;
    ferro_dsp_tick(&device, now_us);
    if (device.faults != 0 || !device.enabled) {
      for (c = 0; c < FERRO_DSP_NUM_COILS; ++c) {
        if (b.driven[c] != 0) abort();
      }
    }
    if (device.parser.size >= FERRO_DSP_COMMAND_FRAME_SIZE) abort();
  }
  return 0;
}
