// SPDX-License-Identifier: Apache-2.0
// Tests on real hardware. They run when the device is there and skip with a message otherwise:
// an ALSA playback device (default, or $GLASSES_ALSA_DEVICE) and the haptic controller on a serial
// port ($GLASSES_HAPTIC_PORT, e.g. /dev/ttyUSB0 with the ATmega32u4 board flashed).
#include <alsa/asoundlib.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <string>
#include <thread>

#include "glasses/feedback/audio.hpp"
#include "glasses/feedback/haptic_link.hpp"

namespace {

std::string alsa_device() {
  const char* env = std::getenv("GLASSES_ALSA_DEVICE");
  return env != nullptr && *env != '\0' ? env : "default";
}

bool alsa_playback_available(const std::string& device) {
  snd_pcm_t* pcm = nullptr;
  if (snd_pcm_open(&pcm, device.c_str(), SND_PCM_STREAM_PLAYBACK, SND_PCM_NONBLOCK) < 0)
    return false;
  snd_pcm_close(pcm);
  return true;
}

TEST(RealAlsa, SpeaksAMessageOnThePlaybackDevice) {
  const std::string device = alsa_device();
  if (!alsa_playback_available(device)) {
    GTEST_SKIP() << "no ALSA playback device '" << device
                 << "' on this machine (set GLASSES_ALSA_DEVICE)";
  }
  auto out = glasses::feedback::make_audio_output("alsa:" + device, "en");
  out->say("Obstacle, 2 metres");
  ASSERT_TRUE(out->wait_idle(10000)) << out->error();
  EXPECT_EQ(out->stats().played, 1) << out->error();
  EXPECT_EQ(out->stats().failed, 0) << out->error();
}

TEST(RealHaptic, ControllerAcceptsPacketsOnTheSerialPort) {
  const char* port = std::getenv("GLASSES_HAPTIC_PORT");
  if (port == nullptr || *port == '\0') {
    GTEST_SKIP() << "no haptic controller: set GLASSES_HAPTIC_PORT to its serial port";
  }
  auto link = glasses::feedback::make_haptic_link(port);
  for (int i = 0; i < 10; ++i) {  // left, centre, right in turn for a second
    link->send({i % 3 == 0, i % 3 == 1, i % 3 == 2});
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  link->send({false, false, false});
  EXPECT_TRUE(link->ok()) << link->error();
}

}  // namespace
