// SPDX-License-Identifier: Apache-2.0
// `glasses flash haptic` (host/app/src/cmd_flash_haptic.cpp) run in-process through its CLI11
// command: stand-in avrdude / bossac scripts first on PATH record their arguments and exit 0 or 1;
// the bootloader's port is a file that appears in a directory of fake ports after a delay; the
// application port is the haptic emulator on a pseudo-terminal, which also records the Due's
// 1200-baud touch and answers the protocol version 2 status request that confirms the build.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "commands.hpp"
#include "haptic_emulator_fixture.hpp"

namespace glasses::app {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using haptic_test::Emulator;
using haptic_test::Line;

struct Result {
  int status = -1;
  std::string out;
  std::string err;
};

class FlashHaptic : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = haptic_test::temp_dir(std::string("flash_") +
                                 ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_ / "bin");
    fs::create_directories(dir_ / "dev");
    std::ofstream(dir_ / "dev" / "ttyACM0") << "";  // a port that was there before the reset
    old_path_ = std::getenv("PATH") != nullptr ? std::getenv("PATH") : "";
    setenv("PATH", ((dir_ / "bin").string() + ":" + old_path_).c_str(), 1);
    std::ofstream(dir_ / "haptic_avr.hex") << ":00000001FF\n";
    std::ofstream(dir_ / "haptic_avr.build") << "board=atmega32u4 version=2.1.0 build=5eed0001\n";
    std::ofstream(dir_ / "haptic_sam3x.bin") << "binary";
    std::ofstream(dir_ / "haptic_sam3x.build") << "board=sam3x8e version=2.1.0 build=5eed0002\n";
  }
  void TearDown() override {
    setenv("PATH", old_path_.c_str(), 1);
    fs::remove_all(dir_);
  }

  /// A stand-in programmer: records its argv (one per line) and exits with `status`.
  void programmer(const std::string& name, int status) {
    const fs::path p = dir_ / "bin" / name;
    std::ofstream(p) << "#!/bin/sh\nfor a in \"$0\" \"$@\"; do printf '%s\\n' \"$a\"; done > '"
                     << (dir_ / (name + ".args")).string() << "'\nexit " << status << "\n";
    fs::permissions(p, fs::perms::owner_all);
  }

  std::vector<std::string> recorded(const std::string& name) const {
    std::ifstream in(dir_ / (name + ".args"));
    std::vector<std::string> args;
    for (std::string l; std::getline(in, l);) args.push_back(l);
    if (!args.empty()) args[0] = fs::path(args[0]).filename().string();
    return args;
  }

  Result run(std::vector<std::string> args) const {
    CLI::App app("glasses");
    CLI::App* flash = app.add_subcommand("flash");
    CommandRunner runner;
    add_flash_haptic_command(*flash, runner);
    args.insert(args.begin(), {"glasses", "flash", "haptic"});
    std::vector<const char*> argv;
    for (const std::string& a : args) argv.push_back(a.c_str());
    Result r;
    testing::internal::CaptureStdout();
    testing::internal::CaptureStderr();
    try {
      app.parse(static_cast<int>(argv.size()), argv.data());
      r.status = runner ? runner() : -2;
    } catch (const CLI::ParseError& e) {
      r.status = app.exit(e);
    }
    r.out = testing::internal::GetCapturedStdout();
    r.err = testing::internal::GetCapturedStderr();
    return r;
  }

  std::string file(const std::string& name) const { return (dir_ / name).string(); }

  fs::path dir_;
  std::string old_path_;
};

int count_lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n' ? 1 : 0;
  return n;
}

