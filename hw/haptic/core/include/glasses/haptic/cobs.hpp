// SPDX-License-Identifier: Apache-2.0
// Consistent Overhead Byte Stuffing (Cheshire & Baker 1999): the encoded frame contains no 0x00, so
// 0x00 delimits frames on the serial line. Encoding n bytes (n < 254) gives n + 1 bytes.
#pragma once

#include <stddef.h>
#include <stdint.h>

namespace glasses {
namespace haptic {

/// Worst-case encoded size of `n` input bytes (without the 0x00 delimiter).
constexpr size_t cobs_max_encoded(size_t n) {
  return n + n / 254 + 1;
}

/// Encodes `len` bytes into `out` (capacity `cap`), no delimiter. Returns the encoded length, or 0
/// when `cap` is too small.
size_t cobs_encode(const uint8_t* in, size_t len, uint8_t* out, size_t cap);

/// Decodes one frame (without its delimiter) into `out` (capacity `cap`). Returns the decoded
/// length, or 0 when the frame is malformed (a 0x00 inside, a code byte that runs past the end,
/// an empty frame) or does not fit.
size_t cobs_decode(const uint8_t* in, size_t len, uint8_t* out, size_t cap);

}  // namespace haptic
}  // namespace glasses
