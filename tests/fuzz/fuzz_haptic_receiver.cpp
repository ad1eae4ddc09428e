// SPDX-License-Identifier: Apache-2.0
// Fuzz target: the haptic controller firmware's receive path (hw/haptic/core): the byte stream
// through Controller::on_byte (FrameReceiver, COBS, packet checks) with a clock, the COBS decoder
// and parse_payload directly. Every accepted packet must encode back to the same command.
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "glasses/haptic/cobs.hpp"
#include "glasses/haptic/controller.hpp"
#include "glasses/haptic/protocol.hpp"

namespace {

using namespace glasses::haptic;

void check(bool ok) {
  if (!ok) std::abort();
}

void check_round_trip(const Command& cmd) {
  check((cmd.motors & ~kMotorMask) == 0);
  check((cmd.cannot_see & ~kMotorMask) == 0);
  check(static_cast<uint8_t>(cmd.pattern) <= kPatternLast);
  uint8_t wire[kWireSize];
  check(encode_packet(cmd, wire) == kWireSize);
  check(wire[kWireSize - 1] == 0);
  uint8_t payload[kPayloadSize + 1];
  const size_t n = cobs_decode(wire, kWireSize - 1, payload, sizeof payload);
  Command back;
  check(n == kPayloadSize && parse_payload(payload, n, back) == DecodeStatus::kOk);
  check(back.seq == cmd.seq && back.motors == cmd.motors && back.pattern == cmd.pattern &&
        back.cannot_see == cmd.cannot_see);
}

// The serial stream: every byte 1 ms after the previous one, the outputs read after each.
void run_controller(const uint8_t* data, size_t size) {
  uint32_t now_ms = 0xFFFFFF00u;  // wraps inside long inputs
  Controller controller(now_ms);
  for (size_t i = 0; i < size; ++i) {
    controller.on_byte(data[i], now_ms);
    check((controller.update(now_ms) & ~kMotorMask) == 0);
    now_ms += 1;
  }
  const Stats& s = controller.stats();
  check(s.packets_ok + s.packets_corrupt <= size);
}

void run_receiver(const uint8_t* data, size_t size) {
  FrameReceiver rx;
  for (size_t i = 0; i < size; ++i) {
    Command cmd;
    if (rx.push(data[i], cmd) == FrameReceiver::Event::kPacket) check_round_trip(cmd);
  }
}

void run_decoder(const uint8_t* data, size_t size) {
  uint8_t out[kMaxFrame];
  const size_t n = cobs_decode(data, size, out, sizeof out);
  check(n <= sizeof out);
  Command cmd;
  if (n > 0 && parse_payload(out, n, cmd) == DecodeStatus::kOk) check_round_trip(cmd);
  // Encoding then decoding any short input gives it back.
  uint8_t encoded[cobs_max_encoded(kMaxFrame)];
  const size_t len = size < kMaxFrame ? size : kMaxFrame;
  const size_t m = cobs_encode(data, len, encoded, sizeof encoded);
  check(m > 0 && std::memchr(encoded, 0, m) == nullptr);
  uint8_t decoded[kMaxFrame];
  const size_t k = cobs_decode(encoded, m, decoded, sizeof decoded);
  check(len == 0 || (k == len && std::memcmp(decoded, data, len) == 0));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  run_controller(data, size);
  run_receiver(data, size);
  run_decoder(data, size);
  return 0;
}
