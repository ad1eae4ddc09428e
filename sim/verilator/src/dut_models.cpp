// SPDX-License-Identifier: Apache-2.0
// The Verilated builds of stereo_top (sim/verilator/CMakeLists.txt) behind glasses::rtl::Dut.
#include <verilated.h>
#include <verilated_cov.h>
#include <verilated_fst_c.h>

#include <cstddef>
#include <cstdint>

#include "dut_builds.inc"  // generated: the Verilated builds' headers
#include "glasses/rtl/dut.hpp"
#include "glasses/stereo/error.hpp"

namespace glasses::rtl {
namespace {

constexpr int kMaxW = 1280;
constexpr int kMaxH = 512;
constexpr int kRectRows = 48;     // -GRROWS (sim/verilator/CMakeLists.txt)
constexpr int kMinGridShift = 3;  // -GMIN_GS

// A stereo_pkg position {v, x[11:0], y[12:0]} one column / one row further (no wrap: the faults
// are planted in the middle of a row).
constexpr std::uint32_t skip_column(std::uint32_t p) {
  return (p & ~(0xfffu << 13)) | ((((p >> 13) + 1) & 0xfffu) << 13);
}
constexpr std::uint32_t skip_row(std::uint32_t p) {
  return (p & ~0x1fffu) | ((p + 1) & 0x1fffu);
}

// kPlant: the build makes the signals of rtl/sva/stereo_plant.vlt writable (the kinds "plant" and
// "plant_check" of sim/verilator/CMakeLists.txt; dut_builds.inc includes their root headers).
template <class V, bool kTrace, bool kCoverage, bool kPlant = false>
class DutImpl final : public Dut {
 public:
  explicit DutImpl(BuildInfo info)
      : info_(std::move(info)), ctx_(std::make_unique<VerilatedContext>()) {
    ctx_->randReset(2);
    ctx_->fatalOnError(false);
    ctx_->traceEverOn(kTrace);
    top_ = std::make_unique<V>(ctx_.get(), "top");
    top_->clk_i = 0;
    top_->rst_ni = 1;
    top_->eval();
  }
  ~DutImpl() override {
    close_trace();
    top_->final();
  }

  const BuildInfo& info() const override { return info_; }

  void reset(int cycles) override {
    DutInputs idle;
    set_inputs(idle);
    top_->rst_ni = 0;
    for (int i = 0; i < cycles; ++i) {
      low_phase();
      rising_edge();
    }
    top_->rst_ni = 1;
    low_phase();
  }

  void pulse_reset() override { reset(1); }

  DutOutputs clock(const DutInputs& in) override {
    set_inputs(in);
    low_phase();
    DutOutputs out;
    out.in_ready = top_->in_ready_o != 0;
    out.out_valid = top_->out_valid_o != 0;
    out.data = static_cast<std::uint16_t>(top_->out_data_o);
    out.sof = top_->out_sof_o != 0;
    out.eol = top_->out_eol_o != 0;
    out.reg_rdata = top_->reg_rdata_o;
    rising_edge();
    return out;
  }

  std::uint32_t read_reg(std::uint8_t addr) override {
    top_->reg_addr_i = addr;
    top_->reg_we_i = 0;
    top_->eval();
    return top_->reg_rdata_o;
  }

  std::uint64_t cycles() const override { return cycles_; }
  bool assertion_failed() const override { return ctx_->gotError(); }

  bool plant(Fault fault) override {
    if constexpr (kPlant) {
      auto& r = *top_->rootp;
      switch (fault) {
        case Fault::kFifoCountLow:
          r.stereo_top__DOT__u_output__DOT__cnt_q =
              (r.stereo_top__DOT__u_output__DOT__cnt_q - 1) & 3;
          break;
        case Fault::kFifoHeadChange:
          if (r.stereo_top__DOT__u_output__DOT__rd_q != 0) {
            r.stereo_top__DOT__u_output__DOT__f1_q ^= 1;
          } else {
            r.stereo_top__DOT__u_output__DOT__f0_q ^= 1;
          }
          break;
        case Fault::kSkipColumn:
          // The step position and the positions kept one step ahead of it (rectify, census
          // centre: stereo_pkg position {v, x[11:0], y[12:0]}) skip a column together.
          r.stereo_top__DOT__xs_q = (r.stereo_top__DOT__xs_q + 1) & 0xfff;
          r.stereo_top__DOT__rect_q = skip_column(r.stereo_top__DOT__rect_q);
          r.stereo_top__DOT__cen_q = skip_column(r.stereo_top__DOT__cen_q);
          break;
        case Fault::kSkipRow:
          r.stereo_top__DOT__ys_q = (r.stereo_top__DOT__ys_q + 1) & 0x1fff;
          r.stereo_top__DOT__rect_q = skip_row(r.stereo_top__DOT__rect_q);
          r.stereo_top__DOT__cen_q = skip_row(r.stereo_top__DOT__cen_q);
          break;
        case Fault::kChainStage: {
          // ch_d holds D fields of IW = log2(D) bits, the ring's F slots of L = D/F stages; the
          // slot the last tick wrote is the last one (F = 1: the whole chain). Lane 3's d gets
          // bit 2 flipped (F = 1: stage 3, d <= 3, then claims 4..7).
          const int d = info_.disparities, lanes = d / info_.fold;
          int iw = 0;
          while ((1 << iw) < d) ++iw;
          const int bit = ((info_.fold - 1) * lanes + 3) * iw + 2;
          auto& chain = r.stereo_top__DOT__u_select__DOT__ch_d;
          chain[static_cast<std::size_t>(bit / 32)] ^= 1U << (bit % 32);
          break;
        }
        case Fault::kRecordDelay:
          // Stage 0 of u_rec: {d*, S(d*-1), S(d*), S(d*+1), unique}, S 10 bits: bits 0..31 hold
          // unique, S(d*+1), S(d*), S(d*-1) and the lowest bit of d*.
          r.stereo_top__DOT__u_select__DOT__u_rec__DOT__sr_q[0] ^= 0xffffffffU;
          break;
        case Fault::kP2Unclamped: {
          // regs_q is the configuration vector of stereo_pkg (C_P2 = 21, P2W = 8 bits: word 0,
          // bits 21..28); the test reads P2 back to confirm the field.
          constexpr int kP2Lsb = 21;
          r.stereo_top__DOT__regs_q[0] |= 0xffU << kP2Lsb;
          break;
        }
      }
      return true;  // the next clock's low phase evaluates the design with the planted value
    } else {
      (void)fault;
      return false;
    }
  }

