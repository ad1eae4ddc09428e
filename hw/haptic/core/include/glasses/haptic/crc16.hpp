// SPDX-License-Identifier: Apache-2.0
// CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF, no reflection, xorout 0; check("123456789") =
// 0x29B1). Freestanding C++14: shared by the firmware (avr-g++ 5) and the host.
#pragma once

#include <stddef.h>
#include <stdint.h>

namespace glasses {
namespace haptic {

constexpr uint16_t kCrcInit = 0xFFFF;

/// Continues a CRC over `len` bytes (bitwise, no table: 6-byte packets do not need one, and a
/// table would cost 512 bytes of the ATmega32u4's 2.5 KB RAM unless placed in flash).
uint16_t crc16_ccitt_update(uint16_t crc, const uint8_t* data, size_t len);

inline uint16_t crc16_ccitt(const uint8_t* data, size_t len) {
  return crc16_ccitt_update(kCrcInit, data, len);
}

}  // namespace haptic
}  // namespace glasses
