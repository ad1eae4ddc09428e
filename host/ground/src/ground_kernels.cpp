// SPDX-License-Identifier: Apache-2.0
// SIMD kernels of the ground stage (ground_kernels.hpp), written once with Google Highway and
// compiled for every attainable target (x86 SSSE3 .. AVX-512/AVX3_DL, Arm NEON and the portable
// fallback); the best target the CPU supports is chosen at run time (HWY_DYNAMIC_DISPATCH), as
// the fast engine does (host/stereo/src/fast_kernels.cpp). Integer lanes and plain loads only: no
// floating-point arithmetic in a kernel, so no target can round differently from the scalar loops
// (the depth's rare division stays in the scalar tail), and the armhf NEON code holds no VFPv4
// instruction.

// The targets compiled (every attainable one, AVX3_DL, no scalable vectors): simd_targets.hpp.
#include "glasses/stereo/simd_targets.hpp"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "ground_kernels.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
// Must come after foreach_target.h.
#include <hwy/highway.h>

#include <bit>
#include <cstddef>
#include <cstdint>

#include "glasses/ground/obstacle_map.hpp"
#include "glasses/ground/vdisparity.hpp"
#include "ground_kernels.hpp"

#ifndef GLASSES_GROUND_KERNELS_ONCE
#define GLASSES_GROUND_KERNELS_ONCE
namespace glasses::ground::kernels::detail {
constexpr std::uint16_t kOutside = kOutsideWord;
constexpr auto kOut = static_cast<std::uint8_t>(Label::kOutside);
constexpr auto kGnd = static_cast<std::uint8_t>(Label::kGround);
constexpr auto kObs = static_cast<std::uint8_t>(Label::kObstacle);
constexpr auto kDrop = static_cast<std::uint8_t>(Label::kDropOff);
constexpr auto kUnk = static_cast<std::uint8_t>(Label::kUnknown);
static_assert(kOutside == 0xFFFF, "the kernels' outside word");
static_assert(std::endian::native == std::endian::little,
              "rotate_segment reads a 16-bit word as the low half of a 32-bit gather");
}  // namespace glasses::ground::kernels::detail
#endif

HWY_BEFORE_NAMESPACE();
namespace glasses::ground::kernels::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;
using namespace glasses::ground::kernels::detail;

// Runs block(u) on the columns [0, w) in vectors of `lanes`; the last vector overlaps the one
// before it (the same columns again, which every block here writes identically). Returns the
// first column left to a scalar loop: w, or 0 when the row is narrower than a vector.
template <class Block>
int VectorColumns(int w, int lanes, const Block& block) {
  int u = 0;
  for (; u + lanes <= w; u += lanes) block(u);
  if (u < w && w >= lanes) {
    block(w - lanes);
    u = w;
  }
  return u;
}

void ConfidenceCounts(const std::uint16_t* p, std::ptrdiff_t pw, int w, int n, int step,
                      const std::uint16_t* tolerance, std::uint16_t* agree,
                      std::uint16_t* samples) {
  const hn::ScalableTag<std::uint16_t> d;
  const int lanes = static_cast<int>(hn::Lanes(d));
  const auto zero = hn::Zero(d);
  const auto outside = hn::Set(d, kOutside);
  for (int u = 0; u < w; u += lanes) {
    const auto centre = hn::LoadU(d, p + u);
    auto agreeing = zero, valid = zero;
    for (int j = -n; j <= n; ++j) {
      const std::uint16_t* row = p + u + static_cast<std::ptrdiff_t>(j * step) * pw;
      const auto tol = hn::Set(d, tolerance[j < 0 ? -j : j]);
      for (int i = -n; i <= n; ++i) {
        const auto q = hn::LoadU(d, row + i * step);
        const auto diff = hn::Or(hn::SaturatedSub(centre, q), hn::SaturatedSub(q, centre));
        // |q - p| <= tol; a mask's vector is all ones (-1): subtracting it counts one.
        agreeing = hn::Sub(agreeing, hn::VecFromMask(d, hn::Eq(hn::SaturatedSub(diff, tol), zero)));
        valid = hn::Sub(valid, hn::VecFromMask(d, hn::Ne(q, outside)));
      }
    }
    hn::StoreU(agreeing, d, agree + u);
    hn::StoreU(valid, d, samples + u);
  }
}

