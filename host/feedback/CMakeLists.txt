# SPDX-License-Identifier: Apache-2.0
# Device library: obstacle map -> motor states, centre distance and spoken message; audio output
# (espeak-ng + ALSA, WAV files) and the host side of the haptic serial link (libserialport).
# OpenCV core only.
find_package(PkgConfig REQUIRED)
pkg_check_modules(GLASSES_SERIALPORT REQUIRED IMPORTED_TARGET libserialport)
pkg_check_modules(GLASSES_ALSA REQUIRED IMPORTED_TARGET alsa)
find_library(GLASSES_ESPEAK_NG espeak-ng REQUIRED)
find_path(GLASSES_ESPEAK_NG_INCLUDE espeak-ng/speak_lib.h REQUIRED)

add_library(glasses_feedback
  src/audio.cpp
  src/config.cpp
  src/feedback.cpp
  src/haptic_link.cpp
  src/hazards.cpp
  src/source_watch.cpp
  src/speech_policy.cpp)
target_include_directories(glasses_feedback PUBLIC include)
target_include_directories(glasses_feedback SYSTEM PRIVATE ${GLASSES_ESPEAK_NG_INCLUDE})
target_link_libraries(glasses_feedback
  PUBLIC opencv_core glasses_stereo glasses_haptic_core Threads::Threads
  PRIVATE fmt::fmt PkgConfig::GLASSES_SERIALPORT PkgConfig::GLASSES_ALSA ${GLASSES_ESPEAK_NG}
          glasses_warnings)
# The obstacle map comes from the ground stage; until its library exists, use its header alone.
if(TARGET glasses_ground)
  target_link_libraries(glasses_feedback PUBLIC glasses_ground)
else()
  target_include_directories(glasses_feedback PUBLIC ${PROJECT_SOURCE_DIR}/host/ground/include)
endif()
