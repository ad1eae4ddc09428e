// SPDX-License-Identifier: Apache-2.0
#include "glasses/feedback/audio.hpp"

#include <alsa/asoundlib.h>
#include <espeak-ng/speak_lib.h>
#include <fmt/format.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "glasses/stereo/error.hpp"

namespace glasses::feedback {

// ---------------------------------------------------------------- audio thread, one pending slot

AsyncAudioOutput::AsyncAudioOutput(std::unique_ptr<MessagePlayer> player)
    : player_(std::move(player)), thread_([this] { run(); }) {}

AsyncAudioOutput::~AsyncAudioOutput() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

void AsyncAudioOutput::say(std::string_view text) {
  {
    std::lock_guard lock(mutex_);
    ++stats_.queued;
    if (pending_) ++stats_.replaced;
    pending_.emplace(text);
  }
  wake_.notify_one();
}

bool AsyncAudioOutput::wait_idle(int timeout_ms) {
  std::unique_lock lock(mutex_);
  return idle_.wait_for(lock, std::chrono::milliseconds(timeout_ms),
                        [this] { return !pending_ && !busy_; });
}

AudioStats AsyncAudioOutput::stats() const {
  std::lock_guard lock(mutex_);
  return stats_;
}

std::string AsyncAudioOutput::error() const {
  std::lock_guard lock(mutex_);
  return error_;
}

void AsyncAudioOutput::run() {
  std::unique_lock lock(mutex_);
  for (;;) {
    wake_.wait(lock, [this] { return stop_ || pending_.has_value(); });
    if (stop_) return;
    std::string text = std::move(*pending_);
    pending_.reset();
    busy_ = true;
    lock.unlock();
    std::string failure;
    try {
      player_->play(text);
    } catch (const std::exception& e) {
      failure = e.what();
    }
    lock.lock();
    busy_ = false;
    if (failure.empty()) {
      ++stats_.played;
      error_.clear();
    } else {
      ++stats_.failed;
      if (failure != error_) std::fprintf(stderr, "%s\n", failure.c_str());  // once per new error
      error_ = failure;
    }
    if (!pending_) idle_.notify_all();
  }
}

// ---------------------------------------------------------------- espeak-ng

namespace {

std::mutex& espeak_mutex() {
  static std::mutex m;
  return m;
}
int g_espeak_rate = 0;  // guarded by espeak_mutex(); 0 = not initialised

int on_samples(short* wav, int n, espeak_EVENT* events) {
  if (wav != nullptr && n > 0 && events != nullptr && events->user_data != nullptr) {
    auto* pcm = static_cast<std::vector<std::int16_t>*>(events->user_data);
    pcm->insert(pcm->end(), wav, wav + n);
  }
  return 0;  // continue
}

}  // namespace

EspeakSynth::EspeakSynth(std::string voice) : voice_(std::move(voice)) {
  std::lock_guard lock(espeak_mutex());
  if (g_espeak_rate == 0) {
    const int rate = espeak_Initialize(AUDIO_OUTPUT_SYNCHRONOUS, 0, nullptr, 0);
    if (rate <= 0) throw Error("audio: cannot initialise espeak-ng (is espeak-ng-data installed?)");
    espeak_SetSynthCallback(on_samples);
    g_espeak_rate = rate;
  }
  rate_ = g_espeak_rate;
  if (espeak_SetVoiceByName(voice_.c_str()) != EE_OK) {
    throw Error(fmt::format("audio: espeak-ng has no voice \"{}\"", voice_));
  }
}

int EspeakSynth::synthesize(const std::string& text, std::vector<std::int16_t>& pcm) {
  pcm.clear();
  std::lock_guard lock(espeak_mutex());
  if (espeak_SetVoiceByName(voice_.c_str()) != EE_OK) {
    throw Error(fmt::format("audio: espeak-ng has no voice \"{}\"", voice_));
  }
  const espeak_ERROR e = espeak_Synth(text.c_str(), text.size() + 1, 0, POS_CHARACTER, 0,
                                      espeakCHARS_UTF8, nullptr, &pcm);
  if (e != EE_OK) throw Error(fmt::format("audio: espeak-ng failed on \"{}\"", text));
  return rate_;
}

// ---------------------------------------------------------------- WAV files

namespace {

void put16(std::ofstream& f, std::uint16_t v) {
  const char b[2] = {static_cast<char>(v & 0xFF), static_cast<char>(v >> 8)};
  f.write(b, 2);
}
void put32(std::ofstream& f, std::uint32_t v) {
  put16(f, static_cast<std::uint16_t>(v & 0xFFFF));
  put16(f, static_cast<std::uint16_t>(v >> 16));
}

}  // namespace

void write_wav(const std::string& path, const std::vector<std::int16_t>& pcm, int rate) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw Error(fmt::format("audio: cannot write {}: {}", tmp, std::strerror(errno)));
    const auto data_bytes = static_cast<std::uint32_t>(pcm.size() * 2);
    f.write("RIFF", 4);
    put32(f, 36 + data_bytes);
    f.write("WAVEfmt ", 8);
    put32(f, 16);
    put16(f, 1);  // PCM
    put16(f, 1);  // mono
    put32(f, static_cast<std::uint32_t>(rate));
    put32(f, static_cast<std::uint32_t>(rate) * 2);
    put16(f, 2);
    put16(f, 16);
    f.write("data", 4);
    put32(f, data_bytes);
    for (std::int16_t s : pcm) put16(f, static_cast<std::uint16_t>(s));
    f.flush();
    if (!f) {
      std::remove(tmp.c_str());
      throw Error(fmt::format("audio: write error on {}", tmp));
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw Error(fmt::format("audio: cannot rename {} to {}: {}", tmp, path, ec.message()));
  }
}

