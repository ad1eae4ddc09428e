// SPDX-License-Identifier: Apache-2.0
// The project's one exception type: its what() is a single line that names the problem.
#pragma once

#include <stdexcept>
#include <string>

namespace glasses {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

}  // namespace glasses
