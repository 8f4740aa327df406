#include "tool_data_flags.h"

#include <cmath>

#include "tcpcal/util/input_error.h"

namespace tcpcal::cli {

void AddToolDataFlags(CLI::App* cmd, ToolDataFlags& f) {
  cmd->add_option("--abb-tooldata", f.abb_tooldata,
                  "existing ABB tooldata: only its tframe is replaced, the load is kept");
  cmd->add_option("--abb-name", f.abb_name, "name of a new ABB tooldata")->capture_default_str();
  cmd->add_option("--mass-kg", f.mass_kg,
                  "tool mass for a new ABB tooldata, kg (> 0; replace the placeholder)")
      ->capture_default_str();
  cmd->add_option("--cog-mm", f.cog_mm, "tool centre of gravity X,Y,Z in the flange, mm")
      ->expected(3)
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--kuka-tool", f.kuka_tool, "KUKA TOOL_DATA number (1..16)")
      ->capture_default_str();
  cmd->add_flag("--kuka-x-forward", f.kuka_x_forward,
                "write the KUKA frame with +X along the tool's z axis (KUKA's tool direction)");
  cmd->add_option("--fanuc-utool", f.fanuc_utool, "Fanuc UTOOL number (1..10)")
      ->capture_default_str();
  cmd->add_option("--yaskawa-tool", f.yaskawa_tool, "Yaskawa tool number (0..63)")
      ->capture_default_str();
}

ToolDataOptions ToToolDataOptions(const ToolDataFlags& f) {
  if (f.kuka_tool < 1 || f.kuka_tool > 16) throw InputError("--kuka-tool: must be in 1..16");
  if (f.fanuc_utool < 1 || f.fanuc_utool > 10) throw InputError("--fanuc-utool: must be in 1..10");
  if (f.yaskawa_tool < 0 || f.yaskawa_tool > 63)
    throw InputError("--yaskawa-tool: must be in 0..63");
  if (!std::isfinite(f.mass_kg)) throw InputError("--mass-kg: must be finite");
  for (double v : f.cog_mm) {
    if (!std::isfinite(v)) throw InputError("--cog-mm: must be finite");
  }
  ToolDataOptions options;
  options.abb_name = f.abb_name;
  options.abb_existing_tooldata = f.abb_tooldata;
  options.abb_mass_kg = f.mass_kg;
  options.abb_cog_mm = Eigen::Vector3d(f.cog_mm[0], f.cog_mm[1], f.cog_mm[2]);
  options.kuka_tool_number = f.kuka_tool;
  options.kuka_tool_along_x = f.kuka_x_forward;
  options.fanuc_utool_number = f.fanuc_utool;
  options.yaskawa_tool_number = f.yaskawa_tool;
  return options;
}

std::vector<std::pair<std::string, std::string>> ToolDataSnippets(const ToolData& d) {
  return {{"ABB", d.abb},
          {"KUKA", d.kuka},
          {"Fanuc UTOOL " + std::to_string(d.fanuc_utool_number), d.fanuc},
          {"Yaskawa tool " + std::to_string(d.yaskawa_tool_number), d.yaskawa},
          {"UR", d.ur}};
}

}  // namespace tcpcal::cli
