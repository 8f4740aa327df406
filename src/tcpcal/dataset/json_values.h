// The JSON spelling of the values tcpcal's files share (dataset.json, truth.json, the cell
// file): a vector is an array of numbers, a rotation the canonical unit quaternion
// "rotation_wxyz" (w >= 0), a transform {"rotation_wxyz", "translation_mm"} (docs/formats.md).
// One writer for each, so every file spells them alike; and the one JSON text reader of them.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <string_view>

#include "tcpcal/geometry/rigid3.h"

namespace tcpcal {

// [v0, v1, ...].
nlohmann::ordered_json VectorJson(const Eigen::VectorXd& v);

// [w, x, y, z] of the normalised quaternion, sign chosen so that w >= 0 (CanonicalQuaternion).
nlohmann::ordered_json QuaternionWxyzJson(const Eigen::Quaterniond& q);

// {"rotation_wxyz": [w, x, y, z], "translation_mm": [x, y, z]}.
nlohmann::ordered_json TransformJson(const Rigid3& t);

// The JSON value of `text`; `file` names it in every message. Throws InputError "FILE: not
// valid JSON: ..." (nlohmann's message, with the line and column), and "FILE:LINE: the number
// 1e400 is beyond the range of a double" for a number that overflows, which nlohmann throws as
// out_of_range without a position (the line is that of the number's first occurrence).
nlohmann::json ParseJsonText(std::string_view text, const std::string& file);
nlohmann::ordered_json ParseOrderedJsonText(std::string_view text, const std::string& file);

}  // namespace tcpcal
