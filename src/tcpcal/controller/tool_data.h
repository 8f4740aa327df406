// Tool data for the robot controller: a calibrated flange_from_tool (the TCP and the tool
// frame's orientation in the flange, tool0) written as each vendor's tool definition, ready to
// paste. Numbers are controller/vendor_pose.h's (six decimals, the vendor's units and rotation
// convention); docs/formats.md "Tool data" has the examples.
//
//   ABB      PERS tooldata NAME :=
//   [TRUE,[[x,y,z],[q1,q2,q3,q4]],[mass,[cx,cy,cz],[1,0,0,0],0,0,0]];
//            (with an existing tooldata given, only its tframe is replaced)
//   KUKA     TOOL_DATA[n]={X ..,Y ..,Z ..,A ..,B ..,C ..}
//   Fanuc    UTOOL n: X .. Y .. Z .. W .. P .. R ..      (the values of the UTOOL frame)
//   Yaskawa  tool n: X .. Y .. Z .. Rx .. Ry .. Rz ..     (the tool file's coordinate values)
//   UR       set_tcp(p[x,y,z,rx,ry,rz])                  (METRES, rotation vector)
//
// Every text, minus the label of Fanuc and Yaskawa, parses back with ParseVendorPose to the
// same flange_from_tool (tested).
#pragma once

#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>
#include <string>

#include "tcpcal/geometry/rigid3.h"
#include "tcpcal/util/field_name.h"

namespace tcpcal {

struct ToolDataOptions {
  // The RAPID name of the tooldata (a RAPID identifier: a letter, then letters, digits or '_',
  // at most 32 characters).
  std::string abb_name = "tcpcal_tool";
  // An existing ABB tooldata (a bare aggregate or a PERS/TASK PERS/CONST/VAR declaration, as
  // ParseVendorPose reads it). When given, the output is this text with only the tframe
  // replaced: robhold, the load data, the name and the declaration are kept verbatim. Empty:
  // a new declaration from abb_name and the load below.
  std::string abb_existing_tooldata;
  // The tool's load for a new ABB tooldata: mass (kg, must be > 0: the controller refuses a
  // tool without mass) and centre of gravity in the flange frame (mm). The defaults are a
  // placeholder load the user should replace with the real tool's (or pass the existing
  // tooldata, whose load is then kept).
  double abb_mass_kg = 1.0;
  Eigen::Vector3d abb_cog_mm = Eigen::Vector3d::Zero();
  // KUKA tool number n of TOOL_DATA[n], 1..16 (KSS).
  int kuka_tool_number = 1;
  // KUKA tools conventionally work along +X of the tool frame (docs/vendor-poses.md). When
  // true, the KUKA frame is flange_from_tool * Ry(-90 deg), whose +X is our tool's +Z;
  // otherwise the frame is written unchanged.
  bool kuka_tool_along_x = false;
  // Fanuc UTOOL number, 1..10.
  int fanuc_utool_number = 1;
  // Yaskawa tool file number, 0..63.
  int yaskawa_tool_number = 0;

  // CHECKs finite load values and the tool numbers' ranges (the CLI validates user input
  // first; mass <= 0 and bad existing tooldata are InputErrors of FormatToolData).
  void Check() const;
};

// The tool-data settings as a user gives them (the flags of `tcpcal tooldata` and `calibrate`,
// the keyword arguments of tcpcal.tool_data), checked by ToToolDataOptions below.
struct ToolDataRequest {
  std::string abb_tooldata;  // existing tooldata: only its tframe is replaced
  std::string abb_name = ToolDataOptions{}.abb_name;
  double mass_kg = ToolDataOptions{}.abb_mass_kg;
  Eigen::Vector3d cog_mm = Eigen::Vector3d::Zero();
  int kuka_tool = 1;  // 1..16
  bool kuka_x_forward = false;
  int fanuc_utool = 1;   // 1..10
  int yaskawa_tool = 0;  // 0..63
};

// The options. Throws InputError "NAME: ..." (NAME = name(field), util/field_name.h) for an
// out-of-range tool number or a non-finite load (mass <= 0 and a malformed existing tooldata
// are FormatToolData's InputErrors).
ToolDataOptions ToToolDataOptions(const ToolDataRequest& request, const FieldName& name);

struct ToolData {
  std::string abb;      // the RAPID declaration, ending in ';'
  std::string kuka;     // TOOL_DATA[n]={...}
  std::string fanuc;    // X .. Y .. Z .. W .. P .. R ..  (enter as UTOOL n)
  std::string yaskawa;  // X .. Y .. Z .. Rx .. Ry .. Rz .. (enter as tool n)
  std::string ur;       // set_tcp(p[...])
  int fanuc_utool_number = 1;
  int yaskawa_tool_number = 0;
};

// The tool data of every controller for flange_from_tool (mm). Throws InputError (prefixed
// "ABB tooldata: ") when the existing tooldata does not parse, is not a tooldata (a pose or
// robtarget), or has a load mass <= 0, and when abb_mass_kg <= 0 or abb_name is no RAPID
// identifier. CHECKs options.Check().
ToolData FormatToolData(const Rigid3& flange_from_tool, const ToolDataOptions& options = {});

// The tool frame to write for a calibrated TCP alone (one target gives the position, not the
// orientation): the rotation of the existing ABB tooldata's tframe when options hold one, so
// that a bent torch keeps its angle, else the flange's axes. Throws InputError (prefixed "ABB
// tooldata: ") when the existing tooldata does not parse.
Rigid3 ToolFrameForTcp(const Eigen::Vector3d& tcp_in_flange_mm, const ToolDataOptions& options);

// The same as a JSON object for tool.json:
//   {"abb": "...", "kuka": "...", "fanuc": {"utool": 1, "text": "..."},
//    "yaskawa": {"tool": 0, "text": "..."}, "ur": "set_tcp(...)"}
nlohmann::ordered_json ToolDataJson(const ToolData& tool_data);

// Human-readable lines, one per controller ("ABB      PERS tooldata ..."), for the CLI.
std::string ToolDataText(const ToolData& tool_data);

}  // namespace tcpcal
