// SPDX-License-Identifier: Apache-2.0
// Driver of the fast engine: owns every buffer (allocated once, in the constructor), a small
// persistent worker pool, and the three phases of a frame:
//   1. rectify (or copy) both images into padded buffers (the right one mirrored), rows spread
//      over the threads;
//   2. census, costs, aggregation, selection and left-right check, one row per task, rows dealt
//      round-robin to the threads; row y follows row y-1 at a distance of a few pixels (the
//      B, C and E paths need the previous row at x-1, x, x+1), which keeps the result identical
//      for any number of threads;
//   3. the 3x3 median, rows split into bands.
#include "glasses/stereo/fast_engine.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <thread>
#include <vector>

#include "fast_internal.hpp"
#include "glasses/stereo/error.hpp"

namespace glasses::stereo {
namespace {

constexpr std::size_t kAlign = 64;

std::size_t round_up(std::size_t n, std::size_t a) {
  return (n + a - 1) / a * a;
}

// A fixed set of worker threads; run() executes fn(t) for t = 0 .. threads-1 (t = 0 on the
// calling thread) and returns when all are done. No allocation per run.
class WorkerPool {
 public:
  explicit WorkerPool(int threads) : count_(threads) {
    for (int t = 1; t < threads; ++t) workers_.emplace_back([this, t] { loop(t); });
  }
  ~WorkerPool() {
    {
      std::lock_guard lock(mutex_);
      stop_ = true;
    }
    start_.notify_all();
    for (std::thread& w : workers_) w.join();
  }
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  template <class F>
  void run(F& f) {
    run_impl(&invoke<F>, &f);
  }

 private:
  template <class F>
  static void invoke(void* context, int t) {
    (*static_cast<F*>(context))(t);
  }

  void run_impl(void (*fn)(void*, int), void* context) {
    if (count_ == 1) {
      fn(context, 0);
      return;
    }
    {
      std::lock_guard lock(mutex_);
      fn_ = fn;
      context_ = context;
      pending_ = count_ - 1;
      ++generation_;
    }
    start_.notify_all();
    fn(context, 0);
    std::unique_lock lock(mutex_);
    done_.wait(lock, [this] { return pending_ == 0; });
  }

  void loop(int t) {
    std::uint64_t seen = 0;
    for (;;) {
      void (*fn)(void*, int) = nullptr;
      void* context = nullptr;
      {
        std::unique_lock lock(mutex_);
        start_.wait(lock, [&] { return stop_ || generation_ != seen; });
        if (stop_) return;
        seen = generation_;
        fn = fn_;
        context = context_;
      }
      fn(context, t);
      {
        std::lock_guard lock(mutex_);
        --pending_;
      }
      done_.notify_one();
    }
  }

