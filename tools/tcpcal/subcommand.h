// Subcommand registry. Each subcommand file (<verb>.cc) registers itself at static
// initialisation with TCPCAL_SUBCOMMAND; main() adds them to the CLI11 app in name order.
// A registration function adds a CLI11 subcommand, binds an options struct and, when the
// subcommand is chosen, sets `run` to a closure that calls Run<Verb>(options) and returns the
// process exit code (0 ok, 1 quality gate failed, 2 bad input).
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <map>
#include <string>

namespace tcpcal::cli {

using RunFn = std::function<int()>;
using RegisterFn = void (*)(CLI::App& app, RunFn& run);

std::map<std::string, RegisterFn>& SubcommandRegistry();

inline bool RegisterSubcommand(const std::string& name, RegisterFn fn) {
  SubcommandRegistry()[name] = fn;
  return true;
}

}  // namespace tcpcal::cli

#define TCPCAL_SUBCOMMAND(name, fn) \
  static const bool tcpcal_subcommand_registered_##fn = ::tcpcal::cli::RegisterSubcommand(name, fn)
