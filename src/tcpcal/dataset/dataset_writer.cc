#include "tcpcal/dataset/dataset_writer.h"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <set>
#include <system_error>

#include "tcpcal/calib/tip_wander.h"
#include "tcpcal/dataset/dataset_manifest.h"
#include "tcpcal/dataset/json_values.h"
#include "tcpcal/geometry/so3.h"
#include "tcpcal/util/atomic_file.h"
#include "tcpcal/util/input_error.h"
#include "tcpcal/util/number_format.h"
#include "tcpcal/util/units.h"
#include "tcpcal/vision/image_file.h"

namespace tcpcal {
namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

constexpr const char* kTopLevelFiles[] = {"dataset.json", "rig.yaml", "poses.csv",
                                          "observations.csv", "truth.json"};

ordered_json SceneItemsJson(const std::vector<SceneItem>& items) {
  ordered_json array = ordered_json::array();
  for (const SceneItem& item : items) {
    array.push_back({{"kind", SceneItemKindName(item.kind)},
                     {"uv_px", VectorJson(item.uv_px)},
                     {"radius_px", item.radius_px},
                     {"dn", item.dn},
                     {"in_image", item.in_image}});
  }
  return array;
}

// The cluttered scene's parameters (scene.h), with the focus depths it derived.
ordered_json SceneJson(const SceneOptions& scene, const Cell& cell) {
  const Eigen::Vector3d focus = cell.TcpInSensor(cell.start_base_from_flange);
  return {{"kind", SceneKindName(scene.kind)},
          {"background", scene.background_name},
          {"background_distance_mm", scene.background_distance_mm},
          {"background_mean_dn", scene.background_mean_dn},
          {"background_contrast_dn", scene.background_contrast_dn},
          {"background_features", scene.background_features},
          {"focal_length_mm", scene.focal_length_mm},
          {"f_number", scene.f_number},
          {"focus_depth_mm", {focus.z(), (cell.rig.right_from_left * focus).z()}},
          {"plate_side_mm", scene.plate_side_mm},
          {"plate_dn", scene.plate_dn},
          {"screw_diameter_mm", scene.screw_diameter_mm},
          {"screw_inset_mm", scene.screw_inset_mm},
          {"screw_dn", scene.screw_dn},
          {"tool_features", scene.tool_features},
          {"tool_body_diameter_mm", scene.tool_body_diameter_mm},
          {"tool_body_dn", scene.tool_body_dn},
          {"flange_diameter_mm", scene.flange_diameter_mm},
          {"flange_dn", scene.flange_dn},
          {"flange_bolts", scene.flange_bolts},
          {"glints", scene.glints},
          {"rim_glint_fraction", scene.rim_glint_fraction},
          {"illumination_gradient", scene.illumination_gradient},
          {"vignetting_exponent", scene.vignetting_exponent},
          {"occlusion_fraction", scene.occlusion_fraction},
          {"cable_width_mm", scene.cable_width_mm},
          {"cable_dn", scene.cable_dn}};
}

std::string ImageName(const SimulatedPose& pose) { return pose.id + ".png"; }

bool IsOurTemporary(const std::string& name) {
  return name.size() > 1 && name[0] == '.' && name.find(".tmp-") != std::string::npos;
}

// The first bytes of a file (fewer when it is shorter), for recognising what wrote it.
std::string FileHead(const fs::path& path, size_t bytes) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) return "";
  std::string head(bytes, '\0');
  head.resize(std::fread(head.data(), 1, bytes, f));
  std::fclose(f);
  return head;
}

}  // namespace

bool IsTcpcalOutput(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return false;
  const std::string ext = path.extension().string();
  if (ext == ".json") {
    const ordered_json j = ordered_json::parse(ReadFileToString(path), nullptr, false);
    if (!j.is_object()) return false;
    if (j.contains("tcpcal_version")) return true;  // tool.json
    return j.contains("format") && j["format"].is_string() &&
           j["format"].get<std::string>().rfind("tcpcal-", 0) == 0 &&
           j["format"] != kDatasetFormatName;  // cell.json
  }
  if (ext == ".html") {
    return FileHead(path, 4096).find("<meta name=\"generator\" content=\"tcpcal\"/>") !=
           std::string::npos;
  }
  if (ext == ".sqlite") {
    return path.filename().string().find("tcpcal") != std::string::npos &&
           FileHead(path, 16) == std::string("SQLite format 3\0", 16);
  }
  return false;
}

