// tcpcal command-line tool. Thin by design: each subcommand lives in its own file, binds an
// options struct with CLI11 and calls the library. Exit codes: 0 success, 1 a quality gate or
// check failed (results still written), 2 bad input (a message names the file and field).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <iostream>

#include "subcommand.h"
#include "tcpcal/util/input_error.h"

int main(int argc, char** argv) {
  CLI::App app{
      "tcpcal: robot tool centre point (TCP) calibration with a stereo camera.\n"
      "Units: mm and degrees at the command line; see docs/cli.md and docs/conventions.md."};
  app.set_version_flag("--version", std::string("tcpcal ") + TCPCAL_VERSION);
  app.require_subcommand(1);
  tcpcal::cli::RunFn run;
  for (const auto& [name, register_fn] : tcpcal::cli::SubcommandRegistry()) register_fn(app, run);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // CLI11 uses exit code 0 for --help/--version; bad flags become our "bad input" code.
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  try {
    return run ? run() : 2;
  } catch (const tcpcal::InputError& e) {
    std::cerr << "tcpcal: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "tcpcal: unexpected error: " << e.what() << "\n";
    return 3;
  }
}
