// Inputs wrong in every way, one at a time, as a new user meets them: each is exit 2 with a
// message naming the file, line or key and what is wrong (never an abort), and a file from a
// newer tcpcal is refused naming its version. Also `tcpcal contact` on tracked-pointer-like
// data: the inlier threshold from the data and a short output however many poses it rejects.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>
#include <string>

#include "cli_test_support.h"

namespace tcpcal::cli::testing {
namespace {

namespace fs = std::filesystem;

void ExpectBadInput(const Result& r, const std::string& message) {
  EXPECT_EQ(r.exit_code, 2) << Describe(r);
  EXPECT_NE(r.err.find(message), std::string::npos) << "stderr lacks \"" << message << "\"\n"
                                                    << Describe(r);
}

// A simulated dataset of this test process (the default `tcpcal simulate` cell).
fs::path Dataset(const std::string& name) {
  const fs::path dir = ScratchDir(name);
  fs::remove_all(dir);
  const Result r = Tcpcal("simulate --seed 3 --out " + dir.string());
  EXPECT_EQ(r.exit_code, 0) << Describe(r);
  return dir;
}

// Replaces the first occurrence of `from` in the file.
void Edit(const fs::path& file, const std::string& from, const std::string& to) {
  std::string text = ReadAll(file);
  const size_t at = text.find(from);
  ASSERT_NE(at, std::string::npos) << from << " not in " << file;
  text.replace(at, from.size(), to);
  WriteAll(file, text);
}

TEST(CliReliability, ATypoOf200MmInAPoseRowIsNamedAndExcludedByEveryMethod) {
  const fs::path dir = Dataset("typo_200mm");
  const fs::path clean_dir = Dataset("typo_200mm_clean");
  // The third pose row's x, 1052.5 written as 1252.5.
  std::string poses = ReadAll(dir / "poses.csv");
  size_t row = 0;
  for (int line = 0; line < 3; ++line) row = poses.find('\n', row) + 1;
  const std::string id = poses.substr(row, poses.find(',', row) - row);
  const size_t x_at = poses.find(',', row) + 1;
  const size_t x_end = poses.find(',', x_at);
  const double x = std::stod(poses.substr(x_at, x_end - x_at));
  poses.replace(x_at, x_end - x_at, std::to_string(x + 200.0));
  WriteAll(dir / "poses.csv", poses);
  for (const char* method : {"ml", "linear", "paper"}) {
    SCOPED_TRACE(method);
    const Result r = Tcpcal("calibrate " + dir.string() + " --json --method " + method);
    ASSERT_EQ(r.exit_code, 0) << Describe(r);
    const nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j.at("format_version"), 1);  // tool.json's layout, for the programs reading it
    ASSERT_EQ(j.at("rejected_poses").size(), 1u) << r.out;
    EXPECT_EQ(j.at("rejected_poses")[0], id);
    bool named = false;
    for (const auto& w : j.at("warnings"))
      named = named || w.get<std::string>().find("rejected pose " + id + " as a gross outlier") !=
                           std::string::npos;
    EXPECT_TRUE(named) << r.out;
    // The clean result of the other 11 poses is the same result within its sigma: compare with
    // the clean dataset's (12 poses), whose sigma is a little smaller.
    const Result c = Tcpcal("calibrate " + clean_dir.string() + " --json --method " + method);
    ASSERT_EQ(c.exit_code, 0) << Describe(c);
    const nlohmann::json k = nlohmann::json::parse(c.out);
    for (int axis = 0; axis < 3; ++axis) {
      EXPECT_NEAR(j.at("tcp_mm")[axis].get<double>(), k.at("tcp_mm")[axis].get<double>(),
                  j.at("tcp_sigma_mm")[axis].get<double>())
          << "axis " << axis;
    }
  }
}

TEST(CliReliability, TwentySkippedPosesAreAFewLinesAndEveryOneIsInTheJson) {
  const fs::path dir = ScratchDir("twenty_skipped");
  fs::remove_all(dir);
  const Result sim =
      Tcpcal("simulate --seed 3 --translations 12 --orientations 24 --out " + dir.string());
  ASSERT_EQ(sim.exit_code, 0) << Describe(sim);
  // 8 translations lose their left image, 12 tilts get an undecodable right one.
  for (int i = 1; i <= 8; ++i) fs::remove(dir / "left" / ("t0" + std::to_string(i) + ".png"));
  for (int i = 1; i <= 12; ++i) {
    WriteAll(dir / "right" / ((i < 10 ? "o0" : "o") + std::to_string(i) + ".png"), "not a png");
  }
  const Result r = Tcpcal("calibrate " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << Describe(r);
  int warning_lines = 0;
  for (size_t at = r.out.find("warning: "); at != std::string::npos;
       at = r.out.find("warning: ", at + 1))
    ++warning_lines;
  EXPECT_LT(warning_lines, 15) << r.out;
  EXPECT_NE(r.out.find("warning: skipped 8 poses (t01-t08), e.g. t01: "), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("warning: skipped 12 poses (o01-o12), e.g. o01: "), std::string::npos)
      << r.out;
  const Result j = Tcpcal("calibrate " + dir.string() + " --json");
  ASSERT_EQ(j.exit_code, 0) << Describe(j);
  EXPECT_EQ(nlohmann::json::parse(j.out).at("skipped_poses").size(), 20u);

  // A failure after many skips says so in one short message, not a list of every pose.
  for (int i = 13; i <= 24; ++i) fs::remove(dir / "left" / ("o" + std::to_string(i) + ".png"));
  const Result failed = Tcpcal("calibrate " + dir.string());
  EXPECT_NE(failed.exit_code, 0) << Describe(failed);
  EXPECT_NE(failed.err.find("4 of 36 poses usable"), std::string::npos) << Describe(failed);
  EXPECT_LT(failed.err.size(), 1200u) << Describe(failed);
}

TEST(CliReliability, AHugeNumberInPosesCsvIsBadInputNotAnAbort) {
  const fs::path dir = Dataset("huge_pose");
  std::string poses = ReadAll(dir / "poses.csv");
  const size_t line2 = poses.find('\n') + 1;
  const size_t comma = poses.find(',', line2);  // after the id: x_mm
  poses.replace(comma + 1, poses.find(',', comma + 1) - comma - 1, "1e308");
  WriteAll(dir / "poses.csv", poses);
  ExpectBadInput(Tcpcal("calibrate " + dir.string()),
                 "poses.csv:2: ABB pose: field x: 1e+308 mm is beyond +-100000 mm");
  for (const char* bad : {"-1e308", "nan", "inf", "1e400"}) {
    std::string p = ReadAll(dir / "poses.csv");
    p.replace(p.find("1e308"), 5, bad);
    WriteAll(dir / "poses.csv", p);
    ExpectBadInput(Tcpcal("calibrate " + dir.string()), "poses.csv:2:");
    p = ReadAll(dir / "poses.csv");
    p.replace(p.find(bad), std::string(bad).size(), "1e308");
    WriteAll(dir / "poses.csv", p);
  }
}

TEST(CliReliability, AbsurdRigAndTargetNumbersAreBadInput) {
  const fs::path dir = Dataset("absurd_rig");
  const std::string rig = ReadAll(dir / "rig.yaml");
  std::string huge = rig;
  const size_t w = huge.find("image_width:");
  ASSERT_NE(w, std::string::npos) << rig;
  huge.replace(w, huge.find('\n', w) - w, "image_width: 1000000000");
  WriteAll(dir / "rig.yaml", huge);
  ExpectBadInput(Tcpcal("calibrate " + dir.string()),
                 "field image_width: 1e+09 px is beyond 16384 px");
  WriteAll(dir / "rig.yaml", rig);
  Edit(dir / "dataset.json", "\"diameter_mm\": 6.0", "\"diameter_mm\": -6.0");
  ExpectBadInput(Tcpcal("calibrate " + dir.string()), "diameter_mm: must be positive");
}

TEST(CliReliability, AStartPoseBeyondTheLimitIsBadInput) {
  ExpectBadInput(
      Tcpcal("plan --preset paper-2015 --tcp-mm 0,0,165 --out " +
             ScratchDir("plan_start").string() + " --start '[[1e308,0,1200],[1,0,0,0]]'"),
      "--start: ABB pose: field x: 1e+308 mm is beyond");
}

TEST(CliReliability, FilesFromANewerTcpcalAreRefusedNamingTheVersion) {
  const fs::path dir = Dataset("newer");
  const fs::path cell = dir / "cell.json";
  ASSERT_EQ(Tcpcal("calibrate " + dir.string() + " --cell " + cell.string()).exit_code, 0);
  ASSERT_TRUE(fs::exists(cell));
  // Files as this tcpcal writes them read back (check against the cell it just wrote).
  const Result ok = Tcpcal("check " + dir.string() + " --cell " + cell.string());
  EXPECT_NE(ok.exit_code, 2) << Describe(ok);

  const fs::path history = dir / "tcpcal-history.sqlite";
  ASSERT_TRUE(fs::exists(history));
  EXPECT_EQ(Tcpcal("history --history " + history.string()).exit_code, 0);

  Edit(cell, "\"version\": 1", "\"version\": 99");
  ExpectBadInput(Tcpcal("check " + dir.string() + " --cell " + cell.string()),
                 "cell.json: format version 99 is newer than this build of tcpcal reads "
                 "(versions 1 to 1)");
  Edit(cell, "\"version\": 99", "\"version\": 1");

  Edit(dir / "dataset.json", "\"version\": 1", "\"version\": 99");
  ExpectBadInput(Tcpcal("calibrate " + dir.string()),
                 "dataset.json: format version 99 is newer than this build of tcpcal reads");
  Edit(dir / "dataset.json", "\"version\": 99", "\"version\": 1");

  // The history database: its schema version in the meta table (sqlite3 is not needed:
  // the value is a short text stored as is, found and replaced in place).
  std::string db = ReadAll(history);
  const std::string key = "schema_version1";
  const size_t at = db.find(key);
  ASSERT_NE(at, std::string::npos);
  db[at + key.size() - 1] = '9';
  WriteAll(history, db);
  ExpectBadInput(Tcpcal("history --history " + history.string()),
                 "history schema version 9 is newer than this build of tcpcal reads (versions 1 "
                 "to 1)");
}

// Touch-ups like a tracked pointer's: 300 poses about one point, 1-3 mm noise, a slow drift,
// 25 gross outliers of 20-40 mm.
std::string TrackedPivotCsv(int n, int outliers) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  const Eigen::Vector3d tcp(1.2, -0.8, 165.3), fixed(850.0, -120.0, 410.0);
  const Eigen::Quaterniond down(Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()));
  std::string csv = "id,x_mm,y_mm,z_mm,q1,q2,q3,q4\n";
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d axis(uniform(rng), uniform(rng), 2.0 * uniform(rng));
    const Eigen::Quaterniond q =
        down * Eigen::Quaterniond(Eigen::AngleAxisd(axis.norm() * 35.0 * std::numbers::pi / 180.0,
                                                    axis.normalized()));
    const double t = static_cast<double>(i) / n;
    Eigen::Vector3d miss =
        (2.0 + uniform(rng)) * Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
    miss += Eigen::Vector3d(1.5 * std::sin(2.0 * std::numbers::pi * t), 0.0, t);
    if (i % (n / outliers) == 3 && i / (n / outliers) < outliers)
      miss += (30.0 + 10.0 * uniform(rng)) *
              Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
    const Eigen::Vector3d p = fixed + miss - q.normalized() * tcp;
    char row[200];
    std::snprintf(row, sizeof(row), "t%d,%.4f,%.4f,%.4f,%.6f,%.6f,%.6f,%.6f\n", i + 1, p.x(), p.y(),
                  p.z(), q.w(), q.x(), q.y(), q.z());
    csv += row;
  }
  return csv;
}

