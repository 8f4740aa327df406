#include "tcpcal/capture/capture_session.h"

#include <cctype>
#include <cmath>
#include <nlohmann/json.hpp>
#include <system_error>

#include "tcpcal/dataset/dataset_manifest.h"
#include "tcpcal/util/atomic_file.h"
#include "tcpcal/util/check.h"
#include "tcpcal/util/input_error.h"
#include "tcpcal/vision/image_file.h"

namespace tcpcal {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

bool IsPoseId(const std::string& id) {
  if (id.empty() || id.size() > 32) return false;
  for (char ch : id) {
    if (std::isalnum(static_cast<unsigned char>(ch)) == 0 && ch != '_' && ch != '-' && ch != '.')
      return false;
  }
  return true;
}

// A folder a session may write into: missing, empty, or a capture dataset. Returns the poses
// already accepted there.
std::vector<RobotPose> OpenFolder(const fs::path& dir) {
  if (!fs::exists(dir)) {
    std::error_code error;
    fs::create_directories(dir, error);
    if (error) throw InputError(dir.string() + ": cannot create the folder: " + error.message());
    return {};
  }
  if (!fs::is_directory(dir)) throw InputError(dir.string() + ": not a folder");
  if (fs::is_empty(dir)) return {};
  const fs::path meta = dir / "dataset.json";
  json j;
  try {
    j = json::parse(ReadFileToString(meta));
  } catch (const std::exception&) {
    throw InputError(dir.string() +
                     ": not empty and not a dataset written by tcpcal serve (no readable "
                     "dataset.json); give a new or empty folder");
  }
  if (!j.is_object() || j.value("format", "") != kDatasetFormatName ||
      j.value("source", "") != kCaptureDatasetSource) {
    throw InputError(meta.string() + ": not a dataset written by " + kCaptureDatasetSource +
                     "; give a new or empty folder");
  }
  if (!fs::exists(dir / "poses.csv")) return {};
  return ReadPoseFile(dir / "poses.csv", PoseFileFormat{});
}

}  // namespace

void CaptureSessionOptions::Check() const {
  TCPCAL_CHECK_MSG(!out_dir.empty(), "out_dir is needed");
  TCPCAL_CHECK_MSG(std::isfinite(marker_diameter_mm) && marker_diameter_mm > 0.0,
                   "marker_diameter_mm=" << marker_diameter_mm);
  quality.Check();
  calibration.Check();
}

CaptureSession::CaptureSession(const CaptureSessionOptions& options, StereoFrameSource* cameras)
    : options_(options), cameras_(cameras) {
  options_.Check();
  TCPCAL_CHECK(cameras_ != nullptr);
  accepted_ = OpenFolder(options_.out_dir);
  for (const char* side : {"left", "right"}) {
    std::error_code error;
    fs::create_directories(options_.out_dir / side, error);
    if (error) throw InputError((options_.out_dir / side).string() + ": " + error.message());
  }
  SaveStereoRig(options_.rig, options_.out_dir / "rig.yaml");
  WriteDatasetJson();
}

void CaptureSession::WriteDatasetJson() const {
  DatasetManifest manifest;
  manifest.source = kCaptureDatasetSource;
  manifest.rig_name = options_.rig.name;
  ToolTarget target;
  target.type = options_.marker_type;
  target.diameter_mm = options_.marker_diameter_mm;
  manifest.targets = {target};
  manifest.declares_targets = true;
  for (const RobotPose& p : accepted_) manifest.ids.push_back(p.id);
  WriteDatasetManifest(options_.out_dir / "dataset.json", manifest);
}

PoseOutcome CaptureSession::AddPose(int index, const std::string& id,
                                    const Rigid3& base_from_flange) {
  PoseOutcome out;
  const int next = NextIndex();
  if (!IsPoseId(id)) {
    out.status = InvalidArgument("bad id '" + id + "': letters, digits, _ - . (at most 32)");
    return out;
  }
  if (index < 1) {
    out.status = InvalidArgument("index " + std::to_string(index) + ": poses count from 1");
    return out;
  }
  if (index < next) {
    const std::string& stored = accepted_[index - 1].id;
    if (stored == id) {
      out.repeated = true;
      return out;
    }
    out.status = InvalidArgument("pose " + std::to_string(index) + " is already " + stored +
                                 ", not " + id + "; next is " + std::to_string(next));
    return out;
  }
  if (index > next) {
    out.status = InvalidArgument("out of order: got pose " + std::to_string(index) + ", expected " +
                                 std::to_string(next));
    return out;
  }
  for (const RobotPose& p : accepted_) {
    if (p.id == id) {
      out.status = InvalidArgument("id " + id + " already used");
      return out;
    }
  }

  StatusOr<StereoFrame> frame = cameras_->Grab();
  if (!frame.ok()) {
    out.status = frame.status();
    return out;
  }
  out.notes = frame.value().notes;
  const StereoFrame& f = frame.value();
  const bool size_ok =
      f.left.cols == options_.rig.left.width && f.left.rows == options_.rig.left.height &&
      f.right.cols == options_.rig.right.width && f.right.rows == options_.rig.right.height;
  if (options_.rig.left.HasImageSize() && !size_ok) {
    out.status = FailedCheck("image size " + std::to_string(f.left.cols) + "x" +
                             std::to_string(f.left.rows) + " differs from the rig's " +
                             std::to_string(options_.rig.left.width) + "x" +
                             std::to_string(options_.rig.left.height));
    return out;
  }
  out.quality = AssessStereoFrame(f, options_.rig, options_.quality);
  if (options_.require_target && !out.quality.both_found()) {
    const bool left = !out.quality.left.target_found;
    out.status =
        FailedCheck(std::string("no target in the ") + (left ? "left" : "right") +
                    " image: " + (left ? out.quality.left : out.quality.right).target_message);
    return out;
  }

  RobotPose pose;
  pose.id = id;
  pose.base_from_flange = base_from_flange;
  try {
    WritePng(options_.out_dir / "left" / (id + ".png"), f.left);
    WritePng(options_.out_dir / "right" / (id + ".png"), f.right);
    std::vector<RobotPose> poses = accepted_;
    poses.push_back(pose);
    // The commit point: the pose is accepted once poses.csv holds its row.
    WriteFileAtomically(options_.out_dir / "poses.csv", FormatPoseCsv(poses, PoseConvention::kAbb));
    accepted_ = std::move(poses);
    WriteDatasetJson();
  } catch (const std::exception& e) {
    out.status = IoError(e.what());
  }
  return out;
}

bool CaptureSession::IsVerification() const {
  std::vector<std::string> ids;
  for (const RobotPose& p : accepted_) ids.push_back(p.id);
  return IsVerificationRun(ids);
}

StatusOr<TipVerification> CaptureSession::Verify() const {
  if (accepted_.empty()) return InvalidArgument("no pose accepted yet");
  TipVerificationMeasurements m;
  try {
    m.images = LoadImageDataset(options_.out_dir);
  } catch (const InputError& e) {
    return InvalidArgument(e.what());
  }
  m.notes = m.images->notes;
  for (const std::string& s : m.images->SkippedPoses()) m.notes.push_back("skipped " + s);
  return VerifyTip(m, options_.verification);
}

StatusOr<DatasetCalibration> CaptureSession::Calibrate() const {
  if (accepted_.empty()) return InvalidArgument("no pose accepted yet");
  return CalibrateDataset(options_.out_dir, options_.calibration);
}

}  // namespace tcpcal
