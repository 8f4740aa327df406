// The after-collision workflow as a user runs it: a full `calibrate --cell` writes
// cell.json; `check` passes the unchanged tool and fails a bumped one (0.8 mm), printing the
// corrected tool data; `calibrate --cell` re-calibrates the bumped tool from 3 orientation poses
// and updates cell.json; a moved sensor is refused. The simulated datasets are written once per
// build (cli_test_data/ac_*), like cli_test.cc's.
//
// The simulator places its sensor for the true tool (sim/cell.h), so a dataset simulated with
// another --tcp-mm has its sensor moved relative to the base by the same amount: that is how
// the moved-sensor case is made. --bump-mm moves the tool only.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "cli_test_support.h"

namespace {

namespace fs = std::filesystem;

using namespace tcpcal::cli::testing;  // NOLINT: the shared harness

fs::path Dataset(const std::string& name, const std::string& simulate_args) {
  return SimulatedDataset("ac_" + name, simulate_args);
}

fs::path Reference() { return Dataset("reference", "--seed 5"); }
fs::path Unbumped() { return Dataset("unbumped", "--seed 6 --translations 0 --orientations 3"); }
fs::path Bumped() {
  return Dataset("bumped", "--seed 7 --translations 0 --orientations 3 --bump-mm 0.8,0,0");
}
fs::path MovedSensor() {
  // The true tool 0.97 mm longer, so the sensor stands 0.97 mm further along the tool axis.
  return Dataset("moved",
                 "--seed 8 --translations 0 --orientations 4 --tcp-mm 0.1245 0.2543 166.5");
}

class AfterCollision : public ::testing::Test {
 protected:
  // One full calibration of the reference dataset for all tests, kept per build like the
  // datasets (ctest runs every test in its own process); each test copies the cell.
  static void SetUpTestSuite() {
    const fs::path cached =
        fs::path(TCPCAL_BINARY_DIR) / "cli_test_data" / "ac_reference_cell.json";
    if (!fs::exists(cached)) {
      const fs::path dir = ScratchDir("reference_cell");
      const Result r = Tcpcal("calibrate " + Reference().string() + " --tool-name torch-1 --cell " +
                              (dir / "cell.json").string());
      ASSERT_EQ(r.exit_code, 0) << Describe(r);
      ASSERT_NE(r.out.find("wrote " + (dir / "cell.json").string()), std::string::npos);
      std::error_code ec;
      fs::rename(dir / "cell.json", cached, ec);  // atomic; another process may have been first
      fs::remove_all(dir);
    }
    *cell_text_ = ReadAll(cached);
  }
  fs::path CellCopy(const std::string& name) {
    const fs::path dir = ScratchDir(name);
    std::ofstream(dir / "cell.json", std::ios::binary) << *cell_text_;
    return dir / "cell.json";
  }
  static inline std::string* cell_text_ = new std::string;
};

TEST_F(AfterCollision, FullCalibrationStoresRigCellAndTool) {
  const nlohmann::json cell = nlohmann::json::parse(*cell_text_);
  EXPECT_EQ(cell.at("format"), "tcpcal-cell");
  EXPECT_EQ(cell.at("rig").at("name").get<std::string>().empty(), false);
  EXPECT_EQ(cell.at("tool").at("name"), "torch-1");
  EXPECT_EQ(cell.at("tool").at("method"), "ml");
  EXPECT_EQ(cell.at("sensor_from_base_covariance").size(), 6u);
}

TEST_F(AfterCollision, CheckPassesTheUnchangedTool) {
  const fs::path cell = CellCopy("pass");
  const Result r = Tcpcal("check " + Unbumped().string() + " --cell " + cell.string() + " --json");
  ASSERT_EQ(r.exit_code, 0) << Describe(r);
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("status"), "pass");
  EXPECT_EQ(j.at("poses").size(), 3u);
  EXPECT_LT(j.at("deviation_norm_mm").get<double>(), 0.1);
  EXPECT_FALSE(j.contains("tool_data"));
}

