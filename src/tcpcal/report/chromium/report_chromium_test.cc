// The report renders in headless Chromium: a report of the simulated paper-2015 cell (12 poses,
// --compare) goes through scripts/check-report.sh, which fails on a Chromium error, an empty or
// truncated DOM, console errors or remote references, and takes the screenshot
// <build>/report-example/report.png. The test then puts it into the source tree as
// docs/report-screenshot.png (the README's picture), so that the picture is always the report
// of the code under test: a change that alters the report shows up in `git status`.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "tcpcal/report/calibration_report.h"
#include "tcpcal/report/testing/simulated_report.h"
#include "tcpcal/util/atomic_file.h"

namespace tcpcal {
namespace {

std::string Chromium() {
  const char* env = std::getenv("CHROMIUM");
  return env != nullptr ? env : "/usr/bin/chromium";
}

TEST(ReportChromiumTest, ChromiumIsInstalled) {
  // Deliberately a failure, not a skip: CI must have the browser (scripts/install-deps.sh).
  ASSERT_TRUE(std::filesystem::exists(Chromium()))
      << Chromium() << " not found: apt-get install -y chromium (or set CHROMIUM)";
}

TEST(ReportChromiumTest, SimulatedReportRendersWithoutErrors) {
  ASSERT_TRUE(std::filesystem::exists(Chromium())) << Chromium() << " not found";
  const std::filesystem::path dir = std::filesystem::path(TCPCAL_BINARY_DIR) / "report-example";
  std::filesystem::create_directories(dir);
  const std::filesystem::path html = dir / "report.html";
  const std::filesystem::path png = dir / "report.png";
  std::filesystem::remove(png);
  WriteCalibrationReport(html, testing::MakeSimulatedReport({}));

  const std::string command = "CHROMIUM='" + Chromium() +
                              "' '" TCPCAL_SOURCE_DIR "/scripts/check-report.sh' '" +
                              html.string() + "' '" + png.string() + "'";
  const int status = std::system(command.c_str());
  ASSERT_TRUE(WIFEXITED(status)) << command;
  EXPECT_EQ(WEXITSTATUS(status), 0) << command;
  EXPECT_GT(std::filesystem::file_size(png), 10000u);
  const std::filesystem::path readme_picture =
      std::filesystem::path(TCPCAL_SOURCE_DIR) / "docs" / "report-screenshot.png";
  if (WEXITSTATUS(status) == 0 && std::filesystem::exists(png)) {
    WriteFileAtomically(readme_picture, ReadFileToString(png));
  }
  // The check really fails on a broken page: an unterminated script logs a console error.
  const std::filesystem::path broken = dir / "broken.html";
  WriteFileAtomically(broken, "<!DOCTYPE html><html><body><script>f(</script></body></html>");
  const int broken_status = std::system(("CHROMIUM='" + Chromium() +
                                         "' '" TCPCAL_SOURCE_DIR "/scripts/check-report.sh' '" +
                                         broken.string() + "' >/dev/null 2>&1")
                                            .c_str());
  ASSERT_TRUE(WIFEXITED(broken_status));
  EXPECT_EQ(WEXITSTATUS(broken_status), 1);
}

}  // namespace
}  // namespace tcpcal
