// SPDX-License-Identifier: Apache-2.0
// One planted error per kind, for `scripts/sanitize.sh --planted KIND` only (not in the CMake
// build): it shows that the script fails when a sanitizer reports. The program exits 0 after the
// error unless the sanitizer stops it, and the script runs it the way a test that ignores its
// child's exit status would, so only the sanitizer's report can make the script fail.
#include <climits>
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <string_view>
#include <thread>

namespace {

int heap_overflow() {
  int* values = new int[4];
  volatile std::size_t bytes = 5 * sizeof(int);
  std::memset(values, 0, bytes);  // ASan: heap-buffer-overflow (through the memset interceptor)
  const int read_back = values[0];
  delete[] values;
  return read_back;
}

int use_after_free() {
  int* value = new int(7);
  delete value;
  return *value;  // ASan: heap-use-after-free
}

int leak() {
  int* volatile leaked = new int[16];  // LSan: never freed
  leaked[0] = 1;
  leaked = nullptr;
  return 0;
}

int signed_overflow() {
  volatile int big = INT_MAX;
  const int sum = big + 1;  // UBSan: signed integer overflow
  return sum == 0 ? 1 : 0;
}

int data_race() {
  int shared = 0;  // TSan: written by two threads without synchronisation
  std::thread other([&shared] { ++shared; });
  ++shared;
  other.join();
  return shared > 2 ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string_view kind = argc > 1 ? argv[1] : "";
  int result = 0;
  if (kind == "heap-overflow") {
    result = heap_overflow();
  } else if (kind == "use-after-free") {
    result = use_after_free();
  } else if (kind == "leak") {
    result = leak();
  } else if (kind == "signed-overflow") {
    result = signed_overflow();
  } else if (kind == "data-race") {
    result = data_race();
  } else {
    std::fprintf(stderr,
                 "planted_error: unknown kind '%.*s' (heap-overflow, use-after-free, leak, "
                 "signed-overflow, data-race)\n",
                 static_cast<int>(kind.size()), kind.data());
    return 2;
  }
  std::printf("planted_error: %.*s ran to the end (result %d)\n", static_cast<int>(kind.size()),
              kind.data(), result);
  return 0;
}
