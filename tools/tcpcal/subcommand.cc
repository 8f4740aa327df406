#include "subcommand.h"

namespace tcpcal::cli {

std::map<std::string, RegisterFn>& SubcommandRegistry() {
  // Function-local static: safe against the static-initialisation order of subcommand files.
  static std::map<std::string, RegisterFn> registry;
  return registry;
}

}  // namespace tcpcal::cli