namespace {

// Refuses a folder we did not write (file comment of WriteDataset).
void CheckWritableDatasetFolder(const fs::path& dir) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) return;
  if (!fs::is_directory(dir, ec)) {
    throw InputError(dir.string() + ": exists and is not a folder");
  }
  if (fs::is_empty(dir, ec)) return;
  const fs::path marker = dir / "dataset.json";
  bool is_dataset = false;
  if (fs::is_regular_file(marker, ec)) {
    const ordered_json j = ordered_json::parse(ReadFileToString(marker), nullptr, false);
    is_dataset = j.is_object() && j.contains("format") && j["format"] == kDatasetFormatName;
  }
  if (!is_dataset) {
    throw InputError(dir.string() +
                     ": folder is not empty and is not a tcpcal dataset (no dataset.json with "
                     "format \"" +
                     kDatasetFormatName +
                     "\"); refusing to write into it: choose a new or empty folder");
  }
  const std::set<std::string> top(std::begin(kTopLevelFiles), std::end(kTopLevelFiles));
  for (const fs::directory_entry& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (IsOurTemporary(name)) continue;
    if (name == "left" || name == "right") {
      if (!entry.is_directory()) {
        throw InputError(entry.path().string() + ": expected a folder of images");
      }
      for (const fs::directory_entry& image : fs::directory_iterator(entry.path())) {
        const std::string image_name = image.path().filename().string();
        if (IsOurTemporary(image_name)) continue;
        if (!image.is_regular_file() || image.path().extension() != ".png") {
          throw InputError(image.path().string() +
                           ": not written by tcpcal; the dataset folder must hold only dataset "
                           "files: remove it or choose another folder");
        }
      }
      continue;
    }
    if (IsTcpcalOutput(entry.path())) continue;  // kept as it is
    if (top.count(name) == 0 || !entry.is_regular_file()) {
      throw InputError(entry.path().string() +
                       ": not written by tcpcal; the dataset folder must hold only dataset "
                       "files: remove it or choose another folder");
    }
  }
}

void CreateFolder(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw InputError(dir.string() + ": cannot create the folder: " + ec.message());
}

// Images of ids that the new dataset no longer has (a previous, longer trajectory).
void RemoveStaleImages(const fs::path& folder, const std::set<std::string>& keep) {
  for (const fs::directory_entry& entry : fs::directory_iterator(folder)) {
    const std::string name = entry.path().filename().string();
    if (keep.count(name) || !entry.is_regular_file()) continue;
    std::error_code ec;
    fs::remove(entry.path(), ec);
    if (ec) throw InputError(entry.path().string() + ": cannot remove: " + ec.message());
  }
}

}  // namespace

std::string FormatPosesCsv(const SimulatedDataset& dataset) {
  std::string out = "id,x_mm,y_mm,z_mm,q1,q2,q3,q4,kind\n";
  for (const SimulatedPose& pose : dataset.poses) {
    const Eigen::Vector3d& t = pose.base_from_flange.translation;
    const Eigen::Quaterniond q = CanonicalQuaternion(pose.base_from_flange.rotation.normalized());
    out += pose.id + "," + FormatFixed(t.x(), 12) + "," + FormatFixed(t.y(), 12) + "," +
           FormatFixed(t.z(), 12) + "," + FormatFixed(q.w(), 12) + "," + FormatFixed(q.x(), 12) +
           "," + FormatFixed(q.y(), 12) + "," + FormatFixed(q.z(), 12) + "," +
           PoseKindName(pose.kind) + "\n";
  }
  return out;
}

std::string FormatObservationsCsv(const SimulatedDataset& dataset) {
  std::string out = "id,u_left,v_left,u_right,v_right\n";
  for (const SimulatedPose& pose : dataset.poses) {
    out += pose.id + "," + FormatFixed(pose.gt_uv_left.x(), 12) + "," +
           FormatFixed(pose.gt_uv_left.y(), 12) + "," + FormatFixed(pose.gt_uv_right.x(), 12) +
           "," + FormatFixed(pose.gt_uv_right.y(), 12) + "\n";
  }
  return out;
}