  int count_;
  std::mutex mutex_;
  std::condition_variable start_;
  std::condition_variable done_;
  std::uint64_t generation_ = 0;
  int pending_ = 0;
  bool stop_ = false;
  void (*fn_)(void*, int) = nullptr;
  void* context_ = nullptr;
  std::vector<std::thread> workers_;
};

std::atomic<int>& testing_rebase_threshold() {
  static std::atomic<int> threshold{fast::kDefaultRebase};
  return threshold;
}

struct FreeDeleter {
  void operator()(void* p) const { std::free(p); }
};

}  // namespace

void rectify_into(const RectTable& t, const RectGrid& g, const cv::Mat& src, std::uint8_t* dst,
                  std::size_t dst_stride, bool mirrored, std::int64_t* row_scratch, int y0,
                  int y1) {
  const int s = t.grid_shift;
  const std::int64_t step = std::int64_t{1} << s;
  const int shift = RectTable::kNodeFracBits + 2 * s - RectTable::kSampleFracBits;
  const std::int64_t half = std::int64_t{1} << (shift - 1);
  constexpr int kFrac = RectTable::kSampleFracBits;
  constexpr int kOne = 1 << kFrac;
  const int nx = t.nodes_x;
  const int max_x = t.width - 1;
  const int max_y = t.height - 1;
  std::int64_t* ax = row_scratch;
  std::int64_t* ay = row_scratch + nx;
  for (int y = y0; y < y1; ++y) {
    const int j = y >> s;
    const std::int64_t fy = y & (step - 1);
    const std::size_t k0 = static_cast<std::size_t>(j) * nx;
    const std::size_t k1 = k0 + nx;
    // Interpolating the node rows first is the same integer sum as the four-weight formula:
    // w00*X00 + w10*X10 + w01*X01 + w11*X11 = (G-fx)*((G-fy)X00 + fy X01) + fx*((G-fy)X10 + fy
    // X11).
    for (int i = 0; i < nx; ++i) {
      ax[i] = (step - fy) * g.x[k0 + i] + fy * g.x[k1 + i];
      ay[i] = (step - fy) * g.y[k0 + i] + fy * g.y[k1 + i];
    }
    std::uint8_t* out = dst + static_cast<std::size_t>(y) * dst_stride;
    for (int x = 0; x < t.width; ++x) {
      const int i = x >> s;
      const std::int64_t fx = x & (step - 1);
      const std::int64_t sx = (step - fx) * ax[i] + fx * ax[i + 1];
      const std::int64_t sy = (step - fx) * ay[i] + fx * ay[i + 1];
      const int px = static_cast<int>((sx + half) >> shift);
      const int py = static_cast<int>((sy + half) >> shift);
      const int ix = px >> kFrac;
      const int iy = py >> kFrac;
      const int fxs = px & (kOne - 1);
      const int fys = py & (kOne - 1);
      const int x0 = std::clamp(ix, 0, max_x);
      const int x1 = std::clamp(ix + 1, 0, max_x);
      const std::uint8_t* r0 = src.ptr<std::uint8_t>(std::clamp(iy, 0, max_y));
      const std::uint8_t* r1 = src.ptr<std::uint8_t>(std::clamp(iy + 1, 0, max_y));
      const int v = (kOne - fxs) * (kOne - fys) * r0[x0] + fxs * (kOne - fys) * r0[x1] +
                    (kOne - fxs) * fys * r1[x0] + fxs * fys * r1[x1];
      out[mirrored ? max_x - x : x] =
          static_cast<std::uint8_t>((v + (1 << (2 * kFrac - 1))) >> (2 * kFrac));
    }
  }
}

struct FastEngine::Impl {
  EngineOptions options;
  fast::Params p;
  fast::Shared sh;
  int threads = 1;
  int rx = 0;
  int ry = 0;
  std::uint8_t* left_img = nullptr;
  std::uint8_t* right_img = nullptr;
  std::uint16_t* raw = nullptr;
  std::vector<fast::Scratch> scratch;
  std::vector<std::int64_t*> rect_scratch;
  std::vector<std::unique_ptr<void, FreeDeleter>> buffers;
  std::unique_ptr<std::atomic<int>[]> progress;
  std::size_t allocations = 0;
  std::size_t bytes = 0;
  std::unique_ptr<WorkerPool> pool;

  template <class T>
  T* allocate(std::size_t count) {
    const std::size_t n = round_up(std::max<std::size_t>(count, 1) * sizeof(T), kAlign);
    void* mem = std::aligned_alloc(kAlign, n);
    if (mem == nullptr) throw Error(fmt::format("fast engine: out of memory ({} bytes)", n));
    std::memset(mem, 0, n);
    buffers.emplace_back(mem);
    ++allocations;
    bytes += n;
    return static_cast<T*>(mem);
  }

  // count slots of slot_stride u16, data zero, sentinels at -1 and D; returns data start of slot 0.
  // Slot data starts are 64-byte aligned (slot_stride is a multiple of 32 u16), so that the
  // middle one of the three loads of a path step never straddles a cache line.
  std::uint16_t* allocate_slots(std::size_t count) {
    std::uint16_t* base = allocate<std::uint16_t>(count * p.slot_stride + 32) + 32 - fast::kSlotPad;
    for (std::size_t i = 0; i < count; ++i) {
      std::uint16_t* slot = base + i * p.slot_stride;
      slot[fast::kSlotPad - 1] = fast::kSentinel;
      slot[fast::kSlotPad + p.disparities] = fast::kSentinel;
    }
    return base + fast::kSlotPad;
  }

