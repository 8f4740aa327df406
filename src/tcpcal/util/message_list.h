// Lists of per-pose messages made short enough to read: a calibration with 20 skipped or
// rejected poses says so in a few lines (how many, which, one example of the reason), while the
// full list stays in the JSON output and the report.
#pragma once

#include <string>
#include <vector>

namespace tcpcal {

// "o01-o04, o07, t02-t03" for ids in their given order: runs of ids that share a prefix and
// count up by one in their trailing number ("o09", "o10"; "9", "10") become a range. At most
// `max_ranges` ranges, then ", ... (N more)".
std::string FormatIdRanges(const std::vector<std::string>& ids, int max_ranges);

// Messages about single poses, "skipped <id>: <reason>" and "rejected pose <id> <reason>", that
// say the same thing of three or more poses (the same reason once file names and numbers are set
// aside) become one line: "skipped 14 poses (o01-o08, t01-t06), e.g. o01: <its reason>". Other
// messages are kept as they are, in order. Nothing changes when `messages` has at most `max_lines`.
std::vector<std::string> CompactPoseMessages(const std::vector<std::string>& messages,
                                             size_t max_lines = 12);

}  // namespace tcpcal
