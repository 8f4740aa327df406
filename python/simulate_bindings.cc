// tcpcal.simulate: the simulated cell (sim/simulation.h Simulate) as arrays, and its dataset
// folder (dataset/dataset_writer.h WriteDataset, the folder `tcpcal simulate --out` writes).
// Arguments are the CLI's flags (sim/simulation_request.h checks both), units in their names.
#include <cmath>
#include <string>
#include <vector>

#include "binding_util.h"
#include "bindings.h"
#include "pose_inputs.h"
#include "tcpcal/dataset/dataset_writer.h"
#include "tcpcal/sim/simulation.h"
#include "tcpcal/sim/simulation_request.h"
#include "tcpcal/tool/pose_kind.h"

namespace tcpcal::python {
namespace {

// Images shared with the dataset, without a copy: the array keeps a reference to the Mat.
py::array ImageArray(const cv::Mat& image) {
  auto* keep = new cv::Mat(image);
  py::capsule owner(keep, [](void* p) { delete static_cast<cv::Mat*>(p); });
  return py::array_t<uint8_t>(
      {static_cast<py::ssize_t>(keep->rows), static_cast<py::ssize_t>(keep->cols)},
      {static_cast<py::ssize_t>(keep->step[0]), py::ssize_t{1}}, keep->ptr<uint8_t>(), owner);
}

py::array_t<double> Transforms(const SimulatedDataset& d, bool truth) {
  const py::ssize_t n = static_cast<py::ssize_t>(d.poses.size());
  py::array_t<double> a({n, py::ssize_t{4}, py::ssize_t{4}});
  auto w = a.mutable_unchecked<3>();
  for (py::ssize_t i = 0; i < n; ++i) {
    const SimulatedPose& p = d.poses[i];
    const Eigen::Matrix4d m = (truth ? p.gt_base_from_flange : p.base_from_flange).ToMatrix4d();
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) w(i, r, c) = m(r, c);
    }
  }
  return a;
}

SimulatedDataset Simulate(uint64_t seed, const std::string& preset, double image_noise_dn,
                          double blur_px, bool shot_noise, double robot_noise_mm,
                          double robot_noise_deg, bool kinematic_errors, double kinematic_error_mm,
                          double kinematic_error_deg, int translations, double step_mm,
                          int orientations, double tilt_deg, const py::object& nominal_tcp_mm,
                          const py::object& tcp_mm, const py::object& bump_mm, double bump_deg,
                          const std::string& tool, const py::object& tool_rotation_deg,
                          const std::string& marker, double marker_diameter_mm, double margin_px,
                          double max_facing_deg, bool render_images) {
  SimulationRequest r;
  r.seed = seed;
  r.preset = preset;
  r.image_noise_dn = image_noise_dn;
  r.blur_px = blur_px;
  r.shot_noise = shot_noise;
  r.robot_noise_mm = robot_noise_mm;
  r.robot_noise_deg = robot_noise_deg;
  r.kinematic_errors = kinematic_errors;
  r.kinematic_error_mm = kinematic_error_mm;
  r.kinematic_error_deg = kinematic_error_deg;
  r.translations = translations;
  r.step_mm = step_mm;
  r.orientations = orientations;
  r.tilt_deg = tilt_deg;
  r.nominal_tcp_mm = Vector3FromArray(nominal_tcp_mm, "nominal_tcp_mm");
  r.tcp_mm = Vector3FromArray(tcp_mm, "tcp_mm");
  r.bump_mm = Vector3FromArray(bump_mm, "bump_mm");
  r.bump_deg = bump_deg;
  r.tool = tool;
  r.tool_rotation_deg = Vector3FromArray(tool_rotation_deg, "tool_rotation_deg");
  r.marker = marker;
  r.marker_diameter_mm = marker_diameter_mm;
  r.margin_px = margin_px;
  r.max_facing_deg = max_facing_deg;
  // The arguments are named as in Python; the library words the checks.
  SimulationOptions options = ToSimulationOptions(r, FieldAsNamed);
  options.render_images = render_images;
  StatusOr<SimulatedDataset> dataset = Status(StatusCode::kNotFound, "not run");
  {
    py::gil_scoped_release release;
    dataset = tcpcal::Simulate(options);
  }
  // Every failure comes from the arguments (a pose out of reach or out of sight): bad input.
  if (!dataset.ok()) RaiseInputError("simulate: " + dataset.status().message());
  return std::move(dataset).value();
}

