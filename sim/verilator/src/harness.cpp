// SPDX-License-Identifier: Apache-2.0
// The cycle-accurate harness (glasses/rtl/harness.hpp). The timing rule it checks is the one of
// rtl/README.md, restated here as a few lines of C++ (struct Control) and applied to the same
// inputs as the design; every clock's in_ready and out_valid must agree with it.
#include "glasses/rtl/harness.hpp"

#include <cstdio>
#include <deque>
#include <fstream>
#include <random>
#include <sstream>

#include "glasses/link/pipeline_registers.hpp"
#include "glasses/model/model.hpp"
#include "glasses/stereo/error.hpp"

namespace glasses::rtl {

namespace {

// Register addresses (rtl/README.md, "Register map").
constexpr std::uint8_t kRegStatus = link::pipeline_reg::kStatus;
constexpr std::uint8_t kRegLatency = link::pipeline_reg::kLatency;

// The documented control rule: steps, the two-word output FIFO, frame start and end.
struct Control {
  int busy = 0;  // clocks of the current step still to come (a step is F clocks)
  bool run = false;
  long s = 0;
  long w = 0, h = 0, lat = 0;
  int frame = -1;
  std::deque<std::pair<int, long>> fifo;  // (frame, word index)
};

}  // namespace

long latency_steps(const BuildInfo& b, int width, int rect_lag) {
  // The folded stages' 6 ticks (census output to select input) are ceil(6 / F) steps.
  constexpr int kFoldTicks = 6;
  const int rx = b.census_w / 2, ry = b.census_h / 2;
  const int folded_steps = (kFoldTicks + b.fold - 1) / b.fold;
  return static_cast<long>(ry + 1 + rect_lag) * width + rx + b.disparities + 21 - kFoldTicks +
         folded_steps;
}

namespace {

link::PipelineBuild pipeline_build(const BuildInfo& b) {
  link::PipelineBuild p;
  p.disparities = b.disparities;
  p.census_w = b.census_w;
  p.census_h = b.census_h;
  p.max_width = b.max_width;
  p.max_height = b.max_height;
  p.rect_rows = b.rect_rows;
  p.min_grid_shift = b.min_grid_shift;
  return p;
}

}  // namespace

// The register values are the host's (host/link, pipeline_registers.hpp): one implementation for
// the glasses and the simulation.
RectSchedule rect_schedule(const BuildInfo& b, const stereo::RectTable& t) {
  const link::RectSchedule sc = link::rect_schedule(pipeline_build(b), t);
  return RectSchedule{sc.lag_rows, sc.ring_rows};
}

std::vector<std::pair<std::uint8_t, std::uint32_t>> table_writes(const stereo::RectTable& t) {
  return link::rect_table_writes(t);
}

std::vector<std::pair<std::uint8_t, std::uint32_t>> register_writes(const BuildInfo& b,
                                                                    const stereo::StereoConfig& c,
                                                                    const stereo::RectTable* rect,
                                                                    RectSchedule* schedule) {
  std::vector<std::pair<std::uint8_t, std::uint32_t>> writes =
      link::pipeline_register_writes(pipeline_build(b), c, rect);
  if (schedule != nullptr) *schedule = rect != nullptr ? rect_schedule(b, *rect) : RectSchedule{};
  return writes;
}

namespace {

SessionReport run_impl(Dut& dut, const std::vector<FrameSpec>& frames, const RunOptions& opt) {
  const BuildInfo& b = dut.info();
  SessionReport rep;
  auto fail = [&](const std::string& what) {
    if (rep.first_error.empty()) rep.first_error = what;
  };
  std::vector<cv::Mat> expected(frames.size());
  std::vector<int> lag(frames.size(), 0);
  std::vector<std::vector<std::pair<std::uint8_t, std::uint32_t>>> writes(frames.size());
  double budget = 10000;
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const FrameSpec& fs = frames[f];
    if (fs.left.type() != CV_8UC1 || fs.right.type() != CV_8UC1 ||
        fs.left.size() != fs.right.size() || fs.config.width != fs.left.cols ||
        fs.config.height != fs.left.rows) {
      throw Error("rtl harness: frame " + std::to_string(f) + " has inconsistent images");
    }
    RectSchedule sc;
    writes[f] = register_writes(b, fs.config, fs.rect.get(), &sc);  // validates
    lag[f] = sc.lag_rows;
    if (fs.rect) {
      budget += 4.0 * static_cast<double>(fs.rect->nodes_x) * fs.rect->nodes_y + 100.0;
    }
    model::StereoModel m(fs.config, fs.rect);
    m.compute(fs.left, fs.right, expected[f]);
    FrameReport fr;
    fr.words = cv::Mat::zeros(fs.left.size(), CV_16UC1);
    const long n = static_cast<long>(fs.config.width) * fs.config.height;
    const long lat = latency_steps(b, fs.config.width, lag[f]);
    fr.expected_words = fs.truncate_after >= 0 ? std::max(0L, fs.truncate_after - lat) : n;
    rep.frames.push_back(fr);
    budget += static_cast<double>(n + lat) * 3.0 * b.fold /
              ((1.0 - opt.in_bubble) * (1.0 - opt.out_stall));
  }

