#include "tcpcal/controller/vendor_pose.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <optional>

#include "tcpcal/geometry/euler.h"
#include "tcpcal/geometry/so3.h"
#include "tcpcal/util/check.h"
#include "tcpcal/util/input_error.h"
#include "tcpcal/util/input_limits.h"
#include "tcpcal/util/text.h"

namespace tcpcal {
namespace {

// Either sign of a quaternion is the same rotation; below this |w| the sign of w is rounding, so
// the vector part decides (ABB canonical form).
constexpr double kAbbHalfTurnTolerance = 1e-9;
// Deeper bracket nesting than any RAPID data type uses is malformed input, not data.
constexpr int kMaxAbbNesting = 8;

// ---------------------------------------------------------------------------------------------
// Errors

std::string Excerpt(std::string_view text) {
  constexpr size_t kMax = 60;
  std::string out(text.substr(0, kMax));
  for (char& ch : out) {
    if (ch == '\n' || ch == '\r' || ch == '\t') ch = ' ';
  }
  if (text.size() > kMax) out += "...";
  return "'" + out + "'";
}

// Every parse error reads "<context>: <Vendor> pose: [field F: ]what".
class ErrorSink {
 public:
  ErrorSink(const std::string& context, PoseConvention convention)
      : context_(context), convention_(convention) {}

  [[noreturn]] void Fail(const std::string& field, const std::string& what) const {
    std::string message;
    if (!context_.empty()) message += context_ + ": ";
    message += std::string(PoseConventionDisplayName(convention_)) + " pose: ";
    if (!field.empty()) message += "field " + field + ": ";
    throw InputError(message + what);
  }
  [[noreturn]] void Fail(const std::string& what) const { Fail("", what); }

 private:
  const std::string& context_;
  PoseConvention convention_;
};

bool EqualsIgnoreCase(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) ==
                  std::tolower(static_cast<unsigned char>(y));
         });
}

bool IsSpace(char ch) { return std::isspace(static_cast<unsigned char>(ch)) != 0; }
bool IsAlpha(char ch) { return std::isalpha(static_cast<unsigned char>(ch)) != 0; }
bool IsIdentChar(char ch) {
  return std::isalnum(static_cast<unsigned char>(ch)) != 0 || ch == '_' || ch == '$';
}
// Characters a number token may contain: a run of these is one token, so "1.0.0" or "12abc"
// is reported whole instead of being read as "1.0" followed by junk.
bool IsNumberChar(char ch) {
  return std::isalnum(static_cast<unsigned char>(ch)) != 0 || ch == '.' || ch == '+' || ch == '-' ||
         ch == '_';
}

// Text up to the first `comment` character (robot languages' line comments).
std::string_view StripComment(std::string_view s, char comment) {
  const size_t at = s.find(comment);
  return at == std::string_view::npos ? s : s.substr(0, at);
}

// A decimal number with optional sign and exponent, all of `token`, finite.
double ParseNumber(std::string_view token, const std::string& field, const ErrorSink& errors) {
  if (token.empty()) errors.Fail(field, "missing number");
  std::string_view digits = token;
  // from_chars takes no '+', but people and some controllers write one.
  if (digits.front() == '+') digits.remove_prefix(1);
  double value = 0.0;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  if (digits.empty() || ec != std::errc() || end != digits.data() + digits.size()) {
    errors.Fail(field, "not a number " + Excerpt(token));
  }
  // from_chars reads "inf" and "nan" too.
  if (!std::isfinite(value)) errors.Fail(field, "not a finite number " + Excerpt(token));
  return value;
}

// A position in a text, skipping white space before every token.
class Cursor {
 public:
  Cursor(std::string_view text, const ErrorSink& errors) : text_(text), errors_(errors) {}

  void SkipSpace() {
    while (pos_ < text_.size() && IsSpace(text_[pos_])) ++pos_;
  }
  bool AtEnd() {
    SkipSpace();
    return pos_ >= text_.size();
  }
  char Peek() {
    SkipSpace();
    return pos_ < text_.size() ? text_[pos_] : '\0';
  }
  bool TryConsume(char ch) {
    if (Peek() != ch) return false;
    ++pos_;
    return true;
  }
  void Expect(char ch, const std::string& where) {
    if (!TryConsume(ch)) {
      errors_.Fail("expected '" + std::string(1, ch) + "' " + where + ", found " + Found());
    }
  }
  // A maximal run of characters satisfying `pred` (empty if none).
  template <typename Pred>
  std::string_view Run(Pred pred) {
    SkipSpace();
    const size_t start = pos_;
    while (pos_ < text_.size() && pred(text_[pos_])) ++pos_;
    return text_.substr(start, pos_ - start);
  }
  std::string_view NumberToken() { return Run(IsNumberChar); }
  std::string_view Identifier() { return Run(IsIdentChar); }
  std::string_view Letters() { return Run(IsAlpha); }
  // "'x...' at column 7", or "the end of the text".
  std::string Found() {
    SkipSpace();
    if (pos_ >= text_.size()) return "the end of the text";
    return Excerpt(text_.substr(pos_, 12)) + " at column " + std::to_string(pos_ + 1);
  }
  std::string_view Rest() {
    SkipSpace();
    return text_.substr(pos_);
  }

