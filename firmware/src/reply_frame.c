/* The reply frame: sync, seq, type, length, ack_seq, five measured currents, faults, CRC. */
#include "ferro_dsp/protocol.h"
#include "octets.h"

unsigned int ferro_dsp_encode_reply(const ferro_dsp_reply* reply, unsigned char* out) {
  unsigned char* payload = out + FERRO_DSP_HEADER_SIZE;
  const unsigned int crc_at = FERRO_DSP_HEADER_SIZE + FERRO_DSP_REPLY_PAYLOAD_SIZE;
  unsigned int coil;
  out[0] = FERRO_DSP_SYNC0;
  out[1] = FERRO_DSP_SYNC1;
  ferro_dsp_put_u16(out + 2, reply->seq);
  out[4] = FERRO_DSP_TYPE_REPLY;
  out[5] = FERRO_DSP_REPLY_PAYLOAD_SIZE;
  ferro_dsp_put_u16(payload, reply->ack_seq);
  for (coil = 0; coil < FERRO_DSP_NUM_COILS; ++coil)
    ferro_dsp_put_i16(payload + 2 + 2 * coil, reply->measured_ma[coil]);
  ferro_dsp_put_u16(payload + 2 + 2 * FERRO_DSP_NUM_COILS, reply->faults);
  /* The CRC covers seq, type, length and the payload. */
  ferro_dsp_put_u16(out + crc_at, ferro_dsp_crc16(out + 2, crc_at - 2));
  return FERRO_DSP_REPLY_FRAME_SIZE;
}
