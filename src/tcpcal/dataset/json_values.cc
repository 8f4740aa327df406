#include "tcpcal/dataset/json_values.h"

#include <nlohmann/json.hpp>

#include "tcpcal/geometry/so3.h"

namespace tcpcal {

nlohmann::ordered_json VectorJson(const Eigen::VectorXd& v) {
  nlohmann::ordered_json array = nlohmann::ordered_json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) array.push_back(v[i]);
  return array;
}

nlohmann::ordered_json QuaternionWxyzJson(const Eigen::Quaterniond& q) {
  const Eigen::Quaterniond c = CanonicalQuaternion(q.normalized());
  return nlohmann::ordered_json::array({c.w(), c.x(), c.y(), c.z()});
}

nlohmann::ordered_json TransformJson(const Rigid3& t) {
  return nlohmann::ordered_json{{"rotation_wxyz", QuaternionWxyzJson(t.rotation)},
                                {"translation_mm", VectorJson(t.translation)}};
}

}  // namespace tcpcal
