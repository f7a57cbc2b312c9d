/* CRC-16/CCITT-FALSE, bit by bit: 8 shifts per octet are cheap at 19 octets a frame, and need
 * no 512-byte table in a small part's memory. */
#include "ferro_dsp/protocol.h"

#define CRC_POLYNOMIAL 0x1021u
#define CRC_INITIAL 0xFFFFu
#define CRC_TOP_BIT 0x8000u
#define OCTET_MASK 0xFFu
#define SIXTEEN_BITS 0xFFFFu

uint16_t ferro_dsp_crc16(const unsigned char* octets, unsigned int size) {
  /* uint_least32_t: wide enough to shift without overflow whatever the width of int. */
  uint_least32_t crc = CRC_INITIAL;
  unsigned int i;
  int bit;
  for (i = 0; i < size; ++i) {
    crc ^= (uint_least32_t)(octets[i] & OCTET_MASK) << 8;
    for (bit = 0; bit < 8; ++bit) {
      crc = (crc & CRC_TOP_BIT) != 0 ? ((crc << 1) ^ CRC_POLYNOMIAL) & SIXTEEN_BITS : (crc << 1) & SIXTEEN_BITS;
    }
  }
  return (uint16_t)crc;
}
