// SPDX-License-Identifier: Apache-2.0
// Tests that start a program of their own build: under qemu-user (make test-arm) that program is a
// target binary, which the kernel runs only through binfmt_misc, so tests/deploy/test_arm.sh names
// the emulator command in GLASSES_TEST_EMULATOR ("qemu-aarch64-static -cpu cortex-a72") and the
// tests put it in front of the program. Natively the variable is unset and nothing changes.
#pragma once

#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

namespace glasses::test {

/// args (program first) with the emulator's words in front when GLASSES_TEST_EMULATOR is set.
inline std::vector<std::string> with_test_emulator(const std::vector<std::string>& args) {
  std::vector<std::string> words;
  if (const char* emulator = std::getenv("GLASSES_TEST_EMULATOR")) {
    std::istringstream in(emulator);
    for (std::string w; in >> w;) words.push_back(w);
  }
  words.insert(words.end(), args.begin(), args.end());
  return words;
}

/// True when the tests run under the emulator: deadlines meant for the board get its slack.
inline bool under_test_emulator() {
  const char* emulator = std::getenv("GLASSES_TEST_EMULATOR");
  return emulator != nullptr && *emulator != '\0';
}

}  // namespace glasses::test
