// One calibration run on a live cell: robot poses come in one by one (from the robot link,
// robot_link_server.h), both cameras are grabbed for each, the target is checked in both
// images, and the accepted poses build a dataset folder in exactly the layout `tcpcal
// simulate` writes and `tcpcal calibrate DIR` reads (docs/formats.md):
//   rig.yaml, poses.csv (abb, base_from_flange), left/<id>.png, right/<id>.png, dataset.json
// (source "tcpcal serve"). At the end Calibrate() runs CalibrateDataset on the folder: the same
// pipeline as `tcpcal calibrate DIR`.
//
// Nothing accepted is lost: for each accepted pose the two images are written atomically, then
// poses.csv is rewritten atomically with the new row (the commit point), then dataset.json.
// A process that dies at any instant leaves every pose it answered OK for on disk, and at most
// an orphan image pair that the next accepted pose of that id replaces. A session opened on a
// folder that already holds a `tcpcal serve` dataset continues it: NextIndex() is the pose
// after the last accepted one, so a robot program that reconnects after a lost connection (or
// is restarted from the top) goes on where it stopped.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/capture/frame_quality.h"
#include "tcpcal/capture/stereo_frame_source.h"
#include "tcpcal/dataset/pose_file.h"
#include "tcpcal/pipeline/dataset_calibration.h"
#include "tcpcal/pipeline/tip_verification.h"
#include "tcpcal/tool/tool_target.h"
#include "tcpcal/util/status.h"

namespace tcpcal {

struct CaptureSessionOptions {
  // The dataset folder: created when missing; an existing non-empty folder must hold a dataset
  // written by `tcpcal serve` (it is continued).
  std::filesystem::path out_dir;
  // The calibrated stereo rig (`tcpcal calibrate-rig`), written to rig.yaml.
  StereoRig rig;
  // The target on the tool (dataset.json "markers"): type and diameter.
  TargetType marker_type = TargetType::kDisk;
  double marker_diameter_mm = 6.0;
  // Refuse a pose unless the target is found in both images (frame_quality.h).
  bool require_target = true;
  FrameQualityOptions quality;
  // The calibration at the end (CalibrateDataset), `tcpcal calibrate DIR`'s defaults.
  DatasetCalibrationOptions calibration;
  // The measurement of a verification run at the end (Verify), `tcpcal verify DIR`'s defaults.
  TipVerificationOptions verification;
  void Check() const;
};

// What happened to one pose request.
struct PoseOutcome {
  // OK: accepted now, or already accepted before with this id (repeated: no new grab).
  Status status;
  bool repeated = false;
  StereoQuality quality;           // of the grabbed frames (empty when not grabbed)
  std::vector<std::string> notes;  // the grab's notes (retries, dropped frames)
};

class CaptureSession {
 public:
  // Creates or continues the folder (file comment). Throws InputError naming the folder when
  // it is not a folder, or is non-empty and not a `tcpcal serve` dataset, or its poses.csv is
  // unreadable. `cameras` must outlive the session. CHECKs options.Check().
  CaptureSession(const CaptureSessionOptions& options, StereoFrameSource* cameras);

  // The 1-based index the next new pose must have: accepted poses + 1.
  int NextIndex() const { return static_cast<int>(accepted_.size()) + 1; }
  const std::vector<RobotPose>& accepted() const { return accepted_; }
  const CaptureSessionOptions& options() const { return options_; }

  // Pose `index` (1-based) with `id` at base_from_flange. index == NextIndex(): grab both
  // cameras, check the target, store. index < NextIndex() with the id accepted there: OK,
  // repeated, nothing grabbed (a program restarted from the top passes through). Errors
  // (kInvalidArgument: out of order, an id already used or not of letters, digits, '_', '-',
  // '.'; kNotFound / kNotConverged: a camera failed, message from the grab; kFailedCheck: no
  // target in an image, naming the camera and the detector's reason; kIoError: the folder
  // could not be written) leave the folder as it was.
  PoseOutcome AddPose(int index, const std::string& id, const Rigid3& base_from_flange);

  // CalibrateDataset on the folder. Fails with the solver's message, or kInvalidArgument
  // when no pose was accepted.
  StatusOr<DatasetCalibration> Calibrate() const;

  // Whether the accepted poses are a verification run (IsVerificationRun: the ids of `tcpcal
  // plan --verify`), which Verify() measures instead of calibrating.
  bool IsVerification() const;
  // VerifyTip on the folder, as `tcpcal verify DIR`. Fails with its message (a work point with
  // fewer than 3 measured poses, no pose measured; a folder the loader refuses), or
  // kInvalidArgument when no pose was accepted.
  StatusOr<TipVerification> Verify() const;

 private:
  void WriteDatasetJson() const;

  CaptureSessionOptions options_;
  StereoFrameSource* cameras_;
  std::vector<RobotPose> accepted_;
};

// The `source` of dataset.json for folders written by a capture session.
inline constexpr const char* kCaptureDatasetSource = "tcpcal serve";

}  // namespace tcpcal
