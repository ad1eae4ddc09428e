// SPDX-License-Identifier: Apache-2.0
// The haptic serial protocol, version 2 (docs/feedback.md, "Haptic serial protocol").
//
// Every packet is COBS(payload) followed by a 0x00 delimiter; the last two payload bytes are the
// CRC-16/CCITT-FALSE of the bytes before them, high byte first; byte 0 says what the packet is.
//
// Host -> controller motor command (the version 1 form, so version 1 controllers obey it):
// Payload, 6 bytes:  [0] kCommandVersion (1)          [1] sequence number (wraps at 256)
//                    [2] motors: bit0 left, bit1 centre, bit2 right; bits 3..5 "cannot see"
//                        (firmware 2.1: bit3 left, bit4 centre, bit5 right); bits 6..7 must be 0
//                    [3] pattern: 0 normal, 1 fault, 2 test, 3 lost camera, 4 waiting for
//                        camera, 5 off (motors off, watchdog disarmed until the next packet)
//                    [4] CRC-16/CCITT-FALSE of bytes 0..3, high byte   [5] low byte
// On the wire: COBS(payload) (7 bytes) followed by the 0x00 delimiter = 8 bytes per packet.
//
// Host -> controller status request (version 2; a version 1 controller drops it as corrupt):
// Payload, 6 bytes:  [0] kRequestKind (2)  [1] sequence number  [2] 0  [3] 0  [4..5] CRC
//
// Controller -> host status report (version 2), on request and once after every start:
// Payload, kReportPayloadSize (44) bytes, multi-byte fields big-endian:
//   [0] kReportKind (3)   [1] protocol version (2)   [2] board (Board)
//   [3..5] firmware version major, minor, patch      [6..9] build id
//   [10] cause of the last reset (ResetCause)        [11] mode (controller.hpp, Mode)
//   [12..15] uptime ms   [16..19] packets ok   [20..23] packets corrupt   [24..27] CRC errors
//   [28..31] sequence gaps   [32..35] link watchdog faults
//   [36..37] hardware watchdog resets since power-on   [38..41] status requests
//   [42..43] CRC. A longer report (a later version) is accepted: its first 42 bytes keep this form.
// Freestanding C++14: shared by the firmware (avr-g++ 5) and the host.
#pragma once

#include <stddef.h>
#include <stdint.h>

