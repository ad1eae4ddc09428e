// SPDX-License-Identifier: Apache-2.0
// Stand-alone driver of host/app/cmd_calib.cpp (`glasses_calib_tool calib ...`), so that the calib
// tools can be built and tested on their own; the real program is `glasses calib ...`.
#include <CLI/CLI.hpp>
#include <functional>

namespace glasses::app {
void add_calib_command(CLI::App& parent, std::function<int()>& run);
}

int main(int argc, char** argv) {
  CLI::App app{"glasses calibration tools"};
  app.require_subcommand(1);
  std::function<int()> run;
  glasses::app::add_calib_command(app, run);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  return run ? run() : 2;
}
