// SPDX-License-Identifier: Apache-2.0
#include "glasses/stereo/engine.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <map>
#include <mutex>

#include "glasses/stereo/error.hpp"

namespace glasses::stereo {
namespace {

struct Registry {
  std::mutex mutex;
  std::map<std::string, EngineFactory, std::less<>> factories;
};

Registry& registry() {
  static Registry r;
  return r;
}

}  // namespace

void register_engine(const std::string& name, EngineFactory factory) {
  Registry& r = registry();
  std::lock_guard lock(r.mutex);
  r.factories[name] = std::move(factory);
}

std::vector<std::string> engine_names() {
  Registry& r = registry();
  std::lock_guard lock(r.mutex);
  std::vector<std::string> names;
  for (const auto& [name, factory] : r.factories) names.push_back(name);
  return names;
}

std::unique_ptr<Engine> make_engine(std::string_view name, const EngineOptions& options) {
  EngineFactory factory;
  {
    Registry& r = registry();
    std::lock_guard lock(r.mutex);
    auto it = r.factories.find(name);
    if (it == r.factories.end()) {
      std::string known;
      for (const auto& [n, f] : r.factories) known += (known.empty() ? "" : ", ") + n;
      throw Error(fmt::format("unknown engine '{}' (known: {})", name, known));
    }
    factory = it->second;
  }
  const std::string problem = options.config.validate();
  if (!problem.empty()) throw Error(problem);
  if (options.threads < 1)
    throw Error(fmt::format("threads must be >= 1, not {}", options.threads));
  if (options.rect) {
    const std::string rect_problem = options.rect->validate();
    if (!rect_problem.empty()) throw Error("rectification table: " + rect_problem);
    if (options.rect->width != options.config.width ||
        options.rect->height != options.config.height) {
      throw Error(fmt::format("rectification table is for {}x{} images, not {}x{}",
                              options.rect->width, options.rect->height, options.config.width,
                              options.config.height));
    }
  }
  return factory(options);
}

void check_engine_inputs(const StereoConfig& config, const cv::Mat& left, const cv::Mat& right) {
  for (const auto* m : {&left, &right}) {
    const char* side = m == &left ? "left" : "right";
    if (m->empty()) throw Error(fmt::format("{} image is empty", side));
    if (m->type() != CV_8UC1) {
      throw Error(fmt::format("{} image must be 8-bit grey (CV_8UC1)", side));
    }
    if (m->cols != config.width || m->rows != config.height) {
      throw Error(fmt::format("{} image is {}x{}, the engine is configured for {}x{}", side,
                              m->cols, m->rows, config.width, config.height));
    }
  }
}

}  // namespace glasses::stereo
