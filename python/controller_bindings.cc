// tcpcal.tool_data, tcpcal.contact and tcpcal.plan: `tcpcal tooldata`, `tcpcal contact` and
// `tcpcal plan` as library calls (controller/tool_data.h FormatToolData, calib/
// pivot_calibration.h CalibratePivot, pipeline/calibration_program.h).
#include <cmath>
#include <string>
#include <vector>

#include "binding_util.h"
#include "bindings.h"
#include "pose_inputs.h"
#include "tcpcal/calib/pivot_calibration.h"
#include "tcpcal/controller/tool_data.h"
#include "tcpcal/pipeline/calibration_program.h"

namespace tcpcal::python {
namespace {

// ---- tool_data ------------------------------------------------------------------------------

py::object ToolDataCall(const py::object& tcp_mm, const py::object& rotation,
                        const py::object& vendor, const std::string& abb_name,
                        const std::string& abb_tooldata, double mass_kg, const py::object& cog_mm,
                        int kuka_tool, bool kuka_x_forward, int fanuc_utool, int yaskawa_tool) {
  const Eigen::Vector3d t = Vector3FromArray(tcp_mm, "tcp_mm");
  const Eigen::Quaterniond q =
      rotation.is_none() ? Eigen::Quaterniond::Identity() : RotationFromArray(rotation, "rotation");
  ToolDataRequest r;
  r.abb_name = abb_name;
  r.abb_tooldata = abb_tooldata;
  r.mass_kg = mass_kg;
  r.cog_mm = Vector3FromArray(cog_mm, "cog_mm");
  r.kuka_tool = kuka_tool;
  r.kuka_x_forward = kuka_x_forward;
  r.fanuc_utool = fanuc_utool;
  r.yaskawa_tool = yaskawa_tool;
  const ToolDataOptions options = ToToolDataOptions(r, FieldAsNamed);
  const ToolData d = FormatToolData(Rigid3(q, t), options);
  if (vendor.is_none()) {
    py::dict all;
    all["abb"] = d.abb;
    all["kuka"] = d.kuka;
    all["fanuc"] = d.fanuc;
    all["yaskawa"] = d.yaskawa;
    all["ur"] = d.ur;
    return all;
  }
  const std::string v = py::str(vendor);
  if (v == "abb") return py::str(d.abb);
  if (v == "kuka") return py::str(d.kuka);
  if (v == "fanuc") return py::str(d.fanuc);
  if (v == "yaskawa") return py::str(d.yaskawa);
  if (v == "ur") return py::str(d.ur);
  RaiseInputError("vendor: expected abb, kuka, fanuc, yaskawa or ur, got '" + v + "'");
}

constexpr const char* kToolDataDoc =
    R"(The tool data a controller reads for a TCP: `tcpcal tooldata` as a library call.

tcp_mm: the TCP in the flange frame, mm (Calibration.tcp_mm).
rotation: the tool frame's orientation in the flange, a 3x3 rotation matrix or q_wxyz (None:
  the flange's axes; Calibration.tool_frame['flange_from_tool'][:3, :3] for several targets).
vendor: 'abb' (PERS tooldata, mm and quaternion), 'kuka' (TOOL_DATA[n], mm and A, B, C deg),
  'fanuc' (UTOOL values X Y Z W P R), 'yaskawa' (tool file values), 'ur' (set_tcp, metres and
  rotation vector); None: a dict of all five.
Keyword arguments: abb_name, abb_tooldata (an existing tooldata: only its tframe is replaced),
mass_kg and cog_mm (the load of a new ABB tooldata; 1 kg at the flange is a placeholder),
kuka_tool (1..16), kuka_x_forward (KUKA +X along the tool's z), fanuc_utool (1..10),
yaskawa_tool (0..63).

Returns the text to paste (six decimals). Raises InputError as the CLI does.)";

// ---- contact --------------------------------------------------------------------------------

py::dict ContactCall(const py::object& poses, const std::string& pose_format, const py::object& ids,
                     double inlier_threshold_mm, uint64_t seed, bool ransac) {
  if (!(std::isfinite(inlier_threshold_mm) && inlier_threshold_mm >= 0.0))
    RaiseInputError("inlier_threshold_mm: must be a positive number of mm (or 0: automatic)");
  std::vector<TouchUpPose> touch_ups;
  for (const RobotPose& p : PosesFromPython(poses, pose_format, nullptr, ids, py::none()))
    touch_ups.push_back({p.id, p.base_from_flange});
  PivotCalibrationOptions options;
  options.inlier_threshold_mm = inlier_threshold_mm;
  options.seed = seed;
  options.use_ransac = ransac;
  StatusOr<PivotCalibration> result = Status(StatusCode::kNotFound, "not run");
  {
    py::gil_scoped_release release;
    result = CalibratePivot(touch_ups, options);
  }
  if (!result.ok()) RaiseStatus(result.status());
  const PivotCalibration& c = *result;
  py::dict d;
  d["tcp_mm"] = ToArray(c.tcp_in_flange);
  d["tcp_covariance_mm2"] = ToArray(c.tcp_covariance_mm2);
  d["tcp_sigma_mm"] = ToArray(c.tcp_sigma_mm);
  d["tcp_95_radius_mm"] = c.tcp_95_radius_mm;
  d["fixed_point_mm"] = ToArray(c.fixed_point_in_base);
  d["fixed_point_covariance_mm2"] = ToArray(c.fixed_point_covariance_mm2);
  d["rms_mm"] = c.rms_mm;
  d["max_mm"] = c.max_mm;
  d["orientation_spread_deg"] = c.orientation_spread_deg;
  d["inlier_threshold_mm"] = c.inlier_threshold_mm;
  d["inlier_threshold_automatic"] = c.inlier_threshold_automatic;
  d["poses_used"] = c.poses_used;
  d["rejected_poses"] = c.rejected_poses;
  d["warnings"] = c.warnings;
  return d;
}

constexpr const char* kContactDoc =
    R"(The contact (4-point / pivot) TCP: `tcpcal contact` as a library call.

poses: the touch-up poses of one fixed point (base_from_flange), in any form calibrate() takes:
  an (N, 4, 4) array (mm), an (N, K) array of vendor numbers, vendor strings or a pose file.
Keyword arguments: pose_format (default abb), ids, inlier_threshold_mm (RANSAC inlier distance,
mm; 0: from the data), seed (RANSAC), ransac (False: use every touch-up).

Returns a dict: tcp_mm (flange frame), tcp_covariance_mm2, tcp_sigma_mm, tcp_95_radius_mm,
fixed_point_mm (base frame), rms_mm, max_mm, orientation_spread_deg, inlier_threshold_mm,
poses_used, rejected_poses, warnings. Raises DegenerateDesignError / InputError with the CLI's
'contact calibration refused' message.)";

// ---- plan -----------------------------------------------------------------------------------

py::dict PlanCall(const StereoRig& rig, const std::string& start, const std::string& pose_format,
                  const py::object& tcp_mm, const py::object& robot, int translations,
                  double step_mm, int orientations, double tilt_deg, const std::string& marker,
                  double marker_diameter_mm, double margin_px, double max_facing_deg,
                  double sigma_px, double robot_sigma_mm, double robot_sigma_deg,
                  const std::string& name, const std::string& capture, const std::string& server,
                  double speed_mm_s, double settle_s) {
  const SerialChain* chain = RobotByName(robot);
  CalibrationProgramRequest r;
  r.translations = translations;
  r.step_mm = step_mm;
  r.orientations = orientations;
  r.tilt_deg = tilt_deg;
  const Eigen::Vector3d tcp = Vector3FromArray(tcp_mm, "tcp_mm");
  r.tcp_mm = {tcp.x(), tcp.y(), tcp.z()};
  r.marker = marker;
  r.marker_diameter_mm = marker_diameter_mm;
  r.margin_px = margin_px;
  r.max_facing_deg = max_facing_deg;
  r.sigma_px = sigma_px;
  r.robot_sigma_mm = robot_sigma_mm;
  r.robot_sigma_deg = robot_sigma_deg;
  r.name = name;
  r.capture = capture;
  r.server = server;
  r.speed_mm_s = speed_mm_s;
  r.settle_s = settle_s;
  CalibrationPlanOptions plan_options = ToCalibrationPlanOptions(r, FieldAsNamed);
  plan_options.robot = chain;
  const PoseFileFormat format = ParsePoseFileFormat(pose_format, "pose_format");
  if (format.layout == PoseFileFormat::Layout::kJoints && chain == nullptr)
    RaiseInputError("start: joint angles need robot='irb2400'");
  const Rigid3 start_pose = ParsePoseString(start, format, "start", PoseFileOptions{chain});
  const DesignSigmaOptions sigma_options = ToDesignSigmaOptions(r, FieldAsNamed);
  const RobotProgramOptions program_options =
      ToRobotProgramOptions(r, CalibrationProgramHeader(r, rig.name), FieldAsNamed);
  StatusOr<CalibrationProgram> program = Status(StatusCode::kNotFound, "not run");
  std::vector<std::pair<std::string, std::string>> files;
  {
    py::gil_scoped_release release;
    program = PlanCalibrationProgram(rig, start_pose, plan_options, sigma_options);
    if (program.ok()) files = CalibrationProgramFiles(*program, program_options);
  }
  if (!program.ok()) RaiseInputError("plan: " + program.status().message());
  const CalibrationPlan& plan = program->plan;
  const py::ssize_t n = static_cast<py::ssize_t>(plan.poses.size());
  py::array_t<double> poses({n, py::ssize_t{4}, py::ssize_t{4}});
  auto w = poses.mutable_unchecked<3>();
  std::vector<std::string> ids, kinds;
  for (py::ssize_t i = 0; i < n; ++i) {
    const Eigen::Matrix4d m = plan.poses[i].base_from_flange.ToMatrix4d();
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) w(i, r, c) = m(r, c);
    }
    ids.push_back(plan.poses[i].id);
    kinds.push_back(PoseKindName(plan.poses[i].kind));
  }
  py::dict d;
  d["poses"] = poses;
  d["ids"] = ids;
  d["kinds"] = kinds;
  d["tcp_sigma_mm"] = ToArray(program->sigma.tcp_sigma_mm);
  d["tcp_covariance_mm2"] = ToArray(program->sigma.tcp_covariance_mm2);
  d["tcp_95_radius_mm"] = program->sigma.tcp_95_radius_mm;
  d["reachability_checked"] = chain != nullptr;
  py::dict texts;
  for (const auto& [file, contents] : files) texts[py::str(file)] = contents;
  d["programs"] = texts;
  return d;
}

