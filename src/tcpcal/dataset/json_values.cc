#include "tcpcal/dataset/json_values.h"

#include <algorithm>
#include <nlohmann/json.hpp>

#include "tcpcal/geometry/so3.h"
#include "tcpcal/util/input_error.h"

namespace tcpcal {
namespace {

// nlohmann's out_of_range 406 says "number overflow parsing '1e400'": the quoted literal.
std::string OverflowingNumber(const std::string& what) {
  const size_t open = what.find('\'');
  const size_t close = open == std::string::npos ? open : what.find('\'', open + 1);
  if (close == std::string::npos) return "";
  return what.substr(open + 1, close - open - 1);
}

template <typename Json>
Json ParseJsonTextAs(std::string_view text, const std::string& file) {
  try {
    return Json::parse(text);
  } catch (const nlohmann::json::out_of_range& e) {
    const std::string number = OverflowingNumber(e.what());
    const size_t at = number.empty() ? std::string_view::npos : text.find(number);
    const int line = at == std::string_view::npos
                         ? 0
                         : 1 + static_cast<int>(std::count(text.begin(), text.begin() + at, '\n'));
    ThrowInputError(file, line, "",
                    number.empty() ? std::string("not valid JSON: ") + e.what()
                                   : "the number " + number + " is beyond the range of a double");
  } catch (const nlohmann::json::exception& e) {
    throw InputError(file + ": not valid JSON: " + e.what());
  }
}

}  // namespace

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

nlohmann::json ParseJsonText(std::string_view text, const std::string& file) {
  return ParseJsonTextAs<nlohmann::json>(text, file);
}

nlohmann::ordered_json ParseOrderedJsonText(std::string_view text, const std::string& file) {
  return ParseJsonTextAs<nlohmann::ordered_json>(text, file);
}

}  // namespace tcpcal
