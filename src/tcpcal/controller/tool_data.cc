#include "tcpcal/controller/tool_data.h"

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <vector>

#include "tcpcal/controller/vendor_pose.h"
#include "tcpcal/util/check.h"
#include "tcpcal/util/input_error.h"
#include "tcpcal/util/number_format.h"
#include "tcpcal/util/text.h"

namespace tcpcal {
namespace {

// RAPID identifiers are at most 32 characters (RAPID reference, "Identifiers").
constexpr size_t kMaxRapidIdentifier = 32;

[[noreturn]] void Fail(const std::string& what) { throw InputError("ABB tooldata: " + what); }

bool IsRapidIdentifier(const std::string& name) {
  if (name.empty() || name.size() > kMaxRapidIdentifier) return false;
  if (std::isalpha(static_cast<unsigned char>(name.front())) == 0) return false;
  for (char ch : name) {
    if (std::isalnum(static_cast<unsigned char>(ch)) == 0 && ch != '_') return false;
  }
  return true;
}

// A RAPID aggregate as a tree of bracketed lists and atoms, each with its span in the text,
// so that one element can be replaced while every other character is kept.
struct Node {
  size_t begin = 0, end = 0;  // [begin, end) in the text
  bool is_list = false;
  std::vector<Node> children;
  std::string_view atom;  // trimmed, for atoms
};

class AggregateParser {
 public:
  explicit AggregateParser(std::string_view text) : text_(text) {}

  Node ParseList(size_t& pos, int depth) {
    if (depth > 8) Fail("brackets nested too deeply");
    Node node;
    node.is_list = true;
    node.begin = pos;
    ++pos;  // '['
    while (true) {
      SkipSpace(pos);
      if (pos >= text_.size()) Fail("unclosed '[' at column " + std::to_string(node.begin + 1));
      if (text_[pos] == '[') {
        node.children.push_back(ParseList(pos, depth + 1));
      } else {
        Node atom;
        atom.begin = pos;
        while (pos < text_.size() && text_[pos] != ',' && text_[pos] != ']' && text_[pos] != '[') {
          ++pos;
        }
        atom.end = pos;
        atom.atom = Trim(text_.substr(atom.begin, atom.end - atom.begin));
        if (atom.atom.empty()) Fail("empty element at column " + std::to_string(atom.begin + 1));
        node.children.push_back(atom);
      }
      SkipSpace(pos);
      if (pos < text_.size() && text_[pos] == ',') {
        ++pos;
        continue;
      }
      if (pos < text_.size() && text_[pos] == ']') {
        ++pos;
        node.end = pos;
        return node;
      }
      Fail("expected ',' or ']' at column " + std::to_string(pos + 1));
    }
  }

