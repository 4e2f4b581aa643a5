// "FILE:LINE:COL: " prefixes for messages about a YAML node (lines and columns from 1).
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>

namespace densereward {

inline std::string yaml_location(const std::string& file, const YAML::Node& node) {
  const YAML::Mark m = node.Mark();
  if (m.line < 0) return file + ": ";
  return file + ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1) + ": ";
}

// The message of a YAML syntax error in `text` (the file's contents, named `file`). yaml-cpp
// reports a tab in the indentation as whatever it could not parse next ("illegal map value"), so
// the first line up to the error that is indented with a tab is named.
inline std::string yaml_syntax_error(const std::string& file, const std::string& text, const YAML::ParserException& e) {
  std::string out = file + ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1) +
                    ": YAML syntax error: " + e.msg;
  int line = 1;
  for (size_t start = 0; start < text.size() && line <= e.mark.line + 1; ++line) {
    size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    const size_t indent = text.find_first_not_of(" \t", start);
    if (indent != std::string::npos && indent <= end && text.find('\t', start) < indent)
      return out + " (line " + std::to_string(line) + " is indented with a tab; YAML indents with spaces only)";
    start = end + 1;
  }
  return out;
}

}  // namespace densereward