TEST_F(FlashHaptic, Avr32u4ThroughTheCaterinaBootloaderAndConfirmsTheBuild) {
  programmer("avrdude", 0);
  Emulator emu(dir_, {"--board", "avr", "--build-id", "5eed0001"});
  // The bootloader's port enumerates 400 ms after the command starts waiting.
  std::thread bootloader([this] {
    std::this_thread::sleep_for(400ms);
    std::ofstream(dir_ / "dev" / "ttyACM3") << "";
  });
  const Result r = run({"--port", emu.port_name(), "--firmware", file("haptic_avr.hex"),
                        "--dev-dir", file("dev"), "--timeout", "5"});
  bootloader.join();
  EXPECT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_EQ(r.err, "");
  const std::string bl = file("dev") + "/ttyACM3";
  const std::vector<std::string> expected = {
      "avrdude", "-p", "atmega32u4", "-c", "avr109", "-P",
      bl,        "-b", "57600",      "-D", "-U",     "flash:w:" + file("haptic_avr.hex") + ":i"};
  EXPECT_EQ(recorded("avrdude"), expected);
  EXPECT_NE(r.out.find("press its reset button twice quickly"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("running avrdude -p atmega32u4 -c avr109 -P " + bl +
                       " -b 57600 -D -U flash:w:" + file("haptic_avr.hex") + ":i\n"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("build 5eed0001 (atmega32u4)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("done: atmega32u4 firmware 2.1.0 build 5eed0001 confirmed"),
            std::string::npos)
      << r.out;
  emu.stop();
  int requests = 0;
  for (const Line& l : emu.lines()) requests += l.kind == "request" ? 1 : 0;
  EXPECT_GE(requests, 1) << "confirmed over protocol version 2";
}

TEST_F(FlashHaptic, Avr32u4ProgrammerFailureIsOneLineAndNonZero) {
  programmer("avrdude", 1);
  std::ofstream(dir_ / "dev" / "ttyACM1") << "";
  const Result r = run({"--port", file("no-app-port"), "--firmware", file("haptic_avr.hex"),
                        "--bootloader-port", file("dev/ttyACM1"), "--timeout", "2"});
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.err.rfind("glasses flash haptic: avrdude failed (exit status 1)", 0), 0u) << r.err;
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_EQ(recorded("avrdude").at(6), file("dev/ttyACM1")) << "the given bootloader port";
}

TEST_F(FlashHaptic, Avr32u4BootloaderPortNeverAppears) {
  programmer("avrdude", 0);
  const Result r = run({"--port", file("no-app-port"), "--firmware", file("haptic_avr.hex"),
                        "--dev-dir", file("dev"), "--timeout", "1"});
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("did not appear within 1 s"), std::string::npos) << r.err;
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_TRUE(recorded("avrdude").empty()) << "avrdude must not run without the bootloader";
}

TEST_F(FlashHaptic, Avr32u4WrongBuildReportedAfterFlashingFails) {
  programmer("avrdude", 0);
  Emulator emu(dir_, {"--board", "avr", "--build-id", "0bad0bad"});
  std::ofstream(dir_ / "dev" / "ttyACM1") << "";
  const Result r = run({"--port", emu.port_name(), "--firmware", file("haptic_avr.hex"),
                        "--bootloader-port", file("dev/ttyACM1")});
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.err,
            "glasses flash haptic: the controller reports build 0bad0bad, not the flashed "
            "5eed0001\n");
}

TEST_F(FlashHaptic, DueTouches1200BaudRunsBossacAndConfirms) {
  programmer("bossac", 0);
  Emulator emu(dir_, {"--board", "sam3x", "--build-id", "5eed0002"});
  const Result r =
      run({"--board", "due", "--port", emu.port_name(), "--firmware", file("haptic_sam3x.bin")});
  EXPECT_EQ(r.status, 0) << r.out << r.err;
  const std::vector<std::string> expected = {
      "bossac", "--usb-port=0", "-p", emu.port_name(),          "-e",
      "-w",     "-v",           "-b", file("haptic_sam3x.bin"), "-R"};
  EXPECT_EQ(recorded("bossac"), expected);
  EXPECT_NE(r.out.find("done: sam3x8e firmware 2.1.0 build 5eed0002 confirmed"), std::string::npos)
      << r.out;
  emu.stop();
  // The emulated programming port saw the line go to 1200 baud (the erase) and back to 38400
  // (the confirmation), in that order.
  std::vector<std::string> bauds;
  std::string log;
  for (const Line& l : emu.lines()) {
    log += l.text + "\n";
    if (l.kind == "baud") bauds.push_back(l.text.substr(l.text.rfind(' ') + 1));
  }
  ASSERT_GE(bauds.size(), 2u) << log;
  EXPECT_EQ(bauds[0], "1200");
  EXPECT_EQ(bauds.back(), "38400");
}

TEST_F(FlashHaptic, DueProgrammerFailureIsOneLineAndNonZero) {
  programmer("bossac", 1);
  Emulator emu(dir_, {"--board", "sam3x"});
  const Result r =
      run({"--board", "due", "--port", emu.port_name(), "--firmware", file("haptic_sam3x.bin")});
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.err.rfind("glasses flash haptic: bossac failed (exit status 1)", 0), 0u) << r.err;
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
}

TEST_F(FlashHaptic, BadInputsAreRefusedBeforeAnyProgrammerRuns) {
  programmer("avrdude", 0);
  programmer("bossac", 0);
  Result r =
      run({"--board", "due", "--port", file("dev/ttyACM0"), "--firmware", file("haptic_avr.hex")});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("is not a .bin image"), std::string::npos) << r.err;
  r = run({"--board", "uno", "--firmware", file("haptic_avr.hex")});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("unknown board 'uno'"), std::string::npos) << r.err;
  r = run({"--firmware", file("missing.hex")});
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  r = run(
      {"--board", "due", "--port", file("dev/ttyNOPE"), "--firmware", file("haptic_sam3x.bin")});
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("no serial port"), std::string::npos) << r.err;
  EXPECT_TRUE(recorded("avrdude").empty());
  EXPECT_TRUE(recorded("bossac").empty());
}

}  // namespace
}  // namespace glasses::app
