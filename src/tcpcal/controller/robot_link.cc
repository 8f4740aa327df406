#include "tcpcal/controller/robot_link.h"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "tcpcal/util/check.h"
#include "tcpcal/util/input_error.h"
#include "tcpcal/util/number_format.h"

namespace tcpcal {
namespace {

std::vector<std::string_view> Split(std::string_view line, bool commas) {
  std::vector<std::string_view> out;
  size_t i = 0;
  auto separator = [&](char c) { return c == ' ' || c == '\t' || (commas && c == ','); };
  while (i < line.size()) {
    while (i < line.size() && separator(line[i])) ++i;
    size_t j = i;
    while (j < line.size() && !separator(line[j])) ++j;
    if (j > i) out.push_back(line.substr(i, j - i));
    i = j;
  }
  return out;
}

bool ParseInt(std::string_view text, int* value) {
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), *value);
  return error == std::errc() && end == text.data() + text.size();
}

bool ParseDouble(std::string_view text, double* value) {
  const std::string s(text);
  char* end = nullptr;
  errno = 0;
  *value = std::strtod(s.c_str(), &end);
  return !s.empty() && end == s.c_str() + s.size() && errno == 0 && std::isfinite(*value);
}

}  // namespace

std::string FormatRobotLinkHello(int num_poses, PoseConvention convention) {
  TCPCAL_CHECK_MSG(num_poses > 0, "num_poses=" << num_poses);
  return "HELLO " + std::to_string(num_poses) + " " + PoseConventionName(convention) + "\n";
}

std::string FormatRobotLinkPose(int index, const std::string& id, const Rigid3& base_from_flange,
                                PoseConvention convention) {
  TCPCAL_CHECK_MSG(convention == PoseConvention::kAbb || convention == PoseConvention::kUr,
                   "the robot link speaks abb and ur, not " << PoseConventionName(convention));
  const std::vector<double> n = ToVendorPoseNumbers(base_from_flange, convention);
  std::string line = "POSE " + std::to_string(index) + " " + id + " ";
  if (convention == PoseConvention::kAbb) {
    for (int i = 0; i < 3; ++i) line += FormatFixedAsPrintf(n[i], kRobotLinkPositionDecimals) + " ";
    for (int i = 3; i < 7; ++i) {
      line += FormatFixedAsPrintf(n[i], kRobotLinkQuaternionDecimals) + (i < 6 ? " " : "");
    }
  } else {
    line += "p[";
    for (int i = 0; i < 6; ++i) line += FormatFixedAsPrintf(n[i], 6) + (i < 5 ? ", " : "]");
  }
  return line + "\n";
}

StatusOr<RobotLinkRequest> ParseRobotLinkRequest(std::string_view line, PoseConvention convention) {
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  const std::vector<std::string_view> head = Split(line, false);
  if (head.empty()) return InvalidArgument("empty line (expected HELLO, POSE or DONE)");
  RobotLinkRequest r;
  const std::string_view keyword = head[0];
  if (keyword == "DONE") {
    if (head.size() != 1) return InvalidArgument("DONE takes no fields");
    r.kind = RobotLinkRequest::Kind::kDone;
    return r;
  }
  if (keyword == "HELLO") {
    if (head.size() != 3) return InvalidArgument("HELLO: expected HELLO <n> <abb|ur>");
    r.kind = RobotLinkRequest::Kind::kHello;
    if (!ParseInt(head[1], &r.num_poses) || r.num_poses < 1) {
      return InvalidArgument("HELLO: pose count '" + std::string(head[1]) + "' is not >= 1");
    }
    if (head[2] == "abb") {
      r.convention = PoseConvention::kAbb;
    } else if (head[2] == "ur") {
      r.convention = PoseConvention::kUr;
    } else {
      return InvalidArgument("HELLO: convention '" + std::string(head[2]) +
                             "' (expected abb or ur)");
    }
    return r;
  }
  if (keyword != "POSE") {
    return InvalidArgument("unknown request '" + std::string(keyword.substr(0, 20)) +
                           "' (expected HELLO, POSE or DONE)");
  }
  r.kind = RobotLinkRequest::Kind::kPose;
  if (head.size() < 3) return InvalidArgument("POSE: expected POSE <index> <id> <pose>");
  if (!ParseInt(head[1], &r.index) || r.index < 1) {
    return InvalidArgument("POSE: index '" + std::string(head[1].substr(0, 20)) +
                           "' is not an integer >= 1");
  }
  r.id = std::string(head[2]);
  // The pose: everything after the id, with UR's "p[...]" wrapper removed.
  const size_t start = head[2].data() + head[2].size() - line.data();
  std::string numbers(line.substr(start));
  for (char& c : numbers) {
    if (c == '[' || c == ']') c = ' ';
  }
  const size_t p = numbers.find_first_not_of(' ');
  if (p != std::string::npos && numbers[p] == 'p') numbers[p] = ' ';
  const std::vector<std::string_view> fields = Split(numbers, true);
  const std::vector<std::string>& names = VendorPoseFieldNames(convention);
  if (fields.size() != names.size()) {
    std::string expected;
    for (const std::string& n : names) expected += (expected.empty() ? "" : " ") + n;
    return InvalidArgument("POSE: expected " + std::to_string(names.size()) + " numbers (" +
                           PoseConventionName(convention) + ": " + expected + "), got " +
                           std::to_string(fields.size()));
  }
  std::vector<double> values(fields.size());
  for (size_t i = 0; i < fields.size(); ++i) {
    if (!ParseDouble(fields[i], &values[i])) {
      return InvalidArgument("POSE: field " + names[i] + ": '" +
                             std::string(fields[i].substr(0, 20)) + "' is not a number");
    }
  }
  try {
    r.base_from_flange = FromVendorPoseNumbers(convention, values, "POSE");
  } catch (const InputError& e) {
    return InvalidArgument(e.what());
  }
  return r;
}

}  // namespace tcpcal
