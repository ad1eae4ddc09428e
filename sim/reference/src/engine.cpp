// SPDX-License-Identifier: Apache-2.0
// The "reference" engine: the whole-image reference behind glasses::stereo's Engine interface.
#include "glasses/stereo/engine.hpp"

#include <memory>
#include <string_view>

#include "glasses/reference/reference.hpp"

namespace glasses::reference {
namespace {

class ReferenceEngine final : public stereo::Engine {
 public:
  explicit ReferenceEngine(const stereo::EngineOptions& options)
      : config_(options.config), rect_(options.rect) {}

  [[nodiscard]] std::string_view name() const override { return "reference"; }
  [[nodiscard]] const stereo::StereoConfig& config() const override { return config_; }

  void compute(const cv::Mat& left, const cv::Mat& right, cv::Mat& disparity) override {
    stereo::check_engine_inputs(config_, left, right);
    const cv::Mat words = compute_disparity(config_, rect_.get(), left, right);
    disparity.create(config_.height, config_.width, CV_16UC1);
    words.copyTo(disparity);
  }

 private:
  stereo::StereoConfig config_;
  std::shared_ptr<const stereo::RectTable> rect_;
};

}  // namespace

void register_reference_engine() {
  stereo::register_engine("reference", [](const stereo::EngineOptions& options) {
    return std::make_unique<ReferenceEngine>(options);
  });
}

}  // namespace glasses::reference
