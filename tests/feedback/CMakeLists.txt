# SPDX-License-Identifier: Apache-2.0
# Feedback stage: regions, persistence, centre distance, speech rules, audio output (real espeak-ng
# to WAV, one-pending-slot rule with a slow fake), haptic sender with a fake clock and port.
add_executable(test_feedback
  test_alloc.cpp
  test_audio.cpp
  test_cannot_see.cpp
  test_distance.cpp
  test_haptic_sender.cpp
  test_hazards.cpp
  test_regions.cpp
  test_source_watch.cpp
  test_speech_policy.cpp)
target_link_libraries(test_feedback PRIVATE glasses_feedback GTest::gtest_main glasses_warnings)
gtest_discover_tests(test_feedback TEST_PREFIX "feedback.")

# Real ALSA device and haptic controller: skipped with a message when absent.
add_executable(test_feedback_devices test_real_devices.cpp)
target_link_libraries(test_feedback_devices PRIVATE glasses_feedback asound GTest::gtest_main glasses_warnings)
gtest_discover_tests(test_feedback_devices TEST_PREFIX "feedback.")

add_executable(bench_feedback bench_feedback.cpp)
target_link_libraries(bench_feedback PRIVATE glasses_feedback benchmark::benchmark_main glasses_warnings)

# Fault tests with deadlines (docs/faults.md): ALSA device missing or wedged (alsa-lib's own
# plugins as the device), haptic serial port gone and back (the emulator on a pty).
add_executable(test_feedback_faults test_audio_faults.cpp test_serial_fault.cpp)
target_link_libraries(test_feedback_faults PRIVATE glasses_feedback GTest::gtest_main
  glasses_warnings)
target_compile_definitions(test_feedback_faults PRIVATE
  GLASSES_HAPTIC_EMULATOR="$<TARGET_FILE:haptic_emulator>")
add_dependencies(test_feedback_faults haptic_emulator)
gtest_discover_tests(test_feedback_faults TEST_PREFIX "feedback." PROPERTIES TIMEOUT 60)
