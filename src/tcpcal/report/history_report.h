// The history's drift report (`tcpcal history --report FILE.html`): per tool, one SVG
// chart per TCP component over the records in order, calibrations as squares and checks as
// circles (green pass, red fail; verifications too), each with its +-1 sigma bar, on the
// tolerance band around the reference each record was judged against (a check's reference is its
// TCP minus its deviation; a calibration's and a verification's is its own TCP). Self-contained,
// well-formed XHTML like the calibration report.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "tcpcal/dataset/history.h"

namespace tcpcal {

struct HistoryReportOptions {
  std::string title = "TCP history";
  // Half-width of the band for records without their own tolerance (calibrations), mm.
  double tolerance_mm = 0.1;
  std::string source;  // the database path, shown in the header
  void Check() const;  // CHECKs a finite tolerance >= 0
};

// One component (axis 0, 1, 2 = x, y, z in the flange frame) of one tool's records (id order;
// CHECKs a non-empty list).
std::string SvgDriftChart(const std::vector<HistoryRecord>& records, int axis,
                          const HistoryReportOptions& options);

// The whole document: a section per tool (first appearance order) with its three charts and a
// table of the records.
std::string HistoryReportHtml(const std::vector<HistoryRecord>& records,
                              const HistoryReportOptions& options);

}  // namespace tcpcal