constexpr const char* kPlanDoc =
    R"(Plans the calibration trajectory from a start pose: `tcpcal plan` as a library call.

rig: the StereoRig. start: the start pose (the target seen near the middle of both images) as a
  vendor pose string in pose_format's convention, or six controller joint angles (deg) for
  pose_format='joints' with robot='irb2400'.
Keyword arguments: pose_format, tcp_mm (the nominal TCP in the flange frame, mm; required),
robot ('irb2400': reachability checked), translations, step_mm, orientations (>= 3; 12 by
default, twice the paper's: docs/cli.md), tilt_deg, marker, marker_diameter_mm, margin_px,
max_facing_deg, sigma_px, robot_sigma_mm, robot_sigma_deg (the predicted sigma's noise model), name, capture ('operator', 'handshake',
'socket'), server (HOST:PORT of tcpcal serve, with capture='socket'), speed_mm_s, settle_s (the
programs). The checks and their messages are the CLI's (pipeline/calibration_program.h), with
the argument names.

Returns a dict: poses ((N, 4, 4) base_from_flange, mm), ids, kinds, tcp_sigma_mm and
tcp_95_radius_mm (the Cramer-Rao bound of the design), programs ({file name: text}: poses.csv,
NAME.mod, NAME.src, NAME.script). Raises InputError with the CLI's message.)";

}  // namespace

