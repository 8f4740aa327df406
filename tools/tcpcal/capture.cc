// tcpcal capture: stills from the two GigE Vision cameras, triggered together, e.g. board
// views for `tcpcal calibrate-rig` or a check that the target is seen. Each pair is written as
// DIR/left/NNN.png and DIR/right/NNN.png (existing files are never overwritten) with a live
// quality line: saturation, and with a rig (--rig/--preset) whether the circular target is
// found, where, and how far from the image centre. With --poses FILE the pairs are named by the
// pose file's ids instead (DIR/left/<id>.png, the dataset folder's layout), one pair per pose
// not yet captured: the operator-triggered route to a dataset. `--list` prints the cameras
// Aravis sees. Exit 0; 1 when a grab failed, or --list found no camera; 2 bad input (a camera
// not found lists the cameras seen).
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "camera_flags.h"
#include "rig_flags.h"
#include "subcommand.h"
#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/capture/frame_quality.h"
#include "tcpcal/capture/gige_camera.h"
#include "tcpcal/capture/prompt_stop.h"
#include "tcpcal/dataset/pose_file.h"
#include "tcpcal/util/input_error.h"
#include "tcpcal/vision/image_file.h"

namespace tcpcal::cli {
namespace {

namespace fs = std::filesystem;

struct CaptureOptionsCli {
  CameraFlags cameras;
  std::string out_dir;
  int count = 1;
  double interval_s = 0.0;  // 0: press Enter before each pair (stdin a terminal), else 1 s
  std::string preset, rig_path;
  bool list = false;
  std::string poses_path;  // name the pairs by this pose file's ids (abb CSV)
};

// The file names of the pairs to grab: <id>.png for the poses of --poses whose images are not
// there yet (in the file's order), else the next free NNN.png numbers.
std::vector<std::string> PairNames(const CaptureOptionsCli& o) {
  std::vector<std::string> names;
  const auto taken = [&](const std::string& name) {
    return fs::exists(fs::path(o.out_dir) / "left" / name) ||
           fs::exists(fs::path(o.out_dir) / "right" / name);
  };
  if (!o.poses_path.empty()) {
    for (const RobotPose& pose : ReadPoseFile(o.poses_path, PoseFileFormat{}))
      if (!taken(pose.id + ".png")) names.push_back(pose.id + ".png");
    return names;
  }
  for (int next = 1; static_cast<int>(names.size()) < o.count; ++next) {
    char name[16];
    std::snprintf(name, sizeof(name), "%03d.png", next);
    if (!taken(name)) names.push_back(name);
  }
  return names;
}

std::string Saturation(const cv::Mat& image) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.1f %% saturated",
                100.0 * cv::countNonZero(image == 255) / static_cast<double>(image.total()));
  return buffer;
}

