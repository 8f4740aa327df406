#include "tcpcal/dataset/dataset_writer.h"

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/persistence.hpp>
#include <sstream>

#include "tcpcal/util/atomic_file.h"
#include "tcpcal/util/input_error.h"
#include "tcpcal/vision/image_file.h"

namespace tcpcal {
namespace {

namespace fs = std::filesystem;

// poses.csv prints 12 decimals: re-reading is exact to 5e-13, well inside 1e-9.
constexpr double kCsvRoundTripTolerance = 1e-9;
// cv::projectPoints against the simulator's Camera::Project, from the files alone.
constexpr double kProjectionAgreementPx = 1e-6;

class TempDir {
 public:
  TempDir() {
    std::string tmpl = (fs::temp_directory_path() / "tcpcal-dataset-test-XXXXXX").string();
    TCPCAL_CHECK(mkdtemp(tmpl.data()) != nullptr);
    path_ = tmpl;
  }
  ~TempDir() { fs::remove_all(path_); }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

// A small rendered dataset: 2 translations + 2 tilts keep the test fast.
SimulatedDataset SmallDataset(std::uint64_t seed = 7, int translations = 2, int orientations = 2) {
  SimulationOptions options;
  options.seed = seed;
  options.trajectory.num_translations = translations;
  options.trajectory.num_orientations = orientations;
  options.kinematic_errors = true;
  StatusOr<SimulatedDataset> dataset = Simulate(options);
  TCPCAL_CHECK(dataset.ok());
  return std::move(dataset).value();
}

std::vector<std::vector<std::string>> ReadCsv(const fs::path& path, std::string* header) {
  std::istringstream in(ReadFileToString(path));
  std::string line;
  std::getline(in, *header);
  std::vector<std::vector<std::string>> rows;
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    std::stringstream ss(line);
    std::string field;
    while (std::getline(ss, field, ',')) fields.push_back(field);
    rows.push_back(fields);
  }
  return rows;
}

std::vector<std::string> ListFiles(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) names.push_back(fs::relative(e.path(), dir).string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

Rigid3 TransformFromJson(const nlohmann::json& j) {
  const auto& q = j.at("rotation_wxyz");
  const auto& t = j.at("translation_mm");
  return Rigid3(Eigen::Quaterniond(q[0], q[1], q[2], q[3]), Eigen::Vector3d(t[0], t[1], t[2]));
}

// One rendered dataset written once, read by the tests of the folder's contents (writing is
// dominated by fsync, so the tests share it).
class WrittenDataset : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    tmp_ = new TempDir;
    dataset_ = new SimulatedDataset(SmallDataset());
    WriteDataset(*dataset_, tmp_->path() / "ds");
  }
  static void TearDownTestSuite() {
    delete dataset_;
    delete tmp_;
  }
  static inline TempDir* tmp_ = nullptr;
  static inline SimulatedDataset* dataset_ = nullptr;
};

TEST_F(WrittenDataset, FolderHoldsExactlyTheDocumentedFiles) {
  const TempDir& tmp = *tmp_;
  const SimulatedDataset& dataset = *dataset_;
  const std::vector<std::string> expected = {
      "dataset.json",     "left/o01.png", "left/o02.png",  "left/t01.png",  "left/t02.png",
      "observations.csv", "poses.csv",    "right/o01.png", "right/o02.png", "right/t01.png",
      "right/t02.png",    "rig.yaml",     "truth.json"};
  std::vector<std::string> sorted = expected;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(ListFiles(tmp.path() / "ds"), sorted);

  const cv::Mat image = ReadImage(tmp.path() / "ds/left/t01.png");
  ASSERT_EQ(image.type(), CV_8UC1);
  EXPECT_EQ(cv::norm(image, dataset.poses[0].left_image, cv::NORM_INF), 0.0);

  const nlohmann::json meta =
      nlohmann::json::parse(ReadFileToString(tmp.path() / "ds/dataset.json"));
  EXPECT_EQ(meta.at("format"), kDatasetFormatName);
  EXPECT_EQ(meta.at("pose_format"), "abb");
  EXPECT_FALSE(meta.contains("markers"));
  ASSERT_EQ(meta.at("targets").size(), 1u);
  EXPECT_EQ(meta.at("targets")[0].at("id"), "tip");
  EXPECT_EQ(meta.at("targets")[0].at("type"), "disk");
  EXPECT_EQ(meta.at("targets")[0].at("diameter_mm"), 6.0);
  EXPECT_EQ(meta.at("targets")[0].at("position_in_tool_mm"),
            nlohmann::json::array({0.0, 0.0, 0.0}));
  EXPECT_EQ(meta.at("targets")[0].at("normal_in_tool"), nlohmann::json::array({0.0, 0.0, 1.0}));
}

TEST_F(WrittenDataset, PosesCsvRoundTrips) {
  const SimulatedDataset& dataset = *dataset_;
  std::string header;
  const auto rows = ReadCsv(tmp_->path() / "ds/poses.csv", &header);
  EXPECT_EQ(header, "id,x_mm,y_mm,z_mm,q1,q2,q3,q4,kind");
  ASSERT_EQ(rows.size(), dataset.poses.size());
  for (size_t i = 0; i < rows.size(); ++i) {
    const SimulatedPose& pose = dataset.poses[i];
    SCOPED_TRACE(pose.id);
    ASSERT_EQ(rows[i].size(), 9u);
    EXPECT_EQ(rows[i][0], pose.id);
    EXPECT_EQ(rows[i][8], PoseKindName(pose.kind));
    const Eigen::Vector3d t(std::stod(rows[i][1]), std::stod(rows[i][2]), std::stod(rows[i][3]));
    // ABB order q1 = w.
    const Eigen::Quaterniond q(std::stod(rows[i][4]), std::stod(rows[i][5]), std::stod(rows[i][6]),
                               std::stod(rows[i][7]));
    EXPECT_GE(q.w(), 0.0);
    EXPECT_LT((t - pose.base_from_flange.translation).norm(), kCsvRoundTripTolerance);
    EXPECT_LT(q.angularDistance(pose.base_from_flange.rotation), kCsvRoundTripTolerance);
    EXPECT_NEAR(q.norm(), 1.0, kCsvRoundTripTolerance);
  }
}

// The acceptance check of issue 3: observations.csv against an independent projection of
// truth.json's TCP through rig.yaml (read with cv::FileStorage, projected by cv::projectPoints).
TEST_F(WrittenDataset, ObservationsAgreeWithProjectingTheTruthThroughTheRig) {
  const fs::path dir = tmp_->path() / "ds";
  cv::FileStorage fs((dir / "rig.yaml").string(), cv::FileStorage::READ);
  ASSERT_TRUE(fs.isOpened());
  cv::Mat m1, d1, m2, d2, r, t;
  fs["M1"] >> m1;
  fs["D1"] >> d1;
  fs["M2"] >> m2;
  fs["D2"] >> d2;
  fs["R"] >> r;
  fs["T"] >> t;
  ASSERT_FALSE(m1.empty() || d1.empty() || m2.empty() || d2.empty() || r.empty() || t.empty());
  cv::Mat rvec_right;
  cv::Rodrigues(r, rvec_right);

  const nlohmann::json truth = nlohmann::json::parse(ReadFileToString(dir / "truth.json"));
  const auto& tcp = truth.at("tcp_mm");
  const Eigen::Vector3d tcp_in_flange(tcp[0], tcp[1], tcp[2]);
  const Rigid3 sensor_from_base = TransformFromJson(truth.at("sensor_from_base"));
  std::map<std::string, Eigen::Vector3d> tcp_in_sensor;
  for (const auto& pose : truth.at("poses")) {
    tcp_in_sensor[pose.at("id")] =
        sensor_from_base * (TransformFromJson(pose.at("gt_base_from_flange")) * tcp_in_flange);
  }

  std::string header;
  const auto rows = ReadCsv(dir / "observations.csv", &header);
  EXPECT_EQ(header, "id,u_left,v_left,u_right,v_right");
  ASSERT_EQ(rows.size(), tcp_in_sensor.size());
  for (const auto& row : rows) {
    SCOPED_TRACE(row[0]);
    ASSERT_EQ(row.size(), 5u);
    const Eigen::Vector3d p = tcp_in_sensor.at(row[0]);
    std::vector<cv::Point3d> points = {{p.x(), p.y(), p.z()}};
    std::vector<cv::Point2d> left, right;
    cv::projectPoints(points, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), m1, d1, left);
    cv::projectPoints(points, rvec_right, t, m2, d2, right);
    EXPECT_NEAR(std::stod(row[1]), left[0].x, kProjectionAgreementPx);
    EXPECT_NEAR(std::stod(row[2]), left[0].y, kProjectionAgreementPx);
    EXPECT_NEAR(std::stod(row[3]), right[0].x, kProjectionAgreementPx);
    EXPECT_NEAR(std::stod(row[4]), right[0].y, kProjectionAgreementPx);
  }
}

