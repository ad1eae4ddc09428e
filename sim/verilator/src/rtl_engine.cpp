// SPDX-License-Identifier: Apache-2.0
// The "rtl" engine (glasses/rtl/rtl_engine.hpp): raw pixels into the Verilated pipeline, whose
// rectify stage runs the calibration table (loaded into the design once; an identity table or
// none: rectification off, which the specification defines as the same).
#include "glasses/rtl/rtl_engine.hpp"

#include <memory>
#include <string>

#include "glasses/rtl/dut.hpp"
#include "glasses/rtl/harness.hpp"
#include "glasses/stereo/engine.hpp"
#include "glasses/stereo/error.hpp"

namespace glasses::rtl {

namespace {

std::string build_for(const stereo::StereoConfig& c) {
  const int w = stereo::census_width(c.census), h = stereo::census_height(c.census);
  for (const BuildInfo& b : builds()) {
    if (b.disparities != c.disparities || b.census_w != w || b.census_h != h) continue;
    // Prefer the speed build when one exists for these parameters.
    if (b.fast) return b.name;
  }
  for (const BuildInfo& b : builds()) {
    if (b.disparities == c.disparities && b.census_w == w && b.census_h == h) return b.name;
  }
  throw Error("rtl engine: no Verilated build for D" + std::to_string(c.disparities) + " " +
              std::string(stereo::to_string(c.census)) + " (builds: D32 5x5, D64 9x7, D128 9x7)");
}

class RtlEngine final : public stereo::Engine {
 public:
  explicit RtlEngine(const stereo::EngineOptions& o)
      : config_(o.config), rect_(o.rect), dut_(make_dut(build_for(o.config))) {
    if (rect_ && rect_->is_identity()) rect_.reset();
    // Refuses configs and tables the build cannot run (size, grid, lag, ring rows).
    (void)register_writes(dut_->info(), config_, rect_.get());
  }
  std::string_view name() const override { return "rtl"; }
  const stereo::StereoConfig& config() const override { return config_; }
  void compute(const cv::Mat& left, const cv::Mat& right, cv::Mat& disparity) override {
    stereo::check_engine_inputs(config_, left, right);
    run_frame(*dut_, config_, rect_.get(), !table_loaded_, left, right, disparity);
    table_loaded_ = true;
  }

 private:
  stereo::StereoConfig config_;
  std::shared_ptr<const stereo::RectTable> rect_;
  std::unique_ptr<Dut> dut_;
  bool table_loaded_ = false;
};

}  // namespace

void register_rtl_engine() {
  stereo::register_engine(
      "rtl", [](const stereo::EngineOptions& o) { return std::make_unique<RtlEngine>(o); });
}

}  // namespace glasses::rtl
