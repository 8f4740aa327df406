// tcpcal.detect: `tcpcal detect` on one image in memory (vision/target_detector.h
// SearchCircularTargets, the perspective-bias correction of vision/circle_pose.h). The image is
// wrapped, not copied, and searched without the GIL.
#include <cmath>
#include <optional>
#include <string>

#include "binding_util.h"
#include "bindings.h"
#include "pose_inputs.h"
#include "tcpcal/util/units.h"
#include "tcpcal/vision/circle_pose.h"
#include "tcpcal/vision/image_file.h"
#include "tcpcal/vision/target_detector.h"

namespace tcpcal::python {
namespace {

py::object Number(double x) { return std::isfinite(x) ? py::float_(x) : py::object(py::none()); }

py::dict QualityDict(const TargetQuality& q) {
  py::dict d;
  d["edge_rms_px"] = q.edge_rms_px;
  d["contrast_dn"] = q.contrast_dn;
  d["foreground_dn"] = q.foreground_dn;
  d["background_dn"] = q.background_dn;
  d["edge_points"] = q.num_edge_points;
  d["outliers"] = q.num_outliers;
  d["saturated_fraction"] = q.saturated_fraction;
  d["edge_width_px"] = Number(q.edge_width_px);
  return d;
}

py::dict CandidateDict(const TargetCandidate& c) {
  py::dict d;
  d["center_px"] = ToArray(c.center_px);
  d["axes_px"] = py::make_tuple(c.major_px, c.minor_px);
  d["contrast_dn"] = Number(c.contrast_dn);
  d["saturated_fraction"] = Number(c.saturated_fraction);
  d["verdict"] = CandidateVerdictName(c.verdict);
  d["reason"] = c.reason;
  return d;
}

struct Correction {
  const Camera* camera = nullptr;
  double radius_mm = 0.0;
  bool sphere = false;
  std::optional<Eigen::Vector3d> normal_in_camera;
};

// The true centre of the target (the bias-corrected centre), as `tcpcal detect` gives it: the
// sphere's centre, or a disk's two candidate poses and, with a normal, the one it picks.
void AddCorrection(const CircularTarget& t, const Correction& c, py::dict* d) {
  const Eigen::Matrix3d q = NormalizedConic(t.conic, *c.camera);
  if (c.sphere) {
    const StatusOr<SphereCentre> sc = SphereCentreFromConic(q, c.radius_mm);
    if (!sc.ok()) {
      (*d)["correction_error"] = "sphere centre: " + sc.status().message();
      return;
    }
    const Eigen::Vector2d corrected = PixelFromNormalized(*c.camera, sc->center_xn);
    (*d)["corrected_center_px"] = ToArray(corrected);
    (*d)["bias_px"] = ToArray(Eigen::Vector2d(t.center_px - corrected));
    if (sc->center_in_cam) (*d)["center_in_camera_mm"] = ToArray(*sc->center_in_cam);
    return;
  }
  const auto poses = DiskPosesFromConic(q, c.radius_mm);
  if (!poses.ok()) {
    (*d)["correction_error"] = "disk pose: " + poses.status().message();
    return;
  }
  py::list candidates;
  for (const DiskPoseCandidate& p : *poses) {
    py::dict k;
    const Eigen::Vector2d corrected = PixelFromNormalized(*c.camera, p.center_xn);
    k["normal_in_camera"] = ToArray(p.normal_in_cam);
    k["corrected_center_px"] = ToArray(corrected);
    k["bias_px"] = ToArray(Eigen::Vector2d(t.center_px - corrected));
    k["tilt_deg"] = std::acos(std::min(1.0, -p.normal_in_cam.dot(p.center_dir_in_cam))) * kRadToDeg;
    if (p.center_in_cam) k["center_in_camera_mm"] = ToArray(*p.center_in_cam);
    candidates.append(k);
  }
  (*d)["pose_candidates"] = candidates;
  if (c.normal_in_camera) {
    const int k = ChooseDiskPoseByNormal(*poses, *c.normal_in_camera);
    (*d)["chosen_candidate"] = k;
    (*d)["corrected_center_px"] = candidates[k]["corrected_center_px"];
    (*d)["bias_px"] = candidates[k]["bias_px"];
  }
}

py::dict TargetDict(const CircularTarget& t, const std::optional<Correction>& correction) {
  py::dict d;
  d["center_px"] = ToArray(t.center_px);
  d["center_covariance_px2"] = ToArray(t.center_covariance_px2);
  d["conic"] = ToArray(t.conic);
  d["undistorted"] = t.undistorted;
  d["axes_px"] = py::make_tuple(t.ellipse.semi_major, t.ellipse.semi_minor);
  d["angle_deg"] = t.ellipse.angle_rad * kRadToDeg;
  d["quality"] = QualityDict(t.quality);
  if (correction) AddCorrection(t, *correction, &d);
  return d;
}

TargetDetectorOptions DetectorOptions(bool dark, bool adaptive, const py::object& roi,
                                      double min_diameter_px, double max_diameter_px) {
  TargetDetectorOptions o;
  o.polarity = dark ? TargetPolarity::kDark : TargetPolarity::kBright;
  o.threshold = adaptive ? ThresholdMethod::kAdaptive : ThresholdMethod::kOtsu;
  CheckPositiveArg("min_diameter_px", min_diameter_px, true);
  CheckPositiveArg("max_diameter_px", max_diameter_px, true);
  o.min_diameter_px = min_diameter_px;
  o.max_diameter_px = max_diameter_px;
  if (!roi.is_none()) {
    const DoubleArray r = CheckedDoubles(roi, "roi", {4});
    for (int i = 0; i < 4; ++i) {
      if (r.data()[i] != std::floor(r.data()[i]))
        RaiseInputError("roi: X,Y,W,H must be whole pixels");
    }
    if (r.data()[2] <= 0 || r.data()[3] <= 0) RaiseInputError("roi: W and H must be positive");
    o.roi = cv::Rect(static_cast<int>(r.data()[0]), static_cast<int>(r.data()[1]),
                     static_cast<int>(r.data()[2]), static_cast<int>(r.data()[3]));
  }
  return o;
}

py::dict Detect(const py::handle& image, const py::object& camera,
                const py::object& marker_diameter_mm, bool sphere, bool dark, bool adaptive,
                const py::object& roi, const py::object& normal_in_camera, double min_diameter_px,
                double max_diameter_px) {
  const cv::Mat grey = GreyImageFromArray(image, "image");
  const Camera* cam = camera.is_none() ? nullptr : &camera.cast<const Camera&>();
  const TargetDetectorOptions options =
      DetectorOptions(dark, adaptive, roi, min_diameter_px, max_diameter_px);
  if (cam != nullptr && cam->HasImageSize() &&
      (grey.cols != cam->width || grey.rows != cam->height))
    RaiseInputError("image is " + std::to_string(grey.cols) + "x" + std::to_string(grey.rows) +
                    " px but the camera's calibration is for " + std::to_string(cam->width) + "x" +
                    std::to_string(cam->height));
  std::optional<Correction> correction;
  if (!marker_diameter_mm.is_none()) {
    if (cam == nullptr) RaiseInputError("marker_diameter_mm: needs camera (the bias correction)");
    const double d = marker_diameter_mm.cast<double>();
    CheckPositiveArg("marker_diameter_mm", d, false);
    correction = Correction{cam, 0.5 * d, sphere, std::nullopt};
    if (!normal_in_camera.is_none()) {
      const Eigen::Vector3d n = Vector3FromArray(normal_in_camera, "normal_in_camera");
      if (!(n.norm() > 0.0)) RaiseInputError("normal_in_camera: zero vector");
      correction->normal_in_camera = n;
    }
  }
  TargetSearch search;
  {
    py::gil_scoped_release release;
    search = SearchCircularTargets(grey, cam, options);
  }
  py::dict out;
  py::list targets, candidates;
  for (const CircularTarget& t : search.targets) targets.append(TargetDict(t, correction));
  for (const TargetCandidate& c : search.candidates) candidates.append(CandidateDict(c));
  out["targets"] = targets;
  out["candidates"] = candidates;
  out["ok"] = search.status.ok();
  out["message"] = search.status.ok() ? std::string() : search.status.message();
  return out;
}

constexpr const char* kDetectDoc =
    R"(Finds the circular targets in one grey image: `tcpcal detect` on an array.

image: a 2-D uint8 (or uint16: its high byte) NumPy array; C-contiguous rows are not copied.
camera: a Camera (rig.left or rig.right): the edges are undistorted and the conic is fitted in
  ideal pixels; None fits in raw pixels.
marker_diameter_mm: with a camera, the target's diameter: adds the bias-corrected centre (the
  image of the true centre) of a sphere, or a disk's two candidate poses (and, with
  normal_in_camera, the one it picks).
