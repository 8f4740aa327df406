// Registration of every subcommand. Each subcommand file defines one Register<Verb>() that adds
// a CLI11 subcommand, binds its options struct and, when chosen, sets `run` to a closure that
// calls Run<Verb>(options) and returns the process exit code.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>

namespace tcpcal::cli {

using RunFn = std::function<int()>;

void RegisterSubcommands(CLI::App& app, RunFn& run);

}  // namespace tcpcal::cli
