// SPDX-License-Identifier: Apache-2.0
#include "glasses/haptic/protocol.hpp"

#include "glasses/haptic/cobs.hpp"
#include "glasses/haptic/crc16.hpp"

namespace glasses {
namespace haptic {

size_t encode_packet(const Command& cmd, uint8_t (&out)[kWireSize]) {
  uint8_t payload[kPayloadSize];
  payload[0] = kCommandVersion;
  payload[1] = cmd.seq;
  payload[2] = static_cast<uint8_t>((cmd.motors & kMotorMask) |
                                    ((cmd.cannot_see & kMotorMask) << kCannotSeeShift));
  payload[3] = static_cast<uint8_t>(cmd.pattern);
  const uint16_t crc = crc16_ccitt(payload, 4);
  payload[4] = static_cast<uint8_t>(crc >> 8);
  payload[5] = static_cast<uint8_t>(crc & 0xFF);
  const size_t n = cobs_encode(payload, kPayloadSize, out, kWireSize - 1);
  out[n] = 0;
  return n + 1;
}

DecodeStatus parse_payload(const uint8_t* payload, size_t len, Command& out) {
  if (len != kPayloadSize) return DecodeStatus::kBadLength;
  const uint16_t crc = crc16_ccitt(payload, 4);
  if (payload[4] != static_cast<uint8_t>(crc >> 8) ||
      payload[5] != static_cast<uint8_t>(crc & 0xFF)) {
    return DecodeStatus::kBadCrc;
  }
  if (payload[0] != kCommandVersion) return DecodeStatus::kBadVersion;
  if ((payload[2] & ~kCommandByte2Mask) != 0 || payload[3] > kPatternLast) {
    return DecodeStatus::kBadField;
  }
  out.seq = payload[1];
  out.motors = static_cast<uint8_t>(payload[2] & kMotorMask);
  out.cannot_see = static_cast<uint8_t>((payload[2] & kCannotSeeMask) >> kCannotSeeShift);
  out.pattern = static_cast<Pattern>(payload[3]);
  return DecodeStatus::kOk;
}

namespace {

bool crc_matches(const uint8_t* payload, size_t len) {
  const uint16_t crc = crc16_ccitt(payload, len - 2);
  return payload[len - 2] == static_cast<uint8_t>(crc >> 8) &&
         payload[len - 1] == static_cast<uint8_t>(crc & 0xFF);
}

void put_u32(uint8_t* p, uint32_t v) {
  p[0] = static_cast<uint8_t>(v >> 24);
  p[1] = static_cast<uint8_t>(v >> 16);
  p[2] = static_cast<uint8_t>(v >> 8);
  p[3] = static_cast<uint8_t>(v);
}

uint32_t get_u32(const uint8_t* p) {
  return (static_cast<uint32_t>(p[0]) << 24) | (static_cast<uint32_t>(p[1]) << 16) |
         (static_cast<uint32_t>(p[2]) << 8) | p[3];
}

}  // namespace

int compare_versions(const FirmwareVersion& a, const FirmwareVersion& b) {
  if (a.major != b.major) return a.major < b.major ? -1 : 1;
  if (a.minor != b.minor) return a.minor < b.minor ? -1 : 1;
  if (a.patch != b.patch) return a.patch < b.patch ? -1 : 1;
  return 0;
}

size_t encode_request(uint8_t seq, uint8_t (&out)[kWireSize]) {
  uint8_t payload[kPayloadSize] = {kRequestKind, seq, 0, 0, 0, 0};
  const uint16_t crc = crc16_ccitt(payload, 4);
  payload[4] = static_cast<uint8_t>(crc >> 8);
  payload[5] = static_cast<uint8_t>(crc & 0xFF);
  const size_t n = cobs_encode(payload, kPayloadSize, out, kWireSize - 1);
  out[n] = 0;
  return n + 1;
}

DecodeStatus parse_request(const uint8_t* payload, size_t len, uint8_t& seq) {
  if (len != kPayloadSize) return DecodeStatus::kBadLength;
  if (!crc_matches(payload, len)) return DecodeStatus::kBadCrc;
  if (payload[0] != kRequestKind) return DecodeStatus::kBadVersion;
  if (payload[2] != 0 || payload[3] != 0) return DecodeStatus::kBadField;
  seq = payload[1];
  return DecodeStatus::kOk;
}

size_t encode_report(const StatusReport& r, uint8_t (&out)[kReportWireSize]) {
  uint8_t p[kReportPayloadSize];
  p[0] = kReportKind;
  p[1] = kProtocolVersion;
  p[2] = static_cast<uint8_t>(r.build.board);
  p[3] = r.build.version.major;
  p[4] = r.build.version.minor;
  p[5] = r.build.version.patch;
  put_u32(p + 6, r.build.build_id);
  p[10] = static_cast<uint8_t>(r.reset_cause);
  p[11] = r.mode;
  put_u32(p + 12, r.uptime_ms);
  put_u32(p + 16, r.packets_ok);
  put_u32(p + 20, r.packets_corrupt);
  put_u32(p + 24, r.crc_errors);
  put_u32(p + 28, r.seq_gaps);
  put_u32(p + 32, r.watchdog_faults);
  p[36] = static_cast<uint8_t>(r.watchdog_resets >> 8);
  p[37] = static_cast<uint8_t>(r.watchdog_resets);
  put_u32(p + 38, r.requests);
  const uint16_t crc = crc16_ccitt(p, kReportPayloadSize - 2);
  p[42] = static_cast<uint8_t>(crc >> 8);
  p[43] = static_cast<uint8_t>(crc & 0xFF);
  const size_t n = cobs_encode(p, kReportPayloadSize, out, kReportWireSize - 1);
  out[n] = 0;
  return n + 1;
}

DecodeStatus parse_report(const uint8_t* p, size_t len, StatusReport& out) {
  if (len < kReportPayloadSize) return DecodeStatus::kBadLength;
  if (!crc_matches(p, len)) return DecodeStatus::kBadCrc;
  if (p[0] != kReportKind || p[1] < 2) return DecodeStatus::kBadVersion;
  out.protocol = p[1];
  out.build.board = static_cast<Board>(p[2]);
  out.build.version.major = p[3];
  out.build.version.minor = p[4];
  out.build.version.patch = p[5];
  out.build.build_id = get_u32(p + 6);
  out.reset_cause = static_cast<ResetCause>(p[10]);
  out.mode = p[11];
  out.uptime_ms = get_u32(p + 12);
  out.packets_ok = get_u32(p + 16);
  out.packets_corrupt = get_u32(p + 20);
  out.crc_errors = get_u32(p + 24);
  out.seq_gaps = get_u32(p + 28);
  out.watchdog_faults = get_u32(p + 32);
  out.watchdog_resets = static_cast<uint16_t>((p[36] << 8) | p[37]);
  out.requests = get_u32(p + 38);
  return DecodeStatus::kOk;
}

}  // namespace haptic
}  // namespace glasses
