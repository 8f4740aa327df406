// tcpcal history: the records that calibrate --cell and check appended to the SQLite history
// (dataset/history.h), oldest first, as a table or --json.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_format.h"
#include "explain.h"
#include "history_flags.h"
#include "subcommand.h"
#include "tcpcal/dataset/history.h"
#include "tcpcal/dataset/json_values.h"
#include "tcpcal/report/history_report.h"
#include "tcpcal/util/atomic_file.h"
#include "tcpcal/util/input_error.h"

namespace tcpcal::cli {
namespace {

struct HistoryOptionsCli {
  std::string history_path;
  std::string cell_path;
  std::string tool;
  std::string report_path;
  double tolerance_mm = HistoryReportOptions{}.tolerance_mm;
  bool json = false;
  bool explain = false;
};

int RunHistory(const HistoryOptionsCli& cli) {
  std::string path = HistoryPath(cli.history_path, cli.cell_path);
  if (path.empty()) path = kHistoryFileName;
  // Listing must not create a database where none was.
  if (!std::filesystem::exists(path))
    throw InputError(path + ": no history database (calibrate --cell and check write one)");
  if (!std::isfinite(cli.tolerance_mm) || cli.tolerance_mm < 0)
    throw InputError("--tolerance-mm: must be >= 0, got " + std::to_string(cli.tolerance_mm));
  const std::vector<HistoryRecord> records = HistoryDb(path).List(cli.tool);
  if (!cli.report_path.empty()) {
    HistoryReportOptions options;
    options.tolerance_mm = cli.tolerance_mm;
    options.source = path;
    if (!cli.tool.empty()) options.title += " of " + cli.tool;
    WriteFileAtomically(cli.report_path, HistoryReportHtml(records, options));
    if (!cli.json) std::cout << "wrote " << cli.report_path << "\n";
  }
  if (cli.json) {
    nlohmann::ordered_json j = nlohmann::ordered_json::array();
    for (const HistoryRecord& r : records) {
      nlohmann::ordered_json o;
      o["id"] = r.id;
      o["time_utc"] = r.time_utc;
      o["command"] = r.command;
      o["tool"] = r.tool;
      o["method"] = r.method;
      o["tcp_mm"] = VectorJson(r.tcp_mm);
      o["tcp_sigma_mm"] = VectorJson(r.tcp_sigma_mm);
      o["deviation_mm"] = r.deviation_mm ? VectorJson(*r.deviation_mm) : nlohmann::ordered_json();
      o["tolerance_mm"] = r.tolerance_mm ? nlohmann::ordered_json(*r.tolerance_mm) : nullptr;
      o["status"] = r.status;
      o["input"] = r.input;
      o["input_digest"] = r.input_digest;
      j.push_back(o);
    }
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::cout << path << ": " << records.size() << " record" << (records.size() == 1 ? "" : "s")
            << (cli.tool.empty() ? "" : " of tool " + cli.tool) << "\n";
  if (records.empty()) return 0;
  std::printf("%-4s %-20s %-11s %-10s %-8s %-32s %-32s %-8s %s\n", "id", "time_utc", "command",
              "tool", "status", "tcp_mm", "sigma_mm", "|dev|mm", "digest");
  for (const HistoryRecord& r : records) {
    char dev[16] = "-";
    if (r.deviation_mm) std::snprintf(dev, sizeof(dev), "%.4f", r.deviation_mm->norm());
    std::printf("%-4lld %-20s %-11s %-10s %-8s %-32s %-32s %-8s %s\n", static_cast<long long>(r.id),
                r.time_utc.c_str(), r.command.c_str(), r.tool.c_str(), r.status.c_str(),
                Vec(r.tcp_mm, 4).c_str(), Vec(r.tcp_sigma_mm, 4).c_str(), dev,
                r.input_digest.c_str());
  }
  return 0;
}

void RegisterHistory(CLI::App& app, RunFn& run) {
  auto o = std::make_shared<HistoryOptionsCli>();
  CLI::App* cmd = app.add_subcommand(
      "history", "List the calibration history that calibrate --cell and check append to");
  cmd->add_option("--history", o->history_path,
                  "the SQLite history (default: tcpcal-history.sqlite beside --cell, else in the "
                  "current folder)");
  cmd->add_option("--cell", o->cell_path, "cell.json whose history to list");
  cmd->add_option("--tool", o->tool, "only this tool's records");
  cmd->add_option("--report", o->report_path,
                  "write an HTML drift report: each TCP component over time with sigma bars and "
                  "tolerance bands");
  cmd->add_option("--tolerance-mm", o->tolerance_mm,
                  "band half-width for records without their own tolerance (calibrations), mm")
      ->capture_default_str();
  cmd->add_flag("--json", o->json, "print the records as a JSON array");
  cmd->add_flag("--explain", o->explain, "end with one line on each column printed");
  cmd->callback([o, &run] {
    run = [o] {
      const int code = RunHistory(*o);
      if (o->explain && !o->json) std::cout << Glossary({"tcp_mm", "tcp_sigma_mm", "digest"});
      return code;
    };
  });
}

}  // namespace

TCPCAL_SUBCOMMAND("history", RegisterHistory);

}  // namespace tcpcal::cli
