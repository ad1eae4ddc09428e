// SPDX-License-Identifier: Apache-2.0
// The one parameter set of the stereo pipeline (docs/stereo-pipeline.md). Every engine — model,
// reference, fast, rtl — takes exactly this struct, so that equal configs mean equal outputs.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace glasses::stereo {

/// Census window, width x height; the centre pixel is excluded from the bit string.
enum class CensusWindow : std::uint8_t { k5x5, k7x7, k9x7 };

/// Sub-pixel fit through S(d*-1), S(d*), S(d*+1).
enum class SubpixelFit : std::uint8_t { kEquiangular, kParabola };

int census_width(CensusWindow w);
int census_height(CensusWindow w);
/// Number of bits of the census code: width * height - 1 (24, 48 or 62).
int census_bits(CensusWindow w);

std::string_view to_string(CensusWindow w);
std::string_view to_string(SubpixelFit f);
/// Parse "5x5", "7x7", "9x7"; false when the text names no window.
bool parse_census_window(std::string_view text, CensusWindow& out);
/// Parse "equiangular", "parabola"; false otherwise.
bool parse_subpixel_fit(std::string_view text, SubpixelFit& out);

/// Limits of the run-time parameters; the bit widths of docs/stereo-pipeline.md depend on them.
inline constexpr int kMaxP1 = 127;
/// Largest path value: SGM path values are 8 bits (docs/stereo-pipeline.md, section 5).
inline constexpr int kMaxPathValue = 255;
/// Largest P2 for a window: path values stay within kMaxPathValue when N + P2 <= 255, N the census
/// bits (193 for 9x7, 207 for 7x7, 231 for 5x5).
int max_p2(CensusWindow w);
inline constexpr int kMaxUniqueness = 99;
inline constexpr int kMaxLrTolerance = 7;
inline constexpr int kMaxEdgeThreshold = 255;

struct StereoConfig {
  int width = 0;         ///< image width in pixels (> disparities)
  int height = 0;        ///< image height in pixels (>= census window height)
  int disparities = 64;  ///< search range D: 32, 64 or 128; d in [0, D-1]
  CensusWindow census = CensusWindow::k9x7;
  int p1 = 12;             ///< SGM small penalty, 0..kMaxP1
  int p2 = 120;            ///< SGM large penalty, p1..max_p2(census)
  int edge_threshold = 8;  ///< intensity step (0..255) from which P2 is halved; 0 disables
  int uniqueness = 0;      ///< percent, 0..kMaxUniqueness; 0 disables the test
  int lr_tolerance = 3;    ///< left-right tolerance in pixels, 0..kMaxLrTolerance; -1 disables
  SubpixelFit fit = SubpixelFit::kEquiangular;
  bool median = true;  ///< 3x3 median on the output

  /// Empty when the config is usable, otherwise a one-line message naming the bad field.
  [[nodiscard]] std::string validate() const;
  /// Same as validate() but without the image size (for configs before images are known).
  [[nodiscard]] std::string validate_parameters() const;
};

bool operator==(const StereoConfig& a, const StereoConfig& b);

/// One-line human-readable summary, e.g. "D64 9x7 P1=10 P2=120 U=5 LR=1 equiangular median".
std::string describe(const StereoConfig& c);

}  // namespace glasses::stereo
