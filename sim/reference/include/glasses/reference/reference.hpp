// SPDX-License-Identifier: Apache-2.0
// The reference implementation of the stereo pipeline, written from docs/stereo-pipeline.md only.
// Every stage works on whole images and whole volumes, in the plainest loops, so that it can be
// checked against the text line by line. It is slow on purpose: it is a second opinion for the
// bit-exact model, not an engine for the glasses.
#pragma once

#include <cstddef>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "glasses/stereo/config.hpp"
#include "glasses/stereo/rect_table.hpp"

namespace glasses::reference {

/// A 3-D array indexed [y][x][d] (height x width x depth). Values are 16-bit: the specification
/// proves C <= 62, L_r <= 317 and S <= 1268 (section 5), so they fit with room to spare.
struct Volume {
  using Value = std::int16_t;
  int height = 0;
  int width = 0;
  int depth = 0;
  std::vector<Value> data;

  Volume() = default;
  Volume(int h, int w, int d, int fill = 0)
      : height(h),
        width(w),
        depth(d),
        data(static_cast<std::size_t>(h) * w * d, static_cast<Value>(fill)) {}
  Value& at(int y, int x, int d) { return data[index(y, x, d)]; }
  const Value& at(int y, int x, int d) const { return data[index(y, x, d)]; }

 private:
  [[nodiscard]] std::size_t index(int y, int x, int d) const {
    return (static_cast<std::size_t>(y) * width + x) * depth + d;
  }
};

/// A 2-D array of 64-bit census codes indexed [y][x].
struct CensusImage {
  int height = 0;
  int width = 0;
  std::vector<std::uint64_t> codes;

  std::uint64_t& at(int y, int x) { return codes[static_cast<std::size_t>(y) * width + x]; }
  std::uint64_t at(int y, int x) const { return codes[static_cast<std::size_t>(y) * width + x]; }
};

/// The four SGM paths of spec section 5, named by the neighbour they come from.
enum class Path { kA, kB, kC, kE };

// ---- Stages (spec sections 2 .. 9) ----

/// Section 2: rectify one raw 8-bit image with one camera's grid of the table. CV_8UC1 result.
cv::Mat rectify(const stereo::RectTable& table, const stereo::RectGrid& grid, const cv::Mat& raw);

/// Section 3: census code of every pixel.
CensusImage census(const cv::Mat& image, stereo::CensusWindow window);

/// Section 4: the cost volume C[y][x][d].
Volume costs(const CensusImage& left, const CensusImage& right, int disparities,
             stereo::CensusWindow window);

/// Section 5: the large penalty P2' of a step from q to p, whose left-image intensities are
/// intensity_p and intensity_q, with edge threshold E (0 = off).
int edge_p2(int p1, int p2, int edge_threshold, int intensity_p, int intensity_q);
/// Section 5: one path's volume L_r[y][x][d]; left is the rectified left image (CV_8UC1 of the
/// volume's size), whose intensity steps adapt P2.
Volume path_costs(const Volume& cost, const cv::Mat& left, Path path, int p1, int p2,
                  int edge_threshold);
/// Section 5: S = L_A + L_B + L_C + L_E.
Volume aggregate(const Volume& cost, const cv::Mat& left, int p1, int p2, int edge_threshold);

/// Section 6: d* of every pixel (CV_32SC1).
cv::Mat select_winner(const Volume& sum);
/// Section 6: 255 where the pixel passes the uniqueness test, 0 where not (CV_8UC1); all 255 for
/// uniqueness 0.
cv::Mat uniqueness_check(const Volume& sum, const cv::Mat& winner, int uniqueness);
/// Section 6: the right image's winner dR(xr) of every right pixel (CV_32SC1).
cv::Mat select_right_winner(const Volume& sum);
/// Section 6: 255 where the pixel passes the left-right check, 0 where not (CV_8UC1); all 255 for
/// tolerance -1.
cv::Mat left_right_check(const cv::Mat& winner, const cv::Mat& right_winner, int tolerance);

/// Section 7 for one pixel: the output word of winner d* with its neighbours' aggregated costs.
std::uint16_t subpixel_word(int winner, int disparities, int sm, int s0, int sp,
                            stereo::SubpixelFit fit);
/// Sections 7, 8: the output words (CV_16UC1); 0 where valid (CV_8UC1) is 0.
cv::Mat subpixel(const Volume& sum, const cv::Mat& winner, const cv::Mat& valid,
                 stereo::SubpixelFit fit);

/// Section 9: 3x3 median of the words, the outer rows and columns unchanged (CV_16UC1).
cv::Mat median(const cv::Mat& words);

/// The whole pipeline. rect may be null (inputs already rectified). Returns CV_16UC1.
cv::Mat compute_disparity(const stereo::StereoConfig& config, const stereo::RectTable* rect,
                          const cv::Mat& left, const cv::Mat& right);

/// Registers the engine "reference" with glasses::stereo's registry; idempotent.
void register_reference_engine();

}  // namespace glasses::reference
