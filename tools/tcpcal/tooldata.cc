// tcpcal tooldata: a given TCP (and tool frame orientation) as every controller's tool data
// (src/tcpcal/controller/tool_data.h). Lengths in mm, the tool's orientation in a vendor format.
#include <cmath>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "subcommand.h"
#include "tcpcal/controller/tool_data.h"
#include "tcpcal/controller/vendor_pose.h"
#include "tcpcal/util/input_error.h"
#include "tool_data_flags.h"

namespace tcpcal::cli {
namespace {

struct ToolDataCliOptions {
  std::vector<double> tcp_mm;
  std::string tool;
  std::string tool_format = "abb";
  ToolDataFlags flags;
  bool json = false;
};

int RunToolData(const ToolDataCliOptions& o) {
  if (o.tcp_mm.empty() == o.tool.empty()) {
    throw InputError(
        "--tcp-mm/--tool: give exactly one (the TCP as X,Y,Z mm, or a whole tool "
        "frame in --tool-format)");
  }
  Rigid3 flange_from_tool;
  if (!o.tool.empty()) {
    flange_from_tool =
        ParseVendorPose(ParsePoseConvention(o.tool_format, "--tool-format"), o.tool, "--tool");
  } else {
    for (double v : o.tcp_mm) {
      if (!std::isfinite(v)) throw InputError("--tcp-mm: must be finite");
    }
    // With an existing ABB tooldata its orientation is kept (a bent tool keeps its angle).
    flange_from_tool = ToolFrameForTcp(Eigen::Vector3d(o.tcp_mm[0], o.tcp_mm[1], o.tcp_mm[2]),
                                       ToToolDataOptions(o.flags));
  }
  const ToolData data = FormatToolData(flange_from_tool, ToToolDataOptions(o.flags));
  if (o.json) {
    std::cout << ToolDataJson(data).dump(2) << "\n";
  } else {
    std::cout << ToolDataText(data);
  }
  return 0;
}

void RegisterToolData(CLI::App& app, RunFn& run) {
  auto o = std::make_shared<ToolDataCliOptions>();
  CLI::App* cmd = app.add_subcommand(
      "tooldata",
      "Write a TCP as tool data for every controller: ABB tooldata, KUKA TOOL_DATA, Fanuc UTOOL, "
      "Yaskawa tool, UR set_tcp (six decimals)");
  cmd->add_option("--tcp-mm", o->tcp_mm, "TCP X,Y,Z in the flange frame, mm (tool axes = flange)")
      ->expected(3)
      ->delimiter(',');
  cmd->add_option("--tool", o->tool,
                  "the whole tool frame (flange_from_tool) in --tool-format, e.g. "
                  "'[[0.12,0.25,165.53],[1,0,0,0]]'");
  cmd->add_option("--tool-format", o->tool_format, "abb, kuka, fanuc, yaskawa or ur")
      ->capture_default_str();
  AddToolDataFlags(cmd, o->flags);
  cmd->add_flag("--json", o->json, "print the JSON object tool.json holds");
  cmd->callback([o, &run] { run = [o] { return RunToolData(*o); }; });
}

TCPCAL_SUBCOMMAND("tooldata", RegisterToolData);

}  // namespace
}  // namespace tcpcal::cli
