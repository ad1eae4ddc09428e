// SPDX-License-Identifier: Apache-2.0
// Helpers shared by the calibration tests: a scratch directory and error-message checks.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <functional>
#include <string>

#include "glasses/stereo/error.hpp"

namespace glasses::calib::testing {

inline std::string default_file(const std::string& size) {
  return std::string(GLASSES_CALIB_DEFAULT_DIR) + "/glasses-" + size + ".yaml";
}

/// A fresh directory for one test, removed afterwards.
class ScratchDir {
 public:
  ScratchDir() {
    static int counter = 0;
    path_ = std::filesystem::temp_directory_path() /
            ("glasses-calib-test-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  [[nodiscard]] std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

/// The message of the glasses::Error that `body` throws ("" if it throws none). Fails the test
/// when the message spans more than one line.
inline std::string error_of(const std::function<void()>& body) {
  try {
    body();
  } catch (const glasses::Error& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.find('\n'), std::string::npos) << "multi-line error: " << m;
    return m;
  }
  return {};
}

inline bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

}  // namespace glasses::calib::testing