  explicit Impl(const EngineOptions& o) : options(o) {
    const StereoConfig& c = o.config;
    const std::string problem = c.validate();
    if (!problem.empty()) throw Error("fast engine: " + problem);
    if (o.threads < 1)
      throw Error(fmt::format("fast engine: threads must be >= 1, not {}", o.threads));
    if (o.rect) {
      const std::string rp = o.rect->validate();
      if (!rp.empty()) throw Error("fast engine: rectification table: " + rp);
      if (o.rect->width != c.width || o.rect->height != c.height) {
        throw Error(fmt::format("fast engine: rectification table is for {}x{} images, not {}x{}",
                                o.rect->width, o.rect->height, c.width, c.height));
      }
    }
    threads = o.threads;
    const int W = c.width;
    const int H = c.height;
    const int D = c.disparities;
    p.width = W;
    p.height = H;
    p.disparities = D;
    p.window = static_cast<int>(c.census);
    p.win_w = census_width(c.census);
    p.win_h = census_height(c.census);
    p.bits = census_bits(c.census);
    p.planes = (p.bits + 7) / 8;
    p.p1 = c.p1;
    p.p2 = c.p2;
    p.edge_threshold = c.edge_threshold;
    p.p2_edge = std::max(c.p1, c.p2 >> 1);
    p.uniqueness = c.uniqueness;
    p.lr_tolerance = c.lr_tolerance;
    p.parabola = c.fit == SubpixelFit::kParabola;
    p.median = c.median;
    rx = p.win_w / 2;
    ry = p.win_h / 2;
    p.img_stride = round_up(static_cast<std::size_t>(W + 2 * rx + fast::kVecPadBytes), kAlign);
    p.plane_stride = round_up(static_cast<std::size_t>(W + D + fast::kVecPadBytes), kAlign);
    p.slot_stride = round_up(static_cast<std::size_t>(D + 2 * fast::kSlotPad), 32);
    p.lr_len = static_cast<std::size_t>(W + D + fast::kVecPadBytes);
    p.sum_stride = static_cast<std::size_t>(D + 32);
    p.rebase_threshold = testing_rebase_threshold().load();

    const std::size_t img_bytes = p.img_stride * static_cast<std::size_t>(H + 2 * ry);
    std::uint8_t* li = allocate<std::uint8_t>(img_bytes);
    std::uint8_t* ri = allocate<std::uint8_t>(img_bytes);
    std::memset(li, 255, img_bytes);
    std::memset(ri, 255, img_bytes);
    sh.left = li;
    sh.right = ri;
    left_img = li + static_cast<std::size_t>(ry) * p.img_stride + rx;
    right_img = ri + static_cast<std::size_t>(ry) * p.img_stride + rx;

    const std::size_t diag = static_cast<std::size_t>(W + H - 1);
    sh.path_b = allocate_slots(diag);
    sh.path_c = allocate_slots(static_cast<std::size_t>(W));
    sh.path_e = allocate_slots(diag);
    sh.min_b = allocate<std::uint16_t>(diag);
    sh.min_c = allocate<std::uint16_t>(static_cast<std::size_t>(W));
    sh.min_e = allocate<std::uint16_t>(diag);
    std::uint16_t* iota = allocate<std::uint16_t>(static_cast<std::size_t>(D + fast::kVecPadBytes));
    for (int d = 0; d < D + fast::kVecPadBytes; ++d) iota[d] = static_cast<std::uint16_t>(d);
    sh.iota = iota;
    std::uint16_t* iota_q =
        allocate<std::uint16_t>(static_cast<std::size_t>(D + fast::kVecPadBytes));
    for (int d = 0; d < D + fast::kVecPadBytes; ++d) iota_q[d] = static_cast<std::uint16_t>(d >> 2);
    sh.iota_q = iota_q;
    progress =
        std::make_unique<std::atomic<int>[]>(static_cast<std::size_t>(H) * fast::kProgressStride);
    ++allocations;
    if (p.median) raw = allocate<std::uint16_t>(static_cast<std::size_t>(W) * H);

    scratch.resize(static_cast<std::size_t>(threads));
    rect_scratch.resize(static_cast<std::size_t>(threads));
    for (int t = 0; t < threads; ++t) {
      fast::Scratch& s = scratch[static_cast<std::size_t>(t)];
      s.census_left = allocate<std::uint8_t>(p.plane_stride * p.planes);
      s.census_right = allocate<std::uint8_t>(p.plane_stride * p.planes);
      s.cost = allocate<std::uint8_t>(static_cast<std::size_t>(D + fast::kVecPadBytes));
      s.path_a = allocate_slots(1);
      s.sums = allocate<std::uint16_t>(fast::kSelectBatch * p.sum_stride);
      s.batch_min = allocate<std::uint16_t>(fast::kSelectBatch * fast::kVecPadBytes);
      s.batch_arg = allocate<std::uint16_t>(fast::kSelectBatch * fast::kVecPadBytes);
      s.lr_best = allocate<std::uint16_t>(fast::kLrCopies * p.lr_len + fast::kVecPadBytes);
      s.lr_arg = allocate<std::uint16_t>(p.lr_len + fast::kVecPadBytes);
      s.p2_row = allocate<std::uint8_t>(4 * p.plane_stride);
      s.winner = allocate<std::uint16_t>(static_cast<std::size_t>(W));
      s.value = allocate<std::uint16_t>(static_cast<std::size_t>(W));
      if (o.rect) {
        rect_scratch[static_cast<std::size_t>(t)] =
            allocate<std::int64_t>(2 * static_cast<std::size_t>(o.rect->nodes_x));
      }
    }
    pool = std::make_unique<WorkerPool>(threads);
  }

