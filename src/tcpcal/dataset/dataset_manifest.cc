#include "tcpcal/dataset/dataset_manifest.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "tcpcal/dataset/json_values.h"
#include "tcpcal/util/atomic_file.h"
#include "tcpcal/util/input_error.h"
#include "tcpcal/util/input_limits.h"

namespace tcpcal {
namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

TargetType ParseMarkerType(const std::string& name, const std::string& where) {
  if (name == "disk") return TargetType::kDisk;
  if (name == "sphere") return TargetType::kSphere;
  throw InputError(where + ": unknown marker type '" + name + "' (expected disk or sphere)");
}

Eigen::Vector3d Vector3(const nlohmann::json& value, const std::string& where) {
  if (!value.is_array() || value.size() != 3) throw InputError(where + ": expected 3 numbers");
  const auto c = value.get<std::vector<double>>();
  const Eigen::Vector3d v(c[0], c[1], c[2]);
  if (!v.allFinite()) throw InputError(where + ": expected finite numbers");
  for (int i = 0; i < 3; ++i) RequirePosition_mm(v[i], where, "");
  return v;
}

const nlohmann::json& RequiredKey(const nlohmann::json& object, const std::string& key,
                                  const std::string& where) {
  if (!object.contains(key)) throw InputError(where + ": missing key " + key);
  return object.at(key);
}

// One entry of `targets` (new_format) or of the legacy `markers`. where = "FILE: key targets[i]".
ToolTarget ParseTarget(const nlohmann::json& m, bool new_format, const std::string& where) {
  if (!m.is_object()) throw InputError(where + ": expected an object");
  ToolTarget target;
  if (new_format) {
    target.id = RequiredKey(m, "id", where).get<std::string>();
    if (target.id.empty()) throw InputError(where + ".id: must not be empty");
  }
  target.type = ParseMarkerType(RequiredKey(m, "type", where).get<std::string>(), where + ".type");
  target.diameter_mm = RequiredKey(m, "diameter_mm", where).get<double>();
  if (!(target.diameter_mm > 0.0) || !std::isfinite(target.diameter_mm)) {
    throw InputError(where + ".diameter_mm: must be positive, got " +
                     std::to_string(target.diameter_mm));
  }
  // A target is a marker on a tool: 1 m across is no marker, and the fits divide by it.
  RequireMagnitudeAtMost(target.diameter_mm, kMaxInputTargetDiameter_mm, "mm",
                         where + ".diameter_mm", "", "no tool carries a marker over 1 m across");
  if (target.diameter_mm < kMinInputTargetDiameter_mm) {
    throw InputError(where + ".diameter_mm: " + std::to_string(target.diameter_mm) +
                     " mm is below " + std::to_string(kMinInputTargetDiameter_mm) +
                     " mm: no camera of a robot cell resolves so small a marker (metres?)");
  }
  const std::string position_key = new_format ? "position_in_tool_mm" : "center_in_tool_mm";
  if (new_format || m.contains(position_key)) {
    target.p_in_tool = Vector3(RequiredKey(m, position_key, where), where + "." + position_key);
  }
  if (m.contains("normal_in_tool")) {
    const Eigen::Vector3d n = Vector3(m.at("normal_in_tool"), where + ".normal_in_tool");
    if (n.norm() < 1e-9) throw InputError(where + ".normal_in_tool: must not be zero");
    target.normal_in_tool = n.normalized();
  }
  return target;
}

}  // namespace

DatasetManifest ReadDatasetManifest(const fs::path& path) {
  if (!fs::exists(path)) return DatasetManifest();
  return ParseDatasetManifest(ReadFileToString(path), path.string());
}