void BindController(py::module_& m) {
  m.def("tool_data", &ToolDataCall, kToolDataDoc, py::arg("tcp_mm"),
        py::arg("rotation") = py::none(), py::arg("vendor") = "abb", py::kw_only(),
        py::arg("abb_name") = ToolDataOptions{}.abb_name, py::arg("abb_tooldata") = "",
        py::arg("mass_kg") = ToolDataOptions{}.abb_mass_kg,
        py::arg("cog_mm") = std::vector<double>{0.0, 0.0, 0.0}, py::arg("kuka_tool") = 1,
        py::arg("kuka_x_forward") = false, py::arg("fanuc_utool") = 1, py::arg("yaskawa_tool") = 0);
  m.def("contact", &ContactCall, kContactDoc, py::arg("poses"), py::kw_only(),
        py::arg("pose_format") = "abb", py::arg("ids") = py::none(),
        py::arg("inlier_threshold_mm") = PivotCalibrationOptions{}.inlier_threshold_mm,
        py::arg("seed") = PivotCalibrationOptions{}.seed, py::arg("ransac") = true);
  m.def("plan", &PlanCall, kPlanDoc, py::arg("rig"), py::arg("start"), py::kw_only(),
        py::arg("pose_format") = "abb", py::arg("tcp_mm"), py::arg("robot") = py::none(),
        py::arg("translations") = 6, py::arg("step_mm") = 15.0,
        py::arg("orientations") = kDefaultPlannedOrientations, py::arg("tilt_deg") = 25.0,
        py::arg("marker") = "disk", py::arg("marker_diameter_mm") = 0.0,
        py::arg("margin_px") = 20.0, py::arg("max_facing_deg") = 60.0, py::arg("sigma_px") = 0.1,
        py::arg("robot_sigma_mm") = kDefaultRobotSigmaMm,
        py::arg("robot_sigma_deg") = kDefaultRobotSigmaDeg, py::arg("name") = "tcpcal_calib",
        py::arg("capture") = "operator", py::arg("server") = "", py::arg("speed_mm_s") = 100.0,
        py::arg("settle_s") = 0.5);
}

}  // namespace tcpcal::python