  dut.reset(4);
  const std::uint64_t cycle0 = dut.cycles();
  std::mt19937 rng(opt.seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  Control ctl;
  std::deque<std::pair<std::uint8_t, std::uint32_t>> regq;
  std::size_t regs_frame = frames.size();     // the frame whose registers have been queued
  long pending = frames.empty() ? -1 : 0;     // the frame whose registers are to be queued
  const stereo::RectTable* loaded = nullptr;  // table in the design's memories
  std::size_t src_f = 0;
  // A new table is written only while no frame runs (after the previous frame's last word, or
  // after a truncated frame's last pixel: no step is taken until the next start of frame).
  auto queue_pending = [&]() {
    if (pending < 0) return;
    const auto f = static_cast<std::size_t>(pending);
    const stereo::RectTable* t = frames[f].rect.get();
    if (t != nullptr && t != loaded) {
      const bool prev_truncated = f > 0 && frames[f - 1].truncate_after >= 0;
      if (src_f != f || (ctl.run && !prev_truncated)) return;
      for (const auto& w : table_writes(*t)) regq.push_back(w);
      loaded = t;
    }
    for (const auto& w : writes[f]) regq.push_back(w);
    regs_frame = f;
    pending = -1;
  };
  long src_k = 0;
  bool presenting = false;
  // The LATENCY register is checked in the clock from which it holds the running frame's LAT.
  std::uint64_t latency_check_cycle = 0;  // 0: no check pending
  long latency_expected = 0;

  auto frame_len = [&](std::size_t f) {
    const long n = static_cast<long>(frames[f].config.width) * frames[f].config.height;
    return frames[f].truncate_after >= 0 ? std::min(n, frames[f].truncate_after) : n;
  };

  while (true) {
    if (src_f >= frames.size() && !ctl.run && ctl.fifo.empty()) break;
    if (static_cast<double>(dut.cycles() - cycle0) > budget) {
      fail("timeout: the session did not finish within " + std::to_string(budget) + " clocks");
      break;
    }
    if (latency_check_cycle != 0 && dut.cycles() >= latency_check_cycle) {
      const long got = static_cast<long>(dut.read_reg(kRegLatency));
      if (got != latency_expected) {
        fail("LATENCY register " + std::to_string(got) + " " +
             std::to_string(kLatencyRegisterClocks + 1) +
             " clocks after the start of frame, documented formula " +
             std::to_string(latency_expected));
      }
      latency_check_cycle = 0;
    }
    queue_pending();
    DutInputs in;
    if (!regq.empty()) {
      in.reg_we = true;
      in.reg_addr = regq.front().first;
      in.reg_wdata = regq.front().second;
    }
    if (!presenting && src_f < frames.size()) {
      const bool regs_done = regs_frame == src_f && regq.empty();
      if ((src_k > 0 || regs_done) && uni(rng) >= opt.in_bubble) presenting = true;
    }
    if (presenting) {
      const FrameSpec& fs = frames[src_f];
      const int wd = fs.config.width;
      const int x = static_cast<int>(src_k % wd), y = static_cast<int>(src_k / wd);
      in.in_valid = true;
      in.left = fs.left.at<std::uint8_t>(y, x);
      in.right = fs.right.at<std::uint8_t>(y, x);
      in.sof = src_k == 0;
      in.eol = (x == wd - 1) != (fs.bad_eol && src_k == 3);
    }
    in.out_ready = uni(rng) >= opt.out_stall;

    const DutOutputs out = dut.clock(in);
    if (in.reg_we) regq.pop_front();

    // The documented rule for this clock.
    const bool room = ctl.fifo.size() < 2;
    const bool input_step = ctl.run && ctl.s < ctl.w * ctl.h;
    const bool busy = ctl.busy > 0;
    const bool exp_in_ready = !busy && room && (!ctl.run || input_step);
    const bool exp_out_valid = !ctl.fifo.empty();
    if (out.in_ready != exp_in_ready || out.out_valid != exp_out_valid) {
      ++rep.timing_errors;
      std::ostringstream os;
      os << "clock " << dut.cycles() - 1 - cycle0 << ": in_ready " << out.in_ready << " (rule "
         << exp_in_ready << "), out_valid " << out.out_valid << " (rule " << exp_out_valid << ")";
      fail(os.str());
    }
    if (exp_out_valid && in.out_ready) {
      const auto [f, k] = ctl.fifo.front();
      ctl.fifo.pop_front();
      if (out.out_valid) {
        FrameReport& fr = rep.frames[static_cast<std::size_t>(f)];
        const int wd = frames[static_cast<std::size_t>(f)].config.width;
        const int x = static_cast<int>(k % wd), y = static_cast<int>(k / wd);
        const std::uint16_t want = expected[static_cast<std::size_t>(f)].at<std::uint16_t>(y, x);
        fr.words.at<std::uint16_t>(y, x) = out.data;
        ++fr.words_out;
        fr.last_out_cycle = dut.cycles() - 1 - cycle0;
        if (out.data != want) {
          ++fr.mismatches;
          ++rep.mismatches;
          std::ostringstream os;
          os << "frame " << f << " pixel (" << x << ", " << y << "): rtl " << out.data << ", model "
             << want;
          fail(os.str());
        }
        if (out.sof != (k == 0) || out.eol != (x == wd - 1)) {
          ++fr.flag_errors;
          ++rep.flag_errors;
          fail("frame " + std::to_string(f) + " word " + std::to_string(k) + ": wrong flags");
        }
      }
    }
    const bool start = !busy && room && in.in_valid && in.sof && (!ctl.run || input_step);
    const bool en = start || (!busy && room && ctl.run && (!input_step || in.in_valid));
    if (busy) --ctl.busy;
    if (en) {
      ctl.busy = b.fold - 1;
      const long k = start ? 0 : ctl.s;
      if (start) {
        const FrameSpec& fs = frames[src_f];
        ctl.run = true;
        ctl.frame = static_cast<int>(src_f);
        ctl.w = fs.config.width;
        ctl.h = fs.config.height;
        ctl.lat = latency_steps(b, fs.config.width, lag[src_f]);
        rep.frames[src_f].first_in_cycle = dut.cycles() - 1 - cycle0;
      } else {
        const long wi = k - ctl.lat;
        if (wi >= 0 && wi < ctl.w * ctl.h) {
          ctl.fifo.emplace_back(ctl.frame, wi);
          if (wi == ctl.w * ctl.h - 1) ctl.run = false;
        }
      }
      ctl.s = k + 1;
    }

    // The source: a beat taken by the design.
    if (in.in_valid && out.in_ready) {
      presenting = false;
      if (src_k == 0) {
        // In the clock after the start step LATENCY is being computed (reads 0); the frame's LAT
        // is checked kLatencyRegisterClocks clocks later.
        if (dut.read_reg(kRegLatency) != 0) {
          fail("LATENCY register not 0 in the clock after the start of frame (being computed)");
        }
        latency_check_cycle = dut.cycles() + static_cast<std::uint64_t>(kLatencyRegisterClocks);
        latency_expected = ctl.lat;
        if (src_f + 1 < frames.size()) pending = static_cast<long>(src_f + 1);
      }
      ++src_k;
      if (src_k >= frame_len(src_f)) {
        const bool do_reset = frames[src_f].reset_after;
        ++src_f;
        src_k = 0;
        if (do_reset) {
          dut.reset(2);
          ctl = Control{};
          latency_check_cycle = 0;
          regq.clear();  // (the table memories keep their contents through reset)
          pending = src_f < frames.size() ? static_cast<long>(src_f) : -1;
          regs_frame = frames.size();
        }
      }
    }
  }
  if (dut.assertion_failed()) fail("an assertion of the design failed (see the log)");
  rep.cycles = dut.cycles() - cycle0;
  rep.status = dut.read_reg(kRegStatus);
  for (std::size_t f = 0; f < frames.size(); ++f) {
    if (!frames[f].reset_after && rep.frames[f].words_out != rep.frames[f].expected_words) {
      fail("frame " + std::to_string(f) + ": " + std::to_string(rep.frames[f].words_out) +
           " words, expected " + std::to_string(rep.frames[f].expected_words));
    }
  }
  return rep;
}

}  // namespace

SessionReport run_session(Dut& dut, const std::vector<FrameSpec>& frames, const RunOptions& opt) {
  SessionReport rep = run_impl(dut, frames, opt);
  if (!rep.ok() && !opt.fst_on_failure.empty() && dut.open_trace(opt.fst_on_failure)) {
    (void)run_impl(dut, frames, opt);
    dut.close_trace();
    rep.trace_written = true;
  }
  return rep;
}

void run_frame(Dut& dut, const stereo::StereoConfig& config, const stereo::RectTable* rect,
               bool load_table, const cv::Mat& left, const cv::Mat& right, cv::Mat& disparity) {
  const BuildInfo& b = dut.info();
  RectSchedule sc;
  auto writes = register_writes(b, config, rect, &sc);
  const int lag = sc.lag_rows;
  if (rect != nullptr && load_table) {
    auto tw = table_writes(*rect);
    writes.insert(writes.begin(), tw.begin(), tw.end());
  }
  const int w = config.width, h = config.height;
  if (left.type() != CV_8UC1 || right.type() != CV_8UC1 || left.cols != w || left.rows != h ||
      right.size() != left.size()) {
    throw Error("rtl: images must be CV_8UC1 of the configured size");
  }
  disparity.create(h, w, CV_16UC1);
  dut.reset(2);  // a known state whatever happened before (registers are rewritten below)
  for (const auto& [addr, value] : writes) {
    DutInputs in;
    in.reg_we = true;
    in.reg_addr = addr;
    in.reg_wdata = value;
    (void)dut.clock(in);
  }
  const long n = static_cast<long>(w) * h;
  const double budget = 3.0 * b.fold * static_cast<double>(n + latency_steps(b, w, lag)) + 1000.0;
  long sent = 0, got = 0;
  const std::uint64_t c0 = dut.cycles();
  while (got < n) {
    if (static_cast<double>(dut.cycles() - c0) > budget) throw Error("rtl: frame timed out");
    DutInputs in;
    in.out_ready = true;
    if (sent < n) {
      const int x = static_cast<int>(sent % w), y = static_cast<int>(sent / w);
      in.in_valid = true;
      in.left = left.at<std::uint8_t>(y, x);
      in.right = right.at<std::uint8_t>(y, x);
      in.sof = sent == 0;
      in.eol = x == w - 1;
    }
    const DutOutputs out = dut.clock(in);
    if (in.in_valid && out.in_ready) ++sent;
    if (out.out_valid) {
      const int x = static_cast<int>(got % w), y = static_cast<int>(got / w);
      if (out.sof != (got == 0) || out.eol != (x == w - 1)) throw Error("rtl: wrong output flags");
      disparity.at<std::uint16_t>(y, x) = out.data;
      ++got;
    }
  }
}

std::pair<long, long> coverage_summary(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error("rtl: cannot read coverage file " + path);
  std::string line;
  long hit = 0, total = 0;
  while (std::getline(in, line)) {
    if (line.size() < 3 || line[0] != 'C' || line[1] != ' ') continue;
    const std::size_t sp = line.find_last_of(' ');
    if (sp == std::string::npos) continue;
    ++total;
    if (std::stol(line.substr(sp + 1)) > 0) ++hit;
  }
  return {hit, total};
}

}  // namespace glasses::rtl