constexpr const char* kSimulateDoc =
    R"(Simulates the paper's calibration cell: `tcpcal simulate` without writing files.

An ABB IRB 2400 moves the tool through the paper's trajectory (translations, then tilts about the
nominal TCP) in front of the paper-2015 stereo rig; the controller reports nominal poses, the
flange really is at the true chain's pose with repeatability noise; the targets are rendered
with defocus and read noise. Same arguments, same data, bit for bit.

Keyword arguments (the CLI's flags): seed, preset ('paper-2015'), image_noise_dn (read noise, DN),
blur_px (defocus sigma, px), shot_noise, robot_noise_mm / robot_noise_deg (repeatability per
axis), kinematic_errors (with kinematic_error_mm, kinematic_error_deg), translations, step_mm,
orientations, tilt_deg, nominal_tcp_mm (the TCP the robot believes, flange frame, mm), tcp_mm
(the true TCP), bump_mm and bump_deg (a collision after the reference calibration: the TCP moved
in the flange frame, the tool turned about its x axis), tool ('disk', 'sphere', 'three-disks'),
tool_rotation_deg (RX, RY, RZ of the true tool frame about the fixed flange axes), marker ('disk' or 'sphere') and
marker_diameter_mm (0: 6 mm disk, 10 mm sphere), margin_px, max_facing_deg, render_images
(False: poses and projections only, fast).

Returns a SimulatedCell: rig, ids, kinds, poses ((N, 4, 4) reported base_from_flange, mm),
images ([(left, right)] uint8 arrays), observations ((N, 4) exact projections of the true TCP,
px), truth (a dict of arrays) and write(path), the dataset folder calibrate_dataset() reads.
Raises InputError for a bad argument or a pose out of reach or sight. Releases the GIL.)";

}  // namespace

