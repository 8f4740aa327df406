#include "tcpcal/util/message_list.h"

#include <cctype>
#include <map>
#include <optional>

namespace tcpcal {
namespace {

// An id split into its prefix and trailing number ("o09" -> "o", 9, width 2).
struct SplitId {
  std::string prefix;
  long number = -1;  // -1: no trailing digits
  size_t width = 0;
};

SplitId Split(const std::string& id) {
  size_t k = id.size();
  while (k > 0 && std::isdigit(static_cast<unsigned char>(id[k - 1]))) --k;
  SplitId out;
  out.prefix = id.substr(0, k);
  const std::string digits = id.substr(k);
  if (digits.empty() || digits.size() > 9) return out;
  out.number = std::stol(digits);
  out.width = digits.size();
  return out;
}

// b follows a in a range: the same prefix, the next number, and the same zero-padded width
// unless neither is padded ("9", "10").
bool Follows(const SplitId& a, const SplitId& b) {
  if (a.number < 0 || b.number != a.number + 1 || a.prefix != b.prefix) return false;
  const bool padded = (a.width > 1 && std::to_string(a.number).size() < a.width) ||
                      (b.width > 1 && std::to_string(b.number).size() < b.width);
  return a.width == b.width || !padded;
}

struct PoseMessage {
  std::string verb;  // "skipped" or "rejected pose"
  std::string id;
  std::string reason;
};

// "skipped <id>: <reason>" or "rejected pose <id> <reason>".
std::optional<PoseMessage> ParsePoseMessage(const std::string& message) {
  for (const std::string verb : {"skipped ", "rejected pose "}) {
    if (message.compare(0, verb.size(), verb) != 0) continue;
    const size_t start = verb.size();
    size_t end = start;
    while (end < message.size() && message[end] != ' ' && message[end] != ':') ++end;
    if (end == start || end >= message.size()) return std::nullopt;
    size_t reason = end;
    if (message[reason] == ':') ++reason;
    while (reason < message.size() && message[reason] == ' ') ++reason;
    return PoseMessage{verb.substr(0, verb.size() - 1), message.substr(start, end - start),
                       message.substr(reason)};
  }
  return std::nullopt;
}

// What a reason says with its file names and numbers set aside (a word holding a '/' or a '.'
// followed by letters as "FILE", every run of digits, signs and points as '#'), cut to its first
// clauses: two poses skipped for "left/o01.png: no target accepted: candidate at (1.2, 3.4)" and
// "left/o02.png: ... (5.6, 7.8)" say the same.
std::string Shape(const std::string& reason) {
  constexpr size_t kShapeChars = 64;
  std::string words;
  size_t start = 0;
  while (start < reason.size()) {
    size_t end = reason.find(' ', start);
    if (end == std::string::npos) end = reason.size();
    std::string word = reason.substr(start, end - start);
    const size_t colon = word.size() > 1 && word.back() == ':' ? 1 : 0;
    const bool file = word.find('/') != std::string::npos ||
                      word.find(".png") != std::string::npos ||
                      word.find(".jpg") != std::string::npos;
    if (file) word = std::string("FILE") + (colon ? ":" : "");
    words += (words.empty() ? "" : " ") + word;
    start = end + 1;
  }
  std::string out;
  bool in_number = false;
  for (char c : words) {
    const bool numeric = std::isdigit(static_cast<unsigned char>(c)) ||
                         (in_number && (c == '.' || c == 'e' || c == '-' || c == '+'));
    if (numeric) {
      if (!in_number) out += '#';
      in_number = true;
      continue;
    }
    in_number = false;
    out += c;
    if (out.size() >= kShapeChars) break;
  }
  return out;
}

struct Group {
  std::string verb;
  std::vector<std::string> ids;
  std::string first_reason;
  std::vector<size_t> members;  // indices into the messages
};

// One line for a group: "skipped 14 poses (o01-o08, t01-t06), e.g. o01: <reason>".
std::string GroupLine(const Group& g, const std::string& how) {
  constexpr int kMaxRanges = 6;
  const bool skipped = g.verb == "skipped";
  return (skipped ? "skipped " : "rejected ") + std::to_string(g.ids.size()) + " poses (" +
         FormatIdRanges(g.ids, kMaxRanges) + ")" + how + ", e.g. " + g.ids.front() +
         (skipped ? ": " : " ") + g.first_reason;
}

// A message, and whether it is already a group's line.
struct Line {
  std::string text;
  bool group = false;
};

// The pose messages grouped by their reason's shape (or by their verb alone); groups of fewer
// than three (two) stay single lines, as do the other messages.
std::vector<Line> Compact(const std::vector<Line>& lines, bool by_verb_only) {
  std::vector<std::optional<PoseMessage>> parsed;
  for (const Line& l : lines) parsed.push_back(l.group ? std::nullopt : ParsePoseMessage(l.text));
  std::map<std::string, Group> groups;
  std::vector<std::string> order;  // the group keys, by first member
  for (size_t i = 0; i < lines.size(); ++i) {
    if (!parsed[i]) continue;
    const std::string key = parsed[i]->verb + (by_verb_only ? "" : "|" + Shape(parsed[i]->reason));
    auto [it, fresh] = groups.try_emplace(key);
    if (fresh) {
      it->second.verb = parsed[i]->verb;
      it->second.first_reason = parsed[i]->reason;
      order.push_back(key);
    }
    it->second.ids.push_back(parsed[i]->id);
    it->second.members.push_back(i);
  }
  const size_t min_group = by_verb_only ? 2 : 3;
  std::vector<Line> out;
  for (size_t i = 0; i < lines.size(); ++i) {
    if (!parsed[i]) {
      out.push_back(lines[i]);
      continue;
    }
    const std::string key = parsed[i]->verb + (by_verb_only ? "" : "|" + Shape(parsed[i]->reason));
    const Group& g = groups.at(key);
    if (g.members.size() < min_group) {
      out.push_back(lines[i]);
    } else if (g.members.front() == i) {
      out.push_back({GroupLine(g, by_verb_only ? " for several reasons" : ""), true});
    }
  }
  return out;
}

}  // namespace

std::string FormatIdRanges(const std::vector<std::string>& ids, int max_ranges) {
  std::string out;
  int ranges = 0;
  size_t i = 0;
  while (i < ids.size()) {
    size_t j = i;
    while (j + 1 < ids.size() && Follows(Split(ids[j]), Split(ids[j + 1]))) ++j;
    if (ranges == max_ranges) {
      out += ", ... (" + std::to_string(ids.size() - i) + " more)";
      break;
    }
    out += (out.empty() ? "" : ", ") + ids[i];
    if (j > i) out += "-" + ids[j];
    ++ranges;
    i = j + 1;
  }
  return out;
}

std::vector<std::string> CompactPoseMessages(const std::vector<std::string>& messages,
                                             size_t max_lines) {
  if (messages.size() <= max_lines) return messages;
  std::vector<Line> lines;
  for (const std::string& m : messages) lines.push_back({m, false});
  lines = Compact(lines, false);
  // Still too many: the remaining single pose messages of each kind become one line each.
  if (lines.size() > max_lines) lines = Compact(lines, true);
  std::vector<std::string> out;
  for (const Line& l : lines) out.push_back(l.text);
  return out;
}

}  // namespace tcpcal