  bool open_trace(const std::string& path) override {
    if constexpr (kTrace) {
      close_trace();
      trace_ = std::make_unique<VerilatedFstC>();
      top_->trace(trace_.get(), 99);
      trace_->open(path.c_str());
      return true;
    } else {
      (void)path;
      return false;
    }
  }

  void close_trace() override {
    if constexpr (kTrace) {
      if (trace_) {
        trace_->close();
        trace_.reset();
      }
    }
  }

  bool write_coverage(const std::string& path) override {
    if constexpr (kCoverage) {
      ctx_->coveragep()->write(path.c_str());
      return true;
    } else {
      (void)path;
      return false;
    }
  }

 private:
  void set_inputs(const DutInputs& in) {
    top_->in_valid_i = in.in_valid;
    top_->in_left_i = in.left;
    top_->in_right_i = in.right;
    top_->in_sof_i = in.sof;
    top_->in_eol_i = in.eol;
    top_->out_ready_i = in.out_ready;
    top_->reg_we_i = in.reg_we;
    top_->reg_addr_i = in.reg_addr;
    top_->reg_wdata_i = in.reg_wdata;
  }

  // A clock is two evaluations: the low phase with the clock's inputs (clk_i is already 0: the
  // outputs of the clock), then the rising edge. rising_edge() lowers clk_i without evaluating;
  // the next low_phase() evaluates that falling edge (no process is sensitive to it) together with
  // the next clock's inputs, so the former separate falling-edge evaluation is not needed.
  void low_phase() {
    top_->eval();
    if constexpr (kTrace) {
      // Once per clock (after reset the first clock evaluates its low phase a second time).
      if (trace_ && low_dumped_ != time_) {
        trace_->dump(time_ * 10 + 5);
        low_dumped_ = time_;
      }
    }
  }

  void rising_edge() {
    top_->clk_i = 1;
    top_->eval();
    ++time_;
    if constexpr (kTrace) {
      if (trace_) trace_->dump(time_ * 10);
    }
    top_->clk_i = 0;
    ++cycles_;
  }

  BuildInfo info_;
  std::unique_ptr<VerilatedContext> ctx_;
  std::unique_ptr<V> top_;
  std::unique_ptr<VerilatedFstC> trace_;
  std::uint64_t time_ = 0;
  std::uint64_t low_dumped_ = ~std::uint64_t{0};  // time_ of the last low-phase dump
  std::uint64_t cycles_ = 0;
};

}  // namespace

// The kinds of build (sim/verilator/CMakeLists.txt): "plant" (assertions, SVA, trace, coverage,
// the writable signals of the fault-planting tests), "plant_check" (the same without coverage),
// "check" (assertions, SVA, trace), "fast".
namespace {
enum class Kind { plant, plant_check, check, fast };

template <Kind kKind>
BuildInfo build_info(const char* name, int d, int cw, int ch, int fold) {
  return BuildInfo{name,
                   d,
                   cw,
                   ch,
                   kMaxW,
                   kMaxH,
                   kKind == Kind::fast,
                   kKind == Kind::plant,
                   kKind != Kind::fast,
                   kRectRows,
                   kMinGridShift,
                   fold,
                   kKind == Kind::plant || kKind == Kind::plant_check};
}

template <class V, Kind kKind>
std::unique_ptr<Dut> make_impl(const BuildInfo& b) {
  if constexpr (kKind == Kind::plant) return std::make_unique<DutImpl<V, true, true, true>>(b);
  if constexpr (kKind == Kind::plant_check) {
    return std::make_unique<DutImpl<V, true, false, true>>(b);
  }
  if constexpr (kKind == Kind::check) return std::make_unique<DutImpl<V, true, false>>(b);
  if constexpr (kKind == Kind::fast) return std::make_unique<DutImpl<V, false, false>>(b);
}
}  // namespace

std::vector<BuildInfo> builds() {
  std::vector<BuildInfo> all;
#define GLASSES_RTL_BUILD(id, d, cw, ch, f, kind) \
  all.push_back(build_info<Kind::kind>(#id, d, cw, ch, f));
#include "dut_builds.inc"
#undef GLASSES_RTL_BUILD
  return all;
}

std::unique_ptr<Dut> make_dut(std::string_view build) {
  for (const BuildInfo& b : builds()) {
    if (b.name != build) continue;
#define GLASSES_RTL_BUILD(id, d, cw, ch, f, kind) \
  if (b.name == #id) return make_impl<Vstereo_##id, Kind::kind>(b);
#include "dut_builds.inc"
#undef GLASSES_RTL_BUILD
  }
  throw Error("rtl: no Verilated build named '" + std::string(build) + "'");
}

}  // namespace glasses::rtl
