// tcpcal serve: the live cell. A TCP server the robot program connects to (the robot link,
// docs/robot-link.md): at each stop the program sends its flange pose, both GigE Vision
// cameras are grabbed, the target is checked in both images and the pose stored in the dataset
// folder --out; after the last pose the folder is calibrated as `tcpcal calibrate DIR` does and
// the TCP with its sigma is sent back; the poses of a verification run (`tcpcal plan --verify`)
// are measured as `tcpcal verify DIR` does instead, and PASS or FAIL with the tip's wander sent
// back. Runs until Ctrl-C (or, with --once, the first successful calibration or verification).
// Exit 0; 1 when --once ended without a calibration, or with a verification that failed; 2 bad
// input (including a camera that is not found, with the cameras Aravis sees).
#include <ctime>
#include <iostream>
#include <memory>
#include <string>

#include "camera_flags.h"
#include "cli_format.h"
#include "rig_flags.h"
#include "subcommand.h"
#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/capture/capture_session.h"
#include "tcpcal/capture/gige_camera.h"
#include "tcpcal/capture/prompt_stop.h"
#include "tcpcal/capture/robot_link_server.h"
#include "tcpcal/controller/tool_data.h"
#include "tcpcal/pipeline/tip_verification.h"
#include "tcpcal/util/input_error.h"

