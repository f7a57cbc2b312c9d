/* The coil driver's DSP (docs/protocol.md, "What the DSP does"): applies each valid command to
 * the coils within its own current limit, answers it with the measured currents and its fault
 * bits, zeroes the coils when commands stop coming (the watchdog), when a measured current
 * exceeds the trip level and when the power stage reports a fault, and keeps them at zero until
 * a command without the enable flag clears the fault.
 *
 * Everything that touches hardware goes through ferro_dsp_hal: set a coil's current (the PWM
 * stage or a current loop's set-point), read a coil's current (its sense ADC), read the power
 * stage's fault lines, and send octets on the UART. Time comes in as a free-running
 * microsecond counter that may wrap. docs/firmware.md says how to port it. No heap, no
 * globals: the device is one struct the caller owns. */
#ifndef FERRO_DSP_DEVICE_H
#define FERRO_DSP_DEVICE_H

#include <stdint.h>

#include "ferro_dsp/protocol.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct ferro_dsp_hal {
  /* Handed back to every callback. */
  void* context;
  /* Drives coil `coil` (0 .. FERRO_DSP_NUM_COILS - 1) with `milliamps`: the H-bridge's
   * direction and duty, or the current loop's set-point. Zero means no current. */
  void (*set_current)(void* context, unsigned int coil, int16_t milliamps);
  /* The current flowing in coil `coil` now, from its sense ADC [mA]. */
  int16_t (*read_current)(void* context, unsigned int coil);
  /* The power stage's fault lines now, as FERRO_DSP_FAULT_OVER_TEMPERATURE and
   * FERRO_DSP_FAULT_SUPPLY bits (other bits are ignored). May be null: no such lines. */
  uint16_t (*read_power_faults)(void* context);
  /* Queues `size` octets (one per element, low 8 bits) for the UART to send. */
  void (*send)(void* context, const unsigned char* octets, unsigned int size);
} ferro_dsp_hal;

typedef struct ferro_dsp_config {
  /* The DSP's own current limit [mA]: a command beyond it latches
   * FERRO_DSP_FAULT_COMMAND_LIMIT (the rig's max_current_a; the PC never sends more). */
  int16_t limit_ma;
  /* A measured |current| beyond this latches FERRO_DSP_FAULT_OVER_CURRENT [mA]; at least
   * limit_ma, so that a coil driven at its limit does not trip. */
  int16_t trip_ma;
  /* While enabled, no valid command for longer than this zeroes the coils and latches
   * FERRO_DSP_FAULT_WATCHDOG [us]; 100 ms is five cycles of the PC's 20 ms loop. */
  uint32_t watchdog_us;
} ferro_dsp_config;

typedef enum ferro_dsp_init_result {
  FERRO_DSP_INIT_OK = 0,
  FERRO_DSP_INIT_BAD_LIMIT,
  FERRO_DSP_INIT_BAD_TRIP,
  FERRO_DSP_INIT_BAD_WATCHDOG,
  FERRO_DSP_INIT_MISSING_CALLBACK
} ferro_dsp_init_result;

typedef struct ferro_dsp_device {
  ferro_dsp_config config;
  ferro_dsp_hal hal;
  ferro_dsp_parser parser;
  /* What each coil is driven with now [mA]. */
  int16_t drive_ma[FERRO_DSP_NUM_COILS];
  /* Nonzero while the coils may carry current (the watchdog is armed). */
  int enabled;
  /* Latched fault bits. */
  uint16_t faults;
  /* The seq of the last reply sent. */
  uint16_t reply_seq;
  /* When the last valid command arrived [us]. */
  uint32_t last_command_us;
  /* The last valid command (has_command nonzero once there was one). */
  ferro_dsp_command last_command;
  int has_command;
  /* Valid commands handled, replies sent, watchdog trips. */
  uint32_t commands;
  uint32_t replies;
  uint32_t watchdog_trips;
} ferro_dsp_device;

/* Checks the configuration and the callbacks (set_current, read_current and send are
 * required), zeroes every coil and starts disabled. On anything but FERRO_DSP_INIT_OK the
 * device must not be used. */
ferro_dsp_init_result ferro_dsp_init(ferro_dsp_device* device, const ferro_dsp_config* config,
                                     const ferro_dsp_hal* hal);

/* Takes one octet from the UART at time now_us. When it completes a valid command, the command
 * is applied and answered (one reply frame through hal.send) before this returns 1; otherwise
 * returns 0. Invalid frames are not answered. */
int ferro_dsp_receive(ferro_dsp_device* device, unsigned int octet, uint32_t now_us);

/* The watchdog and the monitors: the measured currents against trip_ma and the power stage's
 * fault lines. Call it often (every millisecond, from the main loop or a timer) at least
 * between octets; it sends nothing. */
void ferro_dsp_tick(ferro_dsp_device* device, uint32_t now_us);

/* When the watchdog fires unless a command comes first: returns 1 and sets *deadline_us while
 * it is armed, else 0. For hosts that sleep until the next event instead of ticking. */
int ferro_dsp_watchdog_deadline(const ferro_dsp_device* device, uint32_t* deadline_us);

#ifdef __cplusplus
}
#endif

#endif /* FERRO_DSP_DEVICE_H */