  void prepare_rows(const cv::Mat& left, const cv::Mat& right, int t) {
    const int W = p.width;
    const std::size_t slots = static_cast<std::size_t>(W + p.height - 1);
    fast::clear_paths(p, sh, slots * t / threads, slots * (t + 1) / threads);
    for (int y = t; y < p.height; y += threads) {
      sh.progress[static_cast<std::size_t>(y) * fast::kProgressStride].store(
          0, std::memory_order_relaxed);
      if (options.rect) {
        const RectTable& table = *options.rect;
        std::int64_t* rs = rect_scratch[static_cast<std::size_t>(t)];
        rectify_into(table, table.left, left, left_img, p.img_stride, false, rs, y, y + 1);
        rectify_into(table, table.right, right, right_img, p.img_stride, true, rs, y, y + 1);
      } else {
        std::memcpy(left_img + static_cast<std::size_t>(y) * p.img_stride,
                    left.ptr<std::uint8_t>(y), static_cast<std::size_t>(W));
        const std::uint8_t* src = right.ptr<std::uint8_t>(y);
        std::reverse_copy(src, src + W, right_img + static_cast<std::size_t>(y) * p.img_stride);
      }
    }
  }

  void compute(const cv::Mat& left, const cv::Mat& right, cv::Mat& disparity) {
    check_engine_inputs(options.config, left, right);
    disparity.create(p.height, p.width, CV_16UC1);
    sh.progress = progress.get();
    if (p.median) {
      sh.out = raw;
      sh.out_stride = static_cast<std::size_t>(p.width);
    } else {
      sh.out = disparity.ptr<std::uint16_t>(0);
      sh.out_stride = disparity.step1();
    }
    auto phase1 = [&](int t) { prepare_rows(left, right, t); };
    pool->run(phase1);
    auto phase2 = [&](int t) {
      fast::Scratch& s = scratch[static_cast<std::size_t>(t)];
      for (int y = t; y < p.height; y += threads) fast::process_row(p, sh, s, y);
    };
    pool->run(phase2);
    if (p.median) {
      std::uint16_t* out = disparity.ptr<std::uint16_t>(0);
      const std::size_t out_stride = disparity.step1();
      auto phase3 = [&](int t) {
        const int y0 = p.height * t / threads;
        const int y1 = p.height * (t + 1) / threads;
        fast::median_rows(p, raw, static_cast<std::size_t>(p.width), out, out_stride, y0, y1);
      };
      pool->run(phase3);
    }
  }
};

FastEngine::FastEngine(const EngineOptions& options) : impl_(std::make_unique<Impl>(options)) {}
FastEngine::~FastEngine() = default;
const StereoConfig& FastEngine::config() const {
  return impl_->options.config;
}
void FastEngine::compute(const cv::Mat& left, const cv::Mat& right, cv::Mat& disparity) {
  impl_->compute(left, right, disparity);
}
std::size_t FastEngine::buffer_allocations() const {
  return impl_->allocations;
}
std::size_t FastEngine::buffer_bytes() const {
  return impl_->bytes;
}
int FastEngine::threads() const {
  return impl_->threads;
}

void set_fast_engine_rebase_threshold_for_testing(int threshold) {
  testing_rebase_threshold().store(threshold > 0 ? std::min(threshold, fast::kDefaultRebase)
                                                 : fast::kDefaultRebase);
}

std::vector<std::int64_t> fast_engine_targets() {
  return fast::compiled_targets();
}
std::string fast_engine_active_target() {
  return fast::active_target_name();
}

void register_builtin_engines() {
  register_engine("fast", [](const EngineOptions& options) -> std::unique_ptr<Engine> {
    return std::make_unique<FastEngine>(options);
  });
}

}  // namespace glasses::stereo
