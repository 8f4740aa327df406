#include "tcpcal/pipeline/image_dataset.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <thread>
#include <utility>

#include "tcpcal/dataset/dataset_manifest.h"
#include "tcpcal/util/check.h"
#include "tcpcal/util/input_error.h"
#include "tcpcal/util/message_list.h"
#include "tcpcal/vision/image_file.h"

namespace tcpcal {
namespace {

namespace fs = std::filesystem;

// Reads an 8-bit grey image (colour is converted to grey by ReadImage), 16-bit refused. Empty
// Mat + reason on error. Runs on the loader's threads: ReadImage shares no state between calls.
cv::Mat ReadGreyImage(const fs::path& path, std::string* reason) {
  if (!fs::exists(path)) {
    *reason = path.string() + ": missing";
    return {};
  }
  cv::Mat image;
  try {
    image = ReadImage(path);
  } catch (const ImageFileError& e) {
    *reason = path.string() + ": unreadable (" + e.problem() + ")";
    return {};
  }
  if (image.depth() != CV_8U) {
    *reason = path.string() + ": not an 8-bit image";
    return {};
  }
  return image;
}

// The image size of the rig, taken from the first readable pair when the rig file has none.
struct ImagePair {
  cv::Mat left, right;
  std::string reason;  // why not both read
};

ImagePair ReadPair(const fs::path& dir, const std::string& name) {
  ImagePair pair;
  pair.left = ReadGreyImage(dir / "left" / name, &pair.reason);
  if (!pair.left.empty()) pair.right = ReadGreyImage(dir / "right" / name, &pair.reason);
  return pair;
}

// Measures one pose whose images were read.
void MeasurePose(const ImageDataset& ds, const ImagePair& images, const std::string& name,
                 const std::string& too_similar, const ImageDatasetOptions& options,
                 DatasetPose* pose) {
  const cv::Mat& left = images.left;
  const cv::Mat& right = images.right;
  if (left.cols != ds.rig.left.width || left.rows != ds.rig.left.height ||
      right.cols != ds.rig.right.width || right.rows != ds.rig.right.height) {
    pose->skip_reason = name + ": image size differs from the rig's";
    return;
  }
  if (!too_similar.empty()) {
    pose->skip_reason = too_similar;
    return;
  }
  StereoTargetMeasurement m =
      MeasureStereoTargets(left, right, ds.rig, ds.targets, options.measurement, name);
  pose->skip_reason = m.skip_reason;
  pose->targets = std::move(m.targets);
  const TargetDetection& tcp = pose->targets[0];
  pose->left = tcp.left;
  pose->right = tcp.right;
  pose->tilt_deg = tcp.tilt_deg;
  pose->normal_in_sensor = tcp.normal_in_sensor;
}

// The images of pose i: from memory (MeasureImageDataset) or read from ds.dir; the name that
// messages give them.
ImagePair PoseImages(const ImageDataset& ds, int i, std::string* name) {
  if (!ds.images.empty()) {
    *name = ds.poses[i].pose.id;
    return {ds.images[i].left, ds.images[i].right, ""};
  }
  *name = ds.poses[i].pose.id + ".png";
  return ReadPair(ds.dir, *name);
}

// Reads pose i's images and measures them (a pose whose images cannot be read is skipped with
// the reason); every declared target gets an entry.
void ReadAndMeasurePose(const ImageDataset& ds, int i, const std::string& too_similar,
                        const ImageDatasetOptions& options, DatasetPose* pose) {
  std::string name;
  const ImagePair images = PoseImages(ds, i, &name);
  pose->targets.clear();
  pose->images_read = !images.left.empty() && !images.right.empty();
  if (!pose->images_read) {
    pose->skip_reason = images.reason.empty() ? name + ": no image" : images.reason;
  } else {
    MeasurePose(ds, images, name, too_similar, options, pose);
  }
  if (pose->targets.empty()) {
    for (const ToolTarget& m : ds.targets) {
      TargetDetection t;
      t.target_id = m.id;
      t.skip_reason = pose->skip_reason;
      pose->targets.push_back(std::move(t));
    }
  }
}

std::string TooSimilar(const ImageDataset& ds, const ImageDatasetOptions& options) {
  return ds.targets.size() > 1
             ? TooSimilarDiameters(ds.targets, options.measurement.min_diameter_difference)
             : std::string();
}

// Runs work(i) for i in [0, n) on `threads` threads; rethrows the exception of the lowest i that
// threw, after every thread has stopped.
template <typename Work>
void ParallelFor(int n, int threads, const Work& work) {
  threads = std::max(1, std::min(threads, n));
  std::vector<std::exception_ptr> errors(n);
  std::atomic<int> next{0};
  const auto run = [&] {
    for (int i = next++; i < n; i = next++) {
      try {
        work(i);
      } catch (...) {
        errors[i] = std::current_exception();
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(run);
  run();
  for (std::thread& t : pool) t.join();
  for (const std::exception_ptr& e : errors) {
    if (e) std::rethrow_exception(e);
  }
}

int ThreadCount(int requested) {
  if (requested > 0) return requested;
  return std::max(1u, std::thread::hardware_concurrency());
}

// Without an image size in the rig, the first pair with both images sets it (read once more for
// a folder: a cheap price for a rare file that keeps every pose's work independent).
void TakeImageSizeFromImages(ImageDataset* ds) {
  if (ds->rig.left.HasImageSize()) return;
  for (int i = 0; i < static_cast<int>(ds->poses.size()); ++i) {
    std::string name;
    const ImagePair first = PoseImages(*ds, i, &name);
    if (first.left.empty() || first.right.empty()) continue;
    ds->rig.left.width = first.left.cols;
    ds->rig.left.height = first.left.rows;
    ds->rig.right.width = first.right.cols;
    ds->rig.right.height = first.right.rows;
    ds->notes.push_back("image size taken from the images: " + std::to_string(first.left.cols) +
                        "x" + std::to_string(first.left.rows));
    break;
  }
}

// Every pose is read and measured independently, in parallel; progress is reported in pose
// order from the caller's thread as each next pose completes.
void MeasureAllPoses(const std::string& too_similar, const ImageDatasetOptions& options,
                     ImageDataset* ds) {
  TakeImageSizeFromImages(ds);
  const int total = static_cast<int>(ds->poses.size());
  std::vector<std::atomic<bool>> done(total);
  std::atomic<int> reported{0};
  const auto report_progress = [&] {
    if (!options.progress) return;
    int k = reported.load();
    while (k < total && done[k].load()) ++k;
    for (int j = reported.exchange(k); j < k; ++j) options.progress(j + 1, total);
  };
  const std::thread::id caller = std::this_thread::get_id();
  ParallelFor(total, ThreadCount(options.threads), [&](int i) {
    ReadAndMeasurePose(*ds, i, too_similar, options, &ds->poses[i]);
    done[i] = true;
    if (std::this_thread::get_id() == caller) report_progress();
  });
  report_progress();
}

}  // namespace

void ImageDatasetOptions::Check() const {
  TCPCAL_CHECK(!marker_diameter_mm || *marker_diameter_mm > 0.0);
  TCPCAL_CHECK(threads >= 0);
  measurement.Check();
}

std::vector<PixelSample> ImageDataset::Samples() const {
  std::vector<PixelSample> samples;
  for (const DatasetPose& p : poses) {
    if (!p.used()) continue;
    if (!p.targets.empty() && !p.targets[0].used()) continue;  // the TCP target is not
    PixelSample s;
    s.id = p.pose.id;
    s.base_from_flange = p.pose.base_from_flange;
    s.kind = p.pose.kind;
    s.uv_left = p.left.center_px;
    s.uv_right = p.right.center_px;
    Eigen::Matrix4d cov = Eigen::Matrix4d::Zero();
    cov.topLeftCorner<2, 2>() = p.left.covariance_px2;
    cov.bottomRightCorner<2, 2>() = p.right.covariance_px2;
    s.covariance_px2 = cov;
    samples.push_back(s);
  }
  return samples;
}

std::vector<ToolPixelSample> ImageDataset::ToolSamples() const {
  std::vector<ToolPixelSample> samples;
  for (const DatasetPose& p : poses) {
    if (!p.used()) continue;
    ToolPixelSample s;
    s.id = p.pose.id;
    s.base_from_flange = p.pose.base_from_flange;
    s.kind = p.pose.kind;
    for (const TargetDetection& t : p.targets) {
      if (!t.used()) continue;
      TargetPixels pixels;
      pixels.target_id = t.target_id;
      pixels.uv_left = t.left.center_px;
      pixels.uv_right = t.right.center_px;
      Eigen::Matrix4d cov = Eigen::Matrix4d::Zero();
      cov.topLeftCorner<2, 2>() = t.left.covariance_px2;
      cov.bottomRightCorner<2, 2>() = t.right.covariance_px2;
      pixels.covariance_px2 = cov;
      s.targets.push_back(pixels);
    }
    if (!s.targets.empty()) samples.push_back(std::move(s));
  }
  return samples;
}

std::vector<std::string> ImageDataset::SkippedPoses() const {
  std::vector<std::string> out;
  for (const DatasetPose& p : poses) {
    if (!p.used()) out.push_back(p.pose.id + ": " + p.skip_reason);
  }
  return out;
}

std::string ImageDataset::UsableNote(size_t usable) const {
  constexpr size_t kMaxSkipLines = 4;
  std::vector<std::string> skipped;
  for (const std::string& s : SkippedPoses()) skipped.push_back("skipped " + s);
  std::string note =
      " (" + std::to_string(usable) + " of " + std::to_string(poses.size()) + " poses usable";
  for (const std::string& s : CompactPoseMessages(skipped, kMaxSkipLines)) note += "; " + s;
  return note + ")";
}

std::vector<ToolTarget> DeclaredTargets(const fs::path& dir) {
  return ReadDatasetManifest(dir / "dataset.json").targets;
}

ImageDataset LoadImageDataset(const fs::path& dir, const ImageDatasetOptions& options) {
  options.Check();
  if (!fs::is_directory(dir)) throw InputError(dir.string() + ": no such dataset folder");
  ImageDataset ds;
  ds.dir = dir;
  const DatasetManifest meta = ReadDatasetManifest(dir / "dataset.json");
  ds.pose_format = options.pose_format.value_or(meta.pose_format);
  ds.targets = meta.targets;
  if (options.marker_type) ds.targets[0].type = *options.marker_type;
  if (options.marker_diameter_mm) ds.targets[0].diameter_mm = *options.marker_diameter_mm;
  ds.marker = ds.targets[0];
  for (const std::string& n : meta.notes) ds.notes.push_back(n);
  const std::string too_similar = TooSimilar(ds, options);
  if (!too_similar.empty()) ds.notes.push_back("dataset.json: " + too_similar);
  if (!meta.declares_targets && !options.marker_diameter_mm) {
    ds.notes.push_back("no target declared in dataset.json and no diameter given: assuming a " +
                       std::to_string(ds.marker.diameter_mm) + " mm disk");
  }

  const fs::path rig_path = dir / "rig.yaml";
  if (!fs::exists(rig_path)) throw InputError(rig_path.string() + ": missing (the stereo rig)");
  ds.rig = LoadStereoRig(rig_path);
  for (const std::string& n : ds.rig.notes) ds.notes.push_back("rig.yaml: " + n);

  const PoseFileFormat format =
      ParsePoseFileFormat(ds.pose_format, (dir / "dataset.json").string());
  PoseFileOptions pose_options;
  pose_options.robot = options.robot;
  const std::vector<RobotPose> robot_poses =
      ReadPoseFile(dir / meta.poses_file, format, pose_options);
  const int total = static_cast<int>(robot_poses.size());
  ds.poses.resize(total);
  for (int i = 0; i < total; ++i) ds.poses[i].pose = robot_poses[i];

  MeasureAllPoses(too_similar, options, &ds);
  return ds;
}

ImageDataset MeasureImageDataset(const StereoRig& rig, const std::vector<ToolTarget>& targets,
                                 const std::vector<RobotPose>& poses,
                                 std::vector<StereoImages> images,
                                 const ImageDatasetOptions& options) {
  options.Check();
  if (poses.empty()) throw InputError("no poses");
  if (targets.empty()) throw InputError("no targets");
  if (images.size() != poses.size())
    throw InputError(std::to_string(images.size()) + " image pairs for " +
                     std::to_string(poses.size()) + " poses: give one pair per pose");
  for (size_t i = 0; i < images.size(); ++i) {
    for (const cv::Mat* m : {&images[i].left, &images[i].right}) {
      if (!m->empty() && m->type() != CV_8UC1)
        throw InputError(poses[i].id + ": the images must be 8-bit grey (one channel)");
    }
  }
  ImageDataset ds;
  ds.rig = rig;
  ds.targets = targets;
  if (options.marker_type) ds.targets[0].type = *options.marker_type;
  if (options.marker_diameter_mm) ds.targets[0].diameter_mm = *options.marker_diameter_mm;
  ds.marker = ds.targets[0];
  const std::string too_similar = TooSimilar(ds, options);
  if (!too_similar.empty()) ds.notes.push_back(too_similar);
  ds.poses.resize(poses.size());
  for (size_t i = 0; i < poses.size(); ++i) ds.poses[i].pose = poses[i];
  ds.images = std::move(images);
  MeasureAllPoses(too_similar, options, &ds);
  return ds;
}

void RemeasurePoses(const std::vector<std::vector<TargetPrediction>>& predictions,
                    const ImageDatasetOptions& options, ImageDataset* ds) {
  TCPCAL_CHECK(predictions.size() == ds->poses.size());
  const std::string too_similar = TooSimilar(*ds, options);
  std::vector<int> to_measure;
  for (int i = 0; i < static_cast<int>(predictions.size()); ++i) {
    if (!predictions[i].empty()) to_measure.push_back(i);
  }
  ParallelFor(static_cast<int>(to_measure.size()), ThreadCount(options.threads), [&](int k) {
    const int i = to_measure[k];
    ImageDatasetOptions with_prediction = options;
    for (const TargetPrediction& p : predictions[i])
      with_prediction.measurement.predictions.push_back(p);
    ReadAndMeasurePose(*ds, i, too_similar, with_prediction, &ds->poses[i]);
  });
}

}  // namespace tcpcal
