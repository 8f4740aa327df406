#include "subcommands.h"

namespace tcpcal::cli {

// Each subcommand's registration function is defined in its own file (<verb>.cc).

void RegisterSubcommands(CLI::App& app, RunFn& run) {
  (void)app;
  (void)run;
}

}  // namespace tcpcal::cli