int RunCapture(const CaptureOptionsCli& o) {
  if (o.list) {
    const std::vector<GigeCameraInfo> cameras = ListGigeCameras();
    if (cameras.empty()) std::cout << "no camera found (see README: Running on a real cell)\n";
    for (const GigeCameraInfo& c : cameras) {
      std::cout << c.device_id << "  " << c.protocol << "  address " << c.address << "  serial "
                << c.serial << "  model " << c.model << "\n";
    }
    return cameras.empty() ? 1 : 0;
  }
  if (o.out_dir.empty()) throw InputError("--out is required (or --list)");
  if (o.count < 1) throw InputError("--count: must be >= 1");
  const std::vector<std::string> names = PairNames(o);
  if (names.empty()) {
    std::cout << "every pose of " << o.poses_path << " has its images in " << o.out_dir << "\n";
    return 0;
  }
  CheckPositive("--interval-s", o.interval_s, true);
  std::optional<StereoRig> rig;
  if (!o.preset.empty() || !o.rig_path.empty()) rig = SelectStereoRig(o.preset, o.rig_path);
  StatusOr<std::unique_ptr<GigeStereoCamera>> cameras =
      GigeStereoCamera::Open(ToGigeStereoOptions(o.cameras));
  if (!cameras.ok()) throw InputError("cameras: " + cameras.status().message());
  std::cout << "cameras: " << cameras.value()->Describe() << "\n";
  for (const char* side : {"left", "right"}) fs::create_directories(fs::path(o.out_dir) / side);
  const bool interactive = o.interval_s == 0.0 && isatty(STDIN_FILENO) != 0;
  int failures = 0;
  // A stop signal ends the loop before the next pair; the pairs written are kept, and the
  // process exits within kPromptStopDeadline_s even in a grab from a camera that has gone.
  PromptStop::SetExit(0);
  PromptStop::Install(nullptr);
  const int count = static_cast<int>(names.size());
  for (int k = 0; k < count && !PromptStop::Requested(); ++k) {
    const std::string& name = names[k];
    if (interactive) {
      std::cout << "press Enter to grab pair " << (k + 1) << " of " << count
                << (o.poses_path.empty() ? "" : " (pose " + name.substr(0, name.size() - 4) + ")")
                << std::flush;
      std::string line;
      if (!std::getline(std::cin, line)) break;
    } else if (k > 0) {
      std::this_thread::sleep_for(
          std::chrono::duration<double>(o.interval_s > 0.0 ? o.interval_s : 1.0));
    }
    StatusOr<StereoFrame> frame = cameras.value()->Grab();
    if (!frame.ok()) {
      std::cout << "pair " << (k + 1) << ": grab failed: " << frame.status().message() << "\n";
      ++failures;
      PromptStop::SetExit(1);
      continue;
    }
    for (const std::string& note : frame.value().notes) std::cout << "  " << note << "\n";
    WritePng(fs::path(o.out_dir) / "left" / name, frame.value().left);
    WritePng(fs::path(o.out_dir) / "right" / name, frame.value().right);
    std::cout << name << "  ";
    if (rig) {
      std::cout << AssessStereoFrame(frame.value(), *rig, FrameQualityOptions{}).Line() << "\n";
    } else {
      std::cout << "left: " << Saturation(frame.value().left)
                << " | right: " << Saturation(frame.value().right) << "\n";
    }
  }
  return failures == 0 ? 0 : 1;
}

void RegisterCapture(CLI::App& app, RunFn& run) {
  auto o = std::make_shared<CaptureOptionsCli>();
  CLI::App* cmd = app.add_subcommand(
      "capture",
      "Grab stills from the two GigE Vision cameras together (e.g. board views for "
      "calibrate-rig), with a live quality line");
  AddCameraFlags(cmd, o->cameras, /*required=*/false);
  cmd->add_option("--out", o->out_dir, "write DIR/left/NNN.png and DIR/right/NNN.png");
  cmd->add_option("--count", o->count, "pairs to grab")->capture_default_str();
  cmd->add_option("--interval-s", o->interval_s,
                  "seconds between pairs (0: press Enter before each when interactive, else 1)")
      ->capture_default_str();
  auto* preset = cmd->add_option("--preset", o->preset, "rig for the target check: paper-2015");
  auto* rig = cmd->add_option("--rig", o->rig_path, "rig for the target check");
  preset->excludes(rig);
  cmd->add_option("--poses", o->poses_path,
                  "name the pairs by this pose file's ids (poses.csv of tcpcal plan: "
                  "DIR/left/<id>.png, a dataset's layout), one per pose not yet captured "
                  "(--count is then ignored)");
  cmd->add_flag("--list", o->list,
                "list the cameras Aravis sees and exit (exit 1 when there is none)");
  cmd->callback([o, &run] { run = [o] { return RunCapture(*o); }; });
}

TCPCAL_SUBCOMMAND("capture", RegisterCapture);

}  // namespace
}  // namespace tcpcal::cli
