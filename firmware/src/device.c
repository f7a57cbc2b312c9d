/* The DSP's behaviour (docs/protocol.md, "What the DSP does"). */
#include "ferro_dsp/device.h"

#include "octets.h"

#define POWER_FAULTS (FERRO_DSP_FAULT_OVER_TEMPERATURE | FERRO_DSP_FAULT_SUPPLY)

/* |value| without the overflow of -32768 in a 16-bit int. */
static int32_t magnitude(int16_t value) { return value < 0 ? -(int32_t)value : (int32_t)value; }

static void drive(ferro_dsp_device* device, const int16_t* milliamps) {
  unsigned int coil;
  for (coil = 0; coil < FERRO_DSP_NUM_COILS; ++coil) {
    device->drive_ma[coil] = milliamps[coil];
    device->hal.set_current(device->hal.context, coil, milliamps[coil]);
  }
}

static void zero_coils(ferro_dsp_device* device) {
  static const int16_t zero[FERRO_DSP_NUM_COILS] = {0};
  drive(device, zero);
  device->enabled = 0;
}

/* Latches the faults the power stage and the current sense show now. */
static void monitor(ferro_dsp_device* device) {
  unsigned int coil;
  if (device->hal.read_power_faults != 0) {
    device->faults |= (uint16_t)(device->hal.read_power_faults(device->hal.context) & POWER_FAULTS);
  }
  for (coil = 0; coil < FERRO_DSP_NUM_COILS; ++coil) {
    if (magnitude(device->hal.read_current(device->hal.context, coil)) > device->config.trip_ma) {
      device->faults |= FERRO_DSP_FAULT_OVER_CURRENT;
    }
  }
}

static int beyond_limit(const ferro_dsp_device* device, const int16_t* milliamps) {
  unsigned int coil;
  for (coil = 0; coil < FERRO_DSP_NUM_COILS; ++coil) {
    if (magnitude(milliamps[coil]) > device->config.limit_ma) return 1;
  }
  return 0;
}

static void reply(ferro_dsp_device* device, uint16_t ack_seq) {
  ferro_dsp_reply r;
  unsigned char frame[FERRO_DSP_REPLY_FRAME_SIZE];
  unsigned int coil;
  r.seq = ++device->reply_seq;
  r.ack_seq = ack_seq;
  for (coil = 0; coil < FERRO_DSP_NUM_COILS; ++coil)
    r.measured_ma[coil] = device->hal.read_current(device->hal.context, coil);
  r.faults = device->faults;
  device->hal.send(device->hal.context, frame, ferro_dsp_encode_reply(&r, frame));
  ++device->replies;
}

static void handle(ferro_dsp_device* device, const ferro_dsp_command* command, uint32_t now_us) {
  ++device->commands;
  device->last_command = *command;
  device->has_command = 1;
  device->last_command_us = now_us;
  if (!command->enable) {
    zero_coils(device);
    device->faults = 0;
  } else if (device->faults == 0) {
    if (beyond_limit(device, command->current_ma)) {
      device->faults |= FERRO_DSP_FAULT_COMMAND_LIMIT;
    } else {
      drive(device, command->current_ma);
      device->enabled = 1;
    }
  }
  monitor(device);
  if (device->faults != 0) zero_coils(device);
  reply(device, command->seq);
}

ferro_dsp_init_result ferro_dsp_init(ferro_dsp_device* device, const ferro_dsp_config* config,
                                     const ferro_dsp_hal* hal) {
  static const ferro_dsp_command no_command = {0, {0}, 0};
  if (config->limit_ma <= 0) return FERRO_DSP_INIT_BAD_LIMIT;
  if (config->trip_ma < config->limit_ma) return FERRO_DSP_INIT_BAD_TRIP;
  if (config->watchdog_us == 0) return FERRO_DSP_INIT_BAD_WATCHDOG;
  if (hal->set_current == 0 || hal->read_current == 0 || hal->send == 0) return FERRO_DSP_INIT_MISSING_CALLBACK;
  device->config = *config;
  device->hal = *hal;
  ferro_dsp_parser_init(&device->parser);
  device->faults = 0;
  device->reply_seq = 0;
  device->last_command_us = 0;
  device->last_command = no_command;
  device->has_command = 0;
  device->commands = 0;
  device->replies = 0;
  device->watchdog_trips = 0;
  zero_coils(device);
  return FERRO_DSP_INIT_OK;
}

int ferro_dsp_receive(ferro_dsp_device* device, unsigned int octet, uint32_t now_us) {
  ferro_dsp_command command;
  if (!ferro_dsp_parser_push(&device->parser, octet, &command)) return 0;
  handle(device, &command, now_us);
  return 1;
}

void ferro_dsp_tick(ferro_dsp_device* device, uint32_t now_us) {
  /* Unsigned subtraction: right across a wrap of the counter. */
  if (device->enabled && (uint32_t)(now_us - device->last_command_us) > device->config.watchdog_us) {
    device->faults |= FERRO_DSP_FAULT_WATCHDOG;
    ++device->watchdog_trips;
  }
  monitor(device);
  if (device->faults != 0 && device->enabled) zero_coils(device);
}

int ferro_dsp_watchdog_deadline(const ferro_dsp_device* device, uint32_t* deadline_us) {
  if (!device->enabled) return 0;
  *deadline_us = device->last_command_us + device->config.watchdog_us;
  return 1;
}