std::string FormatTruthJson(const SimulatedDataset& dataset) {
  const SimulationOptions& o = dataset.options;
  const Cell& cell = dataset.cell;
  ordered_json truth;
  truth["format"] = "tcpcal-truth";
  truth["version"] = kDatasetFormatVersion;
  truth["seed"] = o.seed;
  truth["tcp_mm"] = VectorJson(cell.gt_flange_from_tool.translation);
  truth["flange_from_tool"] = TransformJson(cell.gt_flange_from_tool);
  truth["sensor_from_base"] = TransformJson(cell.gt_sensor_from_base);
  truth["nominal_flange_from_tool"] = TransformJson(o.trajectory.nominal_flange_from_tool);
  truth["targets"] = TargetsJson(cell.markers);
  if (!o.bump_translation_mm.isZero() || o.bump_rotation_x_rad != 0.0) {
    // Only bumped datasets carry the key, so earlier truth files stay byte-identical.
    truth["bump"] = {{"translation_mm", VectorJson(o.bump_translation_mm)},
                     {"rotation_x_deg", o.bump_rotation_x_rad * kRadToDeg},
                     {"reference_flange_from_tool", TransformJson(o.cell.gt_flange_from_tool)}};
  }

  if (o.verification) {
    // Only verification datasets carry the key: the true tip's wander over the reorientations,
    // what `tcpcal verify` should measure (calib/tip_wander.h).
    std::vector<TipPosition> tips;
    for (const SimulatedPose& pose : dataset.poses)
      tips.push_back({pose.id, pose.gt_tcp_in_sensor, std::nullopt});
    const StatusOr<TipWander> wander = MeasureTipWander(tips);
    ordered_json v{{"num_poses", o.verification->num_poses},
                   {"max_tilt_deg", o.verification->max_tilt_rad * kRadToDeg}};
    if (wander.ok()) {
      v["gt_wander_rms_mm"] = wander->rms_mm;
      v["gt_wander_max_mm"] = wander->max_mm;
    }
    truth["verification"] = v;
  }

  const bool cluttered = o.scene.kind == SceneKind::kCluttered;
  // Only cluttered datasets carry the key, so clean truth files stay byte-identical.
  if (cluttered) truth["scene"] = SceneJson(o.scene, cell);

  ordered_json robot;
  robot["model"] = cell.nominal_robot.name();
  robot["start_q_controller_deg"] = VectorJson(cell.start_q_controller * kRadToDeg);
  robot["start_base_from_flange"] = TransformJson(cell.start_base_from_flange);
  robot["kinematic_errors"] = o.kinematic_errors;
  if (o.kinematic_errors) {
    robot["kinematic_error_sigmas"] = {
        {"length_mm", o.kinematic_error_sizes.length_sigma_mm},
        {"twist_deg", o.kinematic_error_sizes.twist_sigma_rad * kRadToDeg},
        {"joint_zero_deg", o.kinematic_error_sizes.joint_zero_sigma_rad * kRadToDeg}};
  }
  ordered_json dh = ordered_json::array();
  for (const DhRow& row : dataset.gt_kinematic_errors.dh_delta) {
    dh.push_back({{"a_mm", row.a_mm},
                  {"alpha_deg", row.alpha_rad * kRadToDeg},
                  {"d_mm", row.d_mm},
                  {"theta_offset_deg", row.theta_offset_rad * kRadToDeg}});
  }
  robot["dh_delta"] = dh;
  robot["joint_zero_offset_controller_deg"] =
      VectorJson(dataset.gt_kinematic_errors.joint_zero_offset_controller_rad * kRadToDeg);
  truth["robot"] = robot;

  truth["noise"] = {{"image_read_noise_dn", o.render.read_noise_dn},
                    {"image_shot_noise", o.render.shot_noise},
                    {"electrons_per_dn", o.render.electrons_per_dn},
                    {"blur_sigma_px", o.render.blur_sigma_px},
                    {"robot_position_sigma_mm", o.repeatability.position_sigma_mm},
                    {"robot_rotation_sigma_deg", o.repeatability.rotation_sigma_rad * kRadToDeg}};
  truth["render"] = {{"background_dn", o.render.background_dn},
                     {"foreground_dn", o.render.foreground_dn},
                     {"supersample", o.render.supersample}};
  truth["trajectory"] = {{"num_translations", o.trajectory.num_translations},
                         {"translation_step_mm", o.trajectory.translation_step_mm},
                         {"num_orientations", o.trajectory.num_orientations},
                         {"tilt_deg", o.trajectory.tilt_rad * kRadToDeg},
                         {"image_margin_px", o.trajectory.image_margin_px},
                         {"max_facing_angle_deg", o.trajectory.max_facing_angle_rad * kRadToDeg}};

  ordered_json poses = ordered_json::array();
  for (const SimulatedPose& pose : dataset.poses) {
    ordered_json p{{"id", pose.id},
                   {"kind", PoseKindName(pose.kind)},
                   {"q_controller_deg", VectorJson(pose.q_controller * kRadToDeg)},
                   {"q_serial_rad", VectorJson(pose.q_serial)},
                   {"base_from_flange", TransformJson(pose.base_from_flange)},
                   {"gt_base_from_flange", TransformJson(pose.gt_base_from_flange)},
                   {"gt_tcp_in_sensor_mm", VectorJson(pose.gt_tcp_in_sensor)},
                   {"gt_uv_left_px", VectorJson(pose.gt_uv_left)},
                   {"gt_uv_right_px", VectorJson(pose.gt_uv_right)}};
    if (cell.markers.size() > 1) {
      // Only multi-target tools carry the key: for one target it would repeat gt_uv_*.
      ordered_json targets = ordered_json::array();
      for (const SimulatedTargetProjection& t : pose.gt_targets) {
        ordered_json target{{"id", t.id},
                            {"gt_center_in_sensor_mm", VectorJson(t.gt_center_in_sensor)}};
        if (!t.gt_normal_in_sensor.isZero()) {
          target["gt_normal_in_sensor"] = VectorJson(t.gt_normal_in_sensor);
        }
        target["gt_uv_left_px"] = VectorJson(t.gt_uv_left);
        target["gt_uv_right_px"] = VectorJson(t.gt_uv_right);
        targets.push_back(target);
      }
      p["gt_targets"] = targets;
    }
    if (cluttered) {
      p["scene"] = {{"cable", pose.scene_cable},
                    {"rim_glint", pose.scene_left.rim_glint    ? "left"
                                  : pose.scene_right.rim_glint ? "right"
                                                               : "none"},
                    {"occluded_fraction_left", pose.scene_left.occluded_fraction},
                    {"occluded_fraction_right", pose.scene_right.occluded_fraction},
                    {"items_left", SceneItemsJson(pose.scene_left.items)},
                    {"items_right", SceneItemsJson(pose.scene_right.items)}};
    }
    poses.push_back(p);
  }
  truth["poses"] = poses;
  return truth.dump(2) + "\n";
}