 private:
  std::string_view text_;
  const ErrorSink& errors_;
  size_t pos_ = 0;
};

std::string FormatFixed6(double value) {
  TCPCAL_CHECK_MSG(std::isfinite(value), "formatting a non-finite pose number " << value);
  char buffer[400];  // %.6f of the largest double is 316 characters
  std::snprintf(buffer, sizeof(buffer), "%.6f", value);
  std::string out(buffer);
  // Rounds to zero from below: "-0.000000" would read as a sign that is not there.
  if (out.front() == '-' && out.find_first_not_of("-0.") == std::string::npos) out.erase(0, 1);
  return out;
}

std::string JoinFields(PoseConvention convention, size_t from, size_t to) {
  const std::vector<std::string>& names = VendorPoseFieldNames(convention);
  std::string out;
  for (size_t i = from; i < to; ++i) out += (i > from ? ", " : "") + names[i];
  return out;
}

// ---------------------------------------------------------------------------------------------
// Canonical rotations

Eigen::Quaterniond CanonicalAbbQuaternion(const Eigen::Quaterniond& q_in) {
  Eigen::Quaterniond q = q_in.normalized();
  bool flip = q.w() < 0.0;
  if (std::abs(q.w()) <= kAbbHalfTurnTolerance) {
    for (int i = 0; i < 3; ++i) {
      if (std::abs(q.vec()[i]) > kAbbHalfTurnTolerance) {
        flip = q.vec()[i] < 0.0;
        break;
      }
    }
  }
  if (flip) q.coeffs() = -q.coeffs();
  return q;
}

Eigen::Vector3d CanonicalUrRotationVector(const Eigen::Quaterniond& q) {
  Eigen::Vector3d rvec = RotationVectorFromQuaternion(q);
  // v and -v at |v| = pi are the same half turn; near it they differ by 2 |pi - |v||, which is
  // below anything UR's six printed decimals can show, and picking one makes the text unique.
  if (std::abs(rvec.norm() - std::numbers::pi) <= kUrHalfTurnTolerance) {
    for (int i = 0; i < 3; ++i) {
      if (std::abs(rvec[i]) > kUrHalfTurnTolerance) {
        if (rvec[i] < 0.0) rvec = -rvec;
        break;
      }
    }
  }
  return rvec;
}

