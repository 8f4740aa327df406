// The JSON spelling of the values tcpcal's files share (dataset.json, truth.json, the cell
// file): a vector is an array of numbers, a rotation the canonical unit quaternion
// "rotation_wxyz" (w >= 0), a transform {"rotation_wxyz", "translation_mm"} (docs/formats.md).
// One writer for each, so every file spells them alike.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <nlohmann/json_fwd.hpp>

#include "tcpcal/geometry/rigid3.h"

namespace tcpcal {

// [v0, v1, ...].
nlohmann::ordered_json VectorJson(const Eigen::VectorXd& v);

// [w, x, y, z] of the normalised quaternion, sign chosen so that w >= 0 (CanonicalQuaternion).
nlohmann::ordered_json QuaternionWxyzJson(const Eigen::Quaterniond& q);

// {"rotation_wxyz": [w, x, y, z], "translation_mm": [x, y, z]}.
nlohmann::ordered_json TransformJson(const Rigid3& t);

}  // namespace tcpcal
