// `tcpcal verify` as a library call: the controller was told a TCP and reoriented the tool
// about it (the poses of `tcpcal plan --verify`); the tip was measured in every pose, and its
// spread (calib/tip_wander.h) is what a user of that TCP sees, kinematic errors of the robot
// included. No model of the cell is fitted: the tip's positions in the sensor frame are compared
// with their own mean.
//
// Work points: a pose's work point is its id without the trailing digits ("v03" -> "v",
// "w03" -> "w"; plan --verify names the first work point's poses v01.., the second's w01..).
// The tip is a different point at each, so each work point's wander is measured on its own;
// the verification passes when every work point passes.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "tcpcal/calib/tcp_sample.h"
#include "tcpcal/calib/tip_wander.h"
#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/pipeline/image_dataset.h"
#include "tcpcal/util/status.h"

namespace tcpcal {

struct TipVerificationOptions {
  // Largest deviation of the tip from its mean position that passes, mm (default 0.1).
  double tolerance_mm = TipWanderOptions{}.tolerance_mm;
  // For triangulating pixel samples that carry no covariance of their own.
  NoiseModel noise;
  void Check() const;  // CHECKs tolerance_mm >= 0 and noise.Check()
};

// The verification data: a loaded dataset folder (the disk's measured normal gives the tool
// axis), or pixel samples with their rig, or 3-D points in the sensor frame.
struct TipVerificationMeasurements {
  std::optional<ImageDataset> images;
  std::vector<PixelSample> pixels;  // needs rig
  std::optional<StereoRig> rig;
  std::vector<PointSample> points;
  std::vector<std::string> notes;  // e.g. poses the loader skipped; the result's first notes
};

struct WorkPointWander {
  std::string work_point;  // "v", "w", ...
  TipWander wander;
};

struct TipVerification {
  std::vector<WorkPointWander> work_points;  // in order of first appearance
  double tolerance_mm = 0.0;
  bool passed = false;             // every work point within the tolerance
  std::string verdict;             // the work points' verdicts, "; "-joined
  std::vector<std::string> notes;  // skipped poses, measurements without a tool axis
};

// The work point of a pose id: the id without its trailing digits ("v03" -> "v"); an id of
// digits only is its own work point "".
std::string WorkPointOf(const std::string& pose_id);

// Whether poses with these ids are a verification run as `tcpcal plan --verify` names it: at
// least one pose, and every id a work point letter of kVerificationWorkPoints followed by
// digits (v01.., w01..), none a calibration pose (t01.., o01..).
inline constexpr const char* kVerificationWorkPoints = "vw";
bool IsVerificationRun(const std::vector<std::string>& pose_ids);

// kNotFound "no pose measured the tip; ..." without measurements; kDegenerate naming the work
// point when one has fewer than 3 measured poses; the triangulation's status naming the pose.
// CHECKs pixels without a rig and options.Check().
StatusOr<TipVerification> VerifyTip(const TipVerificationMeasurements& measurements,
                                    const TipVerificationOptions& options);

}  // namespace tcpcal
