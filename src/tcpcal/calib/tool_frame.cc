#include "tcpcal/calib/tool_frame.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <utility>

#include "tcpcal/calib/cramer_rao_bound.h"
#include "tcpcal/calib/measurement_jacobian.h"
#include "tcpcal/calib/measurement_model.h"
#include "tcpcal/calib/misfit_statistics.h"
#include "tcpcal/calib/observability.h"
#include "tcpcal/calib/outlier_rejection.h"
#include "tcpcal/calib/robust_start.h"
#include "tcpcal/calib/tcp_fit.h"
#include "tcpcal/calib/tool_frame_solver.h"
#include "tcpcal/geometry/so3.h"
#include "tcpcal/util/check.h"
#include "tcpcal/util/gaussian_statistics.h"
#include "tcpcal/util/linear_algebra.h"
#include "tcpcal/util/number_format.h"
#include "tcpcal/util/units.h"

namespace tcpcal {
namespace {

using tool_frame_internal::Params;
using tool_frame_internal::PoseData;
using tool_frame_internal::Sighting;
using tool_frame_internal::ToolFrameSolver;

// The targets' best-fit line: centroid, direction (unit) and RMS distance from it.
struct TargetLine {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();
  double rms_off_line_mm = 0.0;
};

TargetLine FitLine(const std::vector<ToolTarget>& targets) {
  TargetLine line;
  for (const ToolTarget& t : targets) line.centroid += t.p_in_tool;
  line.centroid /= static_cast<double>(targets.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const ToolTarget& t : targets) {
    const Eigen::Vector3d d = t.p_in_tool - line.centroid;
    scatter += d * d.transpose();
  }
  scatter /= static_cast<double>(targets.size());
  const SymmetricEigen<3> eig(scatter);
  line.direction = eig.eigenvectors().col(2).normalized();
  // Point the axis from the centroid toward the tool origin's side... by convention toward
  // +z of the tool when it is not perpendicular to it, so a sleeve along z reads as +z.
  if (line.direction.z() < 0.0 || (line.direction.z() == 0.0 && line.direction.x() < 0.0))
    line.direction = -line.direction;
  line.rms_off_line_mm = std::sqrt(std::max(eig.eigenvalues()(0) + eig.eigenvalues()(1), 0.0));
  return line;
}

StatusOr<std::vector<PoseData>> Organise(const std::vector<ToolTarget>& targets,
                                         const std::vector<ToolPixelSample>& samples,
                                         const NoiseModel& noise) {
  std::map<std::string, int> index;
  for (size_t k = 0; k < targets.size(); ++k) index[targets[k].id] = static_cast<int>(k);
  std::vector<PoseData> poses;
  for (const ToolPixelSample& sample : samples) {
    if (sample.targets.empty())
      return InvalidArgument("pose " + sample.id + ": no target seen (leave the pose out)");
    PoseData pose{sample.id, sample.base_from_flange, {}};
    std::set<int> seen;
    for (const TargetPixels& t : sample.targets) {
      const auto it = index.find(t.target_id);
      if (it == index.end())
        return InvalidArgument("pose " + sample.id + ": unknown target '" + t.target_id + "'");
      if (!seen.insert(it->second).second)
        return InvalidArgument("pose " + sample.id + ": target '" + t.target_id +
                               "' appears twice");
      Sighting s;
      s.target = it->second;
      s.uv << t.uv_left, t.uv_right;
      s.own =
          t.covariance_px2.value_or(Eigen::Matrix4d::Identity() * noise.sigma_px * noise.sigma_px);
      pose.sightings.push_back(s);
    }
    poses.push_back(std::move(pose));
  }
  return poses;
}

// The PixelSamples of one target (the poses that saw it).
std::vector<PixelSample> SamplesOfTarget(const std::vector<ToolPixelSample>& samples,
                                         const std::string& id) {
  std::vector<PixelSample> out;
  for (const ToolPixelSample& sample : samples)
    for (const TargetPixels& t : sample.targets)
      if (t.target_id == id)
        out.push_back({sample.id, sample.base_from_flange, sample.kind, t.uv_left, t.uv_right,
                       t.covariance_px2});
  return out;
}

// The target's centres triangulated, one per pose that sees it; a sighting that does not
// triangulate (behind a camera) is left out.
std::vector<PointSample> TriangulatedSightings(const StereoRig& rig,
                                               const std::vector<ToolPixelSample>& samples,
                                               const std::string& id, const NoiseModel& noise) {
  std::vector<PointSample> points;
  for (const PixelSample& s : SamplesOfTarget(samples, id)) {
    const StatusOr<std::vector<PointSample>> one = TriangulatePixelSamples(rig, {s}, noise);
    if (one.ok()) points.push_back(one->front());
  }
  return points;
}

// Initial values: sensor_from_base from the TCP-only solve of the most seen target (unless
// known); every sighting triangulated and carried into the flange; flange_from_tool from those
// points by the least-squares rigid fit (full) or the line fit (axis).
// The robust start (robust_start.h) on the most seen target: the poses it finds to be gross
// outliers (a typo in a pose row moves every target of the pose) are left out of the initial
// values and of the solve.
StatusOr<RobustStart> FindToolRobustStart(const StereoRig& rig,
                                          const std::vector<PixelSample>& best,
                                          const NoiseModel& noise,
                                          const ToolFrameOptions& options) {
  const StatusOr<std::vector<PointSample>> points = TriangulatePixelSamples(rig, best, noise);
  if (!points.ok()) return points.status();
  std::vector<std::string> ids;
  for (const PixelSample& p : best) ids.push_back(p.id);
  const RobustStartOptions& robust = options.initialisation.robust_start;
  if (options.known_sensor_from_base.has_value())
    return FindRobustStartKnownCell(ids, *points, *options.known_sensor_from_base, noise, robust);
  return FindRobustStart(ids, *points, noise, robust);
}

bool Contains(const std::vector<std::string>& ids, const std::string& id) {
  return std::find(ids.begin(), ids.end(), id) != ids.end();
}

// The sightings the consensus of each target other than the most seen one left out
// (sighting_consensus.h), as (pose id, target id), with one warning each (or per target).
struct SightingExclusions {
  std::vector<std::pair<std::string, std::string>> excluded;
  std::vector<std::string> warnings;
  bool Contains(const std::string& pose_id, const std::string& target_id) const {
    return std::find(excluded.begin(), excluded.end(), std::make_pair(pose_id, target_id)) !=
           excluded.end();
  }
};

// Records what the consensus of `target`'s `points` left out.
void Record(const ToolTarget& target, const std::vector<PointSample>& points,
            const TargetConsensus& consensus, SightingExclusions* out) {
  if (points.empty()) return;
  if (!consensus.placed) {
    out->warnings.push_back("target " + target.id +
                            " left out of the tool frame: " + consensus.why_not +
                            " (look-alikes picked in its place, or a target that moved on the "
                            "tool)");
  }
  for (size_t i = 0; i < points.size(); ++i) {
    if (!consensus.excluded[i]) continue;
    out->excluded.emplace_back(points[i].id, target.id);
    if (!consensus.placed) continue;
    out->warnings.push_back(
        "pose " + points[i].id + ": target " + target.id + " left out of the tool frame: it puts " +
        "the target " + FormatFixed(consensus.distance_mm[i], 1) + " mm from where " +
        std::to_string(consensus.support) +
        " other poses agree it is on the flange (a look-alike picked in its place)");
  }
}

// Why fewer than two targets have a place on the flange: none of the others was seen, or each
// one seen was left out by the consensus (its reason).
std::string WhyTooFewPlaced(const std::vector<ToolTarget>& targets,
                            const std::vector<TargetSightings>& sightings,
                            const std::vector<TargetConsensus>& consensus) {
  std::string left_out;
  for (size_t k = 0; k < targets.size(); ++k) {
    if (consensus[k].placed || sightings[k].points.empty()) continue;
    left_out +=
        (left_out.empty() ? "" : "; ") + ("target " + targets[k].id + ": ") + consensus[k].why_not;
  }
  if (left_out.empty())
    return "only one of the targets was seen: the tool frame needs at least two";
  return "only one of the targets has a place on the flange (" + left_out +
         "): the tool frame needs at least two";
}

// The samples without the excluded sightings, and without a pose left with none.
std::vector<ToolPixelSample> WithoutSightings(const std::vector<ToolPixelSample>& samples,
                                              const SightingExclusions& exclusions) {
  std::vector<ToolPixelSample> out;
  for (ToolPixelSample sample : samples) {
    std::erase_if(sample.targets, [&](const TargetPixels& t) {
      return exclusions.Contains(sample.id, t.target_id);
    });
    if (!sample.targets.empty()) out.push_back(std::move(sample));
  }
  return out;
}

StatusOr<Params> Initialise(const StereoRig& rig, const std::vector<ToolTarget>& targets,
                            const std::vector<ToolPixelSample>& samples, const NoiseModel& noise,
                            const ToolFrameOptions& options, ToolFrameObservability observability,
                            const TargetLine& line, RobustStart* start,
                            SightingExclusions* exclusions) {
  Params init;
  size_t best = 0, best_count = 0;
  for (size_t k = 0; k < targets.size(); ++k) {
    const size_t count = SamplesOfTarget(samples, targets[k].id).size();
    if (count > best_count) best = k, best_count = count;
  }
  const std::vector<PixelSample> best_pixels = SamplesOfTarget(samples, targets[best].id);
  StatusOr<RobustStart> found = FindToolRobustStart(rig, best_pixels, noise, options);
  if (!found.ok())
    return Status(found.status().code(),
                  "target '" + targets[best].id + "': " + found.status().message());
  *start = std::move(*found);
  if (options.known_sensor_from_base.has_value()) {
    init.sensor_from_base = *options.known_sensor_from_base;
  } else {
    MaximumLikelihoodOptions tip = options.initialisation;
    tip.reject_outliers = false;
    tip.robust_start.enabled = false;  // done above
    const StatusOr<TcpEstimate> first =
        EstimateTcpMaximumLikelihood(rig, KeptSamples(best_pixels, *start), noise, tip);
    if (!first.ok())
      return AfterExclusions(Status(first.status().code(), "target '" + targets[best].id +
                                                               "': " + first.status().message()),
                             start->excluded_ids);
    init.sensor_from_base = first->sensor_from_base;
  }
  // The most seen target's poses were judged whole by the robust start; every other target's
  // sightings are judged against one another and the tool's geometry at the cell just found.
  std::vector<TargetSightings> sightings;
  for (const ToolTarget& target : targets) {
    std::vector<PixelSample> pixels;
    for (const PixelSample& p : SamplesOfTarget(samples, target.id))
      if (!Contains(start->excluded_ids, p.id)) pixels.push_back(p);
    TargetSightings seen{target.id, target.p_in_tool, {}};
    if (!pixels.empty()) {
      StatusOr<std::vector<PointSample>> points = TriangulatePixelSamples(rig, pixels, noise);
      if (!points.ok())
        return Status(points.status().code(),
                      "target '" + target.id + "': " + points.status().message());
      seen.points = std::move(*points);
    }
    sightings.push_back(std::move(seen));
  }
  const std::vector<TargetConsensus> consensus =
      FindSightingConsensus(sightings, best, init.sensor_from_base, options.sightings);
  std::vector<Eigen::Vector3d> in_tool, in_flange;
  for (size_t k = 0; k < targets.size(); ++k) {
    if (k != best) Record(targets[k], sightings[k].points, consensus[k], exclusions);
    if (!consensus[k].placed) continue;
    in_tool.push_back(targets[k].p_in_tool);
    in_flange.push_back(consensus[k].p_in_flange);
  }
  if (in_tool.size() < 2) return Degenerate(WhyTooFewPlaced(targets, sightings, consensus));
  if (observability == ToolFrameObservability::kFull && in_tool.size() >= 3) {
    // The rigid fit (Kabsch; Umeyama without scale): the rotation nearest the cross-covariance
    // of the centred point sets, then the translation that matches the centroids.
    Eigen::Vector3d mean_tool = Eigen::Vector3d::Zero(), mean_flange = Eigen::Vector3d::Zero();
    for (size_t k = 0; k < in_tool.size(); ++k)
      mean_tool += in_tool[k], mean_flange += in_flange[k];
    mean_tool /= static_cast<double>(in_tool.size());
    mean_flange /= static_cast<double>(in_tool.size());
    Eigen::Matrix3d cross = Eigen::Matrix3d::Zero();
    for (size_t k = 0; k < in_tool.size(); ++k)
      cross += (in_flange[k] - mean_flange) * (in_tool[k] - mean_tool).transpose();
    const Eigen::Matrix3d r = FitToRotation(cross);
    init.flange_from_tool = Rigid3(Eigen::Quaterniond(r), mean_flange - r * mean_tool);
    return init;
  }
  // On a line (or a full tool with only collinear targets seen): direction from the two most
  // distant sightings' targets, the smallest rotation onto it, T_ft so the centroid matches.
  size_t a = 0, b = 1;
  double widest = -1.0;
  for (size_t i = 0; i < in_tool.size(); ++i)
    for (size_t j = i + 1; j < in_tool.size(); ++j)
      if ((in_tool[i] - in_tool[j]).norm() > widest)
        widest = (in_tool[i] - in_tool[j]).norm(), a = i, b = j;
  const Eigen::Vector3d u_tool = (in_tool[b] - in_tool[a]).normalized();
  const Eigen::Vector3d u_flange = (in_flange[b] - in_flange[a]).normalized();
  Eigen::Quaterniond r = RotationBetween(u_tool, u_flange);
  if (observability == ToolFrameObservability::kAxis) {
    const Eigen::Vector3d axis_in_flange = r * line.direction;
    r = RotationBetween(line.direction, axis_in_flange);
  }
  Eigen::Vector3d centroid_tool = Eigen::Vector3d::Zero(),
                  centroid_flange = Eigen::Vector3d::Zero();
  for (size_t k = 0; k < in_tool.size(); ++k)
    centroid_tool += in_tool[k], centroid_flange += in_flange[k];
  centroid_tool /= static_cast<double>(in_tool.size());
  centroid_flange /= static_cast<double>(in_tool.size());
  init.flange_from_tool = Rigid3(r.normalized(), centroid_flange - r * centroid_tool);
  return init;
}

// The target nearest the tool origin, whose triangulated centres the misfit test's rotation
// trend is scored on (the TCP-only model of misfit_statistics.h, with that target as its tip).
struct ReferenceTarget {
  int index = 0;
  // Per pose that sees it (by id), from the sightings the solve uses.
  std::vector<PointSample> points;

