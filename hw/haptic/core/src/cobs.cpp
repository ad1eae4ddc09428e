// SPDX-License-Identifier: Apache-2.0
#include "glasses/haptic/cobs.hpp"

namespace glasses {
namespace haptic {

size_t cobs_encode(const uint8_t* in, size_t len, uint8_t* out, size_t cap) {
  if (cap < cobs_max_encoded(len)) return 0;
  size_t code_at = 0;  // where the current block's code byte goes
  size_t o = 1;
  uint8_t code = 1;
  for (size_t i = 0; i < len; ++i) {
    if (in[i] == 0) {
      out[code_at] = code;
      code_at = o++;
      code = 1;
    } else {
      out[o++] = in[i];
      ++code;
      if (code == 0xFF) {
        out[code_at] = code;
        code_at = o++;
        code = 1;
      }
    }
  }
  out[code_at] = code;
  return o;
}

size_t cobs_decode(const uint8_t* in, size_t len, uint8_t* out, size_t cap) {
  if (len == 0) return 0;
  size_t i = 0;
  size_t o = 0;
  while (i < len) {
    const uint8_t code = in[i++];
    if (code == 0) return 0;
    const size_t run = static_cast<size_t>(code) - 1;
    if (i + run > len) return 0;
    for (size_t k = 0; k < run; ++k) {
      if (in[i] == 0 || o >= cap) return 0;
      out[o++] = in[i++];
    }
    // A block shorter than 254 data bytes implies a zero, except at the very end of the frame.
    if (code != 0xFF && i < len) {
      if (o >= cap) return 0;
      out[o++] = 0;
    }
  }
  return o;
}

}  // namespace haptic
}  // namespace glasses
