// `tcpcal rig design` (rig_design_command.cc), added to `tcpcal rig` by rig.cc.
#pragma once

#include <CLI/CLI.hpp>

#include "subcommand.h"

namespace tcpcal::cli {

// Adds the `design` subcommand to `rig` (the `tcpcal rig` app); sets `run` when it is chosen.
void AddRigDesign(CLI::App& rig, RunFn& run);

}  // namespace tcpcal::cli
