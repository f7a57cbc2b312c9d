/* Little-endian fields from and to octets, one octet per unsigned char element. Private to the
 * firmware's sources. */
#ifndef FERRO_DSP_OCTETS_H
#define FERRO_DSP_OCTETS_H

#include <stdint.h>

#define FERRO_DSP_OCTET_MASK 0xFFu

static inline uint16_t ferro_dsp_get_u16(const unsigned char* in) {
  return (uint16_t)((in[0] & FERRO_DSP_OCTET_MASK) | ((unsigned int)(in[1] & FERRO_DSP_OCTET_MASK) << 8));
}

static inline void ferro_dsp_put_u16(unsigned char* out, uint16_t value) {
  out[0] = (unsigned char)(value & FERRO_DSP_OCTET_MASK);
  out[1] = (unsigned char)((value >> 8) & FERRO_DSP_OCTET_MASK);
}

/* Two's complement on the wire, whatever the machine does with a cast of an out-of-range value. */
static inline int16_t ferro_dsp_get_i16(const unsigned char* in) {
  const uint16_t raw = ferro_dsp_get_u16(in);
  return raw < 0x8000u ? (int16_t)raw : (int16_t)((int32_t)raw - 0x10000L);
}

static inline void ferro_dsp_put_i16(unsigned char* out, int16_t value) {
  ferro_dsp_put_u16(out, (uint16_t)(value < 0 ? (int32_t)value + 0x10000L : (int32_t)value));
}

#endif /* FERRO_DSP_OCTETS_H */