void LabelRow(const std::uint16_t* p, const std::uint8_t* conf, std::uint8_t* out, int w,
              std::uint16_t obstacle_word, std::uint16_t drop_word, std::uint8_t min_confidence) {
  const hn::ScalableTag<std::int16_t> di;
  const hn::RebindToUnsigned<decltype(di)> d;
  const hn::Rebind<std::uint8_t, decltype(d)> d8;
  const int lanes = static_cast<int>(hn::Lanes(d));
  const auto zero = hn::Zero(d);
  const auto ow = hn::Set(d, obstacle_word), dw = hn::Set(d, drop_word);
  const auto mc = hn::Set(d, min_confidence);
  const auto outside = hn::Set(d, kOutside);
  const auto obs = hn::Set(d, kObs), gnd = hn::Set(d, kGnd), drop = hn::Set(d, kDrop);
  const auto unk = hn::Set(d, kUnk), out_label = hn::Set(d, kOut);
  const auto block = [&](int u) {
    const auto x = hn::LoadU(d, p + u);
    const auto c = hn::PromoteTo(d, hn::LoadU(d8, conf + u));
    // x > ow <=> x -sat ow != 0 (an obstacle word below 0 is clamped to 0 by the caller: every
    // valid word is then above it, and 0 is kUnknown below).
    auto l = hn::IfThenElse(hn::Ne(hn::SaturatedSub(x, ow), zero), obs, gnd);
    l = hn::IfThenElse(hn::Ne(hn::SaturatedSub(dw, x), zero), drop, l);
    l = hn::IfThenElse(hn::Eq(x, zero), unk, l);
    l = hn::IfThenElse(hn::Ne(hn::SaturatedSub(mc, c), zero), unk, l);
    l = hn::IfThenElse(hn::Eq(x, outside), out_label, l);
    hn::StoreU(hn::DemoteTo(d8, hn::BitCast(di, l)), d8, out + u);
  };
  int u = VectorColumns(w, lanes, block);
  for (; u < w; ++u) {
    const std::uint16_t x = p[u];
    std::uint8_t l = x > obstacle_word ? kObs : kGnd;
    l = x < drop_word ? kDrop : l;
    l = x == 0 ? kUnk : l;
    l = conf[u] < min_confidence ? kUnk : l;
    l = x == kOutside ? kOut : l;
    out[u] = l;
  }
}

void DepthRow(const std::uint16_t* p, float* z, int w, const float* lut, int lut_size, float fb8) {
  const hn::ScalableTag<std::int32_t> di;
  const hn::Rebind<float, decltype(di)> df;
  const hn::Rebind<std::uint16_t, decltype(di)> d16;
  const int lanes = static_cast<int>(hn::Lanes(di));
  const auto size = hn::Set(di, lut_size);
  const auto scalar = [&](int u) {
    const int x = p[u];
    z[u] = x < lut_size ? lut[x] : (x == kOutside ? 0.0f : fb8 / static_cast<float>(x));
  };
  const auto block = [&](int u) {
    const auto x = hn::PromoteTo(di, hn::LoadU(d16, p + u));
    if (hn::AllTrue(di, hn::Lt(x, size))) {
      hn::StoreU(hn::GatherIndex(df, lut, x), df, z + u);
    } else {
      for (int k = u; k < u + lanes; ++k) scalar(k);  // kOutsideWord or a word beyond the table
    }
  };
  int u = VectorColumns(w, lanes, block);
  for (; u < w; ++u) scalar(u);
}