Keyword arguments: sphere (the target is a sphere), dark (dark target on a light background),
adaptive (adaptive instead of Otsu threshold), roi ((x, y, w, h) px search region),
normal_in_camera (approximate disk normal in the camera frame), min_diameter_px,
max_diameter_px (0: no limit).

Returns a dict: targets (accepted, largest first; each with center_px, center_covariance_px2
(px^2), conic (3x3), axes_px, angle_deg, undistorted, quality {edge_rms_px, contrast_dn, ...},
and with the correction corrected_center_px, bias_px, pose_candidates or center_in_camera_mm),
candidates (every blob with its verdict and reason), ok and message (why no target, when none).
Releases the GIL while it searches.)";

// An image file as a NumPy array (the Mat's buffer, not a copy).
py::array ReadImageCall(const py::object& path, bool eight_bit) {
  const std::string file = PathText(path);
  cv::Mat image;
  {
    py::gil_scoped_release release;
    image = ReadImage(file, eight_bit ? ImageDepth::kEightBit : ImageDepth::kAsStored);
  }
  auto* keep = new cv::Mat(image);
  py::capsule owner(keep, [](void* p) { delete static_cast<cv::Mat*>(p); });
  const py::ssize_t item = static_cast<py::ssize_t>(keep->elemSize());
  const std::vector<py::ssize_t> shape = {keep->rows, keep->cols};
  const std::vector<py::ssize_t> strides = {static_cast<py::ssize_t>(keep->step[0]), item};
  if (keep->depth() == CV_16U)
    return py::array_t<uint16_t>(shape, strides, keep->ptr<uint16_t>(), owner);
  return py::array_t<uint8_t>(shape, strides, keep->ptr<uint8_t>(), owner);
}

}  // namespace

void BindDetect(py::module_& m) {
  m.def("read_image", &ReadImageCall, py::arg("path"), py::arg("eight_bit") = true,
        "Reads a PNG or JPEG file as a 2-D grey array: uint8, or with eight_bit=False uint16 for "
        "a 16-bit PNG (eight_bit keeps its high byte, as the dataset reader does). Raises "
        "InputError naming the file when it cannot be read.");
  m.def("detect", &Detect, kDetectDoc, py::arg("image"), py::arg("camera") = py::none(),
        py::arg("marker_diameter_mm") = py::none(), py::kw_only(), py::arg("sphere") = false,
        py::arg("dark") = false, py::arg("adaptive") = false, py::arg("roi") = py::none(),
        py::arg("normal_in_camera") = py::none(),
        py::arg("min_diameter_px") = TargetDetectorOptions{}.min_diameter_px,
        py::arg("max_diameter_px") = TargetDetectorOptions{}.max_diameter_px);
}

}  // namespace tcpcal::python