TEST(DatasetWriter, SameSeedGivesByteIdenticalFolders) {
  TempDir tmp;
  WriteDataset(SmallDataset(7, 1, 1), tmp.path() / "a");
  WriteDataset(SmallDataset(7, 1, 1), tmp.path() / "b");
  const SimulatedDataset other_seed = SmallDataset(8, 1, 1);
  const std::vector<std::string> files = ListFiles(tmp.path() / "a");
  ASSERT_EQ(files, ListFiles(tmp.path() / "b"));
  for (const std::string& f : files) {
    SCOPED_TRACE(f);
    EXPECT_EQ(ReadFileToString(tmp.path() / "a" / f), ReadFileToString(tmp.path() / "b" / f));
  }
  // Another seed: other noise in the images and the truth, the same commanded poses.
  const cv::Mat a_left = ReadImage(tmp.path() / "a/left/t01.png");
  EXPECT_GT(cv::norm(a_left, other_seed.poses[0].left_image, cv::NORM_INF), 0.0);
  EXPECT_NE(ReadFileToString(tmp.path() / "a/truth.json"), FormatTruthJson(other_seed));
  EXPECT_EQ(ReadFileToString(tmp.path() / "a/poses.csv"), FormatPosesCsv(other_seed));
}

TEST(DatasetWriter, RefusesAForeignFolderAndReplacesAPreviousDataset) {
  TempDir tmp;
  const fs::path foreign = tmp.path() / "foreign";
  fs::create_directories(foreign);
  WriteFileAtomically(foreign / "notes.txt", "mine");
  const SimulatedDataset small = SmallDataset(7, 1, 1);
  try {
    WriteDataset(small, foreign);
    FAIL() << "wrote into a foreign folder";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("is not a tcpcal dataset"), std::string::npos) << e.what();
  }
  EXPECT_EQ(ListFiles(foreign), std::vector<std::string>{"notes.txt"});

  // A file where the folder should be.
  EXPECT_THROW(WriteDataset(small, foreign / "notes.txt"), InputError);

  // A previous dataset with more poses is replaced: the folder then holds exactly the new one.
  const fs::path dir = tmp.path() / "ds";
  WriteDataset(SmallDataset(7, 2, 0), dir);
  ASSERT_TRUE(fs::exists(dir / "left/t02.png"));
  WriteDataset(small, dir);
  EXPECT_FALSE(fs::exists(dir / "left/t02.png"));
  EXPECT_FALSE(fs::exists(dir / "right/t02.png"));
  EXPECT_EQ(ListFiles(dir).size(), 9u);  // 5 files + 2 x 2 images
  EXPECT_TRUE(fs::exists(dir / "left/o01.png"));
  EXPECT_EQ(ReadFileToString(dir / "poses.csv"), FormatPosesCsv(small));

  // ... but not when a foreign file sits inside it.
  WriteFileAtomically(dir / "left/readme.txt", "mine");
  EXPECT_THROW(WriteDataset(small, dir), InputError);
  EXPECT_TRUE(fs::exists(dir / "left/readme.txt"));
}

}  // namespace
}  // namespace tcpcal
