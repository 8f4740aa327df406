#include "tool_data_flags.h"

#include <algorithm>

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
  cmd->add_option("--tool-number", f.tool_number,
                  "the tool number to write for KUKA (TOOL_DATA[N]), Fanuc (UTOOL N) and Yaskawa "
                  "(tool N) at once, 1..10: choose a free one (the defaults are 1, 1 and 0)");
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
  if (f.tool_number != 0) {
    if (f.tool_number < 1 || f.tool_number > 10)
      throw InputError(
          "--tool-number: expected 1..10 (the numbers KUKA, Fanuc and Yaskawa all "
          "have), got " +
          std::to_string(f.tool_number));
    const ToolDataFlags defaults;
    if (f.kuka_tool == defaults.kuka_tool) r.kuka_tool = f.tool_number;
    if (f.fanuc_utool == defaults.fanuc_utool) r.fanuc_utool = f.tool_number;
    if (f.yaskawa_tool == defaults.yaskawa_tool) r.yaskawa_tool = f.tool_number;
  }
  return tcpcal::ToToolDataOptions(r, ToolDataFlagOf);
}

std::string ToolDataHeading(const ToolDataFlags& f, const ToolData& d) {
  const ToolDataFlags defaults;
  if (f.tool_number != 0 || f.kuka_tool != defaults.kuka_tool ||
      f.fanuc_utool != defaults.fanuc_utool || f.yaskawa_tool != defaults.yaskawa_tool)
    return "tool data:";
  const std::string kuka = d.kuka.substr(0, d.kuka.find('='));
  return "tool data (the default slots " + kuka + ", UTOOL " +
         std::to_string(d.fanuc_utool_number) + ", Yaskawa tool " +
         std::to_string(d.yaskawa_tool_number) +
         ": pasting overwrites the tool stored there; --tool-number N writes another):";
}

std::vector<std::pair<std::string, std::string>> ToolDataSnippets(const ToolData& d) {
  return {{"ABB", d.abb},
          {"KUKA", d.kuka},
          {"Fanuc UTOOL " + std::to_string(d.fanuc_utool_number), d.fanuc},
          {"Yaskawa tool " + std::to_string(d.yaskawa_tool_number), d.yaskawa},
          {"UR", d.ur}};
}

}  // namespace tcpcal::cli
