#include "tcpcal/tool/pose_kind.h"

namespace tcpcal {

const char* PoseKindName(PoseKind kind) {
  switch (kind) {
    case PoseKind::kTranslation:
      return "translation";
    case PoseKind::kOrientation:
      return "orientation";
  }
  return "unknown";
}

std::optional<PoseKind> ParsePoseKind(std::string_view name) {
  if (name == "translation") return PoseKind::kTranslation;
  if (name == "orientation") return PoseKind::kOrientation;
  return std::nullopt;
}

}  // namespace tcpcal