// Source rows a vector of the rotation may span for the permuted copy (a 16-lane vector spans
// 1 + 15 |tan| rows: 4 at 10 degrees, 7 at 20); more (large angles) take the gather.
constexpr int kPermuteRows = 8;

void RotateSegment(const std::uint16_t* base, std::ptrdiff_t stride, std::size_t elements,
                   std::uint16_t* out, int u0, int u1, std::int32_t x0, std::int32_t y0,
                   std::int32_t dx, std::int32_t dy) {
  const hn::ScalableTag<std::int32_t> di;
  const hn::Rebind<std::uint16_t, decltype(di)> d16;
  const int lanes = static_cast<int>(hn::Lanes(di));
  const auto iota = hn::Iota(di, 0);
  const auto vdx = hn::Set(di, dx), vdy = hn::Set(di, dy);
  const auto step_x = hn::Mul(iota, vdx), step_y = hn::Mul(iota, vdy);
  const auto vstride = hn::Set(di, static_cast<std::int32_t>(stride));
  // A 32-bit gather at the word's byte offset reads the word and the next one: not past the end.
  const auto last = hn::Set(di, static_cast<std::int32_t>(elements - 1));
  const auto mask16 = hn::Set(di, 0xFFFF);
  const auto* words = reinterpret_cast<const std::int32_t*>(base);
  // One vector from column u (its x and y: x0 + (u - u0) dx, y0 + (u - u0) dy); false when it
  // would read the frame's last word (left to the scalar loop).
  const auto block = [&](int u) {
    const std::int32_t x = x0 + (u - u0) * dx, y = y0 + (u - u0) * dy;
    const auto xs = hn::Add(hn::Set(di, x), step_x), ys = hn::Add(hn::Set(di, y), step_y);
    // Small angles (dx >= 0: the source columns of the lanes are sx0 + 0 .. lanes - 1, each
    // used once or twice, and the lanes span a few source rows): per source row one load of
    // the lanes' columns, permuted into place and selected where the lane's row is that row.
    const int sx0 = x >> 16;
    const int sy_first = y >> 16, sy_last = (y + (lanes - 1) * dy) >> 16;
    const int r0 = sy_first < sy_last ? sy_first : sy_last;
    const int r1 = sy_first < sy_last ? sy_last : sy_first;
    if (dx >= 0 && r1 - r0 < kPermuteRows &&
        static_cast<std::size_t>(r1 * stride + sx0 + lanes) <= elements) {
      const auto table = hn::IndicesFromVec(di, hn::Sub(hn::ShiftRight<16>(xs), hn::Set(di, sx0)));
      const auto rows = hn::ShiftRight<16>(ys);
      auto result = hn::Zero(di);
      for (int r = r0; r <= r1; ++r) {
        const auto words_of_row = hn::PromoteTo(di, hn::LoadU(d16, base + r * stride + sx0));
        result = hn::IfThenElse(hn::Eq(rows, hn::Set(di, r)),
                                hn::TableLookupLanes(words_of_row, table), result);
      }
      hn::StoreU(hn::DemoteTo(d16, result), d16, out + u);
      return true;
    }
    const auto index = hn::Add(hn::Mul(hn::ShiftRight<16>(ys), vstride), hn::ShiftRight<16>(xs));
    if (!hn::AllFalse(di, hn::Eq(index, last))) return false;
    const auto gathered = hn::And(hn::GatherOffset(di, words, hn::Add(index, index)), mask16);
    hn::StoreU(hn::DemoteTo(d16, gathered), d16, out + u);
    return true;
  };
  int u = u0;
  while (u + lanes <= u1 && block(u)) u += lanes;
  if (u < u1 && u1 - u0 >= lanes && u + lanes > u1 && block(u1 - lanes)) {
    u = u1;  // the last vector overlaps the previous one (same words again)
  }
  std::int32_t x = x0 + (u - u0) * dx, y = y0 + (u - u0) * dy;
  for (; u < u1; ++u, x += dx, y += dy) {
    out[u] = base[static_cast<std::ptrdiff_t>(y >> 16) * stride + (x >> 16)];
  }
}

