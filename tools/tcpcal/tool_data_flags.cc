#include "tool_data_flags.h"

#include <algorithm>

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

namespace {

// A field of ToolDataRequest as its flag: "kuka_tool" -> "--kuka-tool".
std::string ToolDataFlagOf(const std::string& field) {
  std::string flag = "--" + field;
  std::replace(flag.begin(), flag.end(), '_', '-');
  return flag;
}

}  // namespace

ToolDataOptions ToToolDataOptions(const ToolDataFlags& f) {
  ToolDataRequest r;
  r.abb_tooldata = f.abb_tooldata;
  r.abb_name = f.abb_name;
  r.mass_kg = f.mass_kg;
  r.cog_mm = Eigen::Vector3d(f.cog_mm[0], f.cog_mm[1], f.cog_mm[2]);
  r.kuka_tool = f.kuka_tool;
  r.kuka_x_forward = f.kuka_x_forward;
  r.fanuc_utool = f.fanuc_utool;
  r.yaskawa_tool = f.yaskawa_tool;
  return tcpcal::ToToolDataOptions(r, ToolDataFlagOf);
}

std::vector<std::pair<std::string, std::string>> ToolDataSnippets(const ToolData& d) {
  return {{"ABB", d.abb},
          {"KUKA", d.kuka},
          {"Fanuc UTOOL " + std::to_string(d.fanuc_utool_number), d.fanuc},
          {"Yaskawa tool " + std::to_string(d.yaskawa_tool_number), d.yaskawa},
          {"UR", d.ur}};
}

}  // namespace tcpcal::cli