// (a, b, c) of R = Rz(a) Ry(b) Rx(c) from a vendor's three angles, and back.
Eigen::Vector3d ZyxFromVendorAngles(PoseConvention convention, const Eigen::Vector3d& angles) {
  // KUKA writes (a, b, c) = (A, B, C); Fanuc (W, P, R) and Yaskawa (Rx, Ry, Rz) are (c, b, a).
  return convention == PoseConvention::kKuka ? angles
                                             : Eigen::Vector3d(angles[2], angles[1], angles[0]);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Names

const char* PoseConventionName(PoseConvention convention) {
  switch (convention) {
    case PoseConvention::kAbb:
      return "abb";
    case PoseConvention::kKuka:
      return "kuka";
    case PoseConvention::kFanuc:
      return "fanuc";
    case PoseConvention::kYaskawa:
      return "yaskawa";
    case PoseConvention::kUr:
      return "ur";
  }
  TCPCAL_CHECK_MSG(false, "bad PoseConvention " << static_cast<int>(convention));
  return "";
}

const char* PoseConventionDisplayName(PoseConvention convention) {
  switch (convention) {
    case PoseConvention::kAbb:
      return "ABB";
    case PoseConvention::kKuka:
      return "KUKA";
    case PoseConvention::kFanuc:
      return "Fanuc";
    case PoseConvention::kYaskawa:
      return "Yaskawa";
    case PoseConvention::kUr:
      return "UR";
  }
  TCPCAL_CHECK_MSG(false, "bad PoseConvention " << static_cast<int>(convention));
  return "";
}

PoseConvention ParsePoseConvention(std::string_view name, const std::string& context) {
  for (PoseConvention c : {PoseConvention::kAbb, PoseConvention::kKuka, PoseConvention::kFanuc,
                           PoseConvention::kYaskawa, PoseConvention::kUr}) {
    if (EqualsIgnoreCase(Trim(name), PoseConventionName(c))) return c;
  }
  ThrowInputError(
      context, 0, "",
      "unknown pose convention " + Excerpt(name) + " (expected abb, kuka, fanuc, yaskawa or ur)");
}

const std::vector<std::string>& VendorPoseFieldNames(PoseConvention convention) {
  static const std::vector<std::string> kAbb = {"x", "y", "z", "q1", "q2", "q3", "q4"};
  static const std::vector<std::string> kKuka = {"X", "Y", "Z", "A", "B", "C"};
  static const std::vector<std::string> kFanuc = {"X", "Y", "Z", "W", "P", "R"};
  static const std::vector<std::string> kYaskawa = {"X", "Y", "Z", "Rx", "Ry", "Rz"};
  static const std::vector<std::string> kUr = {"x", "y", "z", "rx", "ry", "rz"};
  switch (convention) {
    case PoseConvention::kAbb:
      return kAbb;
    case PoseConvention::kKuka:
      return kKuka;
    case PoseConvention::kFanuc:
      return kFanuc;
    case PoseConvention::kYaskawa:
      return kYaskawa;
    case PoseConvention::kUr:
      return kUr;
  }
  TCPCAL_CHECK_MSG(false, "bad PoseConvention " << static_cast<int>(convention));
  return kAbb;
}

// ---------------------------------------------------------------------------------------------
// Numbers

std::vector<double> ToVendorPoseNumbers(const Rigid3& target_from_source,
                                        PoseConvention convention) {
  const Eigen::Vector3d& t_mm = target_from_source.translation;
  switch (convention) {
    case PoseConvention::kAbb: {
      const Eigen::Quaterniond q = CanonicalAbbQuaternion(target_from_source.rotation);
      return {t_mm.x(), t_mm.y(), t_mm.z(), q.w(), q.x(), q.y(), q.z()};
    }
    case PoseConvention::kKuka:
    case PoseConvention::kFanuc:
    case PoseConvention::kYaskawa: {
      const Eigen::Vector3d abc_deg = EulerZyxDegFromQuaternion(target_from_source.rotation);
      // The map (a, b, c) <-> vendor order is its own inverse.
      const Eigen::Vector3d angles_deg = ZyxFromVendorAngles(convention, abc_deg);
      return {t_mm.x(), t_mm.y(), t_mm.z(), angles_deg[0], angles_deg[1], angles_deg[2]};
    }
    case PoseConvention::kUr: {
      const Eigen::Vector3d t_m = t_mm / 1000.0;
      const Eigen::Vector3d rvec = CanonicalUrRotationVector(target_from_source.rotation);
      return {t_m.x(), t_m.y(), t_m.z(), rvec.x(), rvec.y(), rvec.z()};
    }
  }
  TCPCAL_CHECK_MSG(false, "bad PoseConvention " << static_cast<int>(convention));
  return {};
}

Rigid3 FromVendorPoseNumbers(PoseConvention convention, const std::vector<double>& numbers,
                             const std::string& context) {
  const ErrorSink errors(context, convention);
  const std::vector<std::string>& names = VendorPoseFieldNames(convention);
  if (numbers.size() != names.size()) {
    errors.Fail("expected " + std::to_string(names.size()) + " numbers (" +
                JoinFields(convention, 0, names.size()) + "), got " +
                std::to_string(numbers.size()));
  }
  for (size_t i = 0; i < numbers.size(); ++i) {
    if (!std::isfinite(numbers[i])) errors.Fail(names[i], "not a finite number");
  }
  // Bounds before any arithmetic: 1e308 is finite, but a rotation or a product of it is not.
  if (convention != PoseConvention::kUr) {
    for (int i = 0; i < 3; ++i) {
      if (std::abs(numbers[i]) > kMaxInputPosition_mm) {
        char buffer[200];
        std::snprintf(buffer, sizeof(buffer),
                      "%g mm is beyond +-%g mm: no robot cell is larger than 100 m (a unit slip "
                      "or a corrupt number?)",
                      numbers[i], kMaxInputPosition_mm);
        errors.Fail(names[i], buffer);
      }
    }
  }
  if (convention == PoseConvention::kKuka || convention == PoseConvention::kFanuc ||
      convention == PoseConvention::kYaskawa) {
    for (int i = 3; i < 6; ++i) {
      if (std::abs(numbers[i]) > kMaxInputAngle_deg) {
        char buffer[200];
        std::snprintf(buffer, sizeof(buffer),
                      "%g deg is beyond +-%g deg: more than ten turns is no controller's angle",
                      numbers[i], kMaxInputAngle_deg);
        errors.Fail(names[i], buffer);
      }
    }
  }
  const Eigen::Vector3d xyz(numbers[0], numbers[1], numbers[2]);
  switch (convention) {
    case PoseConvention::kAbb: {
      const Eigen::Quaterniond q(numbers[3], numbers[4], numbers[5], numbers[6]);
      const double norm = q.norm();
      if (!(std::abs(norm - 1.0) <= kAbbQuaternionNormTolerance)) {
        char buffer[256];
        std::snprintf(buffer, sizeof(buffer),
                      "quaternion [q1,q2,q3,q4] = [%g,%g,%g,%g] has norm %.6g; it must be a unit "
                      "quaternion (norm 1 within %g), q1 = w",
                      q.w(), q.x(), q.y(), q.z(), norm, kAbbQuaternionNormTolerance);
        errors.Fail(buffer);
      }
      return Rigid3(q.normalized(), xyz);
    }
    case PoseConvention::kKuka:
    case PoseConvention::kFanuc:
    case PoseConvention::kYaskawa: {
      const Eigen::Vector3d angles_deg(numbers[3], numbers[4], numbers[5]);
      return Rigid3(QuaternionFromEulerZyxDeg(ZyxFromVendorAngles(convention, angles_deg)), xyz);
    }
    case PoseConvention::kUr: {
      for (int i = 0; i < 3; ++i) {
        if (std::abs(xyz[i]) > kUrMaxPlausibleMetres) {
          char buffer[256];
          std::snprintf(buffer, sizeof(buffer),
                        "%g m is beyond %g m: UR poses are in metres (millimetres here? %g mm is "
                        "%g m)",
                        xyz[i], kUrMaxPlausibleMetres, xyz[i], xyz[i] / 1000.0);
          errors.Fail(names[i], buffer);
        }
      }
      const Eigen::Vector3d rvec(numbers[3], numbers[4], numbers[5]);
      if (rvec.norm() > kUrMaxPlausibleRotationVector) {
        char buffer[256];
        std::snprintf(buffer, sizeof(buffer),
                      "rotation vector (rx,ry,rz) has length %g rad, beyond 2 pi: UR rotation "
                      "vectors are in radians (degrees here?)",
                      rvec.norm());
        errors.Fail(buffer);
      }
      return Rigid3::FromRotationVector(rvec, xyz * 1000.0);
    }
  }
  TCPCAL_CHECK_MSG(false, "bad PoseConvention " << static_cast<int>(convention));
  return {};
}

// ---------------------------------------------------------------------------------------------
// Formatting

std::string FormatVendorPose(const Rigid3& target_from_source, PoseConvention convention) {
  const std::vector<double> n = ToVendorPoseNumbers(target_from_source, convention);
  std::array<std::string, 7> s;
  for (size_t i = 0; i < n.size(); ++i) s[i] = FormatFixed6(n[i]);
  // An Euler angle just above -180 deg is a half turn that rounding happened to put on the
  // other side; printed, it gets the one spelling the numbers use for an exact half turn.
  if (convention == PoseConvention::kKuka || convention == PoseConvention::kFanuc ||
      convention == PoseConvention::kYaskawa) {
    for (size_t i = 3; i < 6; ++i) {
      if (s[i] == "-180.000000") s[i] = "180.000000";
    }
  }
  switch (convention) {
    case PoseConvention::kAbb:
      return "[[" + s[0] + "," + s[1] + "," + s[2] + "],[" + s[3] + "," + s[4] + "," + s[5] + "," +
             s[6] + "]]";
    case PoseConvention::kKuka:
      return "{X " + s[0] + ",Y " + s[1] + ",Z " + s[2] + ",A " + s[3] + ",B " + s[4] + ",C " +
             s[5] + "}";
    case PoseConvention::kFanuc:
      return "X " + s[0] + " Y " + s[1] + " Z " + s[2] + " W " + s[3] + " P " + s[4] + " R " + s[5];
    case PoseConvention::kYaskawa:
      return "X " + s[0] + " Y " + s[1] + " Z " + s[2] + " Rx " + s[3] + " Ry " + s[4] + " Rz " +
             s[5];
    case PoseConvention::kUr:
      return "p[" + s[0] + "," + s[1] + "," + s[2] + "," + s[3] + "," + s[4] + "," + s[5] + "]";
  }
  TCPCAL_CHECK_MSG(false, "bad PoseConvention " << static_cast<int>(convention));
  return "";
}

// ---------------------------------------------------------------------------------------------
// Parsing

namespace {

// ABB RAPID: a nested bracket list whose leaves are tokens (numbers, TRUE/FALSE).
struct RapidNode {
  bool is_list = false;
  std::string_view token;
  std::vector<RapidNode> items;
};

RapidNode ParseRapidValue(Cursor& cursor, int depth, const ErrorSink& errors) {
  if (depth > kMaxAbbNesting) errors.Fail("brackets nested deeper than any RAPID data type");
  RapidNode node;
  if (cursor.TryConsume('[')) {
    node.is_list = true;
    if (cursor.TryConsume(']')) return node;
    do {
      node.items.push_back(ParseRapidValue(cursor, depth + 1, errors));
    } while (cursor.TryConsume(','));
    cursor.Expect(']', "to close a list");
    return node;
  }
  const std::string found = cursor.Found();
  node.token = cursor.NumberToken();
  if (node.token.empty()) errors.Fail("expected a number or '[', found " + found);
  return node;
}

bool IsNumberList(const RapidNode& node, size_t size) {
  if (!node.is_list || node.items.size() != size) return false;
  return std::all_of(node.items.begin(), node.items.end(),
                     [](const RapidNode& item) { return !item.is_list; });
}

std::string DescribeRapid(const RapidNode& node) {
  if (!node.is_list) return Excerpt(node.token);
  return "a list of " + std::to_string(node.items.size());
}

// pose = [[x,y,z],[q1,q2,q3,q4]] -> the seven numbers.
std::vector<double> RapidPoseNumbers(const RapidNode& pose, const std::string& what,
                                     const ErrorSink& errors) {
  if (!pose.is_list || pose.items.size() != 2) {
    errors.Fail(what + " must be [[x,y,z],[q1,q2,q3,q4]], got " + DescribeRapid(pose));
  }
  if (!IsNumberList(pose.items[0], 3)) {
    errors.Fail("trans", "expected [x,y,z] (3 numbers, mm), got " + DescribeRapid(pose.items[0]));
  }
  if (!IsNumberList(pose.items[1], 4)) {
    errors.Fail("rot",
                "expected [q1,q2,q3,q4] (4 numbers, q1 = w), got " + DescribeRapid(pose.items[1]));
  }
  const std::vector<std::string>& names = VendorPoseFieldNames(PoseConvention::kAbb);
  std::vector<double> numbers;
  for (int part = 0; part < 2; ++part) {
    for (const RapidNode& item : pose.items[part].items) {
      numbers.push_back(ParseNumber(item.token, names[numbers.size()], errors));
    }
  }
  return numbers;
}

Rigid3 ParseAbb(std::string_view text, const std::string& context) {
  const ErrorSink errors(context, PoseConvention::kAbb);
  std::string_view body = Trim(StripComment(text, '!'));
  if (body.empty()) errors.Fail("empty text");

  // "[LOCAL] CONST|PERS|VAR <type> <name> := <literal>;" declares; a bare literal does not.
  std::string declared_type;
  const size_t assign = body.find(":=");
  if (assign != std::string_view::npos) {
    std::vector<std::string_view> words;
    std::string_view head = body.substr(0, assign);
    while (!(head = Trim(head)).empty()) {
      size_t end = 0;
      while (end < head.size() && !IsSpace(head[end])) ++end;
      words.push_back(head.substr(0, end));
      head.remove_prefix(end);
    }
    if (words.empty()) errors.Fail("nothing before ':='");
    const std::string_view name = words.back();
    if (!std::all_of(name.begin(), name.end(), IsIdentChar)) {
      errors.Fail("unsupported name " + Excerpt(name) + " (arrays of poses are not supported)");
    }
    if (words.size() >= 2) {
      const std::string_view type = words[words.size() - 2];
      if (!EqualsIgnoreCase(type, "robtarget") && !EqualsIgnoreCase(type, "pose") &&
          !EqualsIgnoreCase(type, "tooldata")) {
        errors.Fail("unsupported RAPID data type " + Excerpt(type) +
                    " (expected robtarget, pose or tooldata)");
      }
      declared_type = std::string(type);
      std::transform(declared_type.begin(), declared_type.end(), declared_type.begin(),
                     [](unsigned char ch) { return std::tolower(ch); });
      for (size_t i = 0; i + 2 < words.size(); ++i) {
        const std::string_view w = words[i];
        if (!EqualsIgnoreCase(w, "CONST") && !EqualsIgnoreCase(w, "PERS") &&
            !EqualsIgnoreCase(w, "VAR") && !EqualsIgnoreCase(w, "LOCAL") &&
            !EqualsIgnoreCase(w, "TASK")) {
          errors.Fail("unexpected " + Excerpt(w) +
                      " in the declaration (expected CONST, PERS, VAR, LOCAL or TASK)");
        }
      }
    }
    body = body.substr(assign + 2);
  }

  Cursor cursor(body, errors);
  if (cursor.Peek() != '[') {
    errors.Fail("expected a RAPID literal starting with '[', found " + cursor.Found());
  }
  const RapidNode top = ParseRapidValue(cursor, 0, errors);
  cursor.TryConsume(';');
  if (!cursor.AtEnd()) errors.Fail("unexpected text after the literal: " + Excerpt(cursor.Rest()));

  const size_t parts = top.items.size();
  const bool is_tooldata = declared_type == "tooldata" ||
                           (declared_type.empty() && parts == 3 && !top.items[0].is_list &&
                            (EqualsIgnoreCase(top.items[0].token, "TRUE") ||
                             EqualsIgnoreCase(top.items[0].token, "FALSE")));
  std::vector<double> numbers;
  if (is_tooldata) {
    // [robhold, tframe, tload]: the tool frame in tool0's (the flange's) frame.
    if (parts != 3 || top.items[0].is_list ||
        !(EqualsIgnoreCase(top.items[0].token, "TRUE") ||
          EqualsIgnoreCase(top.items[0].token, "FALSE")) ||
        !top.items[2].is_list) {
      errors.Fail(
          "a tooldata must be [robhold,[[x,y,z],[q1,q2,q3,q4]],[tload]] with robhold "
          "TRUE or FALSE, got " +
          Excerpt(body));
    }
    numbers = RapidPoseNumbers(top.items[1], "the tframe", errors);
  } else if (declared_type == "pose" || (declared_type.empty() && parts == 2)) {
    numbers = RapidPoseNumbers(top, "a pose", errors);
  } else if (declared_type == "robtarget" || (declared_type.empty() && parts == 4)) {
    if (parts != 4) {
      errors.Fail(
          "a robtarget must be [[x,y,z],[q1,q2,q3,q4],[cf1,cf4,cf6,cfx],[e1,...,e6]], "
          "got " +
          std::to_string(parts) + " parts");
    }
    if (!IsNumberList(top.items[2], 4)) {
      errors.Fail("robconf", "expected [cf1,cf4,cf6,cfx], got " + DescribeRapid(top.items[2]));
    }
    if (!IsNumberList(top.items[3], 6)) {
      errors.Fail("extax",
                  "expected [e1,...,e6] (9E9 for no axis), got " + DescribeRapid(top.items[3]));
    }
    RapidNode trans_rot;
    trans_rot.is_list = true;
    trans_rot.items = {top.items[0], top.items[1]};
    numbers = RapidPoseNumbers(trans_rot, "a robtarget's trans and rot", errors);
  } else {
    errors.Fail(
        "expected a pose [[x,y,z],[q1,q2,q3,q4]], a robtarget (4 parts) or a tooldata "
        "[robhold,[[x,y,z],[q1,q2,q3,q4]],[tload]], got " +
        DescribeRapid(top));
  }
  return FromVendorPoseNumbers(PoseConvention::kAbb, numbers, context);
}

bool IsKukaCartesianType(std::string_view type) {
  return EqualsIgnoreCase(type, "FRAME") || EqualsIgnoreCase(type, "POS") ||
         EqualsIgnoreCase(type, "E6POS");
}
bool IsKukaAxisType(std::string_view type) {
  return EqualsIgnoreCase(type, "AXIS") || EqualsIgnoreCase(type, "E6AXIS");
}

Rigid3 ParseKuka(std::string_view text, const std::string& context) {
  const ErrorSink errors(context, PoseConvention::kKuka);
  const std::string_view body = Trim(text);
  const size_t open = body.find('{');
  if (open == std::string_view::npos) {
    errors.Fail("expected an aggregate {X ..,Y ..,Z ..,A ..,B ..,C ..}, got " + Excerpt(body));
  }
  const size_t close = body.find('}', open);
  if (close == std::string_view::npos) errors.Fail("missing '}' in " + Excerpt(body));
  if (body.find('{', open + 1) < close) errors.Fail("nested '{' in " + Excerpt(body));
  // After the aggregate only a ";" comment may follow.
  const std::string_view tail = Trim(body.substr(close + 1));
  if (!tail.empty() && tail.front() != ';') {
    errors.Fail("unexpected text after '}': " + Excerpt(tail));
  }

  // "[DECL] [GLOBAL] [FRAME|POS|E6POS] NAME =", "TOOL_DATA[1]=", "$TOOL=" or nothing.
  std::string_view head = Trim(body.substr(0, open));
  if (!head.empty()) {
    if (head.back() != '=') {
      errors.Fail("expected 'NAME=' before the aggregate, found " + Excerpt(head));
    }
    head.remove_suffix(1);
    std::vector<std::string_view> words;
    while (!(head = Trim(head)).empty()) {
      size_t end = 0;
      while (end < head.size() && !IsSpace(head[end])) ++end;
      words.push_back(head.substr(0, end));
      head.remove_prefix(end);
    }
    if (words.empty()) errors.Fail("nothing before '='");
    for (size_t i = 0; i + 1 < words.size(); ++i) {
      const std::string_view w = words[i];
      if (IsKukaAxisType(w)) {
        errors.Fail(std::string(w) + " is an axis (joint) position, not a Cartesian pose");
      }
      if (!EqualsIgnoreCase(w, "DECL") && !EqualsIgnoreCase(w, "GLOBAL") &&
          !IsKukaCartesianType(w)) {
        errors.Fail("unexpected " + Excerpt(w) +
                    " before the aggregate (expected DECL, GLOBAL, FRAME, POS or E6POS)");
      }
    }
    const std::string_view name = words.back();
    const bool name_ok = std::all_of(name.begin(), name.end(), [](char ch) {
      return IsIdentChar(ch) || ch == '[' || ch == ']' || ch == ',';
    });
    if (!name_ok) errors.Fail("unexpected variable name " + Excerpt(name));
  }

  std::string_view inside = Trim(body.substr(open + 1, close - open - 1));
  // "{E6POS: X 1, ...}": a type-tagged aggregate.
  const size_t colon = inside.find(':');
  if (colon != std::string_view::npos) {
    const std::string_view type = Trim(inside.substr(0, colon));
    if (IsKukaAxisType(type)) {
      errors.Fail(std::string(type) + " is an axis (joint) position, not a Cartesian pose");
    }
    if (!IsKukaCartesianType(type)) {
      errors.Fail("unexpected aggregate type " + Excerpt(type) + " (expected FRAME, POS or E6POS)");
    }
    inside = inside.substr(colon + 1);
  }

  const std::vector<std::string>& names = VendorPoseFieldNames(PoseConvention::kKuka);
  std::array<std::optional<double>, 6> values;
  bool has_axis_keys = false;
  while (true) {
    const size_t comma = inside.find(',');
    const std::string_view entry = Trim(inside.substr(0, comma));
    if (entry.empty()) errors.Fail("empty entry in " + Excerpt(body) + " (two commas?)");
    // "X 1.5" or "X1.5": a key then a value; "E1 0" keeps its digit only with the space.
    size_t key_end = 0;
    const bool spaced = std::any_of(entry.begin(), entry.end(), IsSpace);
    if (spaced) {
      while (key_end < entry.size() && !IsSpace(entry[key_end])) ++key_end;
    } else {
      while (key_end < entry.size() && (IsAlpha(entry[key_end]) || entry[key_end] == '$')) {
        ++key_end;
      }
    }
    const std::string_view key = entry.substr(0, key_end);
    const std::string_view value = Trim(entry.substr(key_end));
    if (key.empty()) errors.Fail("entry " + Excerpt(entry) + " has no key");
    if (key.size() == 2 && (key[0] == 'A' || key[0] == 'a') && key[1] >= '1' && key[1] <= '6') {
      has_axis_keys = true;
    }
    for (size_t i = 0; i < names.size(); ++i) {
      if (!EqualsIgnoreCase(key, names[i])) continue;
      if (values[i].has_value()) errors.Fail(names[i], "given twice in " + Excerpt(body));
      values[i] = ParseNumber(value, names[i], errors);
    }
    if (comma == std::string_view::npos) break;
    inside.remove_prefix(comma + 1);
  }
  std::vector<double> numbers;
  for (size_t i = 0; i < names.size(); ++i) {
    if (!values[i].has_value()) {
      if (has_axis_keys) {
        errors.Fail("{A1 ..,A2 .., ...} is an axis (joint) position, not a Cartesian pose");
      }
      errors.Fail(names[i], "missing in " + Excerpt(body) + " (expected X, Y, Z, A, B, C)");
    }
    numbers.push_back(*values[i]);
  }
  return FromVendorPoseNumbers(PoseConvention::kKuka, numbers, context);
}

// Fanuc and Yaskawa: "KEY [=] VALUE [unit]" six times, spaces and/or commas between.
Rigid3 ParseKeyValues(PoseConvention convention, std::string_view text,
                      const std::string& context) {
  const ErrorSink errors(context, convention);
  const std::vector<std::string>& names = VendorPoseFieldNames(convention);
  const std::string keys = JoinFields(convention, 0, names.size());
  Cursor cursor(text, errors);
  std::array<std::optional<double>, 6> values;
  while (true) {
    while (cursor.TryConsume(',')) {
    }
    if (cursor.AtEnd()) break;
    const std::string found = cursor.Found();
    const std::string_view key = cursor.Letters();
    if (key.empty()) errors.Fail("expected a key (" + keys + "), found " + found);
    size_t index = names.size();
    for (size_t i = 0; i < names.size(); ++i) {
      if (EqualsIgnoreCase(key, names[i])) index = i;
    }
    if (index == names.size()) {
      errors.Fail("unknown key " + Excerpt(key) + " (expected one of " + keys + ")");
    }
    const std::string& name = names[index];
    if (values[index].has_value()) errors.Fail(name, "given twice");
    cursor.TryConsume('=');
    values[index] = ParseNumber(cursor.NumberToken(), name, errors);
    // An optional unit, which must be the vendor's.
    const char next = cursor.Peek();
    if (IsAlpha(next)) {
      const std::string_view rest = cursor.Rest();
      size_t n = 0;
      while (n < rest.size() && IsAlpha(rest[n])) ++n;
      const std::string_view word = rest.substr(0, n);
      const bool is_unit = EqualsIgnoreCase(word, "mm") || EqualsIgnoreCase(word, "deg") ||
                           EqualsIgnoreCase(word, "m") || EqualsIgnoreCase(word, "cm") ||
                           EqualsIgnoreCase(word, "rad") || EqualsIgnoreCase(word, "in");
      if (is_unit) {
        cursor.Letters();
        const char* want = index < 3 ? "mm" : "deg";
        if (!EqualsIgnoreCase(word, want)) {
          errors.Fail(name, "unit " + Excerpt(word) + ": " + PoseConventionDisplayName(convention) +
                                (index < 3 ? " positions" : " angles") + " are in " + want);
        }
      }
    }
  }
  std::vector<double> numbers;
  for (size_t i = 0; i < names.size(); ++i) {
    if (!values[i].has_value()) errors.Fail(names[i], "missing (expected " + keys + ")");
    numbers.push_back(*values[i]);
  }
  return FromVendorPoseNumbers(convention, numbers, context);
}

Rigid3 ParseUr(std::string_view text, const std::string& context) {
  const ErrorSink errors(context, PoseConvention::kUr);
  Cursor cursor(StripComment(text, '#'), errors);
  bool in_set_tcp = false;
  if (cursor.Peek() == '[') {
    errors.Fail("expected p[x,y,z,rx,ry,rz]; a list without 'p' is joint angles in URScript");
  }
  std::string found = cursor.Found();
  std::string_view word = cursor.Identifier();
  if (word == "set_tcp") {
    cursor.Expect('(', "after set_tcp");
    in_set_tcp = true;
    found = cursor.Found();
    word = cursor.Identifier();
  } else if (!word.empty() && word != "p") {
    cursor.Expect('=', "after the variable name " + std::string(word));
    found = cursor.Found();
    word = cursor.Identifier();
  }
  if (word != "p") errors.Fail("expected p[x,y,z,rx,ry,rz], found " + found);
  cursor.Expect('[', "after 'p'");
  const std::vector<std::string>& names = VendorPoseFieldNames(PoseConvention::kUr);
  std::vector<std::string_view> tokens;
  do {
    tokens.push_back(cursor.NumberToken());
    if (tokens.back().empty()) errors.Fail("expected a number, found " + cursor.Found());
  } while (cursor.TryConsume(','));
  cursor.Expect(']', "to close p[...]");
  if (tokens.size() != names.size()) {
    errors.Fail("p[...] has " + std::to_string(tokens.size()) +
                " numbers, expected 6 (x,y,z in m, rx,ry,rz in rad)");
  }
  if (in_set_tcp) cursor.Expect(')', "to close set_tcp(");
  if (!cursor.AtEnd()) errors.Fail("unexpected text after the pose: " + Excerpt(cursor.Rest()));
  std::vector<double> numbers;
  for (size_t i = 0; i < tokens.size(); ++i) {
    numbers.push_back(ParseNumber(tokens[i], names[i], errors));
  }
  return FromVendorPoseNumbers(PoseConvention::kUr, numbers, context);
}

}  // namespace

Rigid3 ParseVendorPose(PoseConvention convention, std::string_view text,
                       const std::string& context) {
  switch (convention) {
    case PoseConvention::kAbb:
      return ParseAbb(text, context);
    case PoseConvention::kKuka:
      return ParseKuka(text, context);
    case PoseConvention::kFanuc:
    case PoseConvention::kYaskawa:
      return ParseKeyValues(convention, text, context);
    case PoseConvention::kUr:
      return ParseUr(text, context);
  }
  TCPCAL_CHECK_MSG(false, "bad PoseConvention " << static_cast<int>(convention));
  return {};
}

}  // namespace tcpcal