  CellAndTcp At(const std::vector<ToolTarget>& targets, const Params& p) const {
    return {p.sensor_from_base, p.flange_from_tool * targets[index].p_in_tool};
  }
};

int NearestTheOrigin(const std::vector<ToolTarget>& targets) {
  int best = 0;
  for (size_t k = 1; k < targets.size(); ++k)
    if (targets[k].p_in_tool.norm() < targets[best].p_in_tool.norm()) best = static_cast<int>(k);
  return best;
}

// The outlier loop (outlier_rejection.h) over the solver's poses, from `current`, which it
// updates. The robust start's gross outliers are left out from the start; a rotation trend of
// the reference target's residuals at the first solve makes it look only for gross outliers.
StatusOr<OutlierRejection> RejectOutliers(const ToolFrameSolver& solver, const RobustStart& start,
                                          const std::vector<ToolTarget>& targets,
                                          const ReferenceTarget& reference, const NoiseModel& noise,
                                          const ToolFrameOptions& options, int min_poses,
                                          Params* current) {
  const bool known = options.known_sensor_from_base.has_value();
  const std::vector<PoseData>& data = solver.poses();
  std::vector<std::string> ids;
  for (const PoseData& pose : data) ids.push_back(pose.id);
  OutlierRejectionOptions rejection;
  rejection.excluded.assign(data.size(), false);
  for (size_t i = 0; i < data.size(); ++i)
    rejection.excluded[i] = Contains(start.excluded_ids, data[i].id);
  if (start.ran) rejection.min_scale2 = start.scale2;
  rejection.reject_outliers = options.reject_outliers;
  rejection.outlier_probability = options.outlier_probability;
  rejection.min_poses = min_poses;
  rejection.residual_unit = "px";
  rejection.num_parameters = solver.NumFree();
  return SolveRejectingOutliers(
      ids, rejection,
      {.solve = [&](const std::vector<bool>& used,
                    bool robust) { return solver.Solve(used, robust, current); },
       .fit =
           [&](int i) {
             PoseChiSquare fit;
             fit.rms = std::numeric_limits<double>::quiet_NaN();
             fit.chi2 = solver.Chi2(i, *current, &fit.rms);
             fit.dof = 4 * static_cast<int>(data[i].sightings.size());
             return fit;
           },
       // Without the pose: with the cell unknown, the tilts must still separate the tool from
       // T0 as for one target (CheckTcpDesign: along a rotation axis common to all poses T_ft
       // and T0 trade off); and the 12 parameters' information must keep its rank (what the
       // final covariance needs), judged at the current estimate.
       .observable =
           [&](const std::vector<bool>& used) {
             if (!known) {
               std::vector<Rigid3> poses;
               for (size_t i = 0; i < data.size(); ++i)
                 if (used[i]) poses.push_back(data[i].base_from_flange);
               const Status design =
                   CheckTcpDesign(poses, min_poses, false, options.initialisation.observability);
               if (!design.ok()) return design;
             }
             return solver.CovarianceAt(used, *current).status();
           },
       .systematic =
           [&](const std::vector<bool>& used) {
             return DescribeSystematicTrend(
                 reference.points, ids, used, [&](int i) { return solver.Chi2(i, *current); },
                 reference.At(targets, *current), known, noise, options.misfit);
           }});
}

// Rounds of LeaveOutMisfitSightings after the first solve (each one re-solves).
constexpr int kMaxSightingRounds = 3;

// A pose of several targets that failed the outlier test because of one sighting: a glint or a
// neighbouring part on that target's rim, a partial occlusion, biases its centre while the
// pose and its other targets are fine. When the pose without its worst-fitting sighting passes
// the test it failed (the threshold carried to the smaller dof: the data's scale and any
// leniency stay), that sighting is left out with a warning and the pose is used again. A wrong
// pose row moves every target of the pose, so it still fails without any one of them. Returns
// whether a sighting was left out (the caller solves again).
bool LeaveOutMisfitSightings(const ToolFrameSolver& solver, const std::vector<ToolTarget>& targets,
                             const Params& at, const OutlierRejection& rejection,
                             const ToolFrameOptions& options, SightingExclusions* exclusions) {
  bool any = false;
  for (const OutlierVerdict& v : rejection.verdicts) {
    const PoseData& pose = solver.poses()[v.index];
    const size_t k = pose.sightings.size();
    if (k < 2 || v.fit.dof != 4 * static_cast<int>(k)) continue;
    size_t worst = 0;
    double best = std::numeric_limits<double>::infinity();
    for (size_t s = 0; s < k; ++s) {
      const double chi2 = solver.Chi2Without(v.index, s, at);
      if (chi2 < best) best = chi2, worst = s;
    }
    const double p = 1.0 - options.outlier_probability;
    const int dof = v.fit.dof - 4;
    const double threshold =
        v.threshold * ChiSquareQuantile(p, dof) / ChiSquareQuantile(p, v.fit.dof);
    if (!(best <= threshold)) continue;
    const std::string& target = targets[pose.sightings[worst].target].id;
    exclusions->excluded.emplace_back(pose.id, target);
    exclusions->warnings.push_back(
        "pose " + pose.id + ": target " + target +
        " left out of the tool frame: its centres alone misfit the pose (chi2 " +
        FormatSignificant(v.fit.chi2) + " with them, " + FormatSignificant(best) +
        " without them against " + FormatSignificant(threshold) + ", dof " + std::to_string(dof) +
        "): a disturbed rim (a glint, a part beside it, an occlusion)");
    any = true;
  }
  return any;
}

// The misfit test of the final fit (misfit_statistics.h): the pixels' total chi2 and the
// reference target's rotation trend over the used poses (and over the tilts rejected but not
// gross).
void AddFrameMisfitOutcome(const std::vector<ToolTarget>& targets, const ReferenceTarget& reference,
                           const std::vector<bool>& used, const OutlierRejection& rejection,
                           const NoiseModel& noise, const ToolFrameOptions& options,
                           ToolFrameEstimate* out) {
  std::vector<std::string> ids;
  for (const PoseResidual& r : out->residuals) ids.push_back(r.id);
  // RejectOutliers runs the loop with OutlierRejectionOptions' default leniency.
  const MisfitOutcome outcome = TestFinalFit(
      out->chi2, out->dof, reference.points, ids, used, rejection, OutlierRejectionOptions{},
      reference.At(targets, {out->sensor_from_base, out->flange_from_tool}),
      out->sensor_from_base_fixed, noise, options.misfit, options.inflate_covariance_on_misfit);
  out->misfit_factor = outcome.misfit_factor;
  if (outcome.covariance_scale != 1.0)
    out->SetCovariance(out->covariance * outcome.covariance_scale);
  out->predicted_wander_mm = outcome.predicted_wander_mm;
  out->misfit_trend_share = outcome.rotation_trend_share;
  out->misfit_trend_share_probability = outcome.rotation_trend_share_probability;
  if (outcome.warning.empty()) return;
  std::string warning = outcome.warning;
  if (outcome.predicted_wander_mm && targets[reference.index].p_in_tool.norm() > 0.0)
    warning += " (of target " + targets[reference.index].id + ", the one nearest the TCP)";
  out->warnings.push_back(warning);
}

}  // namespace

const char* ToolFrameObservabilityName(ToolFrameObservability o) {
  return o == ToolFrameObservability::kAxis ? "axis" : "full";
}

void ToolFrameOptions::Check() const {
  TCPCAL_CHECK(collinear_tolerance_mm > 0.0 && std::isfinite(collinear_tolerance_mm));
  TCPCAL_CHECK(outlier_probability > 0.0 && outlier_probability < 1.0);
  TCPCAL_CHECK(min_poses >= 3 && min_poses_known_cell >= 1);
  TCPCAL_CHECK(max_reweightings >= 1 && max_iterations >= 1);
  sightings.Check();
  initialisation.Check();
  misfit.Check();
}

StatusOr<ToolFrameObservability> ClassifyTargets(const std::vector<ToolTarget>& targets,
                                                 const ToolFrameOptions& options) {
  if (targets.size() < 2)
    return InvalidArgument("the tool frame needs at least two targets (one gives the TCP only)");
  std::set<std::string> ids;
  for (const ToolTarget& t : targets) {
    if (t.id.empty()) return InvalidArgument("a target has an empty id");
    if (!ids.insert(t.id).second) return InvalidArgument("target id '" + t.id + "' appears twice");
    if (!t.p_in_tool.allFinite())
      return InvalidArgument("target '" + t.id + "': its position is not finite");
  }
  const TargetLine line = FitLine(targets);
  double spread = 0.0;
  for (const ToolTarget& t : targets)
    spread = std::max(spread, (t.p_in_tool - line.centroid).norm());
  if (spread < options.collinear_tolerance_mm)
    return Degenerate("the targets are all at one point: they give the TCP only");
  if (line.rms_off_line_mm >= options.collinear_tolerance_mm) return ToolFrameObservability::kFull;
  const Eigen::Vector3d off = -line.centroid - line.direction * line.direction.dot(-line.centroid);
  if (off.norm() > options.collinear_tolerance_mm)
    return Degenerate("the targets lie on one line that misses the tool origin (the TCP) by " +
                      FormatSignificant(off.norm()) +
                      " mm: with collinear targets the TCP must be on their line. Declare a "
                      "target at the TCP, or add a target off the line for the full frame");
  return ToolFrameObservability::kAxis;
}

double ToolAxisAngleDeg(const Rigid3& a, const Rigid3& b, const Eigen::Vector3d& axis_in_tool) {
  const Eigen::Vector3d u = (a.rotation * axis_in_tool).normalized();
  const Eigen::Vector3d v = (b.rotation * axis_in_tool).normalized();
  return std::atan2(u.cross(v).norm(), u.dot(v)) * kRadToDeg;
}

StatusOr<ToolFrameEstimate> EstimateToolFrame(const StereoRig& rig,
                                              const std::vector<ToolTarget>& targets,
                                              const std::vector<ToolPixelSample>& samples,
                                              const NoiseModel& noise,
                                              const ToolFrameOptions& options) {
  options.Check();
  noise.Check();
  const StatusOr<ToolFrameObservability> observability = ClassifyTargets(targets, options);
  if (!observability.ok()) return observability.status();
  const TargetLine line = FitLine(targets);
  const StatusOr<std::vector<PoseData>> valid = Organise(targets, samples, noise);
  if (!valid.ok()) return valid.status();
  const bool known = options.known_sensor_from_base.has_value();
  const int min_poses = known ? options.min_poses_known_cell : options.min_poses;
  if (static_cast<int>(samples.size()) < min_poses)
    return Degenerate(std::to_string(samples.size()) + " poses: the tool frame needs at least " +
                      std::to_string(min_poses));

  RobustStart start;
  SightingExclusions exclusions;
  StatusOr<Params> init =
      Initialise(rig, targets, samples, noise, options, *observability, line, &start, &exclusions);
  if (!init.ok()) return init.status();
  Params current = *init;
  // Solve and reject; then leave out every sighting that alone made its pose fail, and again.
  ReferenceTarget reference;
  reference.index = NearestTheOrigin(targets);
  std::optional<ToolFrameSolver> solver;
  std::optional<OutlierRejection> rejection;
  for (int round = 0;; ++round) {
    StatusOr<std::vector<PoseData>> poses =
        Organise(targets, WithoutSightings(samples, exclusions), noise);
    if (!poses.ok()) return poses.status();
    solver.emplace(rig, targets, std::move(*poses), noise, options, *observability, line.direction);
    reference.points = TriangulatedSightings(rig, WithoutSightings(samples, exclusions),
                                             targets[reference.index].id, noise);
    StatusOr<OutlierRejection> rejected_or =
        RejectOutliers(*solver, start, targets, reference, noise, options, min_poses, &current);
    if (!rejected_or.ok()) return AfterExclusions(rejected_or.status(), start.excluded_ids);
    rejection = std::move(*rejected_or);
    if (round == kMaxSightingRounds ||
        !LeaveOutMisfitSightings(*solver, targets, current, *rejection, options, &exclusions))
      break;
  }
  const std::vector<PoseData>& data = solver->poses();
  const OutlierRejection* rejected_or = &*rejection;
  const std::vector<bool>& used = rejected_or->used;
  std::vector<std::string> rejected = start.excluded_ids;
  for (const std::string& id : rejected_or->RejectedIds()) rejected.push_back(id);
  const StatusOr<Matrix12d> cov = solver->CovarianceAt(used, current);
  if (!cov.ok()) return AfterRejections(cov.status(), rejected);

  ToolFrameEstimate out;
  out.observability = *observability;
  out.flange_from_tool = current.flange_from_tool;
  out.sensor_from_base = current.sensor_from_base;
  out.sensor_from_base_fixed = known;
  // The axis the estimate is about: the targets' line, or for the full frame the tool z axis
  // (the one tool data and the check speak of).
  out.axis_in_tool =
      *observability == ToolFrameObservability::kAxis ? line.direction : Eigen::Vector3d::UnitZ();
  out.SetCovariance(*cov);
  if (*observability == ToolFrameObservability::kAxis) {
    out.warnings.push_back(
        "the targets lie on one line: the TCP and the tool axis are calibrated, the turn about "
        "the axis is not (it is set to the smallest rotation onto the measured axis). Add a "
        "target off the line for the full tool frame");
  }
  double sum_sq = 0.0;
  for (size_t i = 0; i < data.size(); ++i) {
    double rms = 0.0;
    const double chi2 = solver->Chi2(static_cast<int>(i), current, &rms);
    out.residuals.push_back({data[i].id, rms, chi2, !used[i]});
    if (!used[i]) continue;
    out.poses_used.push_back(data[i].id);
    out.chi2 += chi2;
    out.observations += static_cast<int>(data[i].sightings.size());
    sum_sq += rms * rms * 4.0 * static_cast<double>(data[i].sightings.size());
  }
  out.rms_px = std::sqrt(sum_sq / (4.0 * std::max(out.observations, 1)));
  out.dof = 4 * out.observations - solver->NumFree();
  out.rejected_poses = rejected;
  out.warnings.insert(out.warnings.begin(), exclusions.warnings.begin(), exclusions.warnings.end());
  out.warnings.insert(out.warnings.begin(), start.warnings.begin(), start.warnings.end());
  out.excluded_sightings = exclusions.excluded;
  for (const std::string& w : rejected_or->Warnings()) out.warnings.push_back(w);
  AddFrameMisfitOutcome(targets, reference, used, *rejected_or, noise, options, &out);
  return out;
}

StatusOr<Matrix12d> ToolFrameCramerRaoBound(
    const StereoRig& rig, const std::vector<ToolTarget>& targets,
    const std::vector<ToolPixelSample>& samples, const Rigid3& gt_sensor_from_base,
    const Rigid3& gt_flange_from_tool, const NoiseModel& noise, const ToolFrameOptions& options) {
  options.Check();
  noise.Check();
  const StatusOr<ToolFrameObservability> observability = ClassifyTargets(targets, options);
  if (!observability.ok()) return observability.status();
  StatusOr<std::vector<PoseData>> poses = Organise(targets, samples, noise);
  if (!poses.ok()) return poses.status();
  const ToolFrameSolver solver(rig, targets, std::move(*poses), noise, options, *observability,
                               FitLine(targets).direction);
  return solver.CovarianceAt(std::vector<bool>(samples.size(), true),
                             Params{gt_sensor_from_base, gt_flange_from_tool});
}

TcpEstimate AsTcpEstimate(const ToolFrameEstimate& f) {
  TcpEstimate e;
  e.method = TcpMethod::kMaximumLikelihood;
  e.tcp_in_flange = f.flange_from_tool.translation;
  e.sensor_from_base = f.sensor_from_base;
  e.sensor_from_base_fixed = f.sensor_from_base_fixed;
  Matrix9d cov = Matrix9d::Zero();
  cov.topLeftCorner<6, 6>() = f.covariance.topLeftCorner<6, 6>();
  cov.block<6, 3>(0, kTcpIndex) = f.covariance.block<6, 3>(0, kToolTranslationIndex);
  cov.block<3, 6>(kTcpIndex, 0) = f.covariance.block<3, 6>(kToolTranslationIndex, 0);
  cov.block<3, 3>(kTcpIndex, kTcpIndex) =
      f.covariance.block<3, 3>(kToolTranslationIndex, kToolTranslationIndex);
  e.SetCovariance(cov);
  e.residual_unit = "px";
  e.rms = f.rms_px;
  e.chi2 = f.chi2;
  e.dof = f.dof;
  e.residuals = f.residuals;
  e.poses_used = f.poses_used;
  e.rejected_poses = f.rejected_poses;
  e.warnings = f.warnings;
  e.misfit_factor = f.misfit_factor;
  e.predicted_wander_mm = f.predicted_wander_mm;
  e.misfit_trend_share = f.misfit_trend_share;
  e.misfit_trend_share_probability = f.misfit_trend_share_probability;
  return e;
}

StatusOr<Eigen::Matrix3d> ToolFromUserFrame(const std::vector<ToolTarget>& targets,
                                            const std::string& z_from,
                                            const std::string& x_toward) {
  auto find = [&](const std::string& flag, const std::string& id) -> StatusOr<Eigen::Vector3d> {
    std::string ids;
    for (const ToolTarget& t : targets) {
      if (t.id == id) {
        if (t.p_in_tool.norm() < 1e-6)
          return InvalidArgument(flag + ": target '" + id +
                                 "' is at the TCP and gives no direction");
        return t.p_in_tool;
      }
      ids += (ids.empty() ? "" : ", ") + t.id;
    }
    return InvalidArgument(flag + ": no target '" + id + "' (the tool has: " + ids + ")");
  };
  Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  if (!z_from.empty()) {
    const StatusOr<Eigen::Vector3d> p = find("z_from", z_from);
    if (!p.ok()) return p.status();
    z = (-*p).normalized();
  }
  Eigen::Vector3d x = Eigen::Vector3d::UnitX();
  if (!x_toward.empty()) {
    const StatusOr<Eigen::Vector3d> p = find("x_toward", x_toward);
    if (!p.ok()) return p.status();
    x = *p;
  }
  const double length = x.norm();
  x -= z * z.dot(x);
  if (x.norm() < 1e-6 * length) {
    if (!x_toward.empty())
      return InvalidArgument("x_toward: target '" + x_toward +
                             "' lies on the tool z axis and gives no x direction");
    // The declared x is along the new z: take the declared y instead.
    x = Eigen::Vector3d::UnitY() - z * z.y();
  }
  x.normalize();
  Eigen::Matrix3d r;
  r.col(0) = x;
  r.col(1) = z.cross(x);
  r.col(2) = z;
  return r;
}

ToolFrameInUserAxes InUserAxes(const Rigid3& flange_from_tool, const Matrix6d& covariance,
                               const Eigen::Matrix3d& tool_from_user) {
  ToolFrameInUserAxes out;
  out.flange_from_tool =
      Rigid3(Eigen::Quaterniond(flange_from_tool.RotationMatrix() * tool_from_user).normalized(),
             flange_from_tool.translation);
  Matrix6d a = Matrix6d::Identity();
  a.topLeftCorner<3, 3>() = tool_from_user.transpose();
  out.covariance = a * covariance * a.transpose();
  const Eigen::Matrix3d phi = out.covariance.topLeftCorner<3, 3>();
  for (int j = 0; j < 3; ++j)
    out.axes_sigma_deg(j) = std::sqrt(std::max(phi.trace() - phi(j, j), 0.0)) * kRadToDeg;
  return out;
}

void ToolFrameEstimate::SetCovariance(const Matrix12d& cov) {
  covariance = cov;
  flange_from_tool_covariance = cov.bottomRightCorner<6, 6>();
  const Eigen::Matrix3d tcp_cov = cov.block<3, 3>(kToolTranslationIndex, kToolTranslationIndex);
  tcp_sigma_mm = tcp_cov.diagonal().cwiseMax(0.0).cwiseSqrt();
  tcp_95_radius_mm = GaussianBallRadius(tcp_cov);
  const Eigen::Matrix3d phi = cov.block<3, 3>(kToolRotationIndex, kToolRotationIndex);
  // |phi x e_j|^2 = the two other components of phi.
  for (int j = 0; j < 3; ++j)
    tool_axes_sigma_deg(j) = std::sqrt(std::max(phi.trace() - phi(j, j), 0.0)) * kRadToDeg;
  const Eigen::Matrix3d across =
      Eigen::Matrix3d::Identity() - axis_in_tool * axis_in_tool.transpose();
  axis_sigma_deg = std::sqrt(std::max((across * phi * across).trace(), 0.0)) * kRadToDeg;
  if (observability == ToolFrameObservability::kAxis)
    tool_axes_sigma_deg.setConstant(std::numeric_limits<double>::quiet_NaN());
}

std::string ToolFrameEstimate::BriefReport() const {
  std::ostringstream os;
  os << std::fixed << std::setprecision(4);
  const Eigen::Vector3d& t = flange_from_tool.translation;
  os << "tool frame (" << ToolFrameObservabilityName(observability) << "): TCP [" << t.x() << ", "
     << t.y() << ", " << t.z() << "] mm +- [" << tcp_sigma_mm.x() << ", " << tcp_sigma_mm.y()
     << ", " << tcp_sigma_mm.z() << "]";
  if (observability == ToolFrameObservability::kFull)
    os << "; axes sigma x " << tool_axes_sigma_deg.x() << ", y " << tool_axes_sigma_deg.y()
       << ", z " << tool_axes_sigma_deg.z() << " deg";
  else
    os << "; axis sigma " << axis_sigma_deg << " deg";
  os << "; RMS " << rms_px << " px over " << poses_used.size() << " poses (" << observations
     << " sightings)";
  if (!rejected_poses.empty()) {
    os << "; rejected:";
    for (const std::string& id : rejected_poses) os << " " << id;
  }
  for (const std::string& w : warnings) os << "\nwarning: " << w;
  return os.str();
}

}  // namespace tcpcal