namespace {

class WavPlayer final : public MessagePlayer {
 public:
  WavPlayer(std::string dir, std::string voice) : dir_(std::move(dir)), synth_(std::move(voice)) {
    std::error_code ec;
    std::filesystem::create_directories(dir_, ec);
    if (ec || !std::filesystem::is_directory(dir_)) {
      throw Error(fmt::format("audio: cannot create directory {}", dir_));
    }
    for (const auto& entry : std::filesystem::directory_iterator(dir_, ec)) {
      const std::string name = entry.path().filename().string();
      int n = 0;
      if (std::sscanf(name.c_str(), "speech_%d.wav", &n) == 1 && name.size() == 15) {
        next_ = std::max(next_, n + 1);
      }
    }
  }
  void play(const std::string& text) override {
    synth_.synthesize(text, pcm_);
    write_wav(fmt::format("{}/speech_{:04d}.wav", dir_, next_), pcm_, synth_.sample_rate());
    ++next_;
  }

 private:
  std::string dir_;
  EspeakSynth synth_;
  std::vector<std::int16_t> pcm_;
  int next_ = 1;
};

// ---------------------------------------------------------------- ALSA

// ALSA prints its own diagnostics on stderr; our one-line errors replace them.
void silent_alsa_errors(const char*, int, const char*, int, const char*, ...) {}

class AlsaPlayer final : public MessagePlayer {
 public:
  AlsaPlayer(std::string device, std::string voice)
      : device_(std::move(device)), synth_(std::move(voice)) {
    if (std::string why = open(); !why.empty()) throw Error(why);
  }
  ~AlsaPlayer() override { close(); }
  AlsaPlayer(const AlsaPlayer&) = delete;
  AlsaPlayer& operator=(const AlsaPlayer&) = delete;

  void play(const std::string& text) override {
    synth_.synthesize(text, pcm_);
    if (pcm_handle_ == nullptr) {
      if (std::string why = open(); !why.empty()) throw Error(why);
    }
    std::size_t done = 0;
    while (done < pcm_.size()) {
      snd_pcm_sframes_t n = snd_pcm_writei(pcm_handle_, pcm_.data() + done, pcm_.size() - done);
      if (n < 0) n = snd_pcm_recover(pcm_handle_, static_cast<int>(n), 1);
      if (n < 0) {
        const std::string why = fmt::format("audio: ALSA device {} failed: {}", device_,
                                            snd_strerror(static_cast<int>(n)));
        close();  // reopened on the next message
        throw Error(why);
      }
      done += static_cast<std::size_t>(n);
    }
    snd_pcm_drain(pcm_handle_);
    snd_pcm_prepare(pcm_handle_);
  }

 private:
  std::string open() {
    snd_lib_error_set_handler(silent_alsa_errors);
    const int e = snd_pcm_open(&pcm_handle_, device_.c_str(), SND_PCM_STREAM_PLAYBACK, 0);
    if (e < 0) {
      pcm_handle_ = nullptr;
      return fmt::format("audio: cannot open ALSA device {}: {}", device_, snd_strerror(e));
    }
    const int p =
        snd_pcm_set_params(pcm_handle_, SND_PCM_FORMAT_S16_LE, SND_PCM_ACCESS_RW_INTERLEAVED, 1,
                           static_cast<unsigned>(synth_.sample_rate()), 1, 200000);
    if (p < 0) {
      close();
      return fmt::format("audio: ALSA device {} rejects {} Hz mono S16: {}", device_,
                         synth_.sample_rate(), snd_strerror(p));
    }
    return {};
  }
  void close() {
    if (pcm_handle_ != nullptr) snd_pcm_close(pcm_handle_);
    pcm_handle_ = nullptr;
  }

  std::string device_;
  EspeakSynth synth_;
  std::vector<std::int16_t> pcm_;
  snd_pcm_t* pcm_handle_ = nullptr;
};

class NullOutput final : public AudioOutput {
 public:
  void say(std::string_view) override {
    ++stats_.queued;
    ++stats_.played;
  }
  bool wait_idle(int) override { return true; }
  [[nodiscard]] AudioStats stats() const override { return stats_; }
  [[nodiscard]] std::string error() const override { return {}; }

 private:
  AudioStats stats_;
};

}  // namespace

std::unique_ptr<AudioOutput> make_audio_output(std::string_view spec, const std::string& voice) {
  if (spec == "none") return std::make_unique<NullOutput>();
  if (spec == "alsa" || spec.starts_with("alsa:")) {
    const std::string device = spec == "alsa" ? "default" : std::string(spec.substr(5));
    if (device.empty()) throw Error("audio: \"alsa:\" needs a device name, e.g. alsa:hw:0");
    return std::make_unique<AsyncAudioOutput>(std::make_unique<AlsaPlayer>(device, voice));
  }
  if (spec.starts_with("wav:")) {
    const std::string dir(spec.substr(4));
    if (dir.empty()) throw Error("audio: \"wav:\" needs a directory, e.g. wav:out/speech");
    return std::make_unique<AsyncAudioOutput>(std::make_unique<WavPlayer>(dir, voice));
  }
  throw Error(fmt::format("audio: unknown output \"{}\" (alsa[:DEVICE] | wav:DIR | none)", spec));
}

}  // namespace glasses::feedback