std::string FormatDatasetJson(const SimulatedDataset& dataset) {
  DatasetManifest manifest;
  manifest.source = "tcpcal simulate";
  manifest.rig_name = dataset.cell.rig.name;
  manifest.targets = dataset.cell.markers;
  manifest.declares_targets = true;
  for (const SimulatedPose& pose : dataset.poses) manifest.ids.push_back(pose.id);
  return FormatDatasetManifest(manifest);
}

void WriteDataset(const SimulatedDataset& dataset, const fs::path& dir) {
  for (const SimulatedPose& pose : dataset.poses) {
    TCPCAL_CHECK_MSG(!pose.left_image.empty() && !pose.right_image.empty(),
                     "pose " << pose.id << " has no images: simulate with render_images = true");
  }
  CheckWritableDatasetFolder(dir);
  CreateFolder(dir / "left");
  CreateFolder(dir / "right");
  std::set<std::string> images;
  for (const SimulatedPose& pose : dataset.poses) {
    WritePng(dir / "left" / ImageName(pose), pose.left_image);
    WritePng(dir / "right" / ImageName(pose), pose.right_image);
    images.insert(ImageName(pose));
  }
  RemoveStaleImages(dir / "left", images);
  RemoveStaleImages(dir / "right", images);
  SaveStereoRig(dataset.cell.rig, dir / "rig.yaml");
  WriteFileAtomically(dir / "poses.csv", FormatPosesCsv(dataset));
  WriteFileAtomically(dir / "observations.csv", FormatObservationsCsv(dataset));
  WriteFileAtomically(dir / "truth.json", FormatTruthJson(dataset));
  WriteFileAtomically(dir / "dataset.json", FormatDatasetJson(dataset));
}

}  // namespace tcpcal