void BandRows(const std::uint16_t* frame, std::ptrdiff_t stride, int v0, int v1, int w, int lo,
              unsigned span, std::int32_t* sum, std::int32_t* count) {
  const hn::ScalableTag<std::int32_t> di;
  const hn::Rebind<std::uint16_t, decltype(di)> d16;
  const int lanes = static_cast<int>(hn::Lanes(di));
  const auto vlo = hn::Set(di, lo);
  const auto below = hn::Set(di, -1), above = hn::Set(di, static_cast<std::int32_t>(span) + 1);
  for (int v = v0; v < v1; ++v) {  // row by row: the sums (8 w bytes) stay in the L1 cache
    const std::uint16_t* p = frame + v * stride;
    const auto row = hn::Set(di, v);
    int u = 0;
    for (; u + lanes <= w; u += lanes) {
      const auto offset = hn::Sub(hn::PromoteTo(di, hn::LoadU(d16, p + u)), vlo);
      const auto in = hn::VecFromMask(di, hn::And(hn::Gt(offset, below), hn::Lt(offset, above)));
      hn::StoreU(hn::Add(hn::LoadU(di, sum + u), hn::And(row, in)), di, sum + u);
      hn::StoreU(hn::Sub(hn::LoadU(di, count + u), in), di, count + u);
    }
    for (; u < w; ++u) {
      const std::int32_t in = static_cast<unsigned>(p[u] - lo) <= span ? 1 : 0;
      sum[u] += v & -in;
      count[u] += in;
    }
  }
}

void ValidRange(const std::uint16_t* p, int w, unsigned limit, int& count, unsigned& lo,
                unsigned& hi) {
  const hn::ScalableTag<std::uint16_t> d;
  const int lanes = static_cast<int>(hn::Lanes(d));
  const auto one = hn::Set(d, 1), vlimit = hn::Set(d, static_cast<std::uint16_t>(limit));
  const auto none = hn::Set(d, 0xFFFF), zero = hn::Zero(d);
  auto vlo = none, vhi = zero;
  std::size_t n = 0;
  int u = 0;
  for (; u + lanes <= w; u += lanes) {
    const auto x = hn::LoadU(d, p + u);
    const auto valid = hn::Lt(hn::Sub(x, one), vlimit);  // 0 wraps to 0xFFFF: invalid
    vlo = hn::Min(vlo, hn::IfThenElse(valid, x, none));
    vhi = hn::Max(vhi, hn::IfThenElseZero(valid, x));
    n += hn::CountTrue(d, valid);
  }
  alignas(64) std::uint16_t los[64], his[64];
  hn::StoreU(vlo, d, los);
  hn::StoreU(vhi, d, his);
  unsigned l = limit + 1, h = 0;
  for (int k = 0; k < lanes; ++k) {
    l = los[k] < l ? los[k] : l;  // 0xFFFF (no valid word in the lane) is above limit + 1
    h = his[k] > h ? his[k] : h;
  }
  for (; u < w; ++u) {
    const unsigned x = p[u];
    if (x - 1u < limit) {
      ++n;
      l = x < l ? x : l;
      h = x > h ? x : h;
    }
  }
  count = static_cast<int>(n);
  lo = l;
  hi = h;
}

