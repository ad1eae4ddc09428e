// SPDX-License-Identifier: Apache-2.0
// The in-memory glasses (glasses/link/device_model.hpp).
#include "glasses/link/device_model.hpp"

#include <libusb.h>

#include <algorithm>
#include <cstring>
#include <utility>

#include "byte_order.hpp"
#include "glasses/stereo/error.hpp"

namespace glasses::link {

namespace {

constexpr std::uint32_t node_key(std::uint32_t camera, std::uint32_t j, std::uint32_t n) {
  return (camera << 24) | (j << 12) | n;
}

}  // namespace

DeviceModel::DeviceModel(DeviceModelOptions options) : options_(options) {
  using namespace pipeline_reg;
  regs_[kWidth] = static_cast<std::uint32_t>(options_.build.max_width);
  regs_[kHeight] = static_cast<std::uint32_t>(options_.build.max_height);
  // The pipeline's reset values (rtl/stereo_pkg.sv DEF_*, the specification's defaults).
  regs_[kP1] = 12;
  regs_[kP2] = 120;
  regs_[kEdge] = 8;
  regs_[kUniq] = 0;
  regs_[kLr] = 0x103;
  regs_[kCtrl] = 1;
  regs_[kRect] = 4u | (2u << 8);
}

std::size_t DeviceModel::payload_size() const {
  const auto pixels = static_cast<std::size_t>(options_.width) * options_.height;
  return options_.format == proto::kFormatDisparityLeft ? 3 * pixels : 2 * pixels;
}

bool DeviceModel::streaming() const {
  return (regs_[proto::kRegStream] & 1u) != 0;
}

void DeviceModel::set_protocol_versions(std::uint16_t bridge, std::uint16_t fpga) {
  options_.bridge_protocol = bridge;
  options_.fpga_protocol = fpga;
}

FrameEmission DeviceModel::emit_frame(std::span<const std::uint8_t> payload,
                                      const FrameFault& fault, const PacketSink& sink) {
  if (payload.size() != payload_size()) {
    throw Error("device model: a payload of " + std::to_string(payload.size()) +
                " bytes, the mode needs " + std::to_string(payload_size()));
  }
  FrameEmission e;
  e.frame = next_frame_++;
  time_us_ += options_.frame_period_us;
  if (fault.kind == FaultKind::kDrop) {
    ++status_.dropped;
    return e;
  }
  FrameHeader h;
  h.version = static_cast<std::uint8_t>(options_.fpga_protocol);
  h.format = options_.format;
  h.frame = e.frame;
  h.timestamp_us = static_cast<std::uint32_t>(time_us_ - options_.frame_period_us);
  h.width = static_cast<std::uint16_t>(options_.width);
  h.height = static_cast<std::uint16_t>(options_.height);
  h.config_id = regs_[proto::kRegConfigId];
  h.payload_size = static_cast<std::uint32_t>(payload.size());

  // Payload words are 16 bits: the framer cuts a payload only between words.
  const std::size_t cut = std::min(payload.size(), fault.position & ~std::size_t{1});
  std::size_t payload_sent = payload.size();
  std::uint16_t flags = 0;
  if (fault.kind == FaultKind::kAbort || fault.kind == FaultKind::kSensorError) {
    payload_sent = cut;
    if (fault.kind == FaultKind::kAbort) {
      flags = proto::kTrlFlagAborted;
      ++status_.aborted;
      status_.overflow_words += static_cast<std::uint32_t>((payload.size() - cut) / 2);
    } else {
      flags = proto::kTrlFlagSensorError;
      ++status_.sensor_errors;
    }
  } else {
    ++status_.frames_sent;
  }
  const bool cut_on_the_way = fault.kind == FaultKind::kTruncate || fault.kind == FaultKind::kStall;
  std::size_t offset = 0;  // bytes of this frame's packets so far
  std::size_t payload_offset = 0;
  build_frame_packets(
      h, payload, status_, flags, payload_sent, [&](std::span<const std::uint8_t> p) {
        const std::size_t start = offset;
        offset += p.size();
        const bool is_payload = start >= proto::kHeaderSize && payload_offset < payload_sent;
        if (is_payload) payload_offset += p.size();
        if (cut_on_the_way && start >= proto::kHeaderSize &&
            (!is_payload || payload_offset - p.size() >= cut)) {
          return;  // this packet and all after it are lost
        }
        ++e.packets;
        if (fault.kind == FaultKind::kCorruptByte && fault.position >= start &&
            fault.position < offset && fault.xor_mask != 0) {
          std::memcpy(scratch_.data(), p.data(), p.size());
          scratch_[fault.position - start] ^= fault.xor_mask;
          sink(std::span<const std::uint8_t>(scratch_.data(), p.size()));
          return;
        }
        sink(p);
      });
  e.sent_whole =
      fault.kind == FaultKind::kNone ||
      (fault.kind == FaultKind::kCorruptByte && (fault.position >= offset || fault.xor_mask == 0));
  e.stalled = fault.kind == FaultKind::kStall;
  return e;
}

int DeviceModel::control(std::uint8_t request_type, std::uint8_t request, std::uint16_t value,
                         std::uint16_t index, std::span<std::uint8_t> data, unsigned) {
  ++control_requests_;
  const bool in = (request_type & 0x80) != 0;
  if (request_type != (in ? 0xC0 : 0x40)) return LIBUSB_ERROR_PIPE;
  switch (request) {
    case proto::kVrIdentity:
      return in ? identity(data) : LIBUSB_ERROR_PIPE;
    case proto::kVrKeepalive:
      return in ? keepalive(data) : LIBUSB_ERROR_PIPE;
    case proto::kVrRegRead:
      return in ? register_read(value, index, data) : LIBUSB_ERROR_PIPE;
    case proto::kVrRegWrite:
      return in ? LIBUSB_ERROR_PIPE : register_write(value, index, data);
    case proto::kVrStream:
      if (in || !data.empty() || value > 1 || !options_.fpga_answers) return LIBUSB_ERROR_PIPE;
      if (value == 1) {
        write_one(proto::kRegStream, regs_[proto::kRegStream] | 1u);
      } else {
        write_one(proto::kRegStream, regs_[proto::kRegStream] & ~1u);
      }
      return 0;
    default:
      return LIBUSB_ERROR_PIPE;
  }
}

int DeviceModel::identity(std::span<std::uint8_t> data) const {
  if (data.size() != proto::kIdentitySize) return LIBUSB_ERROR_PIPE;
  const bool fpga = options_.fpga_answers;
  detail::put_u16(data, 0, options_.bridge_protocol);
  detail::put_u16(data, 2, options_.bridge_firmware_bcd);
  detail::put_u32(data, 4, fpga ? options_.build_id : 0xFFFFFFFFu);
  detail::put_u32(data, 8, fpga ? options_.board_id : 0xFFFFFFFFu);
  detail::put_u16(data, 12, fpga ? options_.fpga_protocol : std::uint16_t{0xFFFF});
  detail::put_u16(data, 14, fpga ? 1 : 0);
  return static_cast<int>(data.size());
}

int DeviceModel::keepalive(std::span<std::uint8_t> data) const {
  if (data.size() != proto::kKeepaliveSize) return LIBUSB_ERROR_PIPE;
  detail::put_u32(data, 0, static_cast<std::uint32_t>(time_us_ / 1000));
  data[4] = static_cast<std::uint8_t>((options_.fpga_answers ? proto::kBridgeStatusFpgaOk : 0) |
                                      (streaming() ? proto::kBridgeStatusStreaming : 0));
  data[5] = 0;
  detail::put_u16(data, 6, 0);
  return static_cast<int>(data.size());
}

bool DeviceModel::register_exists(std::uint16_t a) const {
  return a <= proto::kRegSensorInit || (a >= proto::kRegCntFrames && a <= proto::kRegTimeUs);
}

std::uint32_t DeviceModel::read_one(std::uint8_t a) const {
  using namespace pipeline_reg;
  const PipelineBuild& b = options_.build;
  switch (a) {
    case kId:
      return (kIdMagic << 24) | (static_cast<std::uint32_t>(b.census_h) << 20) |
             (static_cast<std::uint32_t>(b.census_w) << 16) |
             (static_cast<std::uint32_t>(b.disparities) << 8) | 2u;
    case kMax:
      return (static_cast<std::uint32_t>(b.max_height) << 16) |
             static_cast<std::uint32_t>(b.max_width);
    case kRect:
      return (regs_[kRect] & kRectWritableMask) | (static_cast<std::uint32_t>(b.rect_rows) << 24) |
             (static_cast<std::uint32_t>(b.min_grid_shift) << 20);
    case kNodeX:
    case kNodeY:
    case kStatus:
    case kLatency:
      return 0;
    case proto::kRegBoardId:
      return options_.board_id;
    case proto::kRegBuildId:
      return options_.build_id;
    case proto::kRegProtocol:
      return options_.fpga_protocol;
    case proto::kRegCntFrames:
      return status_.frames_sent;
    case proto::kRegCntDropped:
      return status_.dropped;
    case proto::kRegCntAborted:
      return status_.aborted;
    case proto::kRegCntSensorErrors:
      return status_.sensor_errors;
    case proto::kRegCntMisaligned:
      return status_.misaligned;
    case proto::kRegCntOverflows:
      return status_.overflow_words;
    case proto::kRegCntI2cErrors:
    case proto::kRegCntClear:
      return 0;
    case proto::kRegTimeUs:
      return static_cast<std::uint32_t>(time_us_);
    default:
      return regs_[a];
  }
}

void DeviceModel::write_one(std::uint8_t a, std::uint32_t v) {
  using namespace pipeline_reg;
  writes_.emplace_back(a, v);
  switch (a) {
    case kNodeY: {
      const std::uint32_t sel = regs_[kNodeSel];
      nodes_[node_key((sel >> 24) & 1u, (sel >> 12) & 0xFFFu, sel & 0xFFFu)] = {
          static_cast<std::int32_t>(regs_[kNodeX]), static_cast<std::int32_t>(v)};
      regs_[kNodeSel] = (sel & ~0xFFFu) | ((sel + 1) & 0xFFFu);
      return;
    }
    case proto::kRegCntClear:
      status_ = DeviceStatus{};
      return;
    case kId:
    case kStatus:
    case kLatency:
    case kMax:
    case proto::kRegBoardId:
    case proto::kRegBuildId:
    case proto::kRegProtocol:
      return;  // read-only
    default:
      if (a >= proto::kRegCntFrames && a <= proto::kRegCntI2cErrors) return;
      if (a == proto::kRegTimeUs) return;
      regs_[a] = v;
  }
}

int DeviceModel::register_read(std::uint16_t address, std::uint16_t mode,
                               std::span<std::uint8_t> data) {
  const std::size_t n = data.size() / 4;
  if (!options_.fpga_answers || data.size() % 4 != 0 || n == 0 || n > proto::kVrMaxWords ||
      mode > proto::kVrModeSame) {
    return LIBUSB_ERROR_PIPE;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint16_t a = mode == proto::kVrModeSame ? address : address + i;
    if (!register_exists(a)) return LIBUSB_ERROR_PIPE;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const auto a = static_cast<std::uint8_t>(mode == proto::kVrModeSame ? address : address + i);
    detail::put_u32(data, 4 * i, read_one(a));
  }
  return static_cast<int>(data.size());
}

int DeviceModel::register_write(std::uint16_t address, std::uint16_t mode,
                                std::span<const std::uint8_t> data) {
  const std::size_t n = data.size() / 4;
  if (!options_.fpga_answers || data.size() % 4 != 0 || n == 0 || n > proto::kVrMaxWords ||
      mode > proto::kVrModeSame) {
    return LIBUSB_ERROR_PIPE;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint16_t a = mode == proto::kVrModeSame ? address : address + i;
    if (!register_exists(a)) return LIBUSB_ERROR_PIPE;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const auto a = static_cast<std::uint8_t>(mode == proto::kVrModeSame ? address : address + i);
    write_one(a, detail::get_u32(data, 4 * i));
  }
  return static_cast<int>(data.size());
}

std::uint32_t DeviceModel::register_value(std::uint8_t address) const {
  return read_one(address);
}

const std::pair<std::int32_t, std::int32_t>* DeviceModel::node(int camera, int j, int n) const {
  const auto it =
      nodes_.find(node_key(static_cast<std::uint32_t>(camera), static_cast<std::uint32_t>(j),
                           static_cast<std::uint32_t>(n)));
  return it == nodes_.end() ? nullptr : &it->second;
}

BulkInAssembler::BulkInAssembler(std::size_t transfer_size, TransferSink sink)
    : buffer_(transfer_size), sink_(std::move(sink)) {
  if (transfer_size == 0 || transfer_size % proto::kUsbMaxPacket != 0) {
    throw Error("link: a bulk transfer of " + std::to_string(transfer_size) +
                " bytes is not a multiple of the packet size " +
                std::to_string(proto::kUsbMaxPacket));
  }
}

void BulkInAssembler::packet(std::span<const std::uint8_t> p) {
  std::memcpy(buffer_.data() + used_, p.data(), p.size());
  used_ += p.size();
  if (p.size() < proto::kUsbMaxPacket || used_ == buffer_.size()) flush();
}

void BulkInAssembler::flush() {
  if (used_ == 0) return;
  sink_(std::span<const std::uint8_t>(buffer_.data(), used_));
  used_ = 0;
}

}  // namespace glasses::link