namespace glasses {
namespace haptic {

constexpr uint8_t kProtocolVersion = 2;  ///< the protocol this core speaks
constexpr uint8_t kCommandVersion = 1;   ///< byte 0 of a motor command (the version 1 format)
constexpr uint8_t kRequestKind = 2;      ///< byte 0 of a status request
constexpr uint8_t kReportKind = 3;       ///< byte 0 of a status report
constexpr size_t kPayloadSize = 6;
constexpr size_t kWireSize = kPayloadSize + 2;  ///< COBS overhead byte + 0x00 delimiter
constexpr uint8_t kMotorMask = 0x07;
constexpr uint8_t kMotorLeft = 0x01;
constexpr uint8_t kMotorCentre = 0x02;
constexpr uint8_t kMotorRight = 0x04;
/// Byte 2's "cannot see" bits (firmware 2.1.0; kept without a version change like patterns 3..5):
/// the regions whose ground the host cannot see, bit kCannotSeeShift + i for region i (left,
/// centre, right). A controller older than 2.1.0 rejects a packet with any of them set as a bad
/// field, so its watchdog shows the fault pattern (safe) while the host sends them; packets
/// without them are unchanged. A region with its motor bit set shows the motor (steady on).
constexpr uint8_t kCannotSeeShift = 3;
constexpr uint8_t kCannotSeeMask = 0x38;
constexpr uint8_t kCommandByte2Mask = kMotorMask | kCannotSeeMask;  ///< bits 6..7 must be 0

/// Patterns 3..5 (and byte 2's "cannot see" bits) were added without a version change: a
/// controller that predates them rejects such a packet as a bad field, and its watchdog then shows
/// the fault pattern (safe), while a version bump would have made it reject every packet of a
/// newer host.
enum class Pattern : uint8_t {
  kNormal = 0,
  kFault = 1,
  kTest = 2,
  kLostCamera = 3,  ///< the host gets no frames from its camera
  kWaiting = 4,     ///< the host is waiting for its camera's first frame
  kOff = 5,         ///< clean stop: motors off, watchdog disarmed until the next valid packet
};
constexpr uint8_t kPatternLast = static_cast<uint8_t>(Pattern::kOff);

struct Command {
  uint8_t seq = 0;
  uint8_t motors = 0;  ///< kMotorLeft | kMotorCentre | kMotorRight
  Pattern pattern = Pattern::kNormal;
  /// Regions whose ground cannot be seen, as motors (kMotorLeft | kMotorCentre | kMotorRight);
  /// on the wire byte 2's bits 3..5. Used by the normal pattern only.
  uint8_t cannot_see = 0;
};

enum class DecodeStatus : uint8_t { kOk, kBadLength, kBadCrc, kBadVersion, kBadField };

/// Which firmware build runs: the controller reports it, the host compares it with the one it
/// ships.
struct FirmwareVersion {
  uint8_t major = 0;
  uint8_t minor = 0;
  uint8_t patch = 0;
};
/// The version of the firmware built from this tree (major = protocol version).
/// 2.1.0: byte 2's "cannot see" bits and their motor pattern.
constexpr FirmwareVersion kFirmwareVersion = {2, 1, 0};
/// -1, 0, 1 as a is older than, equal to or newer than b.
int compare_versions(const FirmwareVersion& a, const FirmwareVersion& b);

enum class Board : uint8_t { kUnknown = 0, kAtmega32u4 = 1, kSam3x8e = 2, kEmulator = 3 };
enum class ResetCause : uint8_t {
  kUnknown = 0,
  kPowerOn = 1,
  kExternal = 2,  ///< the reset pin (button, bootloader exit, USB-serial bridge's DTR)
  kBrownOut = 3,
  kWatchdog = 4,  ///< the chip's hardware watchdog: the main loop hung
  kSoftware = 5,
};

struct BuildInfo {
  FirmwareVersion version;
  uint32_t build_id = 0;  ///< first 32 bits of the SHA-256 of the firmware's sources (0: unknown)
  Board board = Board::kUnknown;
};

struct StatusReport {
  uint8_t protocol = 0;
  BuildInfo build;
  ResetCause reset_cause = ResetCause::kUnknown;
  uint8_t mode = 0;
  uint32_t uptime_ms = 0;
  uint32_t packets_ok = 0;
  uint32_t packets_corrupt = 0;
  uint32_t crc_errors = 0;
  uint32_t seq_gaps = 0;
  uint32_t watchdog_faults = 0;
  uint16_t watchdog_resets = 0;
  uint32_t requests = 0;
};
constexpr size_t kReportPayloadSize = 44;
constexpr size_t kReportWireSize = kReportPayloadSize + 2;

/// Writes the wire form of `cmd` (COBS + trailing 0x00) into `out`; returns kWireSize.
size_t encode_packet(const Command& cmd, uint8_t (&out)[kWireSize]);

/// Checks and parses one decoded payload (after COBS decoding).
DecodeStatus parse_payload(const uint8_t* payload, size_t len, Command& out);

/// Writes the wire form of a status request with sequence number `seq`; returns kWireSize.
size_t encode_request(uint8_t seq, uint8_t (&out)[kWireSize]);
/// Checks one decoded payload for a status request (kBadVersion: not a request).
DecodeStatus parse_request(const uint8_t* payload, size_t len, uint8_t& seq);

/// Writes the wire form of `report` (its protocol field is written as kProtocolVersion);
/// returns the length (at most kReportWireSize).
size_t encode_report(const StatusReport& report, uint8_t (&out)[kReportWireSize]);
/// Checks and parses one decoded status report (kBadVersion: not a report).
DecodeStatus parse_report(const uint8_t* payload, size_t len, StatusReport& out);

}  // namespace haptic
}  // namespace glasses
