// tcpcal.calibrate and tcpcal.calibrate_dataset: `tcpcal calibrate` as library calls
// (pipeline/calibration_methods.h CalibrateSamples, pipeline/dataset_calibration.h
// CalibrateDataset and CalibrateImageDataset on images in memory), and their result,
// tcpcal.Calibration. The solve runs without the GIL.
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "binding_util.h"
#include "bindings.h"
#include "calibration_result.h"
#include "pose_inputs.h"
#include "tcpcal/pipeline/calibration_methods.h"
#include "tcpcal/pipeline/dataset_calibration.h"
#include "tcpcal/tool/tool_target.h"

namespace tcpcal::python {
namespace {

const StereoRig& RigArg(const py::object& rig) {
  if (!py::isinstance<StereoRig>(rig))
    throw py::type_error("rig: expected a tcpcal.StereoRig, got " +
                         py::str(py::type::of(rig).attr("__name__")).cast<std::string>());
  return rig.cast<const StereoRig&>();
}

// What calibrate() and calibrate_dataset() share: the methods and the noise model, as the CLI's
// --method, --compare and noise flags.
struct SolveArgs {
  std::string method = "ml";
  bool compare = false;
  double sigma_px = NoiseModel{}.sigma_px;
  double point_sigma_mm = NoiseModel{}.point_sigma_mm;
  double robot_sigma_mm = 0.02;
  double robot_sigma_deg = 0.002;
  double max_sigma_mm = 0.0;
};

std::vector<TcpMethod> Methods(const SolveArgs& a) {
  const std::optional<TcpMethod> method = ParseTcpMethod(a.method);
  if (!method) RaiseInputError("method: expected ml, linear or paper, got '" + a.method + "'");
  return MethodList(*method, a.compare);
}

NoiseModel Noise(const SolveArgs& a) {
  CheckPositiveArg("sigma_px", a.sigma_px, false);
  CheckPositiveArg("point_sigma_mm", a.point_sigma_mm, false);
  CheckPositiveArg("robot_sigma_mm", a.robot_sigma_mm, true);
  CheckPositiveArg("robot_sigma_deg", a.robot_sigma_deg, true);
  CheckPositiveArg("max_sigma_mm", a.max_sigma_mm, true);
  NoiseModel noise;
  noise.sigma_px = a.sigma_px;
  noise.point_sigma_mm = a.point_sigma_mm;
  noise.robot_sigma_mm = a.robot_sigma_mm;
  noise.robot_sigma_deg = a.robot_sigma_deg;
  return noise;
}

// The image options of a dataset: the TCP target's type and diameter, the bias correction.
struct ImageArgs {
  py::object marker = py::none();
  py::object marker_diameter_mm = py::none();
  bool bias_correction = true;
  int threads = 0;
};

ImageDatasetOptions DatasetOptions(const ImageArgs& a) {
  ImageDatasetOptions options;
  if (!a.marker.is_none()) {
    const std::string marker = py::str(a.marker);
    if (marker != "disk" && marker != "sphere")
      RaiseInputError("marker: expected disk or sphere, got '" + marker + "'");
    options.marker_type = marker == "disk" ? TargetType::kDisk : TargetType::kSphere;
  }
  if (!a.marker_diameter_mm.is_none()) {
    const double d = a.marker_diameter_mm.cast<double>();
    CheckPositiveArg("marker_diameter_mm", d, false);
    options.marker_diameter_mm = d;
  }
  if (a.threads < 0) RaiseInputError("threads: must be >= 0 (0: one per core)");
  options.threads = a.threads;
  options.measurement.correct_bias = a.bias_correction;
  return options;
}

DatasetCalibrationOptions CalibrationOptions(const SolveArgs& solve, const ImageArgs& images) {
  DatasetCalibrationOptions options;
  options.dataset = DatasetOptions(images);
  options.methods = Methods(solve);
  options.noise = Noise(solve);
  return options;
}

// A dataset calibration's outcome: the result, or the exception its failure means.
Calibration FromDataset(StatusOr<DatasetCalibration> calibration, const std::string& source,
                        const SolveArgs& solve) {
  if (!calibration.ok()) RaiseStatus(calibration.status());
  return MakeCalibration(std::move(*calibration), source, solve.max_sigma_mm);
}

std::vector<ToolTarget> TargetsByName(const py::object& tool) {
  const std::string name = tool.is_none() ? "disk" : py::str(tool).cast<std::string>();
  std::vector<ToolTarget> targets = ToolPresetTargets(name);
  if (targets.empty())
    RaiseInputError("tool: expected one of " + ToolPresetNames() + ", got '" + name + "'");
  return targets;
}

// calibrate(images=...): every pair measured as a dataset folder's, then CalibrateImageDataset.
Calibration CalibrateImages(const StereoRig& rig, const std::vector<RobotPose>& poses,
                            const py::handle& images, const py::object& tool,
                            const SolveArgs& solve, const ImageArgs& image_args) {
  const DatasetCalibrationOptions options = CalibrationOptions(solve, image_args);
  const std::vector<ToolTarget> targets = TargetsByName(tool);
  if (!py::isinstance<py::sequence>(images) || py::isinstance<py::str>(images))
    throw py::type_error("images: expected a list of (left, right) arrays, one pair per pose");
  const py::sequence pairs = py::reinterpret_borrow<py::sequence>(images);
  // The Mats wrap the arrays' buffers: the arrays are held here until the call returns, even
  // when the sequence makes them on the fly.
  std::vector<py::object> keep_alive;
  std::vector<StereoImages> memory;
  for (size_t i = 0; i < pairs.size(); ++i) {
    const py::object pair = pairs[i];
    const std::string name = "images[" + std::to_string(i) + "]";
    if (!py::isinstance<py::sequence>(pair) || py::isinstance<py::str>(pair) || py::len(pair) != 2)
      throw py::type_error(name + ": expected a (left, right) pair of arrays");
    const py::sequence lr = py::reinterpret_borrow<py::sequence>(pair);
    keep_alive.push_back(lr[0]);
    keep_alive.push_back(lr[1]);
    memory.push_back({GreyImageFromArray(keep_alive[2 * i], name + "[0]"),
                      GreyImageFromArray(keep_alive[2 * i + 1], name + "[1]")});
  }
  StatusOr<DatasetCalibration> calibration = Status(StatusCode::kNotFound, "not run");
  {
    py::gil_scoped_release release;
    calibration = CalibrateImageDataset(
        MeasureImageDataset(rig, targets, poses, std::move(memory), options.dataset), options);
    if (calibration.ok()) calibration->dataset.images.clear();  // they are the caller's
  }
  return FromDataset(std::move(calibration), "images", solve);
}

Calibration CalibrateSamplesCall(const py::object& rig, const std::vector<RobotPose>& poses,
                                 const py::object& observations, const py::object& points,
                                 const SolveArgs& solve) {
  const std::vector<TcpMethod> methods = Methods(solve);
  const NoiseModel noise = Noise(solve);
  std::vector<std::string> skipped;
  std::vector<MethodResult> results;
  std::string source = "arrays";
  if (!observations.is_none()) {
    if (rig.is_none())
      RaiseInputError("calibrate: observations need the stereo rig: give rig (a StereoRig)");
    const StereoRig& r = RigArg(rig);
    const std::vector<PixelSample> pixels = PixelSamples(poses, observations, &skipped);
    if (IsPath(observations)) source = PathText(observations);
    py::gil_scoped_release release;
    results = CalibrateSamples(r, pixels, methods, noise);
  } else {
    const std::vector<PointSample> samples = PointSamples(poses, points, &skipped);
    if (IsPath(points)) source = PathText(points);
    py::gil_scoped_release release;
    results = CalibrateSamples(samples, methods, noise);
  }
  if (!results.front().estimate.ok()) RaiseStatus(results.front().estimate.status());
  std::vector<std::pair<std::string, std::string>> skips;
  for (const std::string& id : skipped) skips.emplace_back(id, "no measurement");
  return MakeCalibration(std::move(results), skips, source, solve.max_sigma_mm);
}

Calibration Calibrate(const py::object& rig, const py::object& poses,
                      const py::object& observations, const py::object& images,
                      const py::object& points, const std::string& method,
                      const std::string& pose_format, const py::object& ids,
                      const py::object& kinds, const py::object& robot, bool compare,
                      double sigma_px, double point_sigma_mm, double robot_sigma_mm,
                      double robot_sigma_deg, double max_sigma_mm, const py::object& tool,
                      const py::object& marker, const py::object& marker_diameter_mm,
                      bool bias_correction, int threads) {
  const int given = !observations.is_none() + !images.is_none() + !points.is_none();
  if (given != 1)
    RaiseInputError(
        "calibrate: give exactly one of observations (pixels, needs rig), images (stereo "
        "pairs, needs rig) and points (3-D points in the sensor frame)");
  const SolveArgs solve{method,         compare,         sigma_px,    point_sigma_mm,
                        robot_sigma_mm, robot_sigma_deg, max_sigma_mm};
  const std::vector<RobotPose> robot_poses =
      PosesFromPython(poses, pose_format, RobotByName(robot), ids, kinds);
  if (images.is_none()) {
    if (!marker.is_none() || !marker_diameter_mm.is_none() || !bias_correction || !tool.is_none())
      RaiseInputError(
          "tool/marker/marker_diameter_mm/bias_correction: apply to images only (observations "
          "are centres already)");
    return CalibrateSamplesCall(rig, robot_poses, observations, points, solve);
  }
  if (rig.is_none()) RaiseInputError("calibrate: images need the stereo rig: give rig");
  const ImageArgs image_args{marker, marker_diameter_mm, bias_correction, threads};
  return CalibrateImages(RigArg(rig), robot_poses, images, tool, solve, image_args);
}

Calibration CalibrateDatasetCall(const py::object& path, const std::string& method, bool compare,
                                 const py::object& pose_format, const py::object& robot,
                                 double sigma_px, double robot_sigma_mm, double robot_sigma_deg,
                                 double max_sigma_mm, const py::object& marker,
                                 const py::object& marker_diameter_mm, bool bias_correction,
                                 int threads) {
  const SolveArgs solve{method,         compare,         sigma_px,    NoiseModel{}.point_sigma_mm,
                        robot_sigma_mm, robot_sigma_deg, max_sigma_mm};
  const ImageArgs image_args{marker, marker_diameter_mm, bias_correction, threads};
  DatasetCalibrationOptions options = CalibrationOptions(solve, image_args);
  if (!pose_format.is_none()) options.dataset.pose_format = py::str(pose_format);
  options.dataset.robot = RobotByName(robot);
  const std::string dir = PathText(path);
  StatusOr<DatasetCalibration> calibration = Status(StatusCode::kNotFound, "not run");
  {
    py::gil_scoped_release release;
    calibration = CalibrateDataset(dir, options);
  }
  return FromDataset(std::move(calibration), dir, solve);
}

constexpr const char* kCalibrateDoc =
    R"(Calibrates the TCP (and sensor_from_base) from robot poses and target-centre measurements.

The library call behind `tcpcal calibrate --poses ... --observations/--points` and, with images,
behind `tcpcal calibrate DIR` (docs/cli.md): the same methods, noise model, detection and
messages.

Arguments:
  rig          StereoRig; needed for observations and images (None for points).
  poses        the controller-reported base_from_flange of every pose, one of:
                 an (N, 4, 4) array of transforms, mm;
                 an (N, K) array of a vendor's numbers in pose_format's convention (abb: x, y, z
                 mm, q1..q4; kuka: X, Y, Z mm, A, B, C deg; ur: x, y, z m, rx, ry, rz rad; ...);
                 a list of N vendor pose strings ("[[x,y,z],[q1,q2,q3,q4]]", "{X ..,A ..}", ...);
                 a path (str or os.PathLike) of a pose file, read as --poses reads it.
  observations (N, 4) px [u_left, v_left, u_right, v_right] of the target centre, one row per
               pose (or an observations.csv path, joined by id).
  images       a list of N (left, right) 2-D uint8 (or uint16) arrays, one pair per pose:
               detected, named and bias-corrected as a dataset folder's images; the detector's
               covariance weights each centre. uint8 arrays with contiguous rows are not copied.
  points       (N, 3) mm, the target centre in the sensor (left camera) frame (or a points.csv
               path).
  method       'ml' (maximum likelihood, default), 'linear' or 'paper' (Liu et al. 2015).

Keyword arguments:
  pose_format      abb (default), kuka, fanuc, yaskawa, ur, joints, abb-text, kuka-text, ...
  ids, kinds       per-pose ids (default: the file's, else p01, p02, ...) and kinds
                   ('translation' / 'orientation' / None: found by the solver).
  robot            'irb2400' for pose_format='joints'.
  compare          also run the other two methods (Calibration.compare); the result stays
                   method's.
  sigma_px         target-centre noise, 1 sigma per coordinate, px (default 0.1; images use the
                   detector's own covariance).
  point_sigma_mm   3-D point noise for points, 1 sigma per axis, mm (default 0.01).
  robot_sigma_mm   robot pose noise, 1 sigma per base axis, mm (default 0.02).
  robot_sigma_deg  robot orientation noise, 1 sigma per base axis, deg (default 0.002).
  max_sigma_mm     quality gate: Calibration.quality_gate['passed'] is False when any TCP sigma
                   exceeds it (0: no gate).
  tool             images only: the tool's targets, 'disk' (default: one 6 mm disk at the TCP),
                   'sphere' or 'three-disks' (several targets give Calibration.tool_frame).
  marker, marker_diameter_mm  images only: override the TCP target's type ('disk'/'sphere') and
                   diameter, mm.
  bias_correction  images only: correct the perspective bias of the ellipse centres (default).
  threads          images only: threads measuring the images (0: one per core).

Returns a Calibration: tcp_mm (flange frame), tcp_covariance_mm2, sensor_from_base (4x4), the
residuals per pose, the rejected and skipped poses with reasons, warnings, tool_frame.

Raises InputError for bad input (the CLI's message), DegenerateDesignError when the poses cannot
determine the TCP (the CLI's 'calibration refused' message), CalibrationError when the solver
fails, TypeError/ValueError for arrays of the wrong dtype or shape. The solve releases the GIL.)";

constexpr const char* kCalibrateDatasetDoc =
    R"(Calibrates from a dataset folder of images: `tcpcal calibrate DIR` as a library call.

path: the folder (rig.yaml, poses.csv or another pose file, left/<id>.png, right/<id>.png,
dataset.json; docs/formats.md), as `tcpcal simulate` writes it or a capture produces it.
Keyword arguments as calibrate(): method, compare, pose_format (default: dataset.json's), robot,
sigma_px, robot_sigma_mm, robot_sigma_deg, max_sigma_mm, marker, marker_diameter_mm (default:
dataset.json's), bias_correction, threads. The images are decoded and measured in parallel,
skipped poses measured again where the robot predicts the target, several declared targets
solved as one tool frame.

Returns a Calibration (as calibrate()). Raises InputError naming file and key for a bad folder,
DegenerateDesignError / CalibrationError with the CLI's message when too few poses are usable.
Releases the GIL while it works.)";

}  // namespace

void BindCalibrate(py::module_& m) {
  BindCalibrationResult(m);
  m.def("calibrate", &Calibrate, kCalibrateDoc, py::arg("rig"), py::arg("poses"),
        py::arg("observations") = py::none(), py::arg("images") = py::none(),
        py::arg("points") = py::none(), py::arg("method") = "ml", py::kw_only(),
        py::arg("pose_format") = "abb", py::arg("ids") = py::none(), py::arg("kinds") = py::none(),
        py::arg("robot") = py::none(), py::arg("compare") = false,
        py::arg("sigma_px") = NoiseModel{}.sigma_px,
        py::arg("point_sigma_mm") = NoiseModel{}.point_sigma_mm, py::arg("robot_sigma_mm") = 0.02,
        py::arg("robot_sigma_deg") = 0.002, py::arg("max_sigma_mm") = 0.0,
        py::arg("tool") = py::none(), py::arg("marker") = py::none(),
        py::arg("marker_diameter_mm") = py::none(), py::arg("bias_correction") = true,
        py::arg("threads") = 0);
  m.def("calibrate_dataset", &CalibrateDatasetCall, kCalibrateDatasetDoc, py::arg("path"),
        py::kw_only(), py::arg("method") = "ml", py::arg("compare") = false,
        py::arg("pose_format") = py::none(), py::arg("robot") = py::none(),
        py::arg("sigma_px") = NoiseModel{}.sigma_px, py::arg("robot_sigma_mm") = 0.02,
        py::arg("robot_sigma_deg") = 0.002, py::arg("max_sigma_mm") = 0.0,
        py::arg("marker") = py::none(), py::arg("marker_diameter_mm") = py::none(),
        py::arg("bias_correction") = true, py::arg("threads") = 0);
}

}  // namespace tcpcal::python