DatasetManifest ParseDatasetManifest(std::string_view contents, const std::string& file) {
  DatasetManifest out;
  nlohmann::json j = ParseJsonText(contents, file);
  if (!j.is_object()) throw InputError(file + ": expected a JSON object");
  try {
    if (j.contains("version")) {
      const nlohmann::json& version = j.at("version");
      // As double: a 20-digit integer must be refused, not wrap around in an int.
      if (!version.is_number_integer() || version.get<double>() < 1) {
        throw InputError(file + ": key version: expected a whole number >= 1, got " +
                         version.dump());
      }
      if (version.get<double>() > kDatasetFormatVersion) {
        throw InputError(file + ": format version " + version.dump() + " is newer than this " +
                         "build of tcpcal reads (versions 1 to " +
                         std::to_string(kDatasetFormatVersion) +
                         "): a newer tcpcal wrote it; use that version");
      }
    }
    if (j.contains("source")) out.source = j.at("source").get<std::string>();
    if (j.contains("pose_frame")) out.pose_frame = j.at("pose_frame").get<std::string>();
    if (j.contains("rig")) out.rig_file = j.at("rig").get<std::string>();
    if (j.contains("rig_name")) out.rig_name = j.at("rig_name").get<std::string>();
    if (j.contains("ids")) out.ids = j.at("ids").get<std::vector<std::string>>();
    if (j.contains("pose_format")) out.pose_format = j.at("pose_format").get<std::string>();
    if (j.contains("poses")) out.poses_file = j.at("poses").get<std::string>();
    if (j.contains("targets") && j.contains("markers")) {
      throw InputError(file + ": keys targets and markers: give one (markers is the older name)");
    }
    if (j.contains("targets")) {
      const nlohmann::json& targets = j.at("targets");
      if (!targets.is_array() || targets.empty()) {
        throw InputError(file + ": key targets: expected a non-empty array");
      }
      out.targets.clear();
      for (size_t i = 0; i < targets.size(); ++i) {
        const std::string where = file + ": key targets[" + std::to_string(i) + "]";
        ToolTarget marker = ParseTarget(targets[i], /*new_format=*/true, where);
        for (const ToolTarget& previous : out.targets) {
          if (previous.id == marker.id) {
            throw InputError(where + ".id: duplicate id '" + marker.id + "'");
          }
        }
        out.targets.push_back(std::move(marker));
      }
      out.declares_targets = true;
    } else if (j.contains("markers")) {
      // The older key: its first marker is the TCP target, as before `targets` existed.
      const nlohmann::json& markers = j.at("markers");
      if (!markers.is_array() || markers.empty()) {
        throw InputError(file + ": key markers: expected a non-empty array");
      }
      out.targets = {ParseTarget(markers.at(0), /*new_format=*/false, file + ": key markers[0]")};
      if (markers.size() > 1) {
        out.notes.push_back("dataset.json: key markers: only the first of " +
                            std::to_string(markers.size()) +
                            " markers is used (declare several targets with the key targets)");
      }
      out.declares_targets = true;
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError(file + ": " + e.what());
  }
  return out;
}

ordered_json TargetsJson(const std::vector<ToolTarget>& targets) {
  ordered_json array = ordered_json::array();
  for (const ToolTarget& t : targets) {
    ordered_json j{{"id", t.id},
                   {"type", TargetTypeName(t.type)},
                   {"diameter_mm", t.diameter_mm},
                   {"position_in_tool_mm", VectorJson(t.p_in_tool)}};
    if (t.type == TargetType::kDisk)
      j["normal_in_tool"] = VectorJson(t.normal_in_tool.normalized());
    array.push_back(j);
  }
  return array;
}

std::string FormatDatasetManifest(const DatasetManifest& manifest) {
  ordered_json j;
  j["format"] = kDatasetFormatName;
  j["version"] = kDatasetFormatVersion;
  j["source"] = manifest.source;
  j["pose_format"] = manifest.pose_format;
  j["pose_frame"] = manifest.pose_frame;
  if (manifest.poses_file != "poses.csv") j["poses"] = manifest.poses_file;
  j["rig"] = manifest.rig_file;
  j["rig_name"] = manifest.rig_name;
  j["targets"] = TargetsJson(manifest.targets);
  j["ids"] = manifest.ids;
  return j.dump(2) + "\n";
}

void WriteDatasetManifest(const fs::path& path, const DatasetManifest& manifest) {
  WriteFileAtomically(path, FormatDatasetManifest(manifest));
}

}  // namespace tcpcal
