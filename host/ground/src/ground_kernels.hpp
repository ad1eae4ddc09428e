// SPDX-License-Identifier: Apache-2.0
// The ground stage's per-pixel loops as SIMD kernels (ground_kernels.cpp: Google Highway, compiled
// for every attainable target, the best one the CPU supports chosen at run time). Integer lanes
// only (and plain loads of floats), so every target gives the bytes of the scalar loops they
// replace exactly (test_ground, GroundKernels.*). Internal to glasses_ground.
#pragma once

#include <cstddef>
#include <cstdint>

namespace glasses::ground::kernels {

/// Elements a caller keeps readable (and writable, for outputs) past the end of a row that a
/// kernel reads in whole vectors: the widest vector's 16-bit lanes.
inline constexpr int kSlack = 64;

/// Confidence counts of one output row (DisparityConfidence::compute): p points at column 0 of
/// the row in a padded frame of stride pw (invalid words as 0xFFFF, kOutsideWord around), where
/// every word that is not 0xFFFF is farther than every tolerance from 0xFFFF. For u in [0, w):
/// agree[u] = samples q of the window (q = p + i step + j step pw, |i|, |j| <= n, p included)
/// with |q - p[u]| <= tolerance[|j|]; samples[u] = those with q != 0xFFFF. Reads w + kSlack
/// elements of each sample row and writes w rounded up to the vector size.
void confidence_counts(const std::uint16_t* p, std::ptrdiff_t pw, int w, int n, int step,
                       const std::uint16_t* tolerance, std::uint16_t* agree,
                       std::uint16_t* samples);

/// One row of ObstacleMapper::build's labels (values of Label): kOutside for 0xFFFF, else kUnknown
/// for 0 or conf[u] < min_confidence, else kDropOff for p[u] < drop_word, else kObstacle for
/// p[u] > obstacle_word, else kGround.
void label_row(const std::uint16_t* p, const std::uint8_t* conf, std::uint8_t* out, int w,
               std::uint16_t obstacle_word, std::uint16_t drop_word, std::uint8_t min_confidence);

/// z[u] = lut[p[u]] for p[u] < lut_size, 0 for 0xFFFF, else fb8 / p[u].
void depth_row(const std::uint16_t* p, float* z, int w, const float* lut, int lut_size, float fb8);

/// Nearest-neighbour rotation of one row segment (rotate_disparity): out[u] = base[(y >> 16) *
/// stride + (x >> 16)] for u in [u0, u1), x = x0 + (u - u0) dx, y = y0 + (u - u0) dy (16.16 fixed
/// point), every source inside the frame of `elements` words.
void rotate_segment(const std::uint16_t* base, std::ptrdiff_t stride, std::size_t elements,
                    std::uint16_t* out, int u0, int u1, std::int32_t x0, std::int32_t y0,
                    std::int32_t dx, std::int32_t dy);

/// The roll estimate's iso-disparity band over rows [v0, v1) of a frame (stride in words): for
/// every pixel with p - lo in [0, span], sum[u] += v and ++count[u].
void band_rows(const std::uint16_t* frame, std::ptrdiff_t stride, int v0, int v1, int w, int lo,
               unsigned span, std::int32_t* sum, std::int32_t* count);

/// The valid words of a v-disparity row (VDisparity::compute): those with p[u] - 1 < limit
/// (1 .. limit; limit < 0xFFFF): their number, smallest and largest (limit + 1 and 0 when none).
void valid_range(const std::uint16_t* p, int w, unsigned limit, int& count, unsigned& lo,
                 unsigned& hi);

/// The speckle filter's window test (ObstacleMapper's morph): out[u] = 1 when the byte sum (modulo
/// 256) of rows[0][u] .. rows[count - 1][u] is at least need, else 0; rows may overlap (shifted
/// pointers into one row: the sum along a row). count <= kMaxWindowRows.
inline constexpr int kMaxWindowRows = 33;
void window_count(const std::uint8_t* const* rows, int count, int w, std::uint8_t need,
                  std::uint8_t* out);

/// The Highway target the kernels run on now (e.g. "AVX3_DL", "NEON", "EMU128").
const char* active_target();

}  // namespace glasses::ground::kernels
