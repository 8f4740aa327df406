#include "tcpcal/dataset/pose_file.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <map>

#include "tcpcal/dataset/pose_reading.h"
#include "tcpcal/util/atomic_file.h"
#include "tcpcal/util/check.h"
#include "tcpcal/util/input_error.h"
#include "tcpcal/util/text.h"
#include "tcpcal/util/units.h"

namespace tcpcal {
namespace {

std::string Quote(std::string_view s) {
  constexpr size_t kMax = 60;
  return "'" + std::string(s.substr(0, kMax)) + (s.size() > kMax ? "...'" : "'");
}

double ParseCellNumber(std::string_view cell, const std::string& file, int line,
                       const std::string& column) {
  std::string_view digits = cell;
  if (!digits.empty() && digits.front() == '+') digits.remove_prefix(1);
  double value = 0.0;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  if (cell.empty()) ThrowInputError(file, line, column, "empty cell, expected a number");
  if (digits.empty() || ec != std::errc() || end != digits.data() + digits.size()) {
    ThrowInputError(file, line, column, "not a number " + Quote(cell));
  }
  if (!std::isfinite(value)) ThrowInputError(file, line, column, "not a finite number");
  return value;
}

// Ids name image files (left/<id>.png), so they must be safe as file names everywhere.
void CheckId(std::string_view id, const std::string& file, int line) {
  if (id.empty()) ThrowInputError(file, line, "id", "empty id");
  const bool ok = std::all_of(id.begin(), id.end(), [](char ch) {
    return std::isalnum(static_cast<unsigned char>(ch)) != 0 || ch == '_' || ch == '-' || ch == '.';
  });
  if (!ok || id.front() == '.') {
    ThrowInputError(file, line, "id",
                    "id " + Quote(id) +
                        " must be letters, digits, '_', '-' or '.' (not first): it names the "
                        "pose's image files");
  }
}

std::optional<PoseKind> ParseKind(std::string_view cell, const std::string& file, int line) {
  const std::string kind = ToLower(cell);
  if (kind.empty() || kind == "unspecified") return std::nullopt;
  if (kind == PoseKindName(PoseKind::kTranslation)) return PoseKind::kTranslation;
  if (kind == PoseKindName(PoseKind::kOrientation)) return PoseKind::kOrientation;
  ThrowInputError(file, line, "kind",
                  "unknown kind " + Quote(cell) + " (expected translation, orientation or empty)");
}

// The canonical names, their layouts and conventions.
struct FormatName {
  const char* name;
  PoseFileFormat format;
};

const std::vector<FormatName>& FormatNames() {
  using L = PoseFileFormat::Layout;
  static const std::vector<FormatName> kNames = {
      {"abb", {L::kCsv, PoseConvention::kAbb}},
      {"kuka", {L::kCsv, PoseConvention::kKuka}},
      {"fanuc", {L::kCsv, PoseConvention::kFanuc}},
      {"yaskawa", {L::kCsv, PoseConvention::kYaskawa}},
      {"ur", {L::kCsv, PoseConvention::kUr}},
      {"joints", {L::kJoints, PoseConvention::kAbb}},
      {"abb-text", {L::kText, PoseConvention::kAbb}},
      {"kuka-text", {L::kText, PoseConvention::kKuka}},
      {"fanuc-text", {L::kText, PoseConvention::kFanuc}},
      {"yaskawa-text", {L::kText, PoseConvention::kYaskawa}},
      {"ur-text", {L::kText, PoseConvention::kUr}},
      {"abb-xyzw", {L::kCsv, PoseConvention::kAbb, true}},
  };
  return kNames;
}

// The unit suffix of each CSV column of a convention (after the field's lower-case name).
std::vector<std::string> CsvColumnsFor(PoseConvention convention) {
  const std::vector<std::string>& fields = VendorPoseFieldNames(convention);
  std::vector<std::string> columns = {"id"};
  for (size_t i = 0; i < fields.size(); ++i) {
    std::string name = ToLower(fields[i]);
    switch (convention) {
      case PoseConvention::kAbb:
        if (i < 3) name += "_mm";  // q1..q4 carry no unit
        break;
      case PoseConvention::kUr:
        name += i < 3 ? "_m" : "_rad";
        break;
      default:
        name += i < 3 ? "_mm" : "_deg";
    }
    columns.push_back(name);
  }
  return columns;
}

// A column name that differs from an expected one only in its unit suffix: a unit slip worth
// naming ("x_mm" where UR wants "x_m").
std::optional<std::string> SameFieldOtherUnit(const std::string& column,
                                              const std::vector<std::string>& expected) {
  const size_t underscore = column.rfind('_');
  if (underscore == std::string::npos) return std::nullopt;
  const std::string stem = column.substr(0, underscore);
  for (const std::string& want : expected) {
    const size_t u = want.rfind('_');
    if (u != std::string::npos && want.substr(0, u) == stem) return want;
  }
  return std::nullopt;
}

bool IsSkippedCsvLine(std::string_view line) {
  const std::string_view t = Trim(line);
  return t.empty() || t.front() == '#';
}

std::vector<RobotPose> ParseCsv(std::string_view contents, const PoseFileFormat& format,
                                const std::string& file, const PoseFileOptions& options) {
  const bool joints = format.layout == PoseFileFormat::Layout::kJoints;
  if (joints && options.robot == nullptr) {
    ThrowInputError(file, 0, "",
                    "pose format joints needs a robot model (such as irb2400) to turn joint angles "
                    "into flange poses");
  }
  const std::vector<std::string> expected = PoseCsvColumns(format);
  const std::vector<std::string_view> lines = SplitLines(contents);

  size_t header_index = 0;
  while (header_index < lines.size() && IsSkippedCsvLine(lines[header_index])) ++header_index;
  if (header_index == lines.size()) ThrowInputError(file, 0, "", "empty file: no header, no poses");
  const int header_line = static_cast<int>(header_index) + 1;
  const std::string expected_header = [&] {
    std::string h;
    for (const std::string& c : expected) h += (h.empty() ? "" : ",") + c;
    return h + "[,kind]";
  }();

  // Column index of every expected name, and of kind.
  std::map<std::string, size_t> column_of;
  const std::vector<std::string_view> header = SplitCells(lines[header_index]);
  for (size_t i = 0; i < header.size(); ++i) {
    const std::string name = ToLower(header[i]);
    const bool known =
        name == "kind" || std::find(expected.begin(), expected.end(), name) != expected.end();
    if (!known) {
      std::string what = "unknown column " + Quote(header[i]);
      if (std::optional<std::string> other = SameFieldOtherUnit(name, expected)) {
        what += ": pose format " + PoseFileFormatName(format) + " has " + *other;
        if (format.convention == PoseConvention::kUr && !joints) {
          what += " (UR poses are in metres and radians)";
        }
      }
      ThrowInputError(file, header_line, name, what + "; expected header " + expected_header);
    }
    if (column_of.count(name) != 0) ThrowInputError(file, header_line, name, "column given twice");
    column_of[name] = i;
  }
  for (const std::string& name : expected) {
    if (column_of.count(name) == 0) {
      ThrowInputError(file, header_line, name,
                      "missing column (pose format " + PoseFileFormatName(format) +
                          ", expected header " + expected_header + ")");
    }
  }

  std::vector<RobotPose> poses;
  std::map<std::string, int> line_of_id;
  for (size_t index = header_index + 1; index < lines.size(); ++index) {
    if (IsSkippedCsvLine(lines[index])) continue;
    const int line = static_cast<int>(index) + 1;
    const std::vector<std::string_view> cells = SplitCells(lines[index]);
    if (cells.size() != header.size()) {
      ThrowInputError(file, line, "",
                      "row has " + std::to_string(cells.size()) + " cells, the header " +
                          std::to_string(header.size()));
    }
    RobotPose pose;
    pose.line = line;
    pose.id = std::string(cells[column_of.at("id")]);
    CheckId(pose.id, file, line);
    if (auto [it, inserted] = line_of_id.emplace(pose.id, line); !inserted) {
      ThrowInputError(
          file, line, "id",
          "duplicate id " + Quote(pose.id) + " (first on line " + std::to_string(it->second) + ")");
    }
    std::vector<double> numbers;
    for (size_t k = 1; k < expected.size(); ++k) {
      numbers.push_back(ParseCellNumber(cells[column_of.at(expected[k])], file, line, expected[k]));
    }
    if (column_of.count("kind") != 0)
      pose.kind = ParseKind(cells[column_of.at("kind")], file, line);

    if (joints) {
      const SerialChain& robot = *options.robot;
      Joints q_controller_deg;
      for (int k = 0; k < kNumJoints; ++k) {
        q_controller_deg[k] = numbers[k];
        const JointLimit& limit = robot.params().controller_limits[k];
        const double q_rad = numbers[k] * kDegToRad;
        if (q_rad < limit.min_rad - kJointLimitSlackRad ||
            q_rad > limit.max_rad + kJointLimitSlackRad) {
          char buffer[200];
          std::snprintf(buffer, sizeof(buffer),
                        "%g deg is outside the %s's controller limits [%.1f, %.1f] deg "
                        "(joint values in degrees, as the pendant shows them)",
                        numbers[k], robot.name().c_str(), limit.min_rad * kRadToDeg,
                        limit.max_rad * kRadToDeg);
          ThrowInputError(file, line, expected[k + 1], buffer);
        }
      }
      pose.q_controller_deg = q_controller_deg;
      pose.base_from_flange =
          robot.BaseFromFlange(robot.SerialFromControllerJoints(q_controller_deg * kDegToRad));
    } else {
      pose.base_from_flange =
          FromVendorPoseNumbers(format.convention, numbers, InputLocation(file, line, ""));
      if (format.quaternion_xyzw)
        pose.base_from_flange = QuaternionReadAsXyzw(pose.base_from_flange);
    }
    poses.push_back(std::move(pose));
  }
  if (poses.empty()) ThrowInputError(file, 0, "", "no poses after the header");
  return poses;
}

// --------------------------------------------------------------------------------------------
// Controller text

char CommentChar(PoseConvention convention) {
  switch (convention) {
    case PoseConvention::kKuka:
      return ';';
    case PoseConvention::kUr:
      return '#';
    default:
      return '!';  // RAPID, and Fanuc TP comments
  }
}

// The variable a statement declares or assigns ("CONST robtarget p10 := [...]" -> "p10",
// "DECL E6POS XP1={...}" -> "XP1", "home = p[...]" -> "home"); empty when there is none or
// when it is no plain identifier (TOOL_DATA[1]=...).
std::string DeclaredName(std::string_view statement, PoseConvention convention) {
  const size_t literal = statement.find_first_of(convention == PoseConvention::kKuka ? "{" : "[");
  const std::string_view head = statement.substr(0, literal);
  size_t assign = std::string_view::npos;
  if (convention == PoseConvention::kAbb) {
    assign = head.find(":=");
  } else if (convention == PoseConvention::kKuka || convention == PoseConvention::kUr) {
    assign = head.find('=');
  }
  if (assign == std::string_view::npos) return "";
  const std::string_view before = Trim(head.substr(0, assign));
  size_t start = before.size();
  while (start > 0 && (std::isalnum(static_cast<unsigned char>(before[start - 1])) != 0 ||
                       before[start - 1] == '_')) {
    --start;
  }
  if (start == before.size()) return "";
  if (start > 0 && !std::isspace(static_cast<unsigned char>(before[start - 1]))) return "";
  return std::string(before.substr(start));
}

std::vector<RobotPose> ParseText(std::string_view contents, PoseConvention convention,
                                 const std::string& file) {
  const char comment = CommentChar(convention);
  const char open = convention == PoseConvention::kKuka ? '{' : '[';
  const char close = convention == PoseConvention::kKuka ? '}' : ']';
  const std::vector<std::string_view> lines = SplitLines(contents);

  std::vector<RobotPose> poses;
  std::map<std::string, int> line_of_id;
  std::string statement;
  int first_line = 0;
  int depth = 0;
  auto finish = [&]() {
    RobotPose pose;
    pose.line = first_line;
    pose.base_from_flange =
        ParseVendorPose(convention, statement, InputLocation(file, first_line, ""));
    pose.id = DeclaredName(statement, convention);
    if (pose.id.empty()) pose.id = std::to_string(first_line);
    CheckId(pose.id, file, first_line);
    if (auto [it, inserted] = line_of_id.emplace(pose.id, first_line); !inserted) {
      ThrowInputError(
          file, first_line, "id",
          "duplicate id " + Quote(pose.id) + " (first on line " + std::to_string(it->second) + ")");
    }
    poses.push_back(std::move(pose));
    statement.clear();
  };
  for (size_t index = 0; index < lines.size(); ++index) {
    const int line = static_cast<int>(index) + 1;
    std::string_view text = lines[index];
    if (const size_t at = text.find(comment); at != std::string_view::npos) {
      text = text.substr(0, at);
    }
    text = Trim(text);
    if (text.empty()) continue;
    if (statement.empty()) first_line = line;
    statement += (statement.empty() ? "" : " ") + std::string(text);
    for (char ch : text) {
      if (ch == open) ++depth;
      if (ch == close) --depth;
      if (depth < 0) {
        ThrowInputError(file, line, "",
                        std::string("unbalanced '") + close + "' in " + Quote(statement));
      }
    }
    // A statement spans lines while a bracket is open (RAPID declarations are often wrapped).
    if (depth == 0) finish();
  }
  if (!statement.empty()) {
    ThrowInputError(file, first_line, "",
                    std::string("unclosed '") + open + "' in " + Quote(statement) +
                        " (the file ends inside this statement)");
  }
  if (poses.empty()) ThrowInputError(file, 0, "", "no poses in the file");
  return poses;
}

std::string FormatFixed6(double value) {
  char buffer[400];
  std::snprintf(buffer, sizeof(buffer), "%.6f", value);
  std::string out(buffer);
  // As FormatVendorPose: a value that rounds to zero from below is not "-0.000000".
  if (out.front() == '-' && out.find_first_not_of("-0.") == std::string::npos) out.erase(0, 1);
  return out;
}

}  // namespace

PoseFileFormat ParsePoseFileFormat(std::string_view name, const std::string& context) {
  std::string key = ToLower(Trim(name));
  if (key == "rapid") key = "abb-text";
  if (key == "krl") key = "kuka-text";
  if (key == "urscript") key = "ur-text";
  for (const FormatName& entry : FormatNames()) {
    if (key == entry.name) return entry.format;
  }
  std::string known;
  for (const std::string& n : PoseFileFormatNames()) known += (known.empty() ? "" : ", ") + n;
  ThrowInputError(context, 0, "",
                  "unknown pose format " + Quote(name) + " (expected " + known +
                      "; aliases rapid, krl, urscript)");
}

std::string PoseFileFormatName(const PoseFileFormat& format) {
  for (const FormatName& entry : FormatNames()) {
    if (entry.format.layout == format.layout &&
        entry.format.quaternion_xyzw == format.quaternion_xyzw &&
        (format.layout == PoseFileFormat::Layout::kJoints ||
         entry.format.convention == format.convention)) {
      return entry.name;
    }
  }
  TCPCAL_CHECK_MSG(false, "unnamed pose file format");
  return "";
}

std::vector<std::string> PoseFileFormatNames() {
  std::vector<std::string> names;
  for (const FormatName& entry : FormatNames()) names.push_back(entry.name);
  return names;
}

std::vector<std::string> PoseCsvColumns(const PoseFileFormat& format) {
  TCPCAL_CHECK_MSG(format.layout != PoseFileFormat::Layout::kText, "text formats have no columns");
  if (format.layout == PoseFileFormat::Layout::kJoints) {
    std::vector<std::string> columns = {"id"};
    for (int k = 1; k <= kNumJoints; ++k) columns.push_back("j" + std::to_string(k) + "_deg");
    return columns;
  }
  return CsvColumnsFor(format.convention);
}

std::vector<RobotPose> ParsePoseFile(std::string_view contents, const PoseFileFormat& format,
                                     const std::string& file, const PoseFileOptions& options) {
  if (format.layout == PoseFileFormat::Layout::kText) {
    return ParseText(contents, format.convention, file);
  }
  return ParseCsv(contents, format, file, options);
}

std::vector<RobotPose> ReadPoseFile(const std::filesystem::path& path, const PoseFileFormat& format,
                                    const PoseFileOptions& options) {
  return ParsePoseFile(ReadFileToString(path), format, path.string(), options);
}

Rigid3 ParsePoseString(std::string_view text, const PoseFileFormat& format,
                       const std::string& context, const PoseFileOptions& options) {
  if (format.layout != PoseFileFormat::Layout::kJoints) {
    const Rigid3 pose = ParseVendorPose(format.convention, text, context);
    return format.quaternion_xyzw ? QuaternionReadAsXyzw(pose) : pose;
  }
  if (options.robot == nullptr) ThrowInputError(context, 0, "", "joint angles need a robot model");
  // A newline would start a second row of the one-row file below.
  if (text.find_first_of("\r\n") != std::string_view::npos) {
    ThrowInputError(context, 0, "", "expected one line of six joint angles");
  }
  std::string csv = "id,";
  for (const std::string& c : PoseCsvColumns(format)) {
    if (c != "id") csv += c + (c == "j6_deg" ? "\n" : ",");
  }
  csv += "start," + std::string(text) + "\n";
  return ParsePoseFile(csv, format, context, options).front().base_from_flange;
}

std::string FormatPoseCsv(const std::vector<RobotPose>& poses, PoseConvention convention) {
  const std::vector<std::string> columns = CsvColumnsFor(convention);
  const bool euler = convention == PoseConvention::kKuka || convention == PoseConvention::kFanuc ||
                     convention == PoseConvention::kYaskawa;
  const bool with_kind = std::any_of(poses.begin(), poses.end(),
                                     [](const RobotPose& p) { return p.kind.has_value(); });
  std::string out;
  for (const std::string& c : columns) out += (out.empty() ? "" : ",") + c;
  out += with_kind ? ",kind\n" : "\n";
  for (const RobotPose& pose : poses) {
    out += pose.id;
    const std::vector<double> numbers = ToVendorPoseNumbers(pose.base_from_flange, convention);
    for (size_t i = 0; i < numbers.size(); ++i) {
      std::string cell = FormatFixed6(numbers[i]);
      // As FormatVendorPose: a half turn that rounding put just above -180 deg prints as 180.
      if (euler && i >= 3 && cell == "-180.000000") cell = "180.000000";
      out += "," + cell;
    }
    if (with_kind) out += std::string(",") + (pose.kind ? PoseKindName(*pose.kind) : "");
    out += "\n";
  }
  return out;
}

}  // namespace tcpcal
