// SPDX-License-Identifier: Apache-2.0
#include "glasses/sgbm/sgbm_engine.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "glasses/stereo/disparity.hpp"
#include "glasses/stereo/engine.hpp"

namespace glasses::sgbm {
namespace {

class SgbmEngine final : public stereo::Engine {
 public:
  explicit SgbmEngine(const stereo::EngineOptions& o)
      : config_(o.config), rect_(o.rect), threads_(o.threads) {
    constexpr int kBlock = 5;
    sgbm_ = cv::StereoSGBM::create(0, o.config.disparities, kBlock, 8 * kBlock * kBlock,
                                   32 * kBlock * kBlock, 1, 0, 10, 0, 0,
                                   cv::StereoSGBM::MODE_SGBM_3WAY);
  }
  std::string_view name() const override { return "sgbm"; }
  const stereo::StereoConfig& config() const override { return config_; }

  void compute(const cv::Mat& left, const cv::Mat& right, cv::Mat& disparity) override {
    stereo::check_engine_inputs(config_, left, right);
    const cv::Mat* l = &left;
    const cv::Mat* r = &right;
    if (rect_) {
      stereo::rectify(*rect_, rect_->left, left, rect_left_);
      stereo::rectify(*rect_, rect_->right, right, rect_right_);
      l = &rect_left_;
      r = &rect_right_;
    }
    cv::setNumThreads(threads_);
    sgbm_->compute(*l, *r, raw_);
    disparity.create(raw_.rows, raw_.cols, CV_16UC1);
    // OpenCV gives 16 * d in CV_16S, negative when invalid; the pipeline word is round(8 * d).
    for (int y = 0; y < raw_.rows; ++y) {
      const std::int16_t* in = raw_.ptr<std::int16_t>(y);
      std::uint16_t* out = disparity.ptr<std::uint16_t>(y);
      for (int x = 0; x < raw_.cols; ++x) {
        out[x] =
            in[x] > 0 ? static_cast<std::uint16_t>((in[x] + 1) >> 1) : stereo::kInvalidDisparity;
      }
    }
  }

 private:
  stereo::StereoConfig config_;
  std::shared_ptr<const stereo::RectTable> rect_;
  int threads_;
  cv::Ptr<cv::StereoSGBM> sgbm_;
  cv::Mat rect_left_, rect_right_, raw_;
};

}  // namespace

void register_sgbm_engine() {
  stereo::register_engine(
      "sgbm", [](const stereo::EngineOptions& o) { return std::make_unique<SgbmEngine>(o); });
}

}  // namespace glasses::sgbm