namespace tcpcal::cli {
namespace {

struct ServeOptionsCli {
  CameraFlags cameras;
  std::string out_dir;
  std::string preset, rig_path, extrinsics_path;
  std::string host = "0.0.0.0";
  int port = kRobotLinkDefaultPort;
  std::string marker = "disk";
  double marker_diameter_mm = 6.0;
  double robot_sigma_mm = 0.02;
  double robot_sigma_deg = 0.002;
  double tolerance_mm = TipVerificationOptions{}.tolerance_mm;  // of a verification run
  bool no_target_check = false;
  bool once = false;
};

RobotLinkServer* g_server = nullptr;

void OnSignal() {
  if (g_server != nullptr) g_server->Stop();
}

std::string Now() {
  const std::time_t t = std::time(nullptr);
  char buffer[32];
  std::strftime(buffer, sizeof(buffer), "%H:%M:%S", std::localtime(&t));
  return buffer;
}

// A verification run's result (the poses of `tcpcal plan --verify`): exit 0 PASS, 1 FAIL, as
// `tcpcal verify`.
int PrintVerification(const TipVerification& v, const std::string& out_dir) {
  PromptStop::SetExit(v.passed ? 0 : 1);
  std::cout << "\nverification run: " << (v.passed ? "PASS" : "FAIL") << ": " << v.verdict
            << "\nPer pose and report: tcpcal verify " << out_dir << " --report verify.html\n";
  return v.passed ? 0 : 1;
}

int RunServe(const ServeOptionsCli& o) {
  if (o.port < 0 || o.port > 65535) throw InputError("--port: expected 0..65535");
  if (o.marker != "disk" && o.marker != "sphere")
    throw InputError("--marker: expected disk or sphere, got '" + o.marker + "'");
  CheckPositive("--marker-diameter-mm", o.marker_diameter_mm, false);
  CheckPositive("--robot-sigma-mm", o.robot_sigma_mm, true);
  CheckPositive("--robot-sigma-deg", o.robot_sigma_deg, true);
  CheckPositive("--tolerance-mm", o.tolerance_mm, true);
  CaptureSessionOptions session_options;
  session_options.out_dir = o.out_dir;
  session_options.rig = SelectStereoRig(o.preset, o.rig_path, o.extrinsics_path);
  session_options.marker_type = o.marker == "disk" ? TargetType::kDisk : TargetType::kSphere;
  session_options.marker_diameter_mm = o.marker_diameter_mm;
  session_options.require_target = !o.no_target_check;
  session_options.calibration.dataset.marker_type = session_options.marker_type;
  session_options.calibration.dataset.marker_diameter_mm = o.marker_diameter_mm;
  session_options.calibration.noise.robot_sigma_mm = o.robot_sigma_mm;
  session_options.calibration.noise.robot_sigma_deg = o.robot_sigma_deg;
  session_options.verification.tolerance_mm = o.tolerance_mm;

  StatusOr<std::unique_ptr<GigeStereoCamera>> cameras =
      GigeStereoCamera::Open(ToGigeStereoOptions(o.cameras));
  if (!cameras.ok()) throw InputError("cameras: " + cameras.status().message());
  CaptureSession session(session_options, cameras.value().get());
  std::cout << Now() << " cameras: " << cameras.value()->Describe() << "\n"
            << Now() << " dataset: " << o.out_dir << " (" << session.accepted().size()
            << " poses already accepted)\n"
            << std::flush;

  RobotLinkServerOptions server_options;
  server_options.host = o.host;
  server_options.port = o.port;
  server_options.stop_after_done = o.once;
  server_options.log = [](const std::string& line) {
    std::cout << Now() << " " << line << "\n" << std::flush;
  };
  RobotLinkServer server(server_options, &session);
  g_server = &server;
  // A stop signal ends Serve() at once; the process exits within kPromptStopDeadline_s even
  // when closing cameras that have gone away would keep it waiting for Aravis.
  const std::string no_calibration =
      "no calibration (the robot program did not send DONE); the poses are kept in " + o.out_dir +
      ": `tcpcal calibrate " + o.out_dir + "` when complete";
  PromptStop::SetExit(o.once ? 1 : 0, no_calibration);
  PromptStop::Install(OnSignal);
  server.Serve();
  g_server = nullptr;

  if (server.verification()) return PrintVerification(*server.verification(), o.out_dir);
  if (!server.calibration()) {
    std::cout << no_calibration << "\n" << std::flush;
    PromptStop::SetExit(o.once ? 1 : 0);
    return o.once ? 1 : 0;
  }
  PromptStop::SetExit(0);
  const TcpEstimate& e = server.calibration()->Result();
  std::cout << "\nTCP " << Vec(e.tcp_in_flange, 4) << " ± " << Vec(e.tcp_sigma_mm, 4)
            << " mm, 95%: " << FormatFixed(e.tcp_95_radius_mm, 4) << " mm\n\nTool data:\n"
            << ToolDataText(FormatToolData(Rigid3::Translation(e.tcp_in_flange))) << "\n"
            << "Report and tool.json: tcpcal calibrate " << o.out_dir
            << " --report report.html --out tool.json\n";
  return 0;
}

void RegisterServe(CLI::App& app, RunFn& run) {
  auto o = std::make_shared<ServeOptionsCli>();
  CLI::App* cmd = app.add_subcommand(
      "serve",
      "Live cell: a TCP server the robot program connects to; grabs both GigE Vision cameras "
      "at each pose, stores the dataset and calibrates after the last pose "
      "(docs/robot-link.md)");
  AddCameraFlags(cmd, o->cameras, /*required=*/true);
  cmd->add_option("--out", o->out_dir,
                  "dataset folder (created; a folder of an earlier serve is continued)")
      ->required();
  auto* preset = cmd->add_option("--preset", o->preset, "built-in rig: paper-2015");
  auto* rig = cmd->add_option("--rig", o->rig_path, "the stereo rig (tcpcal calibrate-rig)");
  cmd->add_option("--extrinsics", o->extrinsics_path, "OpenCV two-file form: extrinsics.yml")
      ->needs(rig);
  preset->excludes(rig);
  cmd->add_option("--host", o->host, "address to listen on")->capture_default_str();
  cmd->add_option("--port", o->port, "TCP port")->capture_default_str();
  cmd->add_option("--marker", o->marker, "target on the tool: disk or sphere")
      ->capture_default_str();
  cmd->add_option("--marker-diameter-mm", o->marker_diameter_mm, "target diameter, mm")
      ->capture_default_str();
  cmd->add_option("--robot-sigma-mm", o->robot_sigma_mm, "robot repeatability per axis, mm")
      ->capture_default_str();
  cmd->add_option("--robot-sigma-deg", o->robot_sigma_deg,
                  "robot rotation repeatability per axis, deg")
      ->capture_default_str();
  cmd->add_option("--tolerance-mm", o->tolerance_mm,
                  "a verification run (the poses of plan --verify) passes when no pose's tip is "
                  "farther than this from its mean position, mm")
      ->capture_default_str();
  cmd->add_flag("--no-target-check", o->no_target_check,
                "accept a pose even when the target is not found in an image");
  cmd->add_flag("--once", o->once, "exit after the first successful calibration");
  cmd->callback([o, &run] { run = [o] { return RunServe(*o); }; });
}

TCPCAL_SUBCOMMAND("serve", RegisterServe);

}  // namespace
}  // namespace tcpcal::cli