void BindSimulate(py::module_& m) {
  py::class_<SimulatedDataset>(m, "SimulatedCell", "A simulated dataset with its ground truth.")
      .def_property_readonly(
          "rig", [](const SimulatedDataset& d) { return d.cell.rig; }, "the stereo rig (StereoRig)")
      .def_property_readonly(
          "ids",
          [](const SimulatedDataset& d) {
            std::vector<std::string> ids;
            for (const SimulatedPose& p : d.poses) ids.push_back(p.id);
            return ids;
          },
          "pose ids: t01.. (translations), o01.. (tilts)")
      .def_property_readonly(
          "kinds",
          [](const SimulatedDataset& d) {
            std::vector<std::string> kinds;
            for (const SimulatedPose& p : d.poses) kinds.push_back(PoseKindName(p.kind));
            return kinds;
          },
          "'translation' or 'orientation' per pose")
      .def_property_readonly(
          "poses", [](const SimulatedDataset& d) { return Transforms(d, false); },
          "(N, 4, 4) base_from_flange as the controller reports it (poses.csv), mm")
      .def_property_readonly(
          "images",
          [](const SimulatedDataset& d) {
            py::list pairs;
            for (const SimulatedPose& p : d.poses) {
              if (p.left_image.empty()) continue;
              pairs.append(py::make_tuple(ImageArray(p.left_image), ImageArray(p.right_image)));
            }
            return pairs;
          },
          "[(left, right)] 2-D uint8 images per pose (empty without render_images)")
      .def_property_readonly(
          "observations",
          [](const SimulatedDataset& d) {
            const py::ssize_t n = static_cast<py::ssize_t>(d.poses.size());
            py::array_t<double> a({n, py::ssize_t{4}});
            auto w = a.mutable_unchecked<2>();
            for (py::ssize_t i = 0; i < n; ++i) {
              w(i, 0) = d.poses[i].gt_uv_left.x();
              w(i, 1) = d.poses[i].gt_uv_left.y();
              w(i, 2) = d.poses[i].gt_uv_right.x();
              w(i, 3) = d.poses[i].gt_uv_right.y();
            }
            return a;
          },
          "(N, 4) exact projections of the true TCP [u_left, v_left, u_right, v_right], px "
          "(observations.csv)")
      .def_property_readonly(
          "truth",
          [](const SimulatedDataset& d) {
            py::dict t;
            t["tcp_mm"] = ToArray(d.cell.gt_flange_from_tool.translation);
            t["flange_from_tool"] = ToArray(d.cell.gt_flange_from_tool);
            t["sensor_from_base"] = ToArray(d.cell.gt_sensor_from_base);
            t["base_from_flange"] = Transforms(d, true);
            const py::ssize_t n = static_cast<py::ssize_t>(d.poses.size());
            py::array_t<double> p({n, py::ssize_t{3}});
            auto w = p.mutable_unchecked<2>();
            for (py::ssize_t i = 0; i < n; ++i) {
              for (int k = 0; k < 3; ++k) w(i, k) = d.poses[i].gt_tcp_in_sensor[k];
            }
            t["tcp_in_sensor_mm"] = p;
            return t;
          },
          "ground truth: tcp_mm (flange frame), flange_from_tool and sensor_from_base (4x4), "
          "base_from_flange (N, 4, 4: where the flange really was), tcp_in_sensor_mm (N, 3)")
      .def(
          "write",
          [](const SimulatedDataset& d, const py::object& path) {
            if (!d.options.render_images)
              RaiseInputError(
                  "write: the dataset folder needs images: simulate with "
                  "render_images=True");
            const std::string dir = PathText(path);
            py::gil_scoped_release release;
            WriteDataset(d, dir);
          },
          py::arg("path"),
          "Writes the dataset folder (rig.yaml, poses.csv, observations.csv, truth.json, "
          "dataset.json, left/, right/), as tcpcal simulate --out does. Raises InputError for a "
          "folder that holds something else.")
      .def("__len__", [](const SimulatedDataset& d) { return d.poses.size(); })
      .def("__repr__", [](const SimulatedDataset& d) {
        return "<tcpcal.SimulatedCell " + std::to_string(d.poses.size()) + " poses, rig " +
               d.cell.rig.name + ">";
      });

  m.def(
      "simulate", &Simulate, kSimulateDoc, py::kw_only(), py::arg("seed") = 1,
      py::arg("preset") = "paper-2015", py::arg("image_noise_dn") = 2.0, py::arg("blur_px") = 0.7,
      py::arg("shot_noise") = false, py::arg("robot_noise_mm") = 0.02,
      py::arg("robot_noise_deg") = 0.002, py::arg("kinematic_errors") = false,
      py::arg("kinematic_error_mm") = 0.1, py::arg("kinematic_error_deg") = 0.01,
      py::arg("translations") = 6, py::arg("step_mm") = 15.0, py::arg("orientations") = 6,
      py::arg("tilt_deg") = 25.0, py::arg("nominal_tcp_mm") = std::vector<double>{0.0, 0.0, 165.0},
      py::arg("tcp_mm") = std::vector<double>{kPaperTcpInFlangeMm.x(), kPaperTcpInFlangeMm.y(),
                                              kPaperTcpInFlangeMm.z()},
      py::arg("bump_mm") = std::vector<double>{0.0, 0.0, 0.0}, py::arg("bump_deg") = 0.0,
      py::arg("tool") = "disk", py::arg("tool_rotation_deg") = std::vector<double>{0.0, 0.0, 0.0},
      py::arg("marker") = "disk", py::arg("marker_diameter_mm") = 0.0, py::arg("margin_px") = 20.0,
      py::arg("max_facing_deg") = 60.0, py::arg("render_images") = true);
}

}  // namespace tcpcal::python
