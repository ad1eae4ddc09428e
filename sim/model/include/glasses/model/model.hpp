// SPDX-License-Identifier: Apache-2.0
// The bit-exact model of the stereo pipeline (docs/stereo-pipeline.md), organised as the hardware
// works: rows stream in, each stage keeps only the line buffers the specification lists, and
// disparity rows stream out in raster order. It is the oracle for the RTL and the fast engine.
#pragma once

#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

#include "glasses/stereo/config.hpp"
#include "glasses/stereo/engine.hpp"
#include "glasses/stereo/rect_table.hpp"

namespace glasses::model {

/// Stage functions, exposed so tests can check them on hand-computed cases.
/// Census code of pixel (x, y) of an 8-bit image (spec section 3).
std::uint64_t census_code(const cv::Mat& image, int x, int y, stereo::CensusWindow window);
/// One SGM step (spec section 5): prev = L_r(q, .) (D values), cost = C(p, .), out = L_r(p, .),
/// path values of 8 bits. Throws glasses::Error when a value exceeds 255, which the spec's bound
/// P2 <= 255 - N rules out.
void sgm_step(const std::uint8_t* prev, const std::uint8_t* cost, int disparities, int p1, int p2,
              std::uint8_t* out);
/// P2 of one path step (spec section 5): halved, not below P1, when the left image's intensity
/// changes by at least the edge threshold between the predecessor and the pixel.
int effective_p2(const stereo::StereoConfig& config, int intensity_step);
/// Sub-pixel word (spec sections 7, 8) from the winner and its neighbours' aggregated costs.
std::uint16_t subpixel_value(int winner, int disparities, int sm, int s0, int sp,
                             stereo::SubpixelFit fit);

/// The streaming model. push_rows() takes raw input rows in order; completed disparity rows are
/// appended to the output frame in raster order.
class StereoModel {
 public:
  StereoModel(const stereo::StereoConfig& config, std::shared_ptr<const stereo::RectTable> rect);
  ~StereoModel();
  StereoModel(const StereoModel&) = delete;
  StereoModel& operator=(const StereoModel&) = delete;

  /// Whole frame: streams all rows through the pipeline. disparity becomes CV_16UC1.
  void compute(const cv::Mat& left, const cv::Mat& right, cv::Mat& disparity);

 private:
  struct State;
  std::unique_ptr<State> state_;
};

/// Registers the "model" engine with glasses::stereo's registry; idempotent.
void register_model_engine();

}  // namespace glasses::model