TEST(CliReliability, ContactOnNoisyTrackedDataRejectsCompactly) {
  const fs::path dir = ScratchDir("contact_tracked");
  WriteAll(dir / "pivot.csv", TrackedPivotCsv(300, 25));
  const Result r = Tcpcal("contact --poses " + (dir / "pivot.csv").string());
  ASSERT_EQ(r.exit_code, 0) << Describe(r);
  int lines = 0;
  for (char c : r.out) lines += c == '\n';
  EXPECT_LT(lines, 15) << r.out;
  EXPECT_NE(r.out.find("inlier threshold:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("(from the data: 4.0 x"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("warning: rejected "), std::string::npos) << r.out;

  const Result j = Tcpcal("contact --poses " + (dir / "pivot.csv").string() + " --json");
  ASSERT_EQ(j.exit_code, 0) << Describe(j);
  const nlohmann::json result = nlohmann::json::parse(j.out);
  const size_t rejected = result.at("rejected_poses").size();
  EXPECT_GE(rejected, 25u);  // every planted outlier ...
  EXPECT_LE(rejected, 45u);  // ... and few of the 275 inliers
  EXPECT_GT(result.at("inlier_threshold_mm").get<double>(), 4.0);
  EXPECT_NE(r.out.find("rejected " + std::to_string(rejected) + " of 300 touch-ups"),
            std::string::npos)
      << r.out;
  // The old fixed 2 mm threshold on the same data: most poses rejected, said in two lines.
  const Result fixed =
      Tcpcal("contact --poses " + (dir / "pivot.csv").string() + " --inlier-threshold-mm 2");
  ASSERT_EQ(fixed.exit_code, 0) << Describe(fixed);
  lines = 0;
  for (char c : fixed.out) lines += c == '\n';
  EXPECT_LT(lines, 15) << fixed.out;
  EXPECT_NE(fixed.out.find("% of the touch-ups rejected (more than 20 %)"), std::string::npos)
      << fixed.out;
}

}  // namespace
}  // namespace tcpcal::cli::testing
