// tcpcal tooldata: a given TCP (and tool frame orientation) as every controller's tool data
// (src/tcpcal/report/tool_data.h). Lengths in mm, the tool's orientation in a vendor format.
#include <cmath>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "subcommand.h"
#include "tcpcal/geometry/vendor_pose.h"
#include "tcpcal/report/tool_data.h"
#include "tcpcal/util/input_error.h"

namespace tcpcal::cli {
namespace {

struct ToolDataCliOptions {
  std::vector<double> tcp_mm;
  std::string tool;
  std::string tool_format = "abb";
  std::string abb_tooldata;
  std::string abb_name = "tcpcal_tool";
  double mass_kg = 1.0;
  std::vector<double> cog_mm = {0.0, 0.0, 0.0};
  int kuka_tool = 1;
  bool kuka_x_forward = false;
  int fanuc_utool = 1;
  int yaskawa_tool = 0;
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
    flange_from_tool = Rigid3::Translation(Eigen::Vector3d(o.tcp_mm[0], o.tcp_mm[1], o.tcp_mm[2]));
  }
  if (o.kuka_tool < 1 || o.kuka_tool > 16) throw InputError("--kuka-tool: must be in 1..16");
  if (o.fanuc_utool < 1 || o.fanuc_utool > 10) throw InputError("--fanuc-utool: must be in 1..10");
  if (o.yaskawa_tool < 0 || o.yaskawa_tool > 63) {
    throw InputError("--yaskawa-tool: must be in 0..63");
  }
  if (!std::isfinite(o.mass_kg)) throw InputError("--mass-kg: must be finite");
  for (double v : o.cog_mm) {
    if (!std::isfinite(v)) throw InputError("--cog-mm: must be finite");
  }
  ToolDataOptions options;
  options.abb_name = o.abb_name;
  options.abb_existing_tooldata = o.abb_tooldata;
  options.abb_mass_kg = o.mass_kg;
  options.abb_cog_mm = Eigen::Vector3d(o.cog_mm[0], o.cog_mm[1], o.cog_mm[2]);
  options.kuka_tool_number = o.kuka_tool;
  options.kuka_tool_along_x = o.kuka_x_forward;
  options.fanuc_utool_number = o.fanuc_utool;
  options.yaskawa_tool_number = o.yaskawa_tool;
  const ToolData data = FormatToolData(flange_from_tool, options);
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
  cmd->add_option("--abb-tooldata", o->abb_tooldata,
                  "existing ABB tooldata: only its tframe is replaced, the load is kept");
  cmd->add_option("--abb-name", o->abb_name, "name of a new ABB tooldata")->capture_default_str();
  cmd->add_option("--mass-kg", o->mass_kg, "tool mass for a new ABB tooldata, kg (> 0)")
      ->capture_default_str();
  cmd->add_option("--cog-mm", o->cog_mm, "tool centre of gravity X,Y,Z in the flange, mm")
      ->expected(3)
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--kuka-tool", o->kuka_tool, "KUKA TOOL_DATA number")->capture_default_str();
  cmd->add_flag("--kuka-x-forward", o->kuka_x_forward,
                "write the KUKA frame with +X along the tool's z axis (KUKA's tool direction)");
  cmd->add_option("--fanuc-utool", o->fanuc_utool, "Fanuc UTOOL number")->capture_default_str();
  cmd->add_option("--yaskawa-tool", o->yaskawa_tool, "Yaskawa tool number")->capture_default_str();
  cmd->add_flag("--json", o->json, "print the JSON object tool.json holds");
  cmd->callback([o, &run] { run = [o] { return RunToolData(*o); }; });
}

TCPCAL_SUBCOMMAND("tooldata", RegisterToolData);

}  // namespace
}  // namespace tcpcal::cli
