// tcpcal calibrate: the TCP (and sensor_from_base) from robot poses and target-centre
// measurements. Three input forms, one solve-and-output path (Finish):
//   DIR                          a dataset folder of images (pipeline/dataset_calibration.h)
//   --poses --observations       pixels in both cameras, with --rig or --preset
//   --poses --points             3-D points in the sensor frame
// Outputs: a summary (or --json), tool.json (--out), the HTML report (--report, pixel forms),
// and the exit code: 0 ok, 1 the --max-sigma-mm gate failed (outputs still written, marked
// failed), 2 bad input or a design that cannot determine the TCP.
// With --cell FILE: when FILE does not exist, a full calibration that also writes
// it (dataset/cell_file.h); when it exists, a re-calibration of the tool with the stored
// sensor_from_base held fixed (RecalibrateTcp: orientation poses suffice), refused (exit 2)
// when the residuals show that the sensor or the robot base has moved, and the tool in FILE
// updated on success.
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "calibrate_input.h"
#include "calibrate_output.h"
#include "cli_format.h"
#include "explain.h"
#include "history_flags.h"
#include "subcommand.h"
#include "tcpcal/controller/tool_data.h"
#include "tcpcal/dataset/history.h"
#include "tcpcal/pipeline/cell_update.h"
#include "tcpcal/pipeline/history_record.h"
#include "tcpcal/util/input_error.h"

