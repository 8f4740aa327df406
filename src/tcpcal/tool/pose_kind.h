// What a calibration pose was planned as: a pure translation of the start orientation (the
// paper's eqs. 4-5 need these) or a change of orientation (eq. 8). The `kind` column of
// poses.csv (docs/formats.md).
#pragma once

#include <optional>
#include <string_view>

namespace tcpcal {

enum class PoseKind { kTranslation, kOrientation };

// "translation" or "orientation", the `kind` column of poses.csv.
const char* PoseKindName(PoseKind kind);

// The kind a `kind` cell names; nullopt for any other text.
std::optional<PoseKind> ParsePoseKind(std::string_view name);

}  // namespace tcpcal
