#include "tcpcal/report/dataset_report.h"

#include <string>
#include <utility>

namespace tcpcal {
namespace {

std::optional<Eigen::Vector2d> CorrectedCenter(const CameraDetection& d) {
  if (!d.found || d.center_px == d.raw_center_px) return std::nullopt;
  return d.center_px;
}

void AddEstimates(const std::vector<MethodResult>& results, CalibrationReport* report) {
  for (const MethodResult& r : results) {
    if (r.estimate.ok()) {
      report->estimates.push_back(*r.estimate);
    } else {
      report->warnings.push_back(std::string(TcpMethodName(r.method)) +
                                 " gave no result: " + r.estimate.status().message());
    }
  }
}

ReportTargetView TargetView(const CameraDetection& d) {
  ReportTargetView view;
  view.crop = d.crop;
  view.crop_origin_px = Eigen::Vector2i(d.crop_origin.x, d.crop_origin.y);
  view.candidates = d.candidates;
  view.identification = d.identification;
  if (!d.found) {
    view.failure = d.message;
    return view;
  }
  view.target = d.target;
  view.corrected_center_px = CorrectedCenter(d);
  return view;
}

}  // namespace

CalibrationReport MakeCalibrationReport(const DatasetCalibration& calibration) {
  CalibrationReport report;
  report.dataset = calibration.dataset.dir.string();
  report.rig = calibration.dataset.rig;
  for (const DatasetPose& p : calibration.dataset.poses) {
    ReportPose rp;
    rp.id = p.pose.id;
    rp.kind = p.pose.kind;
    rp.base_from_flange = p.pose.base_from_flange;
    rp.left = TargetView(p.left);
    rp.right = TargetView(p.right);
    rp.skip_reason = p.skip_reason;
    report.poses.push_back(std::move(rp));
  }
  AddEstimates(calibration.results, &report);
  report.warnings.insert(report.warnings.end(), calibration.dataset.notes.begin(),
                         calibration.dataset.notes.end());
  return report;
}

CalibrationReport MakeCalibrationReport(const StereoRig& rig,
                                        const std::vector<PixelSample>& samples,
                                        const std::vector<MethodResult>& results) {
  CalibrationReport report;
  report.rig = rig;
  for (const PixelSample& s : samples) {
    ReportPose rp;
    rp.id = s.id;
    rp.kind = s.kind;
    rp.base_from_flange = s.base_from_flange;
    rp.left.corrected_center_px = s.uv_left;
    rp.right.corrected_center_px = s.uv_right;
    report.poses.push_back(std::move(rp));
  }
  AddEstimates(results, &report);
  return report;
}

}  // namespace tcpcal