namespace tcpcal::cli {
namespace {

namespace fs = std::filesystem;

// An output file's folder must exist before minutes of detection are spent.
void CheckWritable(const std::string& flag, const std::string& path) {
  if (path.empty()) return;
  const fs::path parent = fs::absolute(path).parent_path();
  if (!fs::is_directory(parent))
    throw InputError(flag + ": " + path + ": folder " + parent.string() + " does not exist");
  if (fs::is_directory(path)) throw InputError(flag + ": " + path + " is a folder, not a file");
}

// ---- the cell file and the history ---------------------------------------------------------

// The moved-cell test of a re-calibration (pipeline/recalibration.h): exit 2 with the reason,
// or 0.
int RefuseMovedCell(const CellMovement& m, const CalibrateOptionsCli& cli) {
  const std::string fix =
      "Run a full calibration (translations and orientations) with a new cell file: move " +
      cli.cell_path + " aside and run calibrate --cell again";
  if (m.verdict == CellVerdict::kNoFit) {
    std::cerr << "tcpcal: re-calibration refused: with the sensor and base of " << cli.cell_path
              << " (" << cli.cell->created_utc << ") the poses admit no TCP ("
              << m.fit_status.message() << "): the sensor or the robot base has probably moved. "
              << fix << "\n";
    return 2;
  }
  if (m.verdict == CellVerdict::kUntestable) return 0;
  if (m.verdict == CellVerdict::kUnchanged) {
    if (!cli.json)
      std::cout << "cell unchanged: residual chi2/dof " << FormatFixed(m.chi2_per_dof, 2)
                << " (limit " << FormatFixed(m.threshold, 0) << ")\n";
    return 0;
  }
  std::cerr << "tcpcal: re-calibration refused: the residuals are "
            << FormatFixed(std::sqrt(m.chi2_per_dof), 1)
            << " times their expected size (chi2/dof = " << FormatFixed(m.chi2_per_dof, 1)
            << " over " << m.poses << " poses, limit " << FormatFixed(m.threshold, 0)
            << "): the sensor or the robot base has moved since " << cli.cell_path << " was made ("
            << cli.cell->created_utc << "). " << fix << "\n";
  return 2;
}

// Writes what pipeline/cell_update.h decides: a new cell, the re-calibrated tool, or nothing.
void UpdateCellFile(const CalibrationRun& run, const CalibrateOptionsCli& cli, bool gate_passed) {
  CellUpdateInputs in;
  in.estimate = &run.results.front().estimate;
  in.tool_frame = RunToolFrame(run);
  in.rig = run.rig;
  if (run.recalibration) {
    in.movement = run.recalibration->movement;
    in.recalibration_points = run.recalibration->points;
  }
  in.noise = Noise(cli);
  in.gate_passed = gate_passed;
  in.tool_name = cli.tool_name;
  in.z_from = cli.tool_z_from;
  in.x_toward = cli.tool_x_toward;
  in.input = run.source;
  in.utc = UtcTimestamp();
  const StatusOr<CellUpdate> update = UpdateCell(cli.cell, in);
  if (!update.ok()) return;  // a failed calibration or gate leaves the cell file as it was
  if (update->orientation_dropped && !cli.json)
    std::cout << "note: this re-calibration has no tool frame (one target): the orientation "
                 "stored in "
              << cli.cell_path << " is dropped\n";
  WriteCellFile(update->cell, cli.cell_path);
  if (!cli.json)
    std::cout << (update->created ? "wrote " + cli.cell_path + " (cell and tool)"
                                  : "updated the tool in " + cli.cell_path)
              << "\n";
}

void AppendHistory(const CalibrationRun& run, const CalibrateOptionsCli& cli,
                   CalibrationOutcome outcome) {
  const std::string path = HistoryPath(cli.history_path, cli.cell_path);
  if (path.empty()) return;
  HistoryInput input;
  input.source = run.source;
  input.dataset_dir = cli.dataset_dir;
  input.files = {cli.poses_path, cli.observations_path, cli.points_path, cli.rig_path};
  const std::optional<HistoryRecord> record = CalibrationHistoryRecord(
      run.results.front().estimate,
      run.recalibration ? &run.recalibration->fit_without_rejection : nullptr,
      cli.cell ? &*cli.cell : nullptr, cli.tool_name, outcome, input, UtcTimestamp());
  if (!record) return;
  const HistoryRecord written = HistoryDb(path).Append(*record);
  if (!cli.json) std::cout << "history: record " << written.id << " in " << path << "\n";
}

int RunCalibrate(const CalibrateOptionsCli& cli) {
  CheckPositive("--sigma-px", cli.sigma_px, false);
  CheckPositive("--point-sigma-mm", cli.point_sigma_mm, false);
  CheckPositive("--robot-sigma-mm", cli.robot_sigma_mm, true);
  CheckPositive("--robot-sigma-deg", cli.robot_sigma_deg, true);
  CheckPositive("--max-sigma-mm", cli.max_sigma_mm, true);
  CheckWritable("--out", cli.out_path);
  CheckWritable("--report", cli.report_path);
  // Tool-data flags are checked before the solve too: a typo must not cost a calibration run.
  FormatToolData(Rigid3(), ToToolDataOptions(cli.tool));
  CheckWritable("--history", HistoryPath(cli.history_path, cli.cell_path));
  CalibrateOptionsCli with_cell = cli;
  if (!cli.cell_path.empty()) {
    CheckWritable("--cell", cli.cell_path);
    if (fs::exists(cli.cell_path)) {
      with_cell.cell = ReadCellFile(cli.cell_path);
      if (cli.method != "ml" || cli.compare)
        throw InputError(
            "--method/--compare: a re-calibration against a cell file is ml with the cell held "
            "fixed; move " +
            cli.cell_path + " aside for a full calibration");
    }
  }
  if (with_cell.tool_name.empty())
    with_cell.tool_name = with_cell.cell ? with_cell.cell->tool.name : "tool";
  CalibrationRun run;
  if (!cli.dataset_dir.empty()) {
    if (!cli.poses_path.empty() || !cli.observations_path.empty() || !cli.points_path.empty())
      throw InputError(
          "calibrate: give either a dataset folder DIR or --poses with --observations/--points, "
          "not both");
    run = RunOnDataset(with_cell);
  } else {
    if (!cli.marker.empty() || cli.marker_diameter_mm != 0.0 || cli.no_bias_correction)
      throw InputError(
          "--marker/--marker-diameter-mm/--no-bias-correction: apply to a dataset folder of "
          "images only (--observations are centres already)");
    run = RunOnFiles(with_cell);
  }
  if (with_cell.cell && run.recalibration) {
    const int refused = RefuseMovedCell(run.recalibration->movement, with_cell);
    if (refused != 0) {
      AppendHistory(run, with_cell, CalibrationOutcome::kRefused);
      return refused;
    }
  }
  const int code = Finish(run, with_cell);
  if (!cli.cell_path.empty()) UpdateCellFile(run, with_cell, code == 0);
  if (code <= 1)
    AppendHistory(run, with_cell,
                  code == 0 ? CalibrationOutcome::kOk : CalibrationOutcome::kGateFailed);
  return code;
}

void RegisterCalibrate(CLI::App& app, RunFn& run) {
  auto o = std::make_shared<CalibrateOptionsCli>();
  CLI::App* cmd = app.add_subcommand(
      "calibrate",
      "Calibrate the TCP (and sensor_from_base) from a dataset folder of images, or from robot "
      "poses and target-centre measurements (pixels or 3-D points)");
  cmd->add_option("dir", o->dataset_dir,
                  "dataset folder of images: rig.yaml, poses.csv, left/<id>.png, right/<id>.png, "
                  "dataset.json (docs/formats.md)");
  auto* preset = cmd->add_option("--preset", o->preset, "built-in rig: paper-2015");
  auto* rig = cmd->add_option("--rig", o->rig_path, "OpenCV stereo YAML (M1 D1 M2 D2 R T)");
  preset->excludes(rig);
  cmd->add_option("--extrinsics", o->extrinsics_path, "extrinsics file (R T) of the two-file form")
      ->needs(rig);
  cmd->add_option("--poses", o->poses_path, "poses.csv: id,x_mm,y_mm,z_mm,q1,q2,q3,q4[,kind]");
  cmd->add_option("--pose-format", o->pose_format,
                  "pose file format (default abb, or dataset.json's): abb, kuka, fanuc, yaskawa, "
                  "ur, joints, abb-text, kuka-text, fanuc-text, yaskawa-text, ur-text, abb-xyzw");
  cmd->add_option("--robot", o->robot,
                  "robot model for --pose-format joints (the controller's joint values): irb2400");
  cmd->add_option("--observations", o->observations_path,
                  "observations.csv: id,u_left,v_left,u_right,v_right (px)");
  cmd->add_option("--points", o->points_path,
                  "points.csv: id,x_mm,y_mm,z_mm in the sensor frame (instead of --observations)");
  cmd->add_option("--marker", o->marker, "target type for a dataset folder: disk or sphere");
  cmd->add_option("--marker-diameter-mm", o->marker_diameter_mm,
                  "target diameter for a dataset folder, mm (default: dataset.json's)");
  cmd->add_flag("--no-bias-correction", o->no_bias_correction,
                "use the raw ellipse centres (for comparison; biased at tilted poses)");
  cmd->add_option("--method", o->method, "ml (maximum likelihood), linear or paper")
      ->check(CLI::IsMember({"ml", "linear", "paper"}))
      ->capture_default_str();
  cmd->add_flag("--compare", o->compare,
                "also run the other two methods and show them side by side (the result stays "
                "--method's)");
  cmd->add_option("--sigma-px", o->sigma_px,
                  "target-centre noise, 1 sigma per coordinate, px (images: the detector's own "
                  "covariance is used)")
      ->capture_default_str();
  cmd->add_option("--point-sigma-mm", o->point_sigma_mm,
                  "3-D point noise for --points, 1 sigma per axis, mm")
      ->capture_default_str();
  cmd->add_option("--robot-sigma-mm", o->robot_sigma_mm,
                  "robot pose noise, 1 sigma per base axis, mm")
      ->capture_default_str();
  cmd->add_option("--robot-sigma-deg", o->robot_sigma_deg,
                  "robot orientation noise, 1 sigma per base axis, deg")
      ->capture_default_str();
  cmd->add_option("--max-sigma-mm", o->max_sigma_mm,
                  "quality gate: exit 1 (results written, marked failed) when any TCP sigma "
                  "exceeds this, mm");
  cmd->add_option("--out", o->out_path, "write tool.json: the result, tool data and status");
  cmd->add_option("--report", o->report_path, "write the HTML report (docs/report.md)");
  AddToolDataFlags(cmd, o->tool);
  cmd->add_option("--cell", o->cell_path,
                  "cell.json: written by a full calibration when missing; when present, "
                  "re-calibrate the tool with its sensor_from_base fixed (orientation poses "
                  "suffice), refused when the sensor or base has moved (docs/formats.md)");
  cmd->add_option("--tool-z-from", o->tool_z_from,
                  "tool frame convention: tool +z points from this target to the TCP (several "
                  "targets; default: as dataset.json declares them, or the cell file's)");
  cmd->add_option("--tool-x-toward", o->tool_x_toward,
                  "tool frame convention: tool +x points from the TCP toward this target, made "
                  "perpendicular to z");
  cmd->add_option("--tool-name", o->tool_name,
                  "the tool's name in cell.json and the history (default: the cell file's, or "
                  "\"tool\")");
  cmd->add_option("--history", o->history_path,
                  "append a record to this SQLite history (default with --cell: "
                  "tcpcal-history.sqlite beside the cell file)");
  cmd->add_flag("--json", o->json, "print JSON (keys in docs/cli.md)");
  cmd->add_flag("--explain", o->explain, "end with one line on each figure printed");
  cmd->callback([o, &run] {
    run = [o] {
      const int code = RunCalibrate(*o);
      if (o->explain && !o->json)
        std::cout << Glossary({"tcp_mm", "tcp_sigma_mm", "tcp_95_radius_mm", "sensor_from_base",
                               "rms_px", "misfit", "chi2/dof"});
      return code;
    };
  });
}

}  // namespace

TCPCAL_SUBCOMMAND("calibrate", RegisterCalibrate);

}  // namespace tcpcal::cli