TEST_F(AfterCollision, CheckFailsTheBumpedToolAndPrintsCorrectedToolData) {
  const fs::path cell = CellCopy("fail");
  const Result r = Tcpcal("check " + Bumped().string() + " --cell " + cell.string());
  ASSERT_EQ(r.exit_code, 1) << Describe(r);
  EXPECT_NE(r.out.find("FAIL: the TCP moved 0.8"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("corrected tool data"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("PERS tooldata"), std::string::npos) << r.out;
  const Result j = Tcpcal("check " + Bumped().string() + " --cell " + cell.string() + " --json");
  ASSERT_EQ(j.exit_code, 1) << Describe(j);
  const nlohmann::json result = nlohmann::json::parse(j.out);
  EXPECT_EQ(result.at("status"), "fail");
  EXPECT_NEAR(result.at("deviation_mm")[0].get<double>(), 0.8,
              3 * result.at("deviation_sigma_mm")[0].get<double>() + 0.05);
  EXPECT_TRUE(result.contains("tool_data"));
}

// Re-calibration from the 3 orientation poses of the bumped tool restores the truth within 3
// sigma and updates cell.json, after which the check passes.
TEST_F(AfterCollision, RecalibrationRestoresTheTruthAndUpdatesTheCell) {
  const fs::path cell = CellCopy("recalibrate");
  const Result r = Tcpcal("calibrate " + Bumped().string() + " --tool-name torch-1 --cell " +
                          cell.string() + " --json");
  ASSERT_EQ(r.exit_code, 0) << Describe(r);
  const nlohmann::json result = nlohmann::json::parse(r.out);
  const nlohmann::json truth = nlohmann::json::parse(ReadAll(Bumped() / "truth.json"));
  for (int i = 0; i < 3; ++i) {
    const double error = result.at("tcp_mm")[i].get<double>() - truth.at("tcp_mm")[i].get<double>();
    EXPECT_LT(std::abs(error), 3.0 * result.at("tcp_sigma_mm")[i].get<double>()) << "axis " << i;
  }
  const nlohmann::json updated = nlohmann::json::parse(ReadAll(cell));
  EXPECT_EQ(updated.at("tool").at("method"), "recalibration");
  EXPECT_EQ(updated.at("tool").at("flange_from_tool").at("translation_mm"), result.at("tcp_mm"));
  // The cell itself is kept as the full calibration left it.
  EXPECT_EQ(updated.at("sensor_from_base"),
            nlohmann::json::parse(*cell_text_).at("sensor_from_base"));
  const Result check = Tcpcal("check " + Bumped().string() + " --cell " + cell.string());
  EXPECT_EQ(check.exit_code, 0) << Describe(check);
}

TEST_F(AfterCollision, MovedSensorIsRefusedAndTheCellKept) {
  const fs::path cell = CellCopy("moved");
  const Result r = Tcpcal("calibrate " + MovedSensor().string() + " --cell " + cell.string());
  ASSERT_EQ(r.exit_code, 2) << Describe(r);
  EXPECT_NE(r.err.find("the sensor or the robot base has moved"), std::string::npos) << Describe(r);
  EXPECT_NE(r.err.find("Run a full calibration"), std::string::npos) << Describe(r);
  EXPECT_EQ(ReadAll(cell), *cell_text_);
}

TEST_F(AfterCollision, MalformedCellFileNamesTheKey) {
  const fs::path cell = CellCopy("malformed");
  nlohmann::json j = nlohmann::json::parse(*cell_text_);
  j["tool"].erase("tcp_covariance_mm2");
  std::ofstream(cell, std::ios::binary) << j.dump();
  const Result r = Tcpcal("check " + Unbumped().string() + " --cell " + cell.string());
  EXPECT_EQ(r.exit_code, 2) << Describe(r);
  EXPECT_NE(r.err.find("key tool.tcp_covariance_mm2: missing"), std::string::npos) << Describe(r);
  const Result missing = Tcpcal("check " + Unbumped().string() + " --cell /nonexistent/cell.json");
  EXPECT_EQ(missing.exit_code, 2) << Describe(missing);
}

// One pose suffices, and measured centres work like images: the first row of the bumped
// dataset's (noise-free) observations.csv with the cell's own rig.
TEST_F(AfterCollision, OnePoseFromObservationsDetectsTheBump) {
  const fs::path cell = CellCopy("one_pose");
  const std::string observations = ReadAll(Bumped() / "observations.csv");
  const size_t second_row = observations.find('\n', observations.find('\n') + 1);
  const fs::path one = cell.parent_path() / "one.csv";
  std::ofstream(one, std::ios::binary) << observations.substr(0, second_row + 1);
  const Result r =
      Tcpcal("check --poses " + (Bumped() / "poses.csv").string() + " --observations " +
             one.string() + " --cell " + cell.string() + " --json");
  ASSERT_EQ(r.exit_code, 1) << Describe(r);
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("poses").size(), 1u);
  EXPECT_NEAR(j.at("deviation_norm_mm").get<double>(), 0.8, 0.1);
}

// Every calibrate --cell and check appends to the history beside the cell file; history lists
// them, filtered by tool.
TEST_F(AfterCollision, HistoryRecordsEveryCheckAndRecalibration) {
  const fs::path cell = CellCopy("history");
  const fs::path db = cell.parent_path() / "tcpcal-history.sqlite";
  EXPECT_EQ(Tcpcal("check " + Unbumped().string() + " --cell " + cell.string()).exit_code, 0);
  EXPECT_EQ(Tcpcal("check " + Bumped().string() + " --cell " + cell.string()).exit_code, 1);
  EXPECT_EQ(Tcpcal("calibrate " + Bumped().string() + " --cell " + cell.string()).exit_code, 0);
  EXPECT_EQ(Tcpcal("calibrate " + MovedSensor().string() + " --cell " + cell.string()).exit_code,
            2);
  ASSERT_TRUE(fs::exists(db));
  const Result r = Tcpcal("history --cell " + cell.string() + " --json");
  ASSERT_EQ(r.exit_code, 0) << Describe(r);
  const nlohmann::json records = nlohmann::json::parse(r.out);
  ASSERT_EQ(records.size(), 4u);
  EXPECT_EQ(records[0].at("status"), "pass");
  EXPECT_EQ(records[1].at("status"), "fail");
  EXPECT_EQ(records[2].at("command"), "recalibrate");
  EXPECT_EQ(records[2].at("status"), "ok");
  EXPECT_EQ(records[3].at("status"), "refused");
  EXPECT_EQ(records[1].at("input_digest"), records[2].at("input_digest"));  // same dataset
  EXPECT_NE(records[0].at("input_digest"), records[1].at("input_digest"));
  for (const nlohmann::json& record : records) EXPECT_EQ(record.at("tool"), "torch-1");
  EXPECT_NEAR(records[1].at("deviation_mm")[0].get<double>(), 0.8, 0.1);
  const Result other = Tcpcal("history --history " + db.string() + " --tool nobody");
  EXPECT_EQ(other.exit_code, 0) << Describe(other);
  EXPECT_NE(other.out.find("0 records of tool nobody"), std::string::npos) << other.out;
  const fs::path report = cell.parent_path() / "history.html";
  const Result html = Tcpcal("history --cell " + cell.string() + " --report " + report.string());
  EXPECT_EQ(html.exit_code, 0) << Describe(html);
  EXPECT_NE(ReadAll(report).find("<svg"), std::string::npos);
  const Result none = Tcpcal("history --history " + (cell.parent_path() / "none.sqlite").string());
  EXPECT_EQ(none.exit_code, 2) << Describe(none);
}

}  // namespace
