// Robot pose files: the controller-reported flange poses (base_from_flange, ABB tool0 in wobj0)
// of a calibration, read from whichever form the user has them in (`--pose-format`).
// docs/formats.md, "Pose files", has the columns, examples and error messages.
//
//   format             file                                           numbers (units)
//   abb                CSV id,x_mm,y_mm,z_mm,q1,q2,q3,q4[,kind]       mm, quaternion q1 = w
//   abb-xyzw           the same columns, the quaternion as x, y, z, w  mm, quaternion q4 = w
//   kuka               CSV id,x_mm,y_mm,z_mm,a_deg,b_deg,c_deg[,kind] mm, deg, Rz(A)Ry(B)Rx(C)
//   fanuc              CSV id,x_mm,y_mm,z_mm,w_deg,p_deg,r_deg[,kind] mm, deg, Rz(R)Ry(P)Rx(W)
//   yaskawa            CSV id,x_mm,y_mm,z_mm,rx_deg,ry_deg,rz_deg[,kind]
//   ur                 CSV id,x_m,y_m,z_m,rx_rad,ry_rad,rz_rad[,kind]  METRES, rotation vector
//   joints             CSV id,j1_deg,...,j6_deg[,kind]                the CONTROLLER's joints
//   (deg),
//                      turned into base_from_flange by a robot's nominal FK (paper eq. 1)
//   abb-text   (rapid)     RAPID robtarget / pose literals or declarations, one statement each
//   kuka-text  (krl)       KRL {X ..,Y ..,Z ..,A ..,B ..,C ..} / E6POS / FRAME lines
//   fanuc-text, yaskawa-text   "X .. Y .. Z .. W .. P .. R .." lines (Rx Ry Rz for Yaskawa)
//   ur-text    (urscript)  p[x,y,z,rx,ry,rz] lines, optionally "name = p[...]"
//
// The vendor numbers and text are controller/vendor_pose.h's (the same validation: unit
// quaternions within 1e-3, UR lengths in metres, finite numbers). The CSV is the dataset
// folder's poses.csv (sim/dataset_writer.h) generalised to every convention: the `abb` form is
// exactly that file. Column names are matched case-insensitively, in any order; columns other
// than these are an error (a misspelt name must not be silently ignored).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "tcpcal/controller/vendor_pose.h"
#include "tcpcal/geometry/rigid3.h"
#include "tcpcal/robot/serial_chain.h"
#include "tcpcal/sim/trajectory.h"

namespace tcpcal {

struct PoseFileFormat {
  enum class Layout {
    kCsv,     // one row per pose, vendor numbers in named columns
    kText,    // the controller's own text, one statement per pose
    kJoints,  // CSV of controller joint angles, degrees
  };
  Layout layout = Layout::kCsv;
  PoseConvention convention = PoseConvention::kAbb;  // unused for kJoints
  // `abb-xyzw` (kCsv, kAbb only): the columns q1..q4 hold the quaternion as x, y, z, w (the
  // order of ROS, scipy and Eigen's coeffs()) instead of ABB's w, x, y, z.
  bool quaternion_xyzw = false;
};

// "abb", "kuka", ..., "abb-text", ..., "joints", with the aliases "rapid" (abb-text), "krl"
// (kuka-text) and "urscript" (ur-text); case-insensitive. Throws InputError "<context>:
// unknown pose format 'x' (expected ...)".
PoseFileFormat ParsePoseFileFormat(std::string_view name, const std::string& context = "");
// The canonical name ParsePoseFileFormat accepts ("abb", "kuka-text", "joints", ...).
std::string PoseFileFormatName(const PoseFileFormat& format);
// Every canonical name, for help texts and error messages.
std::vector<std::string> PoseFileFormatNames();

// The CSV header of a layout kCsv or kJoints format, without the optional kind column:
// "id,x_mm,y_mm,z_mm,q1,q2,q3,q4" for abb. CHECKs the layout is not kText.
std::vector<std::string> PoseCsvColumns(const PoseFileFormat& format);

// One robot pose of a file.
struct RobotPose {
  std::string id;  // the id column, the declaration's name, or the line number (text)
  // The controller-reported flange pose, mm (for `joints`: nominal FK of the joints).
  Rigid3 base_from_flange;
  // The kind column when the file has one; nullopt for text files and for an empty cell,
  // which lets the solver find the pure translations itself.
  std::optional<PoseKind> kind;
  int line = 0;  // 1-based line of the file the pose came from (its first line)
  // For `joints`: the controller's joint values as read, degrees.
  std::optional<Joints> q_controller_deg;
};

struct PoseFileOptions {
  // For `joints` (required there, ignored otherwise): the robot whose nominal FK turns the
  // controller's joints into base_from_flange, and whose joint limits the values must respect
  // (a joint outside them is refused, since the controller could not have reported it).
  const SerialChain* robot = nullptr;
};

// Parses `contents` of `format`; `file` names the source in every message. Throws InputError
// "FILE:LINE: field FIELD: ..." for: a missing or unknown column, a row with the wrong number
// of cells, a malformed or non-finite number, a position or angle beyond util/input_limits.h's
// limits (1e5 mm, 3600 deg), a quaternion that is not unit within 1e-3, a UR
// length beyond 5 m (millimetres), a UR column header in mm (x_mm) or a vendor header in
// metres, an unknown kind, an empty or duplicate id, a joint outside the robot's limits,
// `joints` without a robot, a text statement that is no pose of the vendor, and a file without
// poses. Blank lines and lines starting with '#' (CSV) or the language's comment character
// (text: '!' RAPID, ';' KRL, '#' URScript, '!' Fanuc/Yaskawa) are skipped.
std::vector<RobotPose> ParsePoseFile(std::string_view contents, const PoseFileFormat& format,
                                     const std::string& file, const PoseFileOptions& options = {});

// ReadFileToString + ParsePoseFile (throws InputError naming the path when unreadable).
std::vector<RobotPose> ReadPoseFile(const std::filesystem::path& path, const PoseFileFormat& format,
                                    const PoseFileOptions& options = {});

// One pose given as a string (`tcpcal plan --start`): the vendor text of `format`'s convention
// (ParseVendorPose, for the CSV and text layouts alike), or for `joints` six comma-separated
// controller joint angles in degrees, read as one row of a joints file (the same limits and
// FK). `context` prefixes every message ("--start: ...").
Rigid3 ParsePoseString(std::string_view text, const PoseFileFormat& format,
                       const std::string& context, const PoseFileOptions& options = {});

// The CSV of a kCsv format for `poses` (header, then one row per pose with six decimals, as
// FormatVendorPose prints them; the kind column when any pose has a kind). Reading it back
// with ParsePoseFile gives the poses to the printed precision (docs/vendor-poses.md).
// CHECKs a kCsv layout.
std::string FormatPoseCsv(const std::vector<RobotPose>& poses, PoseConvention convention);

}  // namespace tcpcal