void WindowCount(const std::uint8_t* const* rows, int count, int w, std::uint8_t need,
                 std::uint8_t* out) {
  const hn::ScalableTag<std::uint8_t> d;
  const int lanes = static_cast<int>(hn::Lanes(d));
  const auto one = hn::Set(d, 1), vneed = hn::Set(d, need);
  const auto block = [&](int u) {
    auto sum = hn::Zero(d);
    for (int k = 0; k < count; ++k) sum = hn::Add(sum, hn::LoadU(d, rows[k] + u));
    // sum >= need <=> need -sat sum == 0
    hn::StoreU(hn::IfThenElseZero(hn::Eq(hn::SaturatedSub(vneed, sum), hn::Zero(d)), one), d,
               out + u);
  };
  int u = VectorColumns(w, lanes, block);
  for (; u < w; ++u) {
    std::uint8_t sum = 0;
    for (int k = 0; k < count; ++k) sum = static_cast<std::uint8_t>(sum + rows[k][u]);
    out[u] = sum >= need;
  }
}

const char* TargetName() {
  return hwy::TargetName(HWY_TARGET);
}

}  // namespace glasses::ground::kernels::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
#include "glasses/ground/kernels.hpp"
#include "glasses/stereo/simd_dispatch.hpp"

namespace glasses::ground {
namespace kernels {

HWY_EXPORT(ConfidenceCounts);
HWY_EXPORT(LabelRow);
HWY_EXPORT(DepthRow);
HWY_EXPORT(RotateSegment);
HWY_EXPORT(BandRows);
HWY_EXPORT(ValidRange);
HWY_EXPORT(WindowCount);
HWY_EXPORT(TargetName);

// Each kernel through GLASSES_SIMD_DISPATCH (glasses/stereo/simd_dispatch.hpp), as the fast
// engine's: Highway's dynamic dispatch, and on armv7 the NEON code that Debian's libhwy does not
// report.

void confidence_counts(const std::uint16_t* p, std::ptrdiff_t pw, int w, int n, int step,
                       const std::uint16_t* tolerance, std::uint16_t* agree,
                       std::uint16_t* samples) {
  (*GLASSES_SIMD_DISPATCH(ConfidenceCounts))(p, pw, w, n, step, tolerance, agree, samples);
}

void label_row(const std::uint16_t* p, const std::uint8_t* conf, std::uint8_t* out, int w,
               std::uint16_t obstacle_word, std::uint16_t drop_word, std::uint8_t min_confidence) {
  (*GLASSES_SIMD_DISPATCH(LabelRow))(p, conf, out, w, obstacle_word, drop_word, min_confidence);
}

void depth_row(const std::uint16_t* p, float* z, int w, const float* lut, int lut_size, float fb8) {
  (*GLASSES_SIMD_DISPATCH(DepthRow))(p, z, w, lut, lut_size, fb8);
}

void rotate_segment(const std::uint16_t* base, std::ptrdiff_t stride, std::size_t elements,
                    std::uint16_t* out, int u0, int u1, std::int32_t x0, std::int32_t y0,
                    std::int32_t dx, std::int32_t dy) {
  (*GLASSES_SIMD_DISPATCH(RotateSegment))(base, stride, elements, out, u0, u1, x0, y0, dx, dy);
}

void band_rows(const std::uint16_t* frame, std::ptrdiff_t stride, int v0, int v1, int w, int lo,
               unsigned span, std::int32_t* sum, std::int32_t* count) {
  (*GLASSES_SIMD_DISPATCH(BandRows))(frame, stride, v0, v1, w, lo, span, sum, count);
}

void valid_range(const std::uint16_t* p, int w, unsigned limit, int& count, unsigned& lo,
                 unsigned& hi) {
  (*GLASSES_SIMD_DISPATCH(ValidRange))(p, w, limit, count, lo, hi);
}

void window_count(const std::uint8_t* const* rows, int count, int w, std::uint8_t need,
                  std::uint8_t* out) {
  (*GLASSES_SIMD_DISPATCH(WindowCount))(rows, count, w, need, out);
}

const char* active_target() {
  return (*GLASSES_SIMD_DISPATCH(TargetName))();
}

}  // namespace kernels

std::vector<std::int64_t> kernel_targets() {
  return simd::dispatch_targets();
}

const char* kernel_target() {
  return kernels::active_target();
}

}  // namespace glasses::ground
#endif  // HWY_ONCE
