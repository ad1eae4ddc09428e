// SPDX-License-Identifier: Apache-2.0
// Counts heap allocations (malloc & co., and so operator new and OpenCV's fastMalloc) while
// g_counting is set: glibc's malloc family is interposed, or under ASan the sanitizer allocator's
// hook is used. Include it in exactly one translation unit of an executable (it defines malloc);
// tests/ground/test_alloc.cpp and tests/bench/host_bench.cpp use it.
#pragma once

#include <atomic>
#include <cerrno>
#include <cstddef>

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
inline void note() {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
}
}  // namespace

#if defined(__SANITIZE_ADDRESS__)  // gcc; clang: __has_feature(address_sanitizer)
#define GLASSES_ALLOC_COUNTER_UNDER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define GLASSES_ALLOC_COUNTER_UNDER_ASAN 1
#endif
#endif

#if defined(GLASSES_ALLOC_COUNTER_UNDER_ASAN)
// Under ASan (scripts/sanitize.sh) malloc is the sanitizer's: memory from an interposed
// __libc_malloc would reach ASan's free() and crash the program before main. Count through the
// sanitizer allocator's hook instead (it sees malloc & co. and operator new alike).
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*)(const volatile void*,
                                                                  std::size_t),
                                                         void (*)(const volatile void*));
namespace {
void on_sanitizer_malloc(const volatile void*, std::size_t) {
  note();
}
void on_sanitizer_free(const volatile void*) {}
[[maybe_unused]] const int g_hooks_installed =
    __sanitizer_install_malloc_and_free_hooks(on_sanitizer_malloc, on_sanitizer_free);
}  // namespace
#else
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
}

extern "C" {
void* malloc(std::size_t n) {
  note();
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t m) {
  note();
  return __libc_calloc(n, m);
}
void* realloc(void* p, std::size_t n) {
  note();
  return __libc_realloc(p, n);
}
void* memalign(std::size_t a, std::size_t n) {
  note();
  return __libc_memalign(a, n);
}
void* aligned_alloc(std::size_t a, std::size_t n) {
  note();
  return __libc_memalign(a, n);
}
int posix_memalign(void** out, std::size_t a, std::size_t n) {
  note();
  void* p = __libc_memalign(a, n);
  if (!p) return ENOMEM;
  *out = p;
  return 0;
}
}
#endif
