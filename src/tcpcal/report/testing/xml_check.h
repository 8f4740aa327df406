// A strict, tiny XML well-formedness checker for tests of generated documents: balanced and
// properly nested elements, quoted and unique attributes, no bare '<' or '&', only the XML
// entities and numeric character references, one root element (after an optional DOCTYPE and
// comments). Enough to prove an HTML report is also XHTML-compatible; not a validating parser.
#pragma once

#include <cctype>
#include <set>
#include <string>
#include <vector>

namespace tcpcal::testing {

// "" when `doc` is well-formed, else what is wrong and the byte offset.
inline std::string XmlWellFormednessError(const std::string& doc) {
  const size_t n = doc.size();
  size_t i = 0;
  std::vector<std::string> stack;
  bool root_seen = false;
  auto at = [&](size_t pos) { return " at offset " + std::to_string(pos); };
  auto starts = [&](const char* s) {
    return doc.compare(i, std::char_traits<char>::length(s), s) == 0;
  };
  auto is_name_start = [](char c) {
    return std::isalpha(static_cast<unsigned char>(c)) || c == '_' || c == ':';
  };
  auto is_name = [&](char c) {
    return is_name_start(c) || std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '.';
  };
  auto skip_space = [&] {
    while (i < n && std::isspace(static_cast<unsigned char>(doc[i]))) ++i;
  };
  auto read_name = [&]() {
    const size_t start = i;
    if (i < n && is_name_start(doc[i])) {
      ++i;
      while (i < n && is_name(doc[i])) ++i;
    }
    return doc.substr(start, i - start);
  };
  // An entity or character reference starting at doc[pos] == '&'; returns its length or 0.
  auto entity_length = [&](size_t pos) -> size_t {
    const size_t semi = doc.find(';', pos);
    if (semi == std::string::npos || semi - pos > 12) return 0;
    const std::string body = doc.substr(pos + 1, semi - pos - 1);
    static const std::set<std::string> kNamed = {"amp", "lt", "gt", "quot", "apos"};
    if (kNamed.count(body)) return semi - pos + 1;
    if (body.size() >= 2 && body[0] == '#') {
      const bool hex = body[1] == 'x';
      const std::string digits = body.substr(hex ? 2 : 1);
      if (digits.empty()) return 0;
      for (char c : digits) {
        if (!(hex ? std::isxdigit(static_cast<unsigned char>(c))
                  : std::isdigit(static_cast<unsigned char>(c)))) {
          return 0;
        }
      }
      return semi - pos + 1;
    }
    return 0;
  };

  while (i < n) {
    if (doc[i] == '<') {
      if (starts("<!--")) {
        const size_t end = doc.find("-->", i + 4);
        if (end == std::string::npos) return "unterminated comment" + at(i);
        i = end + 3;
        continue;
      }
      if (starts("<!DOCTYPE")) {
        if (root_seen) return "DOCTYPE after the root element" + at(i);
        const size_t end = doc.find('>', i);
        if (end == std::string::npos) return "unterminated DOCTYPE" + at(i);
        i = end + 1;
        continue;
      }
      if (starts("</")) {
        const size_t tag_pos = i;
        i += 2;
        const std::string name = read_name();
        skip_space();
        if (i >= n || doc[i] != '>') return "malformed end tag" + at(tag_pos);
        ++i;
        if (stack.empty() || stack.back() != name) {
          return "end tag </" + name + "> does not match <" +
                 (stack.empty() ? std::string("nothing") : stack.back()) + ">" + at(tag_pos);
        }
        stack.pop_back();
        continue;
      }
      const size_t tag_pos = i;
      ++i;
      const std::string name = read_name();
      if (name.empty()) return "bare '<'" + at(tag_pos);
      if (stack.empty() && root_seen) return "second root element <" + name + ">" + at(tag_pos);
      root_seen = true;
      std::set<std::string> attributes;
      while (true) {
        const size_t before = i;
        skip_space();
        if (i >= n) return "unterminated tag <" + name + ">" + at(tag_pos);
        if (starts("/>")) {
          i += 2;
          break;
        }
        if (doc[i] == '>') {
          ++i;
          stack.push_back(name);
          break;
        }
        if (i == before) return "no space before an attribute in <" + name + ">" + at(i);
        const std::string attribute = read_name();
        if (attribute.empty()) return "malformed attribute in <" + name + ">" + at(i);
        if (!attributes.insert(attribute).second) {
          return "duplicate attribute " + attribute + " in <" + name + ">" + at(i);
        }
        skip_space();
        if (i >= n || doc[i] != '=') return "attribute " + attribute + " without a value" + at(i);
        ++i;
        skip_space();
        if (i >= n || (doc[i] != '"' && doc[i] != '\'')) {
          return "unquoted value of " + attribute + at(i);
        }
        const char quote = doc[i++];
        while (i < n && doc[i] != quote) {
          if (doc[i] == '<') return "'<' in the value of " + attribute + at(i);
          if (doc[i] == '&') {
            const size_t len = entity_length(i);
            if (len == 0) return "bad entity in the value of " + attribute + at(i);
            i += len;
          } else {
            ++i;
          }
        }
        if (i >= n) return "unterminated value of " + attribute + at(i);
        ++i;
      }
      continue;
    }
    if (doc[i] == '&') {
      const size_t len = entity_length(i);
      if (len == 0) return "bad entity or bare '&'" + at(i);
      if (stack.empty()) return "text outside the root element" + at(i);
      i += len;
      continue;
    }
    if (stack.empty() && !std::isspace(static_cast<unsigned char>(doc[i]))) {
      return "text outside the root element" + at(i);
    }
    ++i;
  }
  if (!stack.empty()) return "unclosed <" + stack.back() + ">";
  if (!root_seen) return "no root element";
  return "";
}

}  // namespace tcpcal::testing