 private:
  void SkipSpace(size_t& pos) const {
    while (pos < text_.size() && std::isspace(static_cast<unsigned char>(text_[pos]))) ++pos;
  }
  std::string_view text_;
};

double AtomNumber(const Node& node, const std::string& field) {
  if (node.is_list) Fail("field " + field + ": expected a number, found a list");
  double value = 0.0;
  std::string_view digits = node.atom;
  if (!digits.empty() && digits.front() == '+') digits.remove_prefix(1);
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  if (ec != std::errc() || end != digits.data() + digits.size() || !std::isfinite(value)) {
    Fail("field " + field + ": not a number '" + std::string(node.atom) + "'");
  }
  return value;
}

// The existing tooldata with its tframe replaced by `tframe` (RAPID text).
std::string ReplaceTframe(const std::string& existing, const std::string& tframe,
                          const std::string& default_name) {
  // ParseVendorPose validates the tframe's numbers and the declaration syntax, and rejects
  // other data types by name; what remains to check here is that it is a tooldata.
  ParseVendorPose(PoseConvention::kAbb, existing, "ABB tooldata");
  const size_t assign = existing.find(":=");
  const size_t open = existing.find('[', assign == std::string::npos ? 0 : assign);
  if (open == std::string::npos) Fail("no '[' aggregate in the text");
  const std::string head = ToLower(existing.substr(0, open));
  if (assign != std::string::npos && head.find("tooldata") == std::string::npos) {
    Fail("the declaration is not of type tooldata");
  }
  size_t pos = open;
  const Node top = AggregateParser(existing).ParseList(pos, 0);
  // tooldata = [robhold, tframe, tload]; tload = [mass, cog, aom, ix, iy, iz].
  if (top.children.size() != 3 || top.children[0].is_list || !top.children[1].is_list ||
      !top.children[2].is_list) {
    Fail(
        "expected [robhold,[[x,y,z],[q1,q2,q3,q4]],[mass,[cx,cy,cz],[q1,q2,q3,q4],ix,iy,iz]] "
        "(a pose or robtarget is no tooldata)");
  }
  const Node& tload = top.children[2];
  if (tload.children.size() != 6) {
    Fail("field tload: expected [mass,[cx,cy,cz],[q1,q2,q3,q4],ix,iy,iz], got " +
         std::to_string(tload.children.size()) + " elements");
  }
  const double mass_kg = AtomNumber(tload.children[0], "tload.mass");
  if (!(mass_kg > 0.0)) {
    Fail("field tload.mass: " + FormatFixed(mass_kg, 6) +
         " kg; the controller refuses a tool whose load mass is <= 0 (enter the tool's mass)");
  }
  std::string out =
      existing.substr(0, top.children[1].begin) + tframe + existing.substr(top.children[1].end);
  if (assign == std::string::npos) {
    // A bare aggregate: give it the declaration RAPID needs.
    std::string aggregate = out;
    while (!aggregate.empty() && (std::isspace(static_cast<unsigned char>(aggregate.back())) ||
                                  aggregate.back() == ';')) {
      aggregate.pop_back();
    }
    size_t first = 0;
    while (first < aggregate.size() && std::isspace(static_cast<unsigned char>(aggregate[first]))) {
      ++first;
    }
    out = "PERS tooldata " + default_name + " := " + aggregate.substr(first) + ";";
  }
  return out;
}

}  // namespace

void ToolDataOptions::Check() const {
  TCPCAL_CHECK(std::isfinite(abb_mass_kg) && abb_cog_mm.allFinite());
  TCPCAL_CHECK_MSG(kuka_tool_number >= 1 && kuka_tool_number <= 16,
                   "kuka_tool_number=" << kuka_tool_number);
  TCPCAL_CHECK_MSG(fanuc_utool_number >= 1 && fanuc_utool_number <= 10,
                   "fanuc_utool_number=" << fanuc_utool_number);
  TCPCAL_CHECK_MSG(yaskawa_tool_number >= 0 && yaskawa_tool_number <= 63,
                   "yaskawa_tool_number=" << yaskawa_tool_number);
}

Rigid3 ToolFrameForTcp(const Eigen::Vector3d& tcp_in_flange_mm, const ToolDataOptions& options) {
  if (options.abb_existing_tooldata.empty()) return Rigid3::Translation(tcp_in_flange_mm);
  const Rigid3 existing =
      ParseVendorPose(PoseConvention::kAbb, options.abb_existing_tooldata, "ABB tooldata");
  return Rigid3(existing.rotation.normalized(), tcp_in_flange_mm);
}

ToolData FormatToolData(const Rigid3& flange_from_tool, const ToolDataOptions& options) {
  options.Check();
  if (!IsRapidIdentifier(options.abb_name)) {
    Fail("name '" + options.abb_name +
         "' is no RAPID identifier (a letter, then letters, digits or '_', at most 32)");
  }
  ToolData out;
  const std::string tframe = FormatVendorPose(flange_from_tool, PoseConvention::kAbb);
  if (!options.abb_existing_tooldata.empty()) {
    out.abb = ReplaceTframe(options.abb_existing_tooldata, tframe, options.abb_name);
  } else {
    if (!(options.abb_mass_kg > 0.0)) {
      Fail("mass " + FormatFixed(options.abb_mass_kg, 6) +
           " kg; the controller refuses a tool whose load mass is <= 0 (enter the tool's mass)");
    }
    const Eigen::Vector3d& c = options.abb_cog_mm;
    out.abb = "PERS tooldata " + options.abb_name + " := [TRUE," + tframe + ",[" +
              FormatFixed(options.abb_mass_kg, 6) + ",[" + FormatFixed(c.x(), 6) + "," +
              FormatFixed(c.y(), 6) + "," + FormatFixed(c.z(), 6) + "],[1,0,0,0],0,0,0]];";
  }

  Rigid3 kuka_frame = flange_from_tool;
  if (options.kuka_tool_along_x) {
    // Ry(-90 deg) maps +X onto +Z: the KUKA frame's +X is then our tool axis.
    kuka_frame = flange_from_tool *
                 Rigid3(Eigen::Quaterniond(Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitY())),
                        Eigen::Vector3d::Zero());
  }
  out.kuka = "TOOL_DATA[" + std::to_string(options.kuka_tool_number) +
             "]=" + FormatVendorPose(kuka_frame, PoseConvention::kKuka);
  out.fanuc = FormatVendorPose(flange_from_tool, PoseConvention::kFanuc);
  out.yaskawa = FormatVendorPose(flange_from_tool, PoseConvention::kYaskawa);
  out.ur = "set_tcp(" + FormatVendorPose(flange_from_tool, PoseConvention::kUr) + ")";
  out.fanuc_utool_number = options.fanuc_utool_number;
  out.yaskawa_tool_number = options.yaskawa_tool_number;
  return out;
}

