// Building blocks of tcpcal's self-contained HTML documents: text escaping, number formatting
// and images embedded as data: URIs. Everything produced here is also well-formed XML (only the
// five XML entities, quoted attributes), so the report parses with a strict XML parser and
// renders in a browser without fetching anything.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <string_view>

#include "tcpcal/util/number_format.h"  // FormatFixed, used with every builder here

namespace tcpcal {

// Text for an HTML/XML text node or a quoted attribute value: & < > " ' become entities, and
// control characters other than tab, newline and carriage return (invalid in XML 1.0) become
// U+FFFD. Bytes >= 0x80 are passed through (the document is UTF-8).
std::string EscapeHtml(std::string_view text);

// RFC 4648 base64 with padding, no line breaks.
std::string Base64Encode(std::string_view bytes);

// An 8-bit image (CV_8UC1, CV_8UC3 BGR or CV_8UC4 BGRA; CHECKed, non-empty) as
// "data:image/png;base64,...".
std::string PngDataUri(const cv::Mat& image);

}  // namespace tcpcal
