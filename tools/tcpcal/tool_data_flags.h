// The tool-data flags `tcpcal tooldata` and `tcpcal calibrate` share (controller/tool_data.h):
// an existing ABB tooldata whose load is kept, or the name and load of a new one, and the tool
// numbers of the other controllers. One definition, so both commands spell and check them alike.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "tcpcal/controller/tool_data.h"

namespace tcpcal::cli {

struct ToolDataFlags {
  std::string abb_tooldata;  // existing tooldata: only its tframe is replaced
  std::string abb_name = ToolDataOptions{}.abb_name;
  double mass_kg = ToolDataOptions{}.abb_mass_kg;
  std::vector<double> cog_mm = {0.0, 0.0, 0.0};
  int kuka_tool = 1;
  bool kuka_x_forward = false;
  int fanuc_utool = 1;
  int yaskawa_tool = 0;
  // --tool-number N: the KUKA, Fanuc and Yaskawa number at once (1..10, the range all three
  // have); 0: not given. A controller's own flag, when it differs from its default, wins.
  int tool_number = 0;
};

// Adds --abb-tooldata, --abb-name, --mass-kg, --cog-mm, --tool-number, --kuka-tool,
// --kuka-x-forward, --fanuc-utool and --yaskawa-tool bound to `flags` (which must outlive the
// app).
void AddToolDataFlags(CLI::App* cmd, ToolDataFlags& flags);

// The library options; throws InputError naming the flag for an out-of-range tool number or a
// non-finite load (mass <= 0 and a malformed --abb-tooldata are FormatToolData's InputErrors).
ToolDataOptions ToToolDataOptions(const ToolDataFlags& flags);

// The heading of the printed tool data: it names the slots the data go to when they are the
// defaults (pasting overwrites whatever tool is stored there) and the flag that chooses others.
std::string ToolDataHeading(const ToolDataFlags& flags, const ToolData& data);

// Every controller's snippet for the HTML report, in the order of ToolDataText.
std::vector<std::pair<std::string, std::string>> ToolDataSnippets(const ToolData& data);

}  // namespace tcpcal::cli
