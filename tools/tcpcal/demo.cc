// tcpcal demo: the paper's cell end to end. Simulates the paper-2015 cell (sim/simulation.h)
// into a folder, calibrates it from its images with every method (pipeline/dataset_calibration.h),
// prints each TCP with its sigma against the ground truth, and writes the HTML report.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>

#include "cli_format.h"
#include "subcommand.h"
#include "tcpcal/controller/tool_data.h"
#include "tcpcal/dataset/dataset_writer.h"
#include "tcpcal/pipeline/dataset_calibration.h"
#include "tcpcal/report/dataset_report.h"
#include "tcpcal/sim/simulation.h"
#include "tcpcal/util/input_error.h"
#include "tcpcal/util/units.h"
#include "tool_data_flags.h"

namespace tcpcal::cli {
namespace {

namespace fs = std::filesystem;

struct DemoOptions {
  std::uint64_t seed = 1;
  std::string out_dir;  // empty: a new folder under the system's temporary directory
};

fs::path DemoFolder(const DemoOptions& o) {
  if (!o.out_dir.empty()) return o.out_dir;
  std::string tmpl = (fs::temp_directory_path() / "tcpcal-demo-XXXXXX").string();
  if (::mkdtemp(tmpl.data()) == nullptr) throw InputError(tmpl + ": cannot create a folder");
  return tmpl;
}

void PrintResult(const MethodResult& r, const Eigen::Vector3d& gt_tcp) {
  const char* name = TcpMethodName(r.method);
  if (!r.estimate.ok()) {
    std::printf("  %-7s no result: %s\n", name, r.estimate.status().message().c_str());
    return;
  }
  const TcpEstimate& e = *r.estimate;
  const Eigen::Vector3d error = e.tcp_in_flange - gt_tcp;
  const Eigen::Vector3d z = error.cwiseQuotient(e.tcp_sigma_mm);
  std::printf("  %-7s %s ± %s  95%%: %.4f  error %.4f mm  (error/σ %s)\n", name,
              Vec(e.tcp_in_flange, 4).c_str(), Vec(e.tcp_sigma_mm, 4).c_str(), e.tcp_95_radius_mm,
              error.norm(), Vec(z, 1).c_str());
}

int RunDemo(const DemoOptions& o) {
  SimulationOptions sim_options;
  sim_options.seed = o.seed;
  auto sim = Simulate(sim_options);
  if (!sim.ok()) {
    std::cerr << "tcpcal demo: simulation failed: " << sim.status().ToString() << "\n";
    return 3;
  }
  const fs::path dir = DemoFolder(o);
  WriteDataset(*sim, dir);
  const RepeatabilityOptions& rep = sim_options.repeatability;
  std::printf(
      "Simulated the paper-2015 cell (seed %llu): %zu poses (%d translations + %d "
      "orientations of %.0f deg),\n  a %.0f mm %s on the tool tip, image noise %.1f DN, blur %.1f "
      "px, robot repeatability %.3f mm / %.4f deg\n  -> %s\n",
      static_cast<unsigned long long>(o.seed), sim->poses.size(),
      sim_options.trajectory.num_translations, sim_options.trajectory.num_orientations,
      sim_options.trajectory.tilt_rad * kRadToDeg, sim->cell.markers[0].diameter_mm,
      sim->cell.markers[0].type == TargetType::kDisk ? "disk" : "sphere",
      sim_options.render.read_noise_dn, sim_options.render.blur_sigma_px, rep.position_sigma_mm,
      rep.rotation_sigma_rad * kRadToDeg, dir.string().c_str());

  DatasetCalibrationOptions options;
  options.methods = {TcpMethod::kMaximumLikelihood, TcpMethod::kPaper, TcpMethod::kLinear};
  options.noise.robot_sigma_mm = rep.position_sigma_mm;
  options.noise.robot_sigma_deg = rep.rotation_sigma_rad * kRadToDeg;
  auto calibration = CalibrateDataset(dir, options);
  if (!calibration.ok()) {
    std::cerr << "tcpcal demo: calibration failed: " << calibration.status().ToString() << "\n";
    return 3;
  }
  const Eigen::Vector3d gt_tcp = sim->cell.gt_flange_from_tool.translation;
  std::printf("\nCalibrated from the images (tcpcal calibrate %s --compare):\n",
              dir.string().c_str());
  std::printf("  true    %s mm\n", Vec(gt_tcp, 4).c_str());
  for (const MethodResult& r : calibration->results) PrintResult(r, gt_tcp);

  const TcpEstimate& result = calibration->Result();
  const Rigid3 flange_from_tool = Rigid3::Translation(result.tcp_in_flange);
  const ToolData tool_data = FormatToolData(flange_from_tool);
  std::printf("\nTool data (ml):\n%s", ToolDataText(tool_data).c_str());

  CalibrationReport report = MakeCalibrationReport(*calibration);
  report.title = "TCP calibration — tcpcal demo (simulated paper-2015 cell)";
  report.gt_tcp_in_flange = gt_tcp;
  for (const auto& [controller, text] : ToolDataSnippets(tool_data))
    report.tool_data.push_back({controller, text});
  report.versions = {{"tcpcal", TCPCAL_VERSION}};
  const fs::path report_path = dir / "report.html";
  WriteCalibrationReport(report_path, report);
  std::printf("\nReport: %s\n", report_path.string().c_str());
  return 0;
}

void RegisterDemo(CLI::App& app, RunFn& run) {
  auto options = std::make_shared<DemoOptions>();
  CLI::App* cmd = app.add_subcommand(
      "demo",
      "Simulate the paper's cell, calibrate it from its images with every method, and compare "
      "with the ground truth");
  cmd->add_option("--seed", options->seed, "Simulation seed")->capture_default_str();
  cmd->add_option("--out", options->out_dir,
                  "Dataset folder to write (default: a new temporary folder)");
  cmd->callback([options, &run] { run = [options] { return RunDemo(*options); }; });
}

}  // namespace

TCPCAL_SUBCOMMAND("demo", RegisterDemo);

}  // namespace tcpcal::cli