nlohmann::ordered_json ToolDataJson(const ToolData& tool_data) {
  nlohmann::ordered_json j;
  j["abb"] = tool_data.abb;
  j["kuka"] = tool_data.kuka;
  j["fanuc"] = {{"utool", tool_data.fanuc_utool_number}, {"text", tool_data.fanuc}};
  j["yaskawa"] = {{"tool", tool_data.yaskawa_tool_number}, {"text", tool_data.yaskawa}};
  j["ur"] = tool_data.ur;
  return j;
}

std::string ToolDataText(const ToolData& tool_data) {
  return "ABB      " + tool_data.abb + "\n" + "KUKA     " + tool_data.kuka + "\n" +
         "Fanuc    UTOOL " + std::to_string(tool_data.fanuc_utool_number) + ": " + tool_data.fanuc +
         "\n" + "Yaskawa  tool " + std::to_string(tool_data.yaskawa_tool_number) + ": " +
         tool_data.yaskawa + "\n" + "UR       " + tool_data.ur + "\n";
}

ToolDataOptions ToToolDataOptions(const ToolDataRequest& r, const FieldName& name) {
  RequireField(r.kuka_tool >= 1 && r.kuka_tool <= 16, name, "kuka_tool", "must be in 1..16");
  RequireField(r.fanuc_utool >= 1 && r.fanuc_utool <= 10, name, "fanuc_utool", "must be in 1..10");
  RequireField(r.yaskawa_tool >= 0 && r.yaskawa_tool <= 63, name, "yaskawa_tool",
               "must be in 0..63");
  RequireField(std::isfinite(r.mass_kg), name, "mass_kg", "must be finite");
  RequireField(r.cog_mm.allFinite(), name, "cog_mm", "must be finite");
  ToolDataOptions options;
  options.abb_name = r.abb_name;
  options.abb_existing_tooldata = r.abb_tooldata;
  options.abb_mass_kg = r.mass_kg;
  options.abb_cog_mm = r.cog_mm;
  options.kuka_tool_number = r.kuka_tool;
  options.kuka_tool_along_x = r.kuka_x_forward;
  options.fanuc_utool_number = r.fanuc_utool;
  options.yaskawa_tool_number = r.yaskawa_tool;
  return options;
}

}  // namespace tcpcal
