#include "calibration_result.h"

#include <algorithm>
#include <string>

#include "tcpcal/util/number_format.h"

namespace tcpcal::python {
namespace {

// The warnings of `tcpcal calibrate`: the run's notes, the estimate's own, then every other
// method that gave no result.
void AddEstimateWarnings(Calibration* c) {
  c->warnings.insert(c->warnings.end(), c->estimate.warnings.begin(), c->estimate.warnings.end());
  for (const MethodResult& r : c->others) {
    if (!r.estimate.ok())
      c->warnings.push_back(std::string(TcpMethodName(r.method)) +
                            " gave no result: " + r.estimate.status().message());
  }
}

std::string RejectionReason(const TcpEstimate& e, const std::string& id) {
  for (const PoseResidual& r : e.residuals) {
    if (r.id == id)
      return "outlier: chi2 " + FormatFixed(r.chi2, 1) + ", rms " + FormatFixed(r.rms, 4) + " " +
             e.residual_unit;
  }
  return "outlier";
}

py::dict ToolFrameDict(const ToolFrameEstimate& f, const std::vector<ToolTarget>& targets) {
  py::dict d;
  d["observability"] = ToolFrameObservabilityName(f.observability);
  d["flange_from_tool"] = ToArray(f.flange_from_tool);
  d["flange_from_tool_covariance"] = ToArray(Eigen::MatrixXd(f.flange_from_tool_covariance));
  d["axis_in_tool"] = ToArray(f.axis_in_tool);
  d["tcp_sigma_mm"] = ToArray(f.tcp_sigma_mm);
  d["tcp_95_radius_mm"] = f.tcp_95_radius_mm;
  d["tool_axes_sigma_deg"] = ToArray(f.tool_axes_sigma_deg);
  d["axis_sigma_deg"] = f.axis_sigma_deg;
  d["rms_px"] = f.rms_px;
  d["observations"] = f.observations;
  py::list ids;
  for (const ToolTarget& t : targets) ids.append(t.id);
  d["targets"] = ids;
  return d;
}

py::array_t<double> Residuals(const TcpEstimate& e, bool chi2) {
  py::array_t<double> a(static_cast<py::ssize_t>(e.residuals.size()));
  for (size_t i = 0; i < e.residuals.size(); ++i)
    a.mutable_data()[i] = chi2 ? e.residuals[i].chi2 : e.residuals[i].rms;
  return a;
}

}  // namespace

Calibration MakeCalibration(std::vector<MethodResult> results,
                            const std::vector<std::pair<std::string, std::string>>& skipped,
                            const std::string& source, double max_sigma_mm) {
  Calibration c;
  c.estimate = results.front().estimate.value();
  c.others.assign(std::make_move_iterator(results.begin() + 1),
                  std::make_move_iterator(results.end()));
  c.skipped = skipped;
  for (const auto& [id, reason] : skipped)
    c.warnings.push_back("pose " + id + " has no measurement and was skipped");
  AddEstimateWarnings(&c);
  c.gate = TcpSigmaGate(c.estimate, max_sigma_mm);
  c.source = source;
  return c;
}

Calibration MakeCalibration(DatasetCalibration calibration, const std::string& source,
                            double max_sigma_mm) {
  Calibration c = MakeCalibration(std::move(calibration.results), {}, source, max_sigma_mm);
  std::vector<std::string> notes = calibration.dataset.notes;
  for (const DatasetPose& p : calibration.dataset.poses) {
    if (p.used()) continue;
    c.skipped.emplace_back(p.pose.id, p.skip_reason);
    notes.push_back("skipped " + p.pose.id + ": " + p.skip_reason);
  }
  c.warnings.insert(c.warnings.begin(), notes.begin(), notes.end());
  if (calibration.tool_frame && calibration.tool_frame->ok())
    c.tool_frame = **calibration.tool_frame;
  if (calibration.disk_axis) {
    if (calibration.disk_axis->ok()) {
      c.disk_axis = **calibration.disk_axis;
    } else {
      c.warnings.push_back("disk-normal axis: " + calibration.disk_axis->status().message());
    }
  }
  c.targets = calibration.dataset.targets;
  c.robot_prediction = calibration.robot_prediction;
  c.detection = SummariseDetection(calibration.dataset);
  return c;
}

void BindCalibrationResult(py::module_& m) {
  py::class_<PoseResidual>(m, "PoseResidual", "One pose's fit.")
      .def_readonly("id", &PoseResidual::id)
      .def_readonly("rms", &PoseResidual::rms,
                    "RMS of the raw residual components (Calibration.residual_unit: px or mm)")
      .def_readonly("chi2", &PoseResidual::chi2, "squared norm of the whitened residual")
      .def_readonly("rejected", &PoseResidual::rejected, "rejected as an outlier")
      .def("__repr__", [](const PoseResidual& r) {
        return "<PoseResidual " + r.id + " rms " + FormatFixed(r.rms, 4) +
               (r.rejected ? " rejected>" : ">");
      });

  using C = Calibration;
  py::class_<C>(m, "Calibration",
                "The result of calibrate() / calibrate_dataset(): the TCP in the flange frame "
                "(mm), sensor_from_base, their covariance and the account of every pose.")
      .def_property_readonly(
          "method", [](const C& c) { return TcpMethodName(c.estimate.method); },
          "'ml', 'linear' or 'paper'")
      .def_property_readonly(
          "tcp_mm", [](const C& c) { return ToArray(c.estimate.tcp_in_flange); },
          "the TCP in the flange frame (flange_from_tool's translation), mm, shape (3,)")
      .def_property_readonly(
          "tcp_covariance_mm2", [](const C& c) { return ToArray(c.estimate.tcp_covariance_mm2); },
          "covariance of tcp_mm, mm^2, (3, 3)")
      .def_property_readonly(
          "tcp_sigma_mm", [](const C& c) { return ToArray(c.estimate.tcp_sigma_mm); },
          "1-sigma of tcp_mm per flange axis, mm")
      .def_property_readonly(
          "tcp_95_radius_mm", [](const C& c) { return c.estimate.tcp_95_radius_mm; },
          "radius of the ball holding 95 % of the TCP's 3-D error, mm")
      .def_property_readonly(
          "predicted_wander_mm",
          [](const C& c) -> py::object {
            if (!c.estimate.predicted_wander_mm) return py::none();
            return py::float_(*c.estimate.predicted_wander_mm);
          },
          "with the misfit (ml): the tip wander RMS predicted for reorientations about this TCP, "
          "the fit's 3-D residual, mm; else None")
      .def_property_readonly(
          "sensor_from_base", [](const C& c) { return ToArray(c.estimate.sensor_from_base); },
          "4x4 transform from the robot base frame to the sensor (left camera) frame, mm")
      .def_property_readonly("sensor_from_base_fixed",
                             [](const C& c) { return c.estimate.sensor_from_base_fixed; })
      .def_property_readonly(
          "covariance", [](const C& c) { return ToArray(Eigen::MatrixXd(c.estimate.covariance)); },
          "9x9 covariance of [dtheta (rad, right perturbation of sensor_from_base's rotation), "
          "sensor_from_base translation (mm), tcp (mm)]")
      .def_property_readonly(
          "residual_unit", [](const C& c) { return c.estimate.residual_unit; }, "'px' or 'mm'")
      .def_property_readonly(
          "rms", [](const C& c) { return c.estimate.rms; },
          "RMS residual component over the poses used (residual_unit)")
      .def_property_readonly("chi2", [](const C& c) { return c.estimate.chi2; })
      .def_property_readonly("dof", [](const C& c) { return c.estimate.dof; })
      .def_property_readonly(
          "misfit_factor", [](const C& c) { return c.estimate.misfit_factor; },
          "sqrt(chi2/dof) when the residuals exceed the noise model (covariance inflated), "
          "else 0")
      .def_property_readonly(
          "misfit_trend_share", [](const C& c) { return c.estimate.misfit_trend_share; },
          "with the misfit (ml): the share of it that grows with the pose's rotation, as a "
          "robot's kinematic error does (0 to 1); else 0")
      .def_property_readonly(
          "residuals", [](const C& c) { return c.estimate.residuals; },
          "one PoseResidual per pose, in input order")
      .def_property_readonly(
          "residual_ids",
          [](const C& c) {
            std::vector<std::string> ids;
            for (const PoseResidual& r : c.estimate.residuals) ids.push_back(r.id);
            return ids;
          },
          "the ids of residuals, in order")
      .def_property_readonly(
          "residual_rms", [](const C& c) { return Residuals(c.estimate, false); },
          "residuals' rms as an array (residual_unit)")
      .def_property_readonly(
          "residual_chi2", [](const C& c) { return Residuals(c.estimate, true); },
          "residuals' chi2 as an array")
      .def_property_readonly(
          "poses_used", [](const C& c) { return c.estimate.poses_used; }, "ids")
      .def_property_readonly(
          "rejected_poses",
          [](const C& c) {
            std::vector<std::pair<std::string, std::string>> out;
            for (const std::string& id : c.estimate.rejected_poses)
              out.emplace_back(id, RejectionReason(c.estimate, id));
            return out;
          },
          "[(id, reason)] of the poses the solver rejected as outliers, in order of rejection")
      .def_readonly("skipped_poses", &C::skipped,
                    "[(id, reason)] of the poses without a usable measurement")
      .def_readonly("warnings", &C::warnings,
                    "what the user should know, with the fix (as tcpcal calibrate lists them)")
      .def_property_readonly(
          "tool_frame",
          [](const C& c) -> py::object {
            if (!c.tool_frame) return py::none();
            return ToolFrameDict(*c.tool_frame, c.targets);
          },
          "several targets: a dict with flange_from_tool (4x4, mm), its 6x6 covariance (rad, mm), "
          "observability ('full' or 'axis'), tcp_sigma_mm, tool_axes_sigma_deg, ...; else None")
      .def_property_readonly(
          "disk_axis",
          [](const C& c) -> py::object {
            if (!c.disk_axis) return py::none();
            py::dict d;
            d["axis_in_flange"] = ToArray(c.disk_axis->axis_in_flange);
            d["sigma_deg"] = c.disk_axis->sigma_deg;
            d["angle_to_flange_z_deg"] = c.disk_axis->angle_to_flange_z_deg;
            d["scatter_rms_deg"] = c.disk_axis->scatter_rms_deg;
            d["poses"] = c.disk_axis->poses;
            return d;
          },
          "one disk: the disk's normal as the tool axis in the flange frame (valid if the disk "
          "is square to the tool), else None")
      .def_property_readonly(
          "robot_prediction",
          [](const C& c) -> py::object {
            if (!c.robot_prediction) return py::none();
            const RobotPredictionSummary& s = *c.robot_prediction;
            py::dict d;
            d["ran"] = s.ran;
            d["why_not"] = s.why_not;
            d["first_solve_poses"] = s.first_solve_poses;
            d["remeasured"] = s.remeasured;
            d["recovered"] = s.recovered;
            d["contradicted"] = s.contradicted;
            d["targets_recovered"] = s.targets_recovered;
            d["consistency_ran"] = s.consistency_ran;
            d["resolved"] = s.resolved;
            return d;
          },
          "images: what the second pass at the robot's predicted target did, else None")
      .def_property_readonly(
          "detection",
          [](const C& c) -> py::object {
            if (!c.detection) return py::none();
            const DetectionSummary& s = *c.detection;
            const auto range = [](const ValueRange& r) -> py::object {
              if (r.count == 0) return py::none();
              py::dict d;
              d["min"] = r.min;
              d["median"] = r.median;
              d["max"] = r.max;
              d["images"] = r.count;
              return d;
            };
            py::dict d;
            d["pairs"] = s.pairs;
            d["pairs_used"] = s.pairs_used;
            d["candidates_per_image"] = range(s.candidates_per_image);
            d["target_like_per_image"] = range(s.target_like_per_image);
            d["evidence"] = s.evidence;
            d["contrast_dn"] = range(s.contrast_dn);
            d["edge_width_px"] = range(s.edge_width_px);
            d["saturated_fraction"] = range(s.saturated_fraction);
            return d;
          },
          "images: the detection in a few ranges, as calibrate --json's detection_summary "
          "(pairs, pairs_used, candidates_per_image, target_like_per_image, evidence, "
          "contrast_dn, edge_width_px, saturated_fraction; each range min/median/max/images), "
          "else None")
      .def_property_readonly(
          "quality_gate",
          [](const C& c) -> py::object {
            if (!c.gate) return py::none();
            py::dict d;
            d["passed"] = c.gate->passed;
            d["limit_mm"] = c.gate->limit_mm;
            d["largest_mm"] = c.gate->largest_mm;
            d["axis"] = std::string(1, "xyz"[c.gate->axis]);
            return d;
          },
          "with max_sigma_mm: {'passed', 'limit_mm', 'largest_mm', 'axis'}, else None")
      .def_property_readonly(
          "compare",
          [](const C& c) {
            py::dict d;
            for (const MethodResult& r : c.others) {
              if (!r.estimate.ok()) continue;
              Calibration other;
              other.estimate = *r.estimate;
              other.warnings = r.estimate->warnings;
              other.source = c.source;
              d[TcpMethodName(r.method)] = other;
            }
            return d;
          },
          "compare=True: the other methods' results by name (a failed one is in warnings)")
      .def_readonly("source", &C::source)
      .def(
          "brief_report", [](const C& c) { return c.estimate.BriefReport(); },
          "one paragraph: method, TCP with sigma, 95 % radius, RMS, poses, rejections")
      .def("__repr__", [](const C& c) {
        const Eigen::Vector3d& t = c.estimate.tcp_in_flange;
        return "<tcpcal.Calibration " + std::string(TcpMethodName(c.estimate.method)) +
               " tcp_mm [" + FormatFixed(t.x(), 4) + ", " + FormatFixed(t.y(), 4) + ", " +
               FormatFixed(t.z(), 4) + "]>";
      });
}

}  // namespace tcpcal::python
